#include <ompl_mav/replanning/GlobalRoute.h>

#include <ompl_mav/sampling/GuidePath.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ob = ompl::base;

namespace ompl_mav
{

GlobalRoute::GlobalRoute(const GlobalRouteSettings& settings, const Eigen::Vector3d& lower,
                         const Eigen::Vector3d& upper, double robotRadius)
    : settings_(settings), robotRadius_(robotRadius), length_(std::numeric_limits<double>::infinity())
{
    args::requirePositive("GlobalRoute", "resolution", settings.resolution);
    if (!(settings.climbWeight >= 1.0) || !std::isfinite(settings.climbWeight))
        throw std::invalid_argument("GlobalRoute: climbWeight must be finite and >= 1, got " +
                                    std::to_string(settings.climbWeight));
    if (!(settings.unknownWeight >= 1.0) || !std::isfinite(settings.unknownWeight))
        throw std::invalid_argument("GlobalRoute: unknownWeight must be finite and >= 1, got " +
                                    std::to_string(settings.unknownWeight));
    if (!(settings.unknownClimbWeight >= 1.0) || !std::isfinite(settings.unknownClimbWeight))
        throw std::invalid_argument("GlobalRoute: unknownClimbWeight must be finite and >= 1, got " +
                                    std::to_string(settings.unknownClimbWeight));
    args::requireNonNegative("GlobalRoute", "robotRadius", robotRadius);
    args::requireNonNegative("GlobalRoute", "blindRange", settings.blindRange);
    args::requireNonNegative("GlobalRoute", "hysteresis", settings.hysteresis);
    args::requirePositive("GlobalRoute", "keepWidth", settings.keepWidth);
    if (!lower.allFinite() || !upper.allFinite() || !((upper - lower).array() > 0.0).all() ||
        !(upper - lower).allFinite())
        throw std::invalid_argument("GlobalRoute: the bounds must be finite with lower < upper");
    // The grid's space: its bounds only. Cells are judged by the OcTree pass (GuidePath::Occupancy) and
    // edges between free cells are free (a wall's blocked band is at least one cell thick on the grid).
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds bounds(3);
    for (int a = 0; a < 3; ++a)
    {
        bounds.setLow(a, lower[a]);
        bounds.setHigh(a, upper[a]);
    }
    space->setBounds(bounds);
    si_ = std::make_shared<ob::SpaceInformation>(space);
    si_->setStateValidityChecker([](const ob::State*) { return true; });
    si_->setup();
    state_ = si_->allocState();
}

GlobalRoute::~GlobalRoute()
{
    si_->freeState(state_);
}

bool GlobalRoute::update(const octomap::OcTree& tree, const Eigen::Vector3d& from,
                         const Eigen::Vector3d& goal,
                         const std::vector<std::pair<Eigen::Vector3d, double>>& blocked)
{
    std::vector<std::pair<Eigen::Vector3d, double>> avoid = avoided_;
    avoid.insert(avoid.end(), blocked.begin(), blocked.end());
    std::vector<Eigen::Vector3d> last;
    if ((goal - goal_).norm() < 1e-9 && settings_.hysteresis > 0.0) // (false while goal_ is NaN)
        last = std::move(route_);
    goal_ = goal;
    route_.clear();
    length_ = std::numeric_limits<double>::infinity();
    const GuidePath::PointTest free = [](const Eigen::Vector3d&) { return true; };
    std::vector<Eigen::Vector3d> path;
    // First for the radius less half a cell, the camera's blind cone at the start blocked; then without the
    // cone (no other way: the patch above the vehicle is better than no route, which drops the goal);
    // then, before a route is declared missing, for half the radius less half a cell (a gap the map's
    // voxels make narrower than it is, a vehicle flying close to a wall, with all the cells around it
    // blocked at the full radius).
    const bool cone = cameraSlope_ > 0.0 && settings_.blindRange > 0.0;
    const std::pair<double, bool> attempts[] = {
        {robotRadius_, cone}, {robotRadius_, false}, {0.5 * robotRadius_, false}};
    for (std::size_t k = cone ? 0 : 1; k < 3; ++k)
    {
        const auto& [radius, blind] = attempts[k];
        GuidePath::Occupancy occupancy{&tree,
                                       std::max(0.0, radius - 0.5 * settings_.resolution),
                                       avoid,
                                       settings_.climbWeight,
                                       settings_.unknownWeight,
                                       settings_.unknownClimbWeight,
                                       settings_.verticalIntoUnknown};
        if (!last.empty())
        {
            occupancy.preferred = &last;
            occupancy.preferredWidth = settings_.keepWidth;
            occupancy.preferredWeight = 1.0 / (1.0 + settings_.hysteresis);
        }
        if (blind)
        {
            occupancy.blindApex = from;
            occupancy.blindSlope = cameraSlope_;
            occupancy.blindRange = settings_.blindRange;
            occupancy.blindExempt = goal;
        }
        if (GuidePath::search(*si_, state_, from, goal, settings_.resolution, Eigen::Vector3d::Zero(),
                              std::numeric_limits<std::size_t>::max(), path, nullptr, {}, free, &occupancy))
            break;
    }
    if (path.empty())
        return false;
    route_ = std::move(path);
    length_ = GuidePath::length(route_);
    return true;
}

void GlobalRoute::setCameraSlope(double slope)
{
    args::requireNonNegative("GlobalRoute::setCameraSlope", "slope", slope);
    cameraSlope_ = slope;
}

void GlobalRoute::avoid(const Eigen::Vector3d& centre, double radius)
{
    if (!centre.allFinite() || !(radius > 0.0) || !std::isfinite(radius))
        throw std::invalid_argument("GlobalRoute::avoid: the centre must be finite and the radius positive");
    avoided_.emplace_back(centre, radius);
}

Eigen::Vector3d GlobalRoute::pointAlong(double distance) const
{
    if (route_.empty())
        throw std::logic_error("GlobalRoute::pointAlong: there is no route");
    double left = std::max(0.0, distance);
    for (std::size_t i = 1; i < route_.size(); ++i)
    {
        const double l = (route_[i] - route_[i - 1]).norm();
        if (left <= l && l > 0.0)
            return route_[i - 1] + (left / l) * (route_[i] - route_[i - 1]);
        left -= l;
    }
    return route_.back();
}

} // namespace ompl_mav
