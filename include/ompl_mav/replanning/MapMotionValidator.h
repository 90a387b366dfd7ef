#pragma once

#include <ompl/base/MotionValidator.h>

#include <memory>

namespace ompl_mav
{
class MapValidityChecker;

/**
 * Motion validation against a MapValidityChecker by sphere tracing: where the clearance at a point of the
 * segment is c, the next c metres are free (a distance function is 1-Lipschitz), so the walk jumps by c;
 * a clearance below `minStep` (m) makes the motion invalid. It never misses an obstacle the map holds;
 * false collisions lie within minStep of a surface. In open space one query covers metres, so a motion
 * check costs a few distance queries. Thread-safe when the checker is.
 */
class MapMotionValidator : public ompl::base::MotionValidator
{
public:
    /** Throws std::invalid_argument on a null checker or minStep <= 0. */
    MapMotionValidator(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const MapValidityChecker> checker, double minStep = 0.02);

    bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
    bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                     std::pair<ompl::base::State*, double>& lastValid) const override;

    double minStep() const { return minStep_; }

private:
    /** Largest fraction of the segment known free; 1 when the whole motion is valid. */
    double freeFraction(const ompl::base::State* s1, const ompl::base::State* s2) const;

    std::shared_ptr<const MapValidityChecker> checker_;
    double minStep_;
};

} // namespace ompl_mav
