#include <ompl_mav/collision/ConservativeMotionValidator.h>
#include <ompl_mav/collision/MapValidityChecker.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ompl_mav
{

MapValidityChecker::MapValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                       std::shared_ptr<const ObstacleDistance> distance, double radius,
                                       ompl::base::StateValidityCheckerPtr collision)
    : ompl::base::StateValidityChecker(si), distance_(std::move(distance)), collision_(std::move(collision))
{
    if (!distance_)
        throw std::invalid_argument("MapValidityChecker: null obstacle distance");
    setRadius(radius);
    const auto& space = si_->getStateSpace();
    const bool isR3 = space->getType() == ompl::base::STATE_SPACE_REAL_VECTOR && space->getDimension() == 3;
    isSE3_ = space->getType() == ompl::base::STATE_SPACE_SE3;
    if (!isR3 && !isSE3_)
        throw std::invalid_argument("MapValidityChecker: state space '" + space->getName() +
                                    "' is neither RealVectorStateSpace(3) nor SE3StateSpace");
    specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::EXACT;
}

void MapValidityChecker::setRadius(double radius)
{
    radius_ = args::requireNonNegative("MapValidityChecker", "radius", radius);
}

Eigen::Vector3d MapValidityChecker::position(const ompl::base::State* state) const
{
    if (isSE3_)
    {
        const auto* s = state->as<ompl::base::SE3StateSpace::StateType>();
        return {s->getX(), s->getY(), s->getZ()};
    }
    const double* v = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
    return {v[0], v[1], v[2]};
}

bool MapValidityChecker::isValid(const ompl::base::State* state) const
{
    if (collision_)
        return collision_->isValid(state);
    const Eigen::Vector3d p = position(state);
    if (!p.allFinite() || !si_->satisfiesBounds(state))
        return false;
    return distance_->distance(p) > radius_;
}

double MapValidityChecker::clearance(const ompl::base::State* state) const
{
    return clearance(position(state));
}

double MapValidityChecker::minimumClearance(const ompl::geometric::PathGeometric& path, double maxStep) const
{
    if (!(maxStep > 0.0))
        args::fail("MapValidityChecker::minimumClearance", "maxStep", "positive", maxStep);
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
        const std::size_t steps = motionSegments(len, maxStep);
        if (steps == 0)
            return 0.0; // a position that is not finite
        for (std::size_t k = 1; k <= steps; ++k)
            best = std::min(best, clearance(a + (b - a) * (double(k) / double(steps))));
        a = b;
    }
    return best;
}

} // namespace ompl_mav
