#include <ompl_mav/collision/OctoMapValidityChecker.h>

#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>

#include <ompl/util/Console.h>

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace ompl_mav
{
namespace
{
double boxDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& centre, double half)
{
    const Eigen::Vector3d d = ((p - centre).cwiseAbs().array() - half).cwiseMax(0.0);
    return d.norm();
}

// Branch and bound over the OcTree: a node's cube bounds every voxel below it, and an inner node's
// occupancy is the maximum of its children's (OctoMap's invariant, which FCL relies on too), so an
// unoccupied inner node holds no occupied voxel.
void nearestOccupied(const octomap::OcTree& tree, const octomap::OcTreeNode* node,
                     const Eigen::Vector3d& centre, double half, const Eigen::Vector3d& p, double& best)
{
    if (!tree.isNodeOccupied(node) || boxDistance(p, centre, half) >= best)
        return;
    if (!tree.nodeHasChildren(node))
    {
        best = boxDistance(p, centre, half);
        return;
    }
    struct Child
    {
        double lowerBound;
        Eigen::Vector3d centre;
        const octomap::OcTreeNode* node;
    };
    Child children[8];
    int count = 0;
    const double childHalf = 0.5 * half;
    for (unsigned i = 0; i < 8; ++i)
    {
        if (!tree.nodeChildExists(node, i))
            continue;
        const Eigen::Vector3d c =
            centre + Eigen::Vector3d((i & 1) ? childHalf : -childHalf, (i & 2) ? childHalf : -childHalf,
                                     (i & 4) ? childHalf : -childHalf);
        children[count++] = {boxDistance(p, c, childHalf), c, tree.getNodeChild(node, i)};
    }
    for (int i = 1; i < count; ++i) // insertion sort: at most 8, nearest first for tighter bounds
        for (int j = i; j > 0 && children[j].lowerBound < children[j - 1].lowerBound; --j)
            std::swap(children[j], children[j - 1]);
    for (int i = 0; i < count; ++i)
        nearestOccupied(tree, children[i].node, children[i].centre, childHalf, p, best);
}
} // namespace

OctoMapValidityChecker::OctoMapValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                               std::shared_ptr<const octomap::OcTree> tree,
                                               double robotRadius)
    : ompl::base::StateValidityChecker(si), tree_(std::move(tree)), radius_(robotRadius), isSphere_(true)
{
    if (!(robotRadius > 0.0) || !std::isfinite(robotRadius))
        throw std::invalid_argument("OctoMapValidityChecker: robot radius must be positive and finite, got " +
                                    std::to_string(robotRadius));
    geometry_ = std::make_shared<fcl::Sphered>(robotRadius);
    init();
}

OctoMapValidityChecker::OctoMapValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                               std::shared_ptr<const octomap::OcTree> tree,
                                               std::shared_ptr<fcl::CollisionGeometryd> geometry)
    : ompl::base::StateValidityChecker(si), tree_(std::move(tree)), geometry_(std::move(geometry))
{
    if (!geometry_)
        throw std::invalid_argument("OctoMapValidityChecker: null vehicle geometry");
    geometry_->computeLocalAABB();
    radius_ = geometry_->aabb_radius;
    if (auto* sphere = dynamic_cast<const fcl::Sphered*>(geometry_.get()))
    {
        isSphere_ = true;
        radius_ = sphere->radius;
    }
    init();
}

OctoMapValidityChecker::~OctoMapValidityChecker() = default;

std::uint64_t OctoMapValidityChecker::collisionChecks() const
{
    std::uint64_t total = 0;
    for (const CounterShard& shard : checks_)
        total += shard.value.load(std::memory_order_relaxed);
    return total;
}

void OctoMapValidityChecker::resetCounters()
{
    for (CounterShard& shard : checks_)
        shard.value.store(0, std::memory_order_relaxed);
}

void OctoMapValidityChecker::init()
{
    if (!tree_)
        throw std::invalid_argument("OctoMapValidityChecker: null OcTree");
    const auto& space = si_->getStateSpace();
    const bool isR3 = space->getType() == ompl::base::STATE_SPACE_REAL_VECTOR && space->getDimension() == 3;
    isSE3_ = space->getType() == ompl::base::STATE_SPACE_SE3;
    if (!isR3 && !isSE3_)
        throw std::invalid_argument("OctoMapValidityChecker: state space '" + space->getName() +
                                    "' is neither RealVectorStateSpace(3) nor SE3StateSpace");
    fclTree_ = std::make_shared<fcl::OcTreed>(tree_);
    fclTree_->computeLocalAABB();
    specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::EXACT;
}

Eigen::Vector3d OctoMapValidityChecker::position(const ompl::base::State* state) const
{
    if (isSE3_)
    {
        const auto* s = state->as<ompl::base::SE3StateSpace::StateType>();
        return {s->getX(), s->getY(), s->getZ()};
    }
    const double* v = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
    return {v[0], v[1], v[2]};
}

Eigen::Isometry3d OctoMapValidityChecker::pose(const ompl::base::State* state) const
{
    Eigen::Isometry3d tf = Eigen::Isometry3d::Identity();
    tf.translation() = position(state);
    if (isSE3_)
    {
        const auto& r = state->as<ompl::base::SE3StateSpace::StateType>()->rotation();
        tf.linear() = Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
    }
    return tf;
}

