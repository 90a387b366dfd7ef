#include <ompl_mav/collision/InstanceMapClearance.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/util/Exception.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace ompl_mav
{

InstanceMapClearance::InstanceMapClearance(const ompl::base::SpaceInformationPtr& si,
                                           std::shared_ptr<const ObstacleDistance> distance,
                                           double robotRadius, ompl::base::StateValidityCheckerPtr collision)
    : ompl::base::StateValidityChecker(si), distance_(std::move(distance)), radius_(robotRadius),
      collision_(std::move(collision))
{
    if (!distance_)
        throw ompl::Exception("InstanceMapClearance: null ObstacleDistance");
    if (!(robotRadius >= 0.0) || !std::isfinite(robotRadius))
        throw ompl::Exception("InstanceMapClearance: robot radius must be finite and >= 0, got " +
                              std::to_string(robotRadius));
    const auto& space = si_->getStateSpace();
    const bool isR3 = space->getType() == ompl::base::STATE_SPACE_REAL_VECTOR && space->getDimension() == 3;
    isSE3_ = space->getType() == ompl::base::STATE_SPACE_SE3;
    if (!isR3 && !isSE3_)
        throw ompl::Exception("InstanceMapClearance: state space '" + space->getName() +
                              "' is neither RealVectorStateSpace(3) nor SE3StateSpace");
    specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::EXACT;
}

Eigen::Vector3d InstanceMapClearance::position(const ompl::base::State* state) const
{
    if (isSE3_)
    {
        const auto* s = state->as<ompl::base::SE3StateSpace::StateType>();
        return {s->getX(), s->getY(), s->getZ()};
    }
    const double* v = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
    return {v[0], v[1], v[2]};
}

bool InstanceMapClearance::isValid(const ompl::base::State* state) const
{
    if (collision_)
        return collision_->isValid(state);
    return si_->satisfiesBounds(state) && position(state).allFinite() && clearance(state) > 0.0;
}

double InstanceMapClearance::clearance(const Eigen::Vector3d& p) const
{
    return distance_->distance(p) - radius_;
}

double InstanceMapClearance::clearance(const ompl::base::State* state) const
{
    return clearance(position(state));
}

double InstanceMapClearance::minimumClearance(const ompl::geometric::PathGeometric& path,
                                              double maxStep) const
{
    if (!(maxStep > 0.0))
        throw ompl::Exception("InstanceMapClearance::minimumClearance: maxStep must be positive, got " +
                              std::to_string(maxStep));
    const std::size_t n = path.getStateCount();
    if (n == 0)
        return std::numeric_limits<double>::infinity();
    Eigen::Vector3d a = position(path.getState(0));
    double best = clearance(a);
    for (std::size_t i = 1; i < n; ++i)
    {
        const Eigen::Vector3d b = position(path.getState(i));
        const double len = (b - a).norm();
        // Both spaces interpolate positions linearly, so the samples lie on the segment.
        const std::size_t steps =
            std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(len / maxStep)));
        for (std::size_t k = 1; k <= steps; ++k)
            best = std::min(best, clearance(a + (b - a) * (double(k) / double(steps))));
        a = b;
    }
    return best;
}

} // namespace ompl_mav
