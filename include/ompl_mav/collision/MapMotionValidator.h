#pragma once

#include <ompl/base/MotionValidator.h>

#include <Eigen/Core>

#include <functional>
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
 *
 * Optionally (setMaxSlope) a motion may climb or descend at most `slope` m per m of horizontal travel,
 * except within a vertical column of `column` m (horizontal displacement at most that): a vehicle whose
 * depth camera looks level sees only a vertical wedge ahead, so a steeper motion flies into space the
 * camera never saw (Replanner: the flights' collisions with the unseen parts of pillars above or below
 * the height they were seen at). setColumnTest() then also judges the exempt motions: straight up or down,
 * the camera sees none of the space ahead of the vehicle, so such a motion is valid only where the test
 * says that space is known (the Replanner: ObservationHistory::columnKnown).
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

    /** Largest |dz| / |dxy| of a valid motion (0: no limit) and the horizontal displacement (m) up to which
     *  a motion is exempt (straight up or down in the vehicle's own column). Throws std::invalid_argument
     *  on negative or non-finite values. Not to be called while planners run. */
    void setMaxSlope(double slope, double column);
    double maxSlope() const { return maxSlope_; }
    /** Whether a motion p1 -> p2 (m) steeper than the slope limit within the column may be flown (empty:
     *  always, the default). Called from the planners' threads at once: it must be thread-safe. Not to be
     *  called while planners run. */
    using ColumnTest = std::function<bool(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2)>;
    void setColumnTest(ColumnTest test) { columnTest_ = std::move(test); }
    /** Whether p1 -> p2 (m) keeps the slope limit (and passes the column test where it applies). */
    bool slopeValid(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) const;

private:
    /** Largest fraction of the segment known free; 1 when the whole motion is valid. */
    double freeFraction(const ompl::base::State* s1, const ompl::base::State* s2) const;

    std::shared_ptr<const MapValidityChecker> checker_;
    double minStep_;
    double maxSlope_{0.0};
    double column_{0.0};
    ColumnTest columnTest_;
};

} // namespace ompl_mav
