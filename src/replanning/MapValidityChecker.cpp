#include <ompl_mav/replanning/MapValidityChecker.h>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace ompl_mav
{

MapValidityChecker::MapValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                       std::shared_ptr<const ObstacleDistance> distance, double radius)
    : ompl::base::StateValidityChecker(si), distance_(std::move(distance)), radius_(0.0)
{
    if (!distance_)
        throw std::invalid_argument("MapValidityChecker: null obstacle distance");
    setRadius(radius);
    specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::EXACT;
}

void MapValidityChecker::setRadius(double radius)
{
    if (!(radius >= 0.0) || !std::isfinite(radius))
        throw std::invalid_argument("MapValidityChecker: radius must be finite and >= 0, got " +
                                    std::to_string(radius));
    radius_ = radius;
}

Eigen::Vector3d MapValidityChecker::position(const ompl::base::State* state)
{
    const double* v = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
    return {v[0], v[1], v[2]};
}

bool MapValidityChecker::isValid(const ompl::base::State* state) const
{
    const Eigen::Vector3d p = position(state);
    if (!p.allFinite() || !si_->satisfiesBounds(state))
        return false;
    return distance_->distance(p) > radius_;
}

double MapValidityChecker::clearance(const ompl::base::State* state) const
{
    return clearance(position(state));
}

} // namespace ompl_mav
