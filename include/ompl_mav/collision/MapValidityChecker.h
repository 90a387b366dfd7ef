#pragma once

#include <ompl_mav/environment/ObstacleDistance.h>

#include <ompl/base/StateValidityChecker.h>
#include <ompl/geometric/PathGeometric.h>

#include <Eigen/Core>

#include <memory>

namespace ompl_mav
{

/**
 * Validity and clearance of a sphere vehicle against an ObstacleDistance (typically the InstanceMap, which
 * may change while the vehicle flies): the one adapter from a distance to what the planning stages ask
 * for. clearance(state) is the distance (m) from the sphere's surface (`radius` m) to the nearest obstacle;
 * minimumClearance(path) is its minimum along a geometric path. Space the distance does not cover
 * (unknown, or beyond the InstanceMap's range) is free, as in the paper.
 *
 * isValid delegates to `collision` when one is given (for example the FCL checker, which then stays the
 * authority on collision while ParallelPlan's safety check and the iLQR obstacle cost use this clearance);
 * without it a state is valid when it is in bounds, finite and farther than `radius` from every obstacle.
 *
 * Works on RealVectorStateSpace(3) and SE3StateSpace. Thread-safe as long as the ObstacleDistance is
 * (InstanceMap is, also while it is updated) and the radius is not changed while planners run.
 */
class MapValidityChecker : public ompl::base::StateValidityChecker
{
public:
    /** Throws std::invalid_argument on a null distance, a negative or non-finite radius, or a state space
     *  that is neither RealVectorStateSpace(3) nor SE3StateSpace. */
    MapValidityChecker(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const ObstacleDistance> distance, double radius,
                       ompl::base::StateValidityCheckerPtr collision = nullptr);

    bool isValid(const ompl::base::State* state) const override;
    /** Distance (m) from the sphere's surface to the nearest obstacle; <= 0 in contact; +inf when the map
     *  is empty. */
    double clearance(const ompl::base::State* state) const override;
    double clearance(const Eigen::Vector3d& p) const { return distance_->distance(p) - radius_; }

    /** Minimum clearance (m) over the path's waypoints and points on its segments at most `maxStep` (m)
     *  apart; +inf for an empty path. Throws std::invalid_argument on maxStep <= 0. */
    double minimumClearance(const ompl::geometric::PathGeometric& path, double maxStep = 0.05) const;

    /** The vehicle's position (m) in a state of this space. */
    Eigen::Vector3d position(const ompl::base::State* state) const;

    /** Throws std::invalid_argument on a negative or non-finite radius (m). */
    void setRadius(double radius);
    double radius() const { return radius_; }
    const ObstacleDistance& distance() const { return *distance_; }
    std::shared_ptr<const ObstacleDistance> distancePtr() const { return distance_; }

private:
    std::shared_ptr<const ObstacleDistance> distance_;
    double radius_{0.0};
    ompl::base::StateValidityCheckerPtr collision_;
    bool isSE3_{false};
};

} // namespace ompl_mav
