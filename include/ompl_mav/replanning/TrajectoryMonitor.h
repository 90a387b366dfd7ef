#pragma once

#include <ompl_mav/environment/ObstacleDistance.h>
#include <ompl_mav/replanning/ObservationHistory.h>
#include <ompl_mav/trajectory/BSplineTrajectory.h>

#include <Eigen/Core>

#include <limits>
#include <memory>

namespace ompl_mav
{

/** Settings of a TrajectoryMonitor (m). */
struct TrajectoryMonitorSettings
{
    /** The check also counts as an obstruction a trajectory sample within this length ahead that none of
     *  the counted depth scans saw (outside each one's field of view, or behind an occupied voxel on the
     *  line of sight), or whose gap to the map was not seen: planning treats unknown space as free, but
     *  the vehicle brakes rather than fly into space its camera has not seen (e.g. climbing beyond the
     *  camera's vertical field of view, or turning faster than the yaw follows). 0 turns the check off. */
    double unseenLookahead{1.0};
};

/** The first obstruction on the remaining part of a trajectory. */
struct Obstruction
{
    enum Kind
    {
        None,      ///< the remaining trajectory is clear
        Collision, ///< a sample closer to the map than the threshold
        Unseen,    ///< a sample within unseenLookahead that no counted scan saw
        UnseenGap, ///< ... whose gap to the map no counted scan saw
    };
    Kind kind{None};
    /** Length (m) along the trajectory to it; +inf for None. */
    double distance{std::numeric_limits<double>::infinity()};
    /** Where it is (m): the sample, or the unobserved point of the gap. */
    Eigen::Vector3d point{Eigen::Vector3d::Zero()};
};

/**
 * The Exec check of the trajectory being flown: walks the remaining trajectory (steps of 5 cm at vMax)
 * against the current map and, near the vehicle, against what the camera has seen (ObservationHistory),
 * and reports the first obstruction. A sample collides when its distance to the map is at most
 * min(robotRadius + planningMargin / 2, plannedRadius - 1 cm). Within unseenLookahead, samples outside the
 * vehicle's own column (horizontal distance above robotRadius) must have been observed, and those more than
 * a diameter away must have their gap to the map observed too; samples within it, above or below the
 * vehicle by more than the camera's vertical wedge covers at robotRadius, must have the space ahead of the
 * sphere known (ObservationHistory::columnKnown): a level camera never sees straight up or down.
 */
class TrajectoryMonitor
{
public:
    /** Lengths in m, vMax in m/s; throws std::invalid_argument naming a bad setting or a null map. */
    TrajectoryMonitor(const TrajectoryMonitorSettings& settings, double robotRadius, double planningMargin,
                      double vMax, std::shared_ptr<const ObstacleDistance> map,
                      const ObservationHistory& observations);

    /** The first obstruction of `trajectory` from its time `from` (s) on; `plannedRadius` is the checker
     *  radius (m) it was planned with, `vehicle` the vehicle's position (m), and `checkUnseen` whether the
     *  unseen checks apply (off while a trajectory from rest waits for the vehicle to turn to it). */
    Obstruction firstObstruction(const BSplineTrajectory& trajectory, double from, double plannedRadius,
                                 const Eigen::Vector3d& vehicle, bool checkUnseen) const;

    const TrajectoryMonitorSettings& settings() const { return settings_; }

private:
    /** The unseen checks of sample p, `along` m ahead; None when it passes them. */
    Obstruction unseenAt(const Eigen::Vector3d& p, double along, const Eigen::Vector3d& vehicle) const;

    TrajectoryMonitorSettings settings_;
    double robotRadius_;
    double planningMargin_;
    double vMax_;
    std::shared_ptr<const ObstacleDistance> map_;
    const ObservationHistory& observations_;
};

} // namespace ompl_mav
