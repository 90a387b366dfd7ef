#pragma once

#include <ompl_mav/environment/ObstacleDistance.h>

#include <ompl/base/StateValidityChecker.h>

#include <Eigen/Core>

#include <memory>

namespace ompl_mav
{

/**
 * Validity of a sphere vehicle against a map that changes while the vehicle flies (the Replanner's
 * InstanceMap, updated after every depth scan): a state of a RealVectorStateSpace(3) is valid when it is in
 * bounds, finite and its centre is farther than `radius` (m) from every obstacle of the ObstacleDistance.
 * clearance() is that distance minus the radius (m). Space the map does not cover (unknown or beyond the
 * InstanceMap's range) is free, as in the paper.
 *
 * Thread-safe as long as the ObstacleDistance is (InstanceMap is, also while it is updated) and the
 * radius is not changed while planners run.
 */
class MapValidityChecker : public ompl::base::StateValidityChecker
{
public:
    /** Throws std::invalid_argument on a null distance or a negative or non-finite radius. */
    MapValidityChecker(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const ObstacleDistance> distance, double radius);

    bool isValid(const ompl::base::State* state) const override;
    double clearance(const ompl::base::State* state) const override;

    /** Distance (m) from the sphere's surface at p to the nearest obstacle (+inf when the map is empty). */
    double clearance(const Eigen::Vector3d& p) const { return distance_->distance(p) - radius_; }
    static Eigen::Vector3d position(const ompl::base::State* state);

    void setRadius(double radius);
    double radius() const { return radius_; }
    const ObstacleDistance& distance() const { return *distance_; }

private:
    std::shared_ptr<const ObstacleDistance> distance_;
    double radius_;
};

} // namespace ompl_mav
