#include <ompl_mav/environment/InstanceMap.h>

#include <octomap/OcTree.h>

#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <boost/iterator/function_output_iterator.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;

namespace ompl_mav
{
namespace
{
using BPoint = bg::model::point<double, 3, bg::cs::cartesian>;
using BBox = bg::model::box<BPoint>;
// Packing ignores the split algorithm; 16 entries per node keeps the tree shallow for a few 10^4 boxes.
using RTree = bgi::rtree<BBox, bgi::quadratic<8, 4>>;

/** Closest point of box b to p, and the squared distance to it; exact, 0 inside. */
double closestOnBox(const BBox& b, const Eigen::Vector3d& p, Eigen::Vector3d& closest)
{
    closest.x() = std::clamp(p.x(), bg::get<bg::min_corner, 0>(b), bg::get<bg::max_corner, 0>(b));
    closest.y() = std::clamp(p.y(), bg::get<bg::min_corner, 1>(b), bg::get<bg::max_corner, 1>(b));
    closest.z() = std::clamp(p.z(), bg::get<bg::min_corner, 2>(b), bg::get<bg::max_corner, 2>(b));
    return (closest - p).squaredNorm();
}
} // namespace

class InstanceMap::Snapshot
{
public:
    Snapshot(const std::vector<BBox>& boxes, const Eigen::Vector3d& centre, double range, double resolution)
        : tree(boxes.begin(), boxes.end()), centre(centre), range(range), resolution(resolution)
    {
    }

