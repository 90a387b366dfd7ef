#include <ompl_mav/collision/FastSphereValidityChecker.h>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>

namespace ompl_mav
{
namespace
{
std::pair<Eigen::Vector3d, Eigen::Vector3d> boundsOf(const ompl::base::SpaceInformationPtr& si)
{
    const auto& space = si->getStateSpace();
    const ompl::base::RealVectorBounds& b =
        space->getType() == ompl::base::STATE_SPACE_SE3 ?
            space->as<ompl::base::SE3StateSpace>()->getBounds() :
            space->as<ompl::base::RealVectorStateSpace>()->getBounds();
    return {Eigen::Vector3d(b.low[0], b.low[1], b.low[2]), Eigen::Vector3d(b.high[0], b.high[1], b.high[2])};
}
}  // namespace

FastSphereValidityChecker::FastSphereValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                                     std::shared_ptr<const octomap::OcTree> tree, double robotRadius)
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
    return centreDistance(p) > radius;  // the band about one voxel thick around the surface
}

}  // namespace ompl_mav
