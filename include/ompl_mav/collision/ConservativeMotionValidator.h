#pragma once

#include <ompl/base/MotionValidator.h>

#include <memory>

namespace ompl_mav
{
class OctoMapValidityChecker;

/**
 * Motion validation that never misses a collision of a sphere vehicle: the segment is cut into intervals
 * of at most `step` metres and each interval's midpoint is checked with the sphere inflated by half the
 * interval, so every point of the segment lies within that of a checked sample. A segment that passes
 * within the vehicle radius of an occupied voxel is therefore never valid; false collisions happen only
 * within step/2 of the true surface (2.5 cm at the default 5 cm step). s1 is taken as valid (OMPL's
 * contract), so a 5 cm motion costs one check. A motion that would need more than 10^5 checks (5 km at
 * the default step), or whose length is not finite, is reported invalid without a check.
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
