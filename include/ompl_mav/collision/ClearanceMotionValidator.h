#pragma once

#include <ompl/base/MotionValidator.h>

#include <memory>

namespace ompl_mav
{
class FastSphereValidityChecker;

/**
 * Motion validation by sphere tracing, for sphere vehicles: where the vehicle's clearance at a point of
 * the segment is c > 0, the next c metres of the segment are free (the clearance is 1-Lipschitz), so the
 * walk jumps by c. The clearance comes from the DistanceField's lower bound, and from the exact OcTree
 * distance where the bound is too small; where even the exact clearance is below `minStep` (m) the motion
 * is reported invalid. It never misses an obstacle, and false collisions lie within `minStep` of a
 * surface (2.5 cm by default, as ConservativeMotionValidator's), with far fewer queries than fixed steps:
 * in open space one query covers metres. Thread-safe.
 */
class ClearanceMotionValidator : public ompl::base::MotionValidator
{
public:
    ClearanceMotionValidator(const ompl::base::SpaceInformationPtr& si,
                             std::shared_ptr<const FastSphereValidityChecker> checker,
                             double minStep = 0.025);

    bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
    bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                     std::pair<ompl::base::State*, double>& lastValid) const override;

    double minStep() const { return minStep_; }
    /** Whether motions are sphere-traced through the distance field (false when the checker counts unknown
     *  space as occupied: then fixed steps are checked). A traced motion's free part, checked on its own,
     *  visits the same points and is free again. */
    bool sphereTraced() const;

private:
    /** Walks from s1 towards s2; returns the largest fraction known free (1 when the motion is valid). */
    double freeFraction(const ompl::base::State* s1, const ompl::base::State* s2) const;

    std::shared_ptr<const FastSphereValidityChecker> checker_;
    double minStep_;
};

} // namespace ompl_mav