    RTree tree;
    Eigen::Vector3d centre;
    double range;
    double resolution;
};

struct InstanceMap::Builder
{
    /** A node still to visit: the lowest voxel key it covers and its depth. */
    struct Frame
    {
        const octomap::OcTreeNode* node;
        std::array<int, 3> minKey;
        unsigned depth;
    };
    std::vector<BBox> boxes;
    std::vector<Frame> stack;
};

InstanceMap::InstanceMap() : builder_(std::make_unique<Builder>()) {}

InstanceMap::~InstanceMap() = default;

std::size_t InstanceMap::update(const octomap::OcTree& tree, const Eigen::Vector3d& centre, double range)
{
    if (!(range > 0.0) || !std::isfinite(range))
        throw std::invalid_argument("InstanceMap::update: range must be positive and finite, got " +
                                    std::to_string(range));
    if (!centre.allFinite())
        throw std::invalid_argument("InstanceMap::update: centre must be finite, got (" +
                                    std::to_string(centre.x()) + ", " + std::to_string(centre.y()) + ", " +
                                    std::to_string(centre.z()) + ")");

    std::lock_guard<std::mutex> lock(updateMutex_);
    std::vector<BBox>& boxes = builder_->boxes;
    boxes.clear();

    const double res = tree.getResolution();
    const double half = 0.5 * res;
    const double range2 = range * range;
    const unsigned maxDepth = tree.getTreeDepth();

    const auto push = [&](const Eigen::Vector3d& c)
    {
        boxes.emplace_back(BPoint(c.x() - half, c.y() - half, c.z() - half),
                           BPoint(c.x() + half, c.y() + half, c.z() + half));
    };
    // Lower corner (m) of the voxel with key index k on one axis.
    const double maxVal = double(tree.coordToKey(0.0)); // the key of the voxel [0, res)
    const auto lowerCorner = [&](int k) { return (double(k) - maxVal) * res; };

    // Depth-first walk that only enters nodes which overlap the range ball and are occupied: an inner
    // node's occupancy is the maximum of its children's (OctoMap keeps it so on every non-lazy update), so
    // a free or unknown subtree holds no occupied voxel and is skipped whole. This avoids visiting the
    // many free leaves the sensor's rays carve.
    std::vector<Builder::Frame>& stack = builder_->stack;
    stack.clear();
    if (tree.getRoot() != nullptr)
        stack.push_back({tree.getRoot(), {0, 0, 0}, 0});
    while (!stack.empty())
    {
        const Builder::Frame f = stack.back();
        stack.pop_back();
        const int size = 1 << (maxDepth - f.depth); // edge length in voxels
        Eigen::Vector3d lo, hi;
        for (int a = 0; a < 3; ++a)
        {
            lo[a] = lowerCorner(f.minKey[a]);
            hi[a] = lo[a] + size * res;
        }
        // No voxel centre of this node is within range if its whole box is farther away.
        if ((centre.cwiseMax(lo).cwiseMin(hi) - centre).squaredNorm() > range2 ||
            !tree.isNodeOccupied(f.node))
            continue;
        if (tree.nodeHasChildren(f.node))
        {
            const int childSize = size / 2;
            for (unsigned i = 0; i < 8; ++i)
                if (tree.nodeChildExists(f.node, i))
                    stack.push_back(
                        {tree.getNodeChild(f.node, i),
                         {f.minKey[0] + ((i & 1) ? childSize : 0), f.minKey[1] + ((i & 2) ? childSize : 0),
                          f.minKey[2] + ((i & 4) ? childSize : 0)},
                         f.depth + 1});
            continue;
        }
        // An occupied leaf, possibly pruned (a cube of size^3 voxels): emit the voxels whose centre is in
        // range.
        Eigen::Vector3d c;
        for (int dx = 0; dx < size; ++dx)
        {
            c.x() = lo.x() + (dx + 0.5) * res;
            for (int dy = 0; dy < size; ++dy)
            {
                c.y() = lo.y() + (dy + 0.5) * res;
                for (int dz = 0; dz < size; ++dz)
                {
                    c.z() = lo.z() + (dz + 0.5) * res;
                    if ((c - centre).squaredNorm() <= range2)
                        push(c);
                }
            }
        }
    }

    auto next = std::make_shared<const Snapshot>(boxes, centre, range, res);
    const std::size_t n = next->tree.size();
    std::atomic_store(&front_, std::shared_ptr<const Snapshot>(std::move(next)));
    return n;
}

std::shared_ptr<const InstanceMap::Snapshot> InstanceMap::snapshot() const
{
    return std::atomic_load(&front_);
}

double InstanceMap::distance(const Snapshot* map, const Eigen::Vector3d& p)
{
    if (map == nullptr || map->tree.empty())
        return std::numeric_limits<double>::infinity();
    // The non-incremental query is cheaper than the query iterator; its one result is the box with the
    // least comparable (squared) point-box distance, which is the exact nearest box.
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d closest;
    map->tree.query(bgi::nearest(BPoint(p.x(), p.y(), p.z()), 1),
                    boost::make_function_output_iterator(
                        [&](const BBox& b) { best = std::min(best, closestOnBox(b, p, closest)); }));
    return std::sqrt(best);
}

double InstanceMap::distance(const Eigen::Vector3d& p) const
{
    const std::shared_ptr<const Snapshot> map = snapshot();
    return distance(map.get(), p);
}

std::size_t InstanceMap::nearest(const Eigen::Vector3d& p, std::size_t k, ObstacleProximity* out) const
{
    const std::shared_ptr<const Snapshot> map = snapshot();
    if (!map || map->tree.empty() || k == 0)
        return 0;
    // The query returns the k boxes of least comparable (squared) point-box distance in no stated order:
    // sort them by their exact distance.
    std::size_t n = 0;
    map->tree.query(bgi::nearest(BPoint(p.x(), p.y(), p.z()), static_cast<unsigned>(k)),
                    boost::make_function_output_iterator(
                        [&](const BBox& b)
                        {
                            if (n < k)
                            {
                                out[n].distance = std::sqrt(closestOnBox(b, p, out[n].closestPoint));
                                ++n;
                            }
                        }));
    std::sort(out, out + n,
              [](const ObstacleProximity& a, const ObstacleProximity& b) { return a.distance < b.distance; });
    return n;
}

std::vector<ObstacleProximity> InstanceMap::nearest(const Eigen::Vector3d& p, std::size_t k) const
{
    std::vector<ObstacleProximity> result(std::min(k, size()));
    result.resize(nearest(p, result.size(), result.data()));
    return result;
}

std::size_t InstanceMap::size() const
{
    const auto map = snapshot();
    return map ? map->tree.size() : 0;
}

Eigen::Vector3d InstanceMap::centre() const
{
    const auto map = snapshot();
    return map ? map->centre : Eigen::Vector3d::Zero();
}

double InstanceMap::range() const
{
    const auto map = snapshot();
    return map ? map->range : 0.0;
}

double InstanceMap::resolution() const
{
    const auto map = snapshot();
    return map ? map->resolution : 0.0;
}

std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> InstanceMap::boxes() const
{
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> result;
    const auto map = snapshot();
    if (!map)
        return result;
    result.reserve(map->tree.size());
    for (const BBox& b : map->tree)
        result.emplace_back(Eigen::Vector3d(bg::get<bg::min_corner, 0>(b), bg::get<bg::min_corner, 1>(b),
                                            bg::get<bg::min_corner, 2>(b)),
                            Eigen::Vector3d(bg::get<bg::max_corner, 0>(b), bg::get<bg::max_corner, 1>(b),
                                            bg::get<bg::max_corner, 2>(b)));
    return result;
}

} // namespace ompl_mav
