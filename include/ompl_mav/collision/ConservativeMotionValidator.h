#pragma once

#include <ompl/base/MotionValidator.h>

#include <memory>

namespace ompl_mav
{
class OctoMapValidityChecker;

/** Most intervals one motion check cuts a motion into (65,536: about 0.2 s at the 3 us of an FCL sphere
 *  check beside obstacles): a longer motion (over 3.3 km at the default 5 cm step) is cut
 *  into this many longer intervals, which for a sphere stays conservative (each interval's check grows the
 *  sphere by half its length) and bounds the work of any check; for another geometry the samples are then
 *  farther apart than the step. */
constexpr unsigned kMaxMotionSegments = 1u << 16;
/** Smallest step (m) the motion validators take. */
constexpr double kMinMotionStep = 1e-4;

/** How many intervals no longer than `step` (m) cover `length` (m): at least 1, at most
 *  kMaxMotionSegments; 0 when `length` is not finite (the motion is then invalid). */
unsigned motionSegments(double length, double step);

/**
 * Motion validation that never misses a collision of a sphere vehicle: the segment is cut into intervals
 * of at most `step` metres and each interval's midpoint is checked with the sphere inflated by half the
 * interval, so every point of the segment lies within that of a checked sample. A segment that passes
 * within the vehicle radius of an occupied voxel is therefore never valid; false collisions happen only
 * within step/2 of the true surface (2.5 cm at the default 5 cm step). s1 is taken as valid (OMPL's
 * contract), so a 5 cm motion costs one check.
 *
 * For non-spherical geometries the samples are checked with the plain geometry (orientation
 * interpolated by the space), so the guarantee then holds only up to the step.
 * Thread-safe: only reads shared data. For spheres a check allocates nothing.
 */
class ConservativeMotionValidator : public ompl::base::MotionValidator
{
public:
    ConservativeMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                std::shared_ptr<const OctoMapValidityChecker> checker, double step = 0.05);

    bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
    bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                     std::pair<ompl::base::State*, double>& lastValid) const override;

    /** Largest distance (m) between consecutive checked samples. */
    double step() const { return step_; }

private:
    std::shared_ptr<const OctoMapValidityChecker> checker_;
    double step_;
};

} // namespace ompl_mav
