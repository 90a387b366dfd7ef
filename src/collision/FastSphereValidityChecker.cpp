#include <ompl_mav/collision/FastSphereValidityChecker.h>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>

#include <cmath>

namespace ompl_mav
{
namespace
{
std::pair<Eigen::Vector3d, Eigen::Vector3d> boundsOf(const ompl::base::SpaceInformationPtr& si)
{
    const auto& space = si->getStateSpace();
    const ompl::base::RealVectorBounds& b = space->getType() == ompl::base::STATE_SPACE_SE3
                                                ? space->as<ompl::base::SE3StateSpace>()->getBounds()
                                                : space->as<ompl::base::RealVectorStateSpace>()->getBounds();
    return {Eigen::Vector3d(b.low[0], b.low[1], b.low[2]), Eigen::Vector3d(b.high[0], b.high[1], b.high[2])};
}
} // namespace

FastSphereValidityChecker::FastSphereValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                                     std::shared_ptr<const octomap::OcTree> tree,
                                                     double robotRadius)
    : OctoMapValidityChecker(si, tree, robotRadius)
{
    const auto [lower, upper] = boundsOf(si);
    field_ = std::make_shared<const DistanceField>(*tree, lower, upper, robotRadius + 1.0);
}

bool FastSphereValidityChecker::sphereFree(const Eigen::Vector3d& p, double radius) const
{
    if (unknownIsOccupied())
        return OctoMapValidityChecker::sphereFree(p, radius);
    countCheck();
    if (field_->lowerBound(p) > radius)
        return true;
    if (field_->upperBound(p) <= radius)
        return false;
    // the band about one voxel thick around the surface: is any occupied voxel within the radius?
    double d;
    if (field_->exactDistance(p, radius, d))
        return d > radius;
    return centreDistance(p) > radius;
}

double FastSphereValidityChecker::exactCentreDistance(const Eigen::Vector3d& p) const
{
    // Near obstacles the bit grid within the field's upper bound holds the answer; far from them (a
    // search cube of more than ~1 m) the OcTree's branch and bound is cheaper than scanning the rows.
    constexpr double kGridSearchLimit = 1.0; // m
    const double upper = field_->upperBound(p);
    double d;
    if (upper <= kGridSearchLimit && field_->exactDistance(p, upper, d) && std::isfinite(d))
        return d; // (a voxel within the bound always exists; +inf would only mean rounding: ask the OcTree)
    return centreDistance(p);
}

double FastSphereValidityChecker::clearance(const ompl::base::State* state) const
{
    return exactCentreDistance(position(state)) - robotRadius();
}

} // namespace ompl_mav
