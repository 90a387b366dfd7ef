#pragma once

#include <ompl_mav/sampling/EllipsoidLattice.h>

#include <ompl/base/StateSampler.h>
#include <ompl/base/StateValidityChecker.h>

#include <Eigen/Core>

#include <cstdint>

namespace ompl_mav
{

/**
 * The paper's adaptive search space as an OMPL state sampler: sampleUniform picks a point of an
 * EllipsoidLattice uniformly at random and jitters it by at most h/2 per axis of the ellipsoid's frame
 * (h the lattice spacing), so the samples cover the union of the lattice's cells uniformly instead of
 * repeating a finite set; the result is clamped to the bounds. Positions in metres.
 *
 * Spaces: RealVectorStateSpace(3) (the state is the position) and SE3StateSpace (the position part comes
 * from the lattice, the orientation is uniform). The constructor throws std::invalid_argument for any
 * other space; supports() tells beforehand.
 *
 * Fallback to uniform sampling of the bounds (the paper leaves it open): after `fallbackThreshold`
 * consecutive invalid picks, the next sample is uniform over the whole bounds, and the count starts again
 * (a threshold of 0 never falls back; an empty lattice always does). "Consecutive invalid picks" rather
 * than a fixed mixing ratio, because it keeps the planner on the lattice while the
 * lattice is useful and leaves it exactly when the ellipsoid is blocked (the only case where the lattice
 * alone cannot find a path), which keeps the planner complete. A pick is judged invalid either
 *  - by feedback: a planner calls reportInvalid() / reportValid() after checking what it made of the
 *    sample (AdaptiveRRTstar does, so no collision check is spent on the sample itself), or
 *  - by the sampler itself when a validity checker is set (setValidityChecker): sampleUniform then retries
 *    lattice picks until one is valid, up to the threshold. This is the mode for OMPL planners that give no
 *    feedback (e.g. OMPL's RRTstar through StateSpace::setStateSamplerAllocator, see allocator()).
 *
 * sampleUniformNear and sampleGaussian are the space's default sampler's (uniform in the L_inf box of
 * half-width `distance`, resp. Gaussian per coordinate, clamped to the bounds), as OMPL documents them:
 * they are local moves, where an ellipsoid has nothing to add.
 *
 * Not thread-safe (an OMPL sampler belongs to one planner).
 */
class AdaptiveEllipsoidSampler : public ompl::base::StateSampler
{
public:
    AdaptiveEllipsoidSampler(const ompl::base::StateSpace* space, EllipsoidLattice lattice,
                             unsigned fallbackThreshold = 10);

    /** Whether this sampler can work in `space` (RealVectorStateSpace of dimension 3, or SE3StateSpace). */
    static bool supports(const ompl::base::StateSpace* space);

    /** The position bounds (m) of a supported space. */
    static void positionBounds(const ompl::base::StateSpace* space, Eigen::Vector3d& lower,
                               Eigen::Vector3d& upper);
    /** The position (m) of a state of a supported space, and setting it. */
    static Eigen::Vector3d position(const ompl::base::StateSpace* space, const ompl::base::State* state);
    static void setPosition(const ompl::base::StateSpace* space, ompl::base::State* state,
                            const Eigen::Vector3d& p);

    /**
     * An allocator for StateSpace::setStateSamplerAllocator: builds EllipsoidLattice::between(start, goal)
     * in the bounds of the space it is called for. With `si` set, the sampler judges its picks with si's
     * validity checker (for planners that give no feedback).
     */
    static ompl::base::StateSamplerAllocator allocator(const Eigen::Vector3d& start,
                                                       const Eigen::Vector3d& goal, double minRadius = 4.0,
                                                       unsigned order = 4, unsigned fallbackThreshold = 10,
                                                       const ompl::base::SpaceInformationPtr& si = nullptr);

    void sampleUniform(ompl::base::State* state) override;
    void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near, double distance) override;
    void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double stdDev) override;

    /** Feedback from a planner: what it made of the last sample was invalid / valid. */
    void reportInvalid() { ++consecutiveInvalid_; }
    void reportValid() { consecutiveInvalid_ = 0; }

    /** Replaces the lattice (e.g. when start or goal changed). */
    void setLattice(EllipsoidLattice lattice);
    const EllipsoidLattice& lattice() const { return lattice_; }

    void setValidityChecker(ompl::base::StateValidityCheckerPtr checker) { checker_ = std::move(checker); }

    void setFallbackThreshold(unsigned threshold) { fallbackThreshold_ = threshold; }
    unsigned fallbackThreshold() const { return fallbackThreshold_; }

    /** Samples drawn from the lattice / uniformly from the bounds since construction. */
    std::uint64_t latticeSamples() const { return latticeSamples_; }
    std::uint64_t fallbackSamples() const { return fallbackSamples_; }

private:
    void sampleLattice(ompl::base::State* state);

    EllipsoidLattice lattice_;
    ompl::base::StateSamplerPtr default_;
    ompl::base::StateValidityCheckerPtr checker_;
    Eigen::Vector3d lower_;
    Eigen::Vector3d upper_;
    unsigned fallbackThreshold_;
    unsigned consecutiveInvalid_{0};
    std::uint64_t latticeSamples_{0};
    std::uint64_t fallbackSamples_{0};
    bool se3_{false};
};

} // namespace ompl_mav
