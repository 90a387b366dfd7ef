#pragma once

#include <ompl_mav/collision/DistanceField.h>
#include <ompl_mav/environment/ObstacleDistance.h>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace ompl_mav
{
class OctoMapValidityChecker;

/**
 * Safety as part of what a planner optimises: path length plus a penalty for every metre flown closer
 * than the safety clearance to an obstacle. The cost of a straight motion from a to b is
 *
 *     length(a, b) + w * integral over the segment of phi(c(x)) ds,   phi(c) = clamp((b - c) / b, 0, 1),
 *
 * where c(x) is the clearance (m) of the vehicle at x (distance from the centre to the nearest obstacle
 * minus the vehicle radius), b = bandFactor * s the band (m) over the safety clearance s, and w the weight
 * (dimensionless). A metre flown at b or more costs 1 m, a metre flown in contact costs 1 + w m. The band
 * reaches beyond s (by half of it by default) so that paths a planner has not yet converged on, whose
 * vertices sit anywhere the penalty is low, still keep s. The penalty is soft: a door narrower than
 * radius + 2 s is still passed when it is the way, at a price, where an inflated vehicle could not pass.
 *
 * Every cost is at least the path's length, so the length heuristics of PathLengthOptimizationObjective
 * (costToGo, OMPL's informed samplers, AdaptiveRRTstar's informed rejection) stay admissible; that is why
 * it derives from it.
 *
 * The integral is a midpoint rule on steps of `step` m (default b / 3) where the segment is within the
 * band, and skips the rest by the clearance bound: clearance is 1-Lipschitz along a segment, so after a
 * sample of clearance c >= b no point within c - b of it is penalised. With a DistanceField the O(1)
 * lower bound skips open space (a few array reads a metre) and the exact bit-grid distance answers only
 * near surfaces; with any other ObstacleDistance (the InstanceMap of the replanning loop) every sample
 * is one distance() query. Positions are the first three coordinates of RealVectorStateSpace states or
 * the translation of SE3StateSpace states. Thread-safe: motionCost only reads.
 */
class ClearanceObjective : public ompl::base::PathLengthOptimizationObjective
{
public:
    struct Settings
    {
        double robotRadius{0.3};     ///< m, subtracted from the distance to the nearest obstacle
        double safetyClearance{0.1}; ///< s (m, > 0): the clearance paths are to keep
        double bandFactor{1.5};      ///< b / s (>= 1): the penalty starts at clearance b
        double weight{10.0};         ///< w (>= 0): extra cost per metre flown in contact
        double step{0.0};            ///< integration step (m) in the band; 0 means b / 3
    };

    /** Clearance from a distance field of the map (shared, e.g. FastSphereValidityChecker's). */
    ClearanceObjective(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const DistanceField> field,
                       const Settings& settings);
    /** Clearance from any obstacle distance (its distance() is exact). */
    ClearanceObjective(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const ObstacleDistance> distance, const Settings& settings);

    ompl::base::Cost motionCost(const ompl::base::State* s1, const ompl::base::State* s2) const override;

    /** The penalty part of a straight motion between two positions (m): w * integral of phi. */
    double penalty(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
    /** The clearance (m) at p when it is below `limit` (m); otherwise a lower bound of it, >= limit. */
    double clearanceUpTo(const Eigen::Vector3d& p, double limit) const;

    const Settings& settings() const { return settings_; }
    /** b (m): the clearance below which flight is penalised. */
    double band() const { return band_; }
    Eigen::Vector3d position(const ompl::base::State* state) const;

private:
    void init();

    std::shared_ptr<const DistanceField> field_;
    std::shared_ptr<const ObstacleDistance> distance_;
    Settings settings_;
    double band_{0.15};
    double step_{0.05};
    bool se3_{false};
};

/** The optimisation objectives the project's programs and problem files name: "length" (OMPL's
 *  PathLengthOptimizationObjective) and "clearance" (ClearanceObjective). */
const std::vector<std::string>& objectiveNames();

/**
 * The objective `name` for a space whose validity checker is an OctoMapValidityChecker (as
 * makeSpaceInformation builds): "length", or "clearance" with the checker's radius, safety clearance
 * `safetyClearance` (m, > 0) and `weight`, sharing a FastSphereValidityChecker's distance field or
 * building one from the checker's OcTree over the space's bounds. Throws std::invalid_argument naming an
 * unknown objective, a bad value, or a checker that has no map.
 */
ompl::base::OptimizationObjectivePtr makeObjective(const std::string& name,
                                                   const ompl::base::SpaceInformationPtr& si,
                                                   double safetyClearance, double weight = 10.0);
/** The same with the map's checker given (when the space's own checker wraps it, as the benchmark's
 *  timing wrapper does). */
ompl::base::OptimizationObjectivePtr makeObjective(const std::string& name,
                                                   const ompl::base::SpaceInformationPtr& si,
                                                   const OctoMapValidityChecker& checker,
                                                   double safetyClearance, double weight = 10.0);

} // namespace ompl_mav
