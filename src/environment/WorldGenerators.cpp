#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/util/Arguments.h>

#include "PortableUniform.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ompl_mav
{
namespace
{
using detail::PortableUniform;

// Voxel index range [first, last] of voxels of size `res` whose interior overlaps (lo, hi) on one axis.
// OctoMap voxels are aligned to multiples of the resolution.
std::pair<long, long> overlapRange(double lo, double hi, double res)
{
    const long first = static_cast<long>(std::floor(lo / res + 1e-9));
    const long last = static_cast<long>(std::ceil(hi / res - 1e-9)) - 1;
    return {first, last};
}

void setOccupied(octomap::OcTree& tree, long i, long j, long k, double res)
{
    const octomap::point3d centre(static_cast<float>((i + 0.5) * res), static_cast<float>((j + 0.5) * res),
                                  static_cast<float>((k + 0.5) * res));
    octomap::OcTreeKey key;
    if (!tree.coordToKeyChecked(centre, key))
        throw std::out_of_range("voxelise: obstacle outside the OcTree's addressable range");
    tree.updateNode(key, tree.getClampingThresMaxLog(), true);
}

// Marks the aligned cube of 2^level finest voxels whose lowest key is `base` occupied. A cube with no
// node inside it yet becomes one leaf (what prune() would make of its 2^(3 level) voxels); a cube inside
// an occupied leaf is left as it is; a cube with nodes below it is split into its eight octants.
void setCube(octomap::OcTree& tree, const octomap::OcTreeKey& base, unsigned level)
{
    const float occupied = tree.getClampingThresMaxLog();
    if (level == 0 || !tree.getRoot())
    {
        tree.updateNode(base, occupied, true); // (creates the root, if need be, with a path to base)
        if (level == 0)
            return;
    }
    const unsigned depth = tree.getTreeDepth();
    octomap::OcTreeNode* node = tree.getRoot();
    bool fresh = false;
    for (unsigned d = 0; d < depth - level; ++d)
    {
        const unsigned child = octomap::computeChildIdx(base, static_cast<int>(depth - 1 - d));
        if (!tree.nodeChildExists(node, child))
        {
            // a leaf above the cube: occupied as a whole already (voxelise writes occupied voxels only)
            if (!fresh && node != tree.getRoot() && !tree.nodeHasChildren(node))
                return;
            tree.createNodeChild(node, child);
            fresh = true;
        }
        node = tree.getNodeChild(node, child);
    }
    if (!tree.nodeHasChildren(node))
    {
        node->setLogOdds(occupied);
        return;
    }
    const int half = 1 << (level - 1);
    for (int c = 0; c < 8; ++c)
        setCube(tree,
                octomap::OcTreeKey(static_cast<octomap::key_type>(base[0] + ((c & 1) ? half : 0)),
                                   static_cast<octomap::key_type>(base[1] + ((c & 2) ? half : 0)),
                                   static_cast<octomap::key_type>(base[2] + ((c & 4) ? half : 0))),
                level - 1);
}

// Covers the key range [lo, hi] (inclusive, per axis) with the largest aligned cubes inside it.
void fillKeys(octomap::OcTree& tree, const long lo[3], const long hi[3], const long base[3], unsigned level)
{
    const long size = 1L << level;
    bool inside = true;
    for (int a = 0; a < 3; ++a)
    {
        if (base[a] + size - 1 < lo[a] || base[a] > hi[a])
            return;
        inside = inside && base[a] >= lo[a] && base[a] + size - 1 <= hi[a];
    }
    if (inside)
        return setCube(tree,
                       octomap::OcTreeKey(static_cast<octomap::key_type>(base[0]),
                                          static_cast<octomap::key_type>(base[1]),
                                          static_cast<octomap::key_type>(base[2])),
                       level);
    const long half = size / 2;
    for (int c = 0; c < 8; ++c)
    {
        const long child[3] = {base[0] + ((c & 1) ? half : 0), base[1] + ((c & 2) ? half : 0),
                               base[2] + ((c & 4) ? half : 0)};
        fillKeys(tree, lo, hi, child, level - 1);
    }
}

void fillBox(octomap::OcTree& tree, const Box& b, double res)
{
    const auto [i0, i1] = overlapRange(b.min.x(), b.max.x(), res);
    const auto [j0, j1] = overlapRange(b.min.y(), b.max.y(), res);
    const auto [k0, k1] = overlapRange(b.min.z(), b.max.z(), res);
    if (i1 < i0 || j1 < j0 || k1 < k0)
        return;
    octomap::OcTreeKey first, last;
    const auto centre = [res](long i, long j, long k)
    {
        return octomap::point3d(static_cast<float>((i + 0.5) * res), static_cast<float>((j + 0.5) * res),
                                static_cast<float>((k + 0.5) * res));
    };
    if (!tree.coordToKeyChecked(centre(i0, j0, k0), first) ||
        !tree.coordToKeyChecked(centre(i1, j1, k1), last))
        throw std::out_of_range("voxelise: obstacle outside the OcTree's addressable range");
    const long lo[3] = {first[0], first[1], first[2]}, hi[3] = {last[0], last[1], last[2]};
    const long root[3] = {0, 0, 0};
    fillKeys(tree, lo, hi, root, tree.getTreeDepth());
}

void fillCylinder(octomap::OcTree& tree, const Cylinder& c, double res)
{
    const auto [i0, i1] = overlapRange(c.centre.x() - c.radius, c.centre.x() + c.radius, res);
    const auto [j0, j1] = overlapRange(c.centre.y() - c.radius, c.centre.y() + c.radius, res);
    const auto [k0, k1] = overlapRange(c.zMin, c.zMax, res);
    for (long i = i0; i <= i1; ++i)
        for (long j = j0; j <= j1; ++j)
        {
            // the voxel column overlaps the disc when the square's closest point lies strictly inside it
            const double dx = std::max({0.0, i * res - c.centre.x(), c.centre.x() - (i + 1) * res});
            const double dy = std::max({0.0, j * res - c.centre.y(), c.centre.y() - (j + 1) * res});
            if (dx * dx + dy * dy >= c.radius * c.radius)
                continue;
            for (long k = k0; k <= k1; ++k)
                setOccupied(tree, i, j, k, res);
        }
}
/** Largest vehicle radius (m) the outdoor worlds take: beyond it, obstacles kept that far from the start
 *  and goal leave little of the world, and placing them could take without end. */
constexpr double kMaxOutdoorRadius = 2.0;
/** Draws of obstacles a generator makes at most before it gives up (a few thousand suffice at 2 m). */
constexpr unsigned kMaxDraws = 1000000;

/** The checks of the generators' shared arguments. */
void checkArguments(const char* who, double resolution, double robotRadius)
{
    args::requireInRange(who, "resolution", resolution, kMinResolution, kMaxResolution);
    args::requireInRange(who, "robotRadius", robotRadius, 0.0, kMaxOutdoorRadius);
}

[[noreturn]] void tooManyDraws(const char* who, std::size_t placed, double robotRadius)
{
    throw std::runtime_error(std::string(who) + ": placed only " + std::to_string(placed) + " obstacles in " +
                             std::to_string(kMaxDraws) + " draws with robotRadius " +
                             args::text(robotRadius) + " m");
}
} // namespace

std::shared_ptr<octomap::OcTree> voxelise(const World& world, double resolution)
{
    if (!(resolution > 0.0) || !std::isfinite(resolution))
        throw std::invalid_argument("voxelise: resolution must be positive and finite, got " +
                                    std::to_string(resolution));
    auto tree = std::make_shared<octomap::OcTree>(resolution);
    for (const Box& b : world.boxes)
        fillBox(*tree, b, resolution);
    for (const Cylinder& c : world.cylinders)
        fillCylinder(*tree, c, resolution);
    tree->updateInnerOccupancy();
    tree->prune();
    return tree;
}

World makePaperBoxes(std::uint64_t seed, double resolution, double robotRadius)
{
    World w;
    w.name = "paper-boxes";
    w.lower = Eigen::Vector3d::Zero();
    w.upper = Eigen::Vector3d::Constant(20.0);
    w.start = Eigen::Vector3d::Constant(1.0);
    w.goal = Eigen::Vector3d::Constant(19.0);
    checkArguments("makePaperBoxes", resolution, robotRadius);
    PortableUniform uniform(seed);
    for (unsigned draws = 0; w.boxes.size() < 50; ++draws)
    {
        if (draws == kMaxDraws)
            tooManyDraws("makePaperBoxes", w.boxes.size(), robotRadius);
        Eigen::Vector3d centre, half;
        for (int a = 0; a < 3; ++a)
            centre[a] = uniform(w.lower[a], w.upper[a]);
        for (int a = 0; a < 3; ++a)
            half[a] = uniform(0.2, 2.0);
        Box b{(centre - half).cwiseMax(w.lower), (centre + half).cwiseMin(w.upper)};
        if (b.distance(w.start) <= robotRadius || b.distance(w.goal) <= robotRadius)
            continue;
        w.boxes.push_back(b);
    }
    w.tree = voxelise(w, resolution);
    return w;
}

World makeForest(std::uint64_t seed, double resolution, double robotRadius, double density)
{
    if (!(density > 0.0 && density <= 1.0))
        throw std::invalid_argument("makeForest: density must be in (0, 1] pillars per m^2, got " +
                                    std::to_string(density));
    World w;
    w.name = "forest";
    w.lower = Eigen::Vector3d(-20.0, -10.0, 0.0);
    w.upper = Eigen::Vector3d(20.0, 10.0, 5.0);
    w.start = Eigen::Vector3d(-19.0, 0.0, 1.0);
    w.goal = Eigen::Vector3d(19.0, 0.0, 1.0);
    checkArguments("makeForest", resolution, robotRadius);
    PortableUniform uniform(seed);
    const double clearance = 2.0 + robotRadius;
    const auto pillars = static_cast<std::size_t>(
        std::lround(density * (w.upper.x() - w.lower.x()) * (w.upper.y() - w.lower.y())));
    for (unsigned draws = 0; w.cylinders.size() < pillars; ++draws)
    {
        if (draws == kMaxDraws)
            tooManyDraws("makeForest", w.cylinders.size(), robotRadius);
        Cylinder c{Eigen::Vector2d(uniform(w.lower.x(), w.upper.x()), uniform(w.lower.y(), w.upper.y())),
                   0.5 * uniform(0.5, 0.7), w.lower.z(), w.upper.z()};
        if (c.distance(w.start) <= clearance || c.distance(w.goal) <= clearance)
            continue;
        w.cylinders.push_back(c);
    }
    w.tree = voxelise(w, resolution);
    return w;
}

World makeWorld(const std::string& name, std::uint64_t seed, double resolution, double robotRadius)
{
    if (name == "paper-boxes")
        return makePaperBoxes(seed, resolution, robotRadius);
    if (name == "forest")
        return makeForest(seed, resolution, robotRadius);
    if (name == "office")
        return makeOffice(seed, resolution, robotRadius);
    if (name == "storeys")
        return makeStoreys(seed, resolution, robotRadius);
    throw std::invalid_argument("unknown world '" + name + "' (known: paper-boxes, forest, office, storeys)");
}

} // namespace ompl_mav
