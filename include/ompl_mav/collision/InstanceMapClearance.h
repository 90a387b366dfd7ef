#pragma once

#include <ompl_mav/environment/ObstacleDistance.h>

#include <ompl/base/StateValidityChecker.h>
#include <ompl/geometric/PathGeometric.h>

#include <Eigen/Core>

#include <memory>

namespace ompl_mav
{

/**
 * Adapter from an ObstacleDistance (typically the InstanceMap) to what the planning stages ask for: a
 * StateValidityChecker whose clearance(state) is the distance (m) from the vehicle's surface (a sphere of
 * `robotRadius` m) to the nearest obstacle, and the minimum clearance along a geometric path. Install it
 * with si->setStateValidityChecker so ParallelPlan's safety check uses it; give its distance() to the
 * iLQR obstacle cost.
 *
 * isValid delegates to `collision` when one is given (the FCL checker stays the authority on collision);
 * without it a state is valid when it is in bounds, finite and its clearance is positive.
 * Works on RealVectorStateSpace(3) and SE3StateSpace. Thread-safe if the ObstacleDistance is.
 */
class InstanceMapClearance : public ompl::base::StateValidityChecker
{
public:
    /** Throws ompl::Exception on a null distance, a negative or non-finite radius, or another state space. */
    InstanceMapClearance(const ompl::base::SpaceInformationPtr& si,
                         std::shared_ptr<const ObstacleDistance> distance, double robotRadius,
                         ompl::base::StateValidityCheckerPtr collision = nullptr);

    bool isValid(const ompl::base::State* state) const override;

    /** Distance (m) from the sphere's surface to the nearest obstacle; <= 0 in contact; +inf when the
     *  map is empty. */
    double clearance(const ompl::base::State* state) const override;
    double clearance(const Eigen::Vector3d& position) const;

    /** Minimum clearance (m) over the path's waypoints and points on its segments at most `maxStep`
     *  (m, default 0.05) apart; +inf for an empty path. Throws ompl::Exception on maxStep <= 0. */
    double minimumClearance(const ompl::geometric::PathGeometric& path, double maxStep = 0.05) const;

    /** The vehicle's position (m) in a state of this space. */
    Eigen::Vector3d position(const ompl::base::State* state) const;

    const ObstacleDistance& distance() const { return *distance_; }
    std::shared_ptr<const ObstacleDistance> distancePtr() const { return distance_; }
    double robotRadius() const { return radius_; }

private:
    std::shared_ptr<const ObstacleDistance> distance_;
    double radius_;
    ompl::base::StateValidityCheckerPtr collision_;
    bool isSE3_{false};
};

} // namespace ompl_mav
