#include <ompl_mav/replanning/TrajectoryMonitor.h>
#include <ompl_mav/util/Arguments.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ompl_mav
{

TrajectoryMonitor::TrajectoryMonitor(const TrajectoryMonitorSettings& settings, double robotRadius,
                                     double planningMargin, double vMax,
                                     std::shared_ptr<const ObstacleDistance> map,
                                     const ObservationHistory& observations)
    : settings_(settings), robotRadius_(robotRadius), planningMargin_(planningMargin), vMax_(vMax),
      map_(std::move(map)), observations_(observations)
{
    if (!map_)
        throw std::invalid_argument("TrajectoryMonitor: null map");
    args::requireNonNegative("Replanner", "setting monitor.unseenLookahead", settings.unseenLookahead);
}

Obstruction TrajectoryMonitor::unseenAt(const Eigen::Vector3d& p, double along,
                                        const Eigen::Vector3d& vehicle) const
{
    const double own = (p - vehicle).head<2>().norm();
    if (along > settings_.unseenLookahead || (own <= robotRadius_ && !observations_.settings().vertical))
        return {};
    // Within the vehicle's own column a point straight above or below is at the apex of every scan's
    // wedge and never counts as seen from here. A climb or descent there needs the space ahead of the
    // sphere known from earlier scans (free voxels of the map, or a counted scan) beyond the height the
    // camera's wedge covers at a radius; closer than that the sample passes (a vertical descent would
    // otherwise brake at once and creep down).
    if (own <= robotRadius_ && observations_.settings().vertical)
    {
        const double dz = p.z() - vehicle.z();
        if (observations_.columnKnown(vehicle, p, robotRadius_))
            return {};
        return {Obstruction::Unseen, along,
                p + Eigen::Vector3d(0.0, 0.0, dz > 0.0 ? robotRadius_ : -robotRadius_)};
    }
    if (!observations_.observed(p))
        return {Obstruction::Unseen, along, p};
    // The gap of a sample less than a diameter ahead is beside the camera, which cannot see it; the check
    // a scan earlier covered it, and the vehicle can still stop before it.
    Eigen::Vector3d gap;
    if (own > 2.0 * robotRadius_ && !observations_.gapObserved(p, robotRadius_, gap))
        return {Obstruction::UnseenGap, along, gap};
    return {};
}

Obstruction TrajectoryMonitor::firstObstruction(const BSplineTrajectory& traj, double from,
                                                double plannedRadius, const Eigen::Vector3d& vehicle,
                                                bool checkUnseen) const
{
    const double threshold = std::min(robotRadius_ + 0.5 * planningMargin_, plannedRadius - 0.01);
    checkUnseen = checkUnseen && settings_.unseenLookahead > 0.0 && observations_.size() > 0;
    const double dt = 0.05 / std::max(0.1, vMax_);
    double along = 0.0;
    Eigen::Vector3d last = traj.position(std::clamp(from, 0.0, traj.duration()));
    for (double tau = std::max(0.0, from);; tau += dt)
    {
        const double t = std::min(tau, traj.duration());
        const Eigen::Vector3d p = traj.position(t);
        along += (p - last).norm();
        last = p;
        if (map_->distance(p) <= threshold)
            return {Obstruction::Collision, along, p};
        if (checkUnseen)
        {
            const Obstruction unseen = unseenAt(p, along, vehicle);
            if (unseen.kind != Obstruction::None)
                return unseen;
        }
        if (t >= traj.duration())
            break;
    }
    return {};
}

} // namespace ompl_mav