bool OctoMapValidityChecker::inBoundsAndFinite(const ompl::base::State* state) const
{
    if (isSE3_)
    {
        const auto* s = state->as<ompl::base::SE3StateSpace::StateType>();
        const auto& r = s->rotation();
        for (double v : {s->getX(), s->getY(), s->getZ(), r.x, r.y, r.z, r.w})
            if (!std::isfinite(v))
                return false;
    }
    else
    {
        const double* v = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
        if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
            return false;
    }
    return si_->satisfiesBounds(state);
}

bool OctoMapValidityChecker::collides(const fcl::CollisionGeometryd& geometry,
                                      const Eigen::Isometry3d& tf) const
{
    countCheck();
    // The geometry overload of fcl::collide: constructing a CollisionObject would recompute the shared
    // geometry's local AABB, a write that races when several planners check states at once.
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    fcl::collide(&geometry, tf, fclTree_.get(), fcl::Transform3d::Identity(), request, result);
    return result.isCollision();
}

bool OctoMapValidityChecker::touchesUnknown(const Eigen::Vector3d& c, double radius) const
{
    const double res = tree_->getResolution();
    octomap::OcTreeKey lo, hi;
    if (!tree_->coordToKeyChecked(c.x() - radius, c.y() - radius, c.z() - radius, lo) ||
        !tree_->coordToKeyChecked(c.x() + radius, c.y() + radius, c.z() + radius, hi))
        return true;
    for (unsigned i = lo[0]; i <= hi[0]; ++i)
        for (unsigned j = lo[1]; j <= hi[1]; ++j)
            for (unsigned k = lo[2]; k <= hi[2]; ++k)
            {
                const octomap::OcTreeKey key(i, j, k);
                const Eigen::Vector3d centre(tree_->keyToCoord(key[0]), tree_->keyToCoord(key[1]),
                                             tree_->keyToCoord(key[2]));
                if (boxDistance(c, centre, 0.5 * res) < radius && tree_->search(key) == nullptr)
                    return true;
            }
    return false;
}

std::string OctoMapValidityChecker::motionResolutionWarning() const
{
    if (!dynamic_cast<const ompl::base::DiscreteMotionValidator*>(si_->getMotionValidator().get()))
        return {};
    const double extent = si_->getMaximumExtent();
    const double spacing = si_->getStateValidityCheckingResolution() * extent;
    const double safe = std::min(kSafeMotionSpacing, radius_);
    if (!(spacing > safe) || !(extent > 0.0))
        return {};
    const double half = 0.5 * spacing;
    const double depth = half < radius_ ? radius_ - std::sqrt(radius_ * radius_ - half * half) : radius_;
    std::ostringstream out;
    out.precision(3);
    out << "OctoMapValidityChecker: the space checks motions with OMPL's DiscreteMotionValidator every "
        << spacing << " m (state validity checking resolution " << si_->getStateValidityCheckingResolution()
        << " of the extent " << extent << " m): a sphere of radius " << radius_ << " m can reach " << depth
        << " m into an obstacle between two samples. Call setStateValidityCheckingResolution("
        << safe / extent << ") (" << safe
        << " m, the largest safe resolution) before setup(), or install ompl_mav::ConservativeMotionValidator"
           " (ompl_mav::makeSpaceInformation does)";
    return out.str();
}

bool OctoMapValidityChecker::isValid(const ompl::base::State* state) const
{
    std::call_once(motionResolutionChecked_,
                   [this]
                   {
                       const std::string warning = motionResolutionWarning();
                       if (!warning.empty())
                           OMPL_WARN("%s", warning.c_str());
                   });
    if (!inBoundsAndFinite(state))
        return false;
    if (isSphere_)
        return sphereFree(position(state), radius_);
    const Eigen::Isometry3d tf = pose(state);
    if (collides(*geometry_, tf))
        return false;
    return !(unknownIsOccupied_ && touchesUnknown(tf.translation(), radius_));
}

bool OctoMapValidityChecker::isValidInflated(const ompl::base::State* state, double inflation) const
{
    if (!isSphere_)
        throw std::invalid_argument("OctoMapValidityChecker::isValidInflated: the vehicle is not a sphere");
    return inBoundsAndFinite(state) && sphereFree(position(state), radius_ + std::max(0.0, inflation));
}

bool OctoMapValidityChecker::sphereFree(const Eigen::Vector3d& centre, double radius) const
{
    const fcl::Sphered sphere(radius);
    Eigen::Isometry3d tf = Eigen::Isometry3d::Identity();
    tf.translation() = centre;
    if (collides(sphere, tf))
        return false;
    return !(unknownIsOccupied_ && touchesUnknown(centre, radius));
}

const OctoMapValidityChecker* OctoMapValidityChecker::of(const ompl::base::SpaceInformation& si)
{
    return dynamic_cast<const OctoMapValidityChecker*>(si.getStateValidityChecker().get());
}

double OctoMapValidityChecker::centreDistance(const Eigen::Vector3d& p) const
{
    double best = std::numeric_limits<double>::infinity();
    if (const octomap::OcTreeNode* root = tree_->getRoot())
    {
        const double rootHalf =
            std::ldexp(tree_->getResolution(), static_cast<int>(tree_->getTreeDepth()) - 1);
        nearestOccupied(*tree_, root, Eigen::Vector3d::Zero(), rootHalf, p, best);
    }
    return best;
}

double OctoMapValidityChecker::clearance(const ompl::base::State* state) const
{
    if (isSphere_)
        return centreDistance(position(state)) - radius_;
    fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    fcl::distance(geometry_.get(), pose(state), fclTree_.get(), fcl::Transform3d::Identity(), request,
                  result);
    if (result.min_distance <= 0.0)
        return 0.0;
    return result.min_distance;
}

} // namespace ompl_mav
