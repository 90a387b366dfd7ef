#include <ompl_mav/collision/MapValidityChecker.h>
#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/environment/WorldGenerators.h>

#include <ompl/base/ScopedState.h>
#include <ompl/geometric/PathGeometric.h>

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <vector>

namespace
{
using ompl_mav::InstanceMap;
using ompl_mav::ObstacleProximity;

struct VoxelBox
{
    Eigen::Vector3d min, max;
    double distance(const Eigen::Vector3d& p) const { return (p.cwiseMax(min).cwiseMin(max) - p).norm(); }
};

/** Reference: every occupied voxel of the tree whose centre is within range of centre, found by walking
 *  all leaves and splitting pruned ones through their double-precision centre and size. */
std::vector<VoxelBox> bruteForceVoxels(const octomap::OcTree& tree, const Eigen::Vector3d& centre,
                                       double range)
{
    std::vector<VoxelBox> out;
    const double res = tree.getResolution();
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    {
        if (!tree.isNodeOccupied(*it))
            continue;
        const double size = it.getSize();
        const int n = static_cast<int>(std::lround(size / res));
        Eigen::Vector3d lo;
        for (int a = 0; a < 3; ++a)
            lo[a] = tree.keyToCoord(it.getKey()[a], it.getDepth()) - 0.5 * size;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                for (int k = 0; k < n; ++k)
                {
                    const Eigen::Vector3d c = lo + res * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
                    if ((c - centre).norm() <= range)
                        out.push_back({c - Eigen::Vector3d::Constant(0.5 * res),
                                       c + Eigen::Vector3d::Constant(0.5 * res)});
                }
    }
    return out;
}

/** A 0.2 m tree with scattered voxels and two solid blocks that OctoMap prunes into bigger leaves. */
std::unique_ptr<octomap::OcTree> makeTree(unsigned seed)
{
    auto tree = std::make_unique<octomap::OcTree>(0.2);
    std::mt19937 gen(seed);
    std::uniform_real_distribution<double> u(-4.0, 4.0);
    for (int i = 0; i < 600; ++i)
        tree->updateNode(octomap::point3d(float(u(gen)), float(u(gen)), float(u(gen))), true);
    // A few free voxels: they must not appear in the map.
    for (int i = 0; i < 100; ++i)
        tree->updateNode(octomap::point3d(float(u(gen)), float(u(gen)), float(u(gen))), false);
    // Solid blocks aligned to 0.8 m: pruned into depth-14 leaves, one of them straddling the range limit.
    for (double x = 0.1; x < 1.6; x += 0.2)
        for (double y = 0.1; y < 1.6; y += 0.2)
            for (double z = 0.1; z < 1.6; z += 0.2)
            {
                tree->updateNode(octomap::point3d(float(x), float(y), float(z)), true);
                tree->updateNode(octomap::point3d(float(x - 3.2), float(y + 1.6), float(z - 0.8)), true);
            }
    return tree;
}

bool hasPrunedOccupiedLeaf(const octomap::OcTree& tree)
{
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
        if (tree.isNodeOccupied(*it) && it.getDepth() < tree.getTreeDepth())
            return true;
    return false;
}

TEST(InstanceMap, EmptyAnswersInfinity)
{
    InstanceMap map;
    EXPECT_EQ(map.distance(Eigen::Vector3d(1, 2, 3)), std::numeric_limits<double>::infinity());
    EXPECT_TRUE(map.nearest(Eigen::Vector3d::Zero(), 3).empty());
    EXPECT_EQ(map.size(), 0u);

    octomap::OcTree tree(0.1);
    tree.updateNode(octomap::point3d(10.f, 0.f, 0.f), true); // occupied, but out of range
    tree.updateNode(octomap::point3d(0.5f, 0.f, 0.f), false);
    EXPECT_EQ(map.update(tree, Eigen::Vector3d::Zero(), 4.0), 0u);
    EXPECT_EQ(map.distance(Eigen::Vector3d(1, 2, 3)), std::numeric_limits<double>::infinity());
    ObstacleProximity out[2];
    EXPECT_EQ(map.nearest(Eigen::Vector3d::Zero(), 2, out), 0u);
}

TEST(InstanceMap, SingleVoxelAnalytic)
{
    octomap::OcTree tree(0.1);
    tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), true); // the voxel [0, 0.1]^3
    InstanceMap map;
    ASSERT_EQ(map.update(tree, Eigen::Vector3d::Zero()), 1u);
    EXPECT_NEAR(map.resolution(), 0.1, 1e-12);
    EXPECT_NEAR(map.distance(Eigen::Vector3d(1.1, 0.05, 0.05)), 1.0, 1e-9);   // face
    EXPECT_NEAR(map.distance(Eigen::Vector3d(0.4, 0.5, 0.05)), 0.5, 1e-9);    // edge: (0.3, 0.4) -> 0.5
    EXPECT_NEAR(map.distance(Eigen::Vector3d(-1, -2, -2)), 3.0, 1e-9);        // corner (0,0,0)
    EXPECT_NEAR(map.distance(Eigen::Vector3d(0.05, 0.02, 0.09)), 0.0, 1e-12); // inside
    const auto near = map.nearest(Eigen::Vector3d(0.4, 0.5, 0.05), 4);
    ASSERT_EQ(near.size(), 1u);
    EXPECT_NEAR(near[0].distance, 0.5, 1e-9);
    EXPECT_TRUE(near[0].closestPoint.isApprox(Eigen::Vector3d(0.1, 0.1, 0.05), 1e-9));
}

/** Integer voxel keys (lower corner / resolution) of every voxel inside the boxes, one entry per box
 *  voxel: the boxes are disjoint and cover exactly `ref` iff the sorted lists are equal. */
using VoxelKey = std::tuple<long, long, long>;
std::vector<VoxelKey> voxelsOfBoxes(const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& boxes,
                                    double res)
{
    std::vector<VoxelKey> keys;
    for (const auto& b : boxes)
    {
        std::array<long, 3> lo{}, hi{};
        for (int a = 0; a < 3; ++a)
        {
            lo[a] = std::lround(b.first[a] / res);
            hi[a] = std::lround(b.second[a] / res);
            // Corners lie on the voxel grid.
            EXPECT_NEAR(b.first[a], double(lo[a]) * res, 1e-9);
            EXPECT_NEAR(b.second[a], double(hi[a]) * res, 1e-9);
            EXPECT_GT(hi[a], lo[a]);
        }
        for (long x = lo[0]; x < hi[0]; ++x)
            for (long y = lo[1]; y < hi[1]; ++y)
                for (long z = lo[2]; z < hi[2]; ++z)
                    keys.emplace_back(x, y, z);
    }
    std::sort(keys.begin(), keys.end());
    return keys;
}

std::vector<VoxelKey> voxelKeys(const std::vector<VoxelBox>& ref, double res)
{
    std::vector<VoxelKey> keys;
    for (const auto& v : ref)
        keys.emplace_back(std::lround(v.min.x() / res), std::lround(v.min.y() / res),
                          std::lround(v.min.z() / res));
    std::sort(keys.begin(), keys.end());
    return keys;
}

const char* modeName(InstanceMap::BoxMode mode)
{
    return mode == InstanceMap::BoxMode::Merged ? "merged" : "voxels";
}

// distance() equals the brute-force minimum over every voxel in range; nearest(k) equals the brute force
// over the map's boxes (the voxels themselves with BoxMode::Voxels), and its first entry is the voxel
// minimum; the boxes cover exactly the voxels in range, each once.
TEST(InstanceMap, MatchesBruteForceAtRandomPoints)
{
    const auto tree = makeTree(7);
    ASSERT_TRUE(hasPrunedOccupiedLeaf(*tree));
    const Eigen::Vector3d centre(0.37, -0.21, 0.13);
    const double range = 3.0;
    const std::vector<VoxelBox> ref = bruteForceVoxels(*tree, centre, range);
    ASSERT_GT(ref.size(), 300u);

    for (const auto mode : {InstanceMap::BoxMode::Merged, InstanceMap::BoxMode::Voxels})
    {
        SCOPED_TRACE(modeName(mode));
        InstanceMap map(mode);
        EXPECT_EQ(map.boxMode(), mode);
        const std::size_t n = map.update(*tree, centre, range);
        EXPECT_EQ(map.size(), n);
        EXPECT_EQ(map.voxelCount(), ref.size());
        if (mode == InstanceMap::BoxMode::Voxels)
        {
            ASSERT_EQ(n, ref.size());
        }
        else
        {
            ASSERT_LT(3 * n, ref.size()); // the solid blocks and touching voxels merge
        }
        const auto boxes = map.boxes();
        ASSERT_EQ(voxelsOfBoxes(boxes, 0.2), voxelKeys(ref, 0.2));
        std::vector<VoxelBox> stored;
        for (const auto& b : boxes)
            stored.push_back({b.first, b.second});

        std::mt19937 gen(11);
        std::uniform_real_distribution<double> u(-6.0, 6.0);
        const std::size_t k = 6;
        std::vector<double> dists(ref.size()), boxDists(stored.size());
        ObstacleProximity out[k];
        for (int trial = 0; trial < 10000; ++trial)
        {
            const Eigen::Vector3d p(u(gen), u(gen), u(gen));
            for (std::size_t i = 0; i < ref.size(); ++i)
                dists[i] = ref[i].distance(p);
            for (std::size_t i = 0; i < stored.size(); ++i)
                boxDists[i] = stored[i].distance(p);
            std::partial_sort(dists.begin(), dists.begin() + k, dists.end());
            std::partial_sort(boxDists.begin(), boxDists.begin() + k, boxDists.end());
            ASSERT_NEAR(map.distance(p), dists[0], 1e-9) << "at (" << p.transpose() << ")";
            ASSERT_EQ(map.nearest(p, k, out), k);
            ASSERT_NEAR(out[0].distance, dists[0], 1e-9);
            for (std::size_t i = 0; i < k; ++i)
            {
                ASSERT_NEAR(out[i].distance, boxDists[i], 1e-9)
                    << "neighbour " << i << " at (" << p.transpose() << ")";
                if (mode == InstanceMap::BoxMode::Voxels)
                {
                    ASSERT_NEAR(out[i].distance, dists[i], 1e-9);
                }
                ASSERT_NEAR((out[i].closestPoint - p).norm(), out[i].distance, 1e-9);
            }
        }
    }
}

// A solid slab merges into one box per block of the greedy cover; a checkerboard cannot merge at all.
TEST(InstanceMap, MergesSolidBlocksAndKeepsIsolatedVoxels)
{
    octomap::OcTree slab(0.1), checker(0.1);
    for (int i = 0; i < 20; ++i)
        for (int j = 0; j < 10; ++j)
            for (int l = 0; l < 3; ++l)
            {
                const octomap::point3d p(0.05f + 0.1f * float(i), 0.05f + 0.1f * float(j),
                                         0.05f + 0.1f * float(l));
                slab.updateNode(p, true);
                if ((i + j + l) % 2 == 0)
                    checker.updateNode(p, true);
            }
    EXPECT_EQ(InstanceMap().boxMode(), InstanceMap::BoxMode::Voxels); // the default
    InstanceMap map(InstanceMap::BoxMode::Merged);
    ASSERT_EQ(map.update(slab, Eigen::Vector3d(1, 0.5, 0.15), 4.0), 1u);
    EXPECT_EQ(map.voxelCount(), 600u);
    const auto box = map.boxes().front();
    EXPECT_LT(box.first.norm(), 1e-9);
    EXPECT_TRUE(box.second.isApprox(Eigen::Vector3d(2.0, 1.0, 0.3), 1e-9));
    EXPECT_NEAR(map.distance(Eigen::Vector3d(3.0, 2.0, 0.1)), std::sqrt(2.0), 1e-9);
    EXPECT_EQ(map.update(checker, Eigen::Vector3d(1, 0.5, 0.15), 4.0), 300u);
    EXPECT_EQ(map.voxelCount(), 300u);
}

// Readers may keep a snapshot after the map itself is gone (its arena must stay valid).
TEST(InstanceMap, SnapshotOutlivesTheMap)
{
    const auto tree = makeTree(5);
    std::shared_ptr<const InstanceMap::Snapshot> snap;
    const Eigen::Vector3d p(0.3, 2.9, -0.4);
    double d = 0.0;
    {
        InstanceMap map;
        map.update(*tree, Eigen::Vector3d::Zero(), 3.0);
        snap = map.snapshot();
        d = map.distance(p);
        map.update(*tree, Eigen::Vector3d(1, 1, 1), 2.0); // the old snapshot stays with us
        EXPECT_NE(map.distance(p), std::numeric_limits<double>::infinity());
    }
    EXPECT_EQ(InstanceMap::distance(snap.get(), p), d);
}

TEST(InstanceMap, RangeFilterKeepsExactlyTheVoxelsInRange)
{
    const auto tree = makeTree(3);
    for (const auto mode : {InstanceMap::BoxMode::Merged, InstanceMap::BoxMode::Voxels})
    {
        SCOPED_TRACE(modeName(mode));
        InstanceMap map(mode);
        for (const double range : {0.5, 1.3, 2.0, 4.0})
        {
            const Eigen::Vector3d centre(-1.13, 0.91, 0.27); // off the voxel grid: no centre exactly at range
            const auto ref = bruteForceVoxels(*tree, centre, range);
            const std::size_t n = map.update(*tree, centre, range);
            if (mode == InstanceMap::BoxMode::Voxels)
            {
                ASSERT_EQ(n, ref.size()) << "range " << range;
            }
            EXPECT_EQ(map.voxelCount(), ref.size()) << "range " << range;
            EXPECT_DOUBLE_EQ(map.range(), range);
            EXPECT_TRUE(map.centre().isApprox(centre));
            const auto boxes = map.boxes();
            ASSERT_EQ(boxes.size(), n);
            if (mode == InstanceMap::BoxMode::Voxels)
                for (const auto& b : boxes)
                {
                    EXPECT_NEAR((b.second - b.first).maxCoeff(), 0.2, 1e-9);
                    EXPECT_NEAR((b.second - b.first).minCoeff(), 0.2, 1e-9);
                    EXPECT_LE((0.5 * (b.first + b.second) - centre).norm(), range + 1e-9);
                }
            EXPECT_EQ(voxelsOfBoxes(boxes, 0.2), voxelKeys(ref, 0.2)) << "range " << range;
        }
    }
}

TEST(InstanceMap, RejectsBadInput)
{
    octomap::OcTree tree(0.1);
    InstanceMap map;
    EXPECT_THROW(map.update(tree, Eigen::Vector3d::Zero(), 0.0), std::invalid_argument);
    EXPECT_THROW(map.update(tree, Eigen::Vector3d::Zero(), -1.0), std::invalid_argument);
    EXPECT_THROW(map.update(tree, Eigen::Vector3d::Zero(), std::numeric_limits<double>::infinity()),
                 std::invalid_argument);
    EXPECT_THROW(map.update(tree, Eigen::Vector3d(0, std::nan(""), 0), 4.0), std::invalid_argument);
}

// Readers on several threads while one thread keeps republishing two different maps: every answer must
// come from one whole map (its size and its distance both match the same map), never from a partial one;
// old snapshots are freed by whichever thread drops them last, and their arenas reused.
TEST(InstanceMapConcurrency, ReadersSeeWholeMaps)
{
    // Voxels 0.4 m apart (one free voxel between): no two touch, so both box modes keep one box each.
    octomap::OcTree a(0.2), b(0.2);
    for (int i = 0; i < 40; ++i)
        a.updateNode(octomap::point3d(0.4f * float(i % 8) - 1.5f, 1.1f, 0.4f * float(i / 8)), true);
    for (int i = 0; i < 90; ++i)
        b.updateNode(octomap::point3d(-1.1f, 0.4f * float(i % 9) - 1.7f, 0.4f * float(i / 9) - 1.9f), true);
    const Eigen::Vector3d probe(0.3, -0.2, 0.1);

    for (const auto mode : {InstanceMap::BoxMode::Merged, InstanceMap::BoxMode::Voxels})
    {
        SCOPED_TRACE(modeName(mode));
        InstanceMap map(mode);
        const std::size_t nA = map.update(a, Eigen::Vector3d::Zero(), 4.0);
        const double dA = map.distance(probe);
        const std::size_t nB = map.update(b, Eigen::Vector3d::Zero(), 4.0);
        const double dB = map.distance(probe);
        ASSERT_EQ(nA, 40u);
        ASSERT_EQ(nB, 90u);
        ASSERT_GT(std::abs(dA - dB), 0.05);

        std::atomic<bool> done{false};
        std::atomic<int> bad{0};
        std::atomic<int> reads{0};
        std::vector<std::thread> readers;
        for (int t = 0; t < 3; ++t)
            readers.emplace_back(
                [&]
                {
                    std::vector<ObstacleProximity> out(200);
                    while (!done.load())
                    {
                        const std::size_t n = map.nearest(probe, out.size(), out.data());
                        const bool wholeA = n == nA && std::abs(out[0].distance - dA) < 1e-12;
                        const bool wholeB = n == nB && std::abs(out[0].distance - dB) < 1e-12;
                        const double d = map.distance(probe);
                        if ((!wholeA && !wholeB) || (d != dA && d != dB))
                            bad.fetch_add(1);
                        reads.fetch_add(1);
                    }
                });
        // Keep republishing until the readers have overlapped many updates.
        for (int i = 0; i < 1000 || reads.load() < 1500; ++i)
            map.update(i % 2 == 0 ? a : b, Eigen::Vector3d::Zero(), 4.0);
        done.store(true);
        for (auto& r : readers)
            r.join();
        EXPECT_EQ(bad.load(), 0);
        EXPECT_GE(reads.load(), 1500);
    }
}

ompl_mav::World twoBoxWorld()
{
    ompl_mav::World w;
    w.name = "two-boxes";
    w.lower = Eigen::Vector3d(0, 0, 0);
    w.upper = Eigen::Vector3d(6, 6, 4);
    w.boxes.push_back({Eigen::Vector3d(2.0, 2.0, 0.0), Eigen::Vector3d(2.6, 3.0, 2.0)});
    w.boxes.push_back({Eigen::Vector3d(3.6, 1.0, 1.0), Eigen::Vector3d(4.0, 1.4, 3.0)});
    w.tree = ompl_mav::voxelise(w, 0.1);
    return w;
}

ompl::geometric::PathGeometric makePath(const ompl::base::SpaceInformationPtr& si,
                                        const std::vector<Eigen::Vector3d>& points)
{
    ompl::geometric::PathGeometric path(si);
    ompl::base::ScopedState<> s(si);
    for (const Eigen::Vector3d& p : points)
    {
        s[0] = p.x();
        s[1] = p.y();
        s[2] = p.z();
        path.append(s.get());
    }
    return path;
}

// With every obstacle in range, the adapter's clearance equals the FCL checker's exact sphere clearance.
TEST(MapValidityChecker, MatchesTheValidityCheckersClearance)
{
    const ompl_mav::World w = twoBoxWorld();
    const double radius = 0.3;
    const auto si = ompl_mav::makeSpaceInformation(w, radius);
    auto map = std::make_shared<InstanceMap>();
    map->update(*w.tree, Eigen::Vector3d(3, 3, 2), 6.0);
    ompl_mav::MapValidityChecker adapter(si, map, radius, si->getStateValidityChecker());
    const auto& checker = *si->getStateValidityChecker();

    ompl::base::ScopedState<> s(si);
    std::mt19937 gen(5);
    std::uniform_real_distribution<double> ux(0.0, 6.0), uz(0.0, 4.0);
    for (int i = 0; i < 300; ++i)
    {
        s[0] = ux(gen);
        s[1] = ux(gen);
        s[2] = uz(gen);
        const double c = adapter.clearance(s.get());
        ASSERT_NEAR(c, map->distance(adapter.position(s.get())) - radius, 1e-12);
        if (c > 0.0) // in collision the checker reports penetration in its own way
        {
            ASSERT_NEAR(c, checker.clearance(s.get()), 1e-6) << s[0] << " " << s[1] << " " << s[2];
        }
        ASSERT_EQ(adapter.isValid(s.get()), checker.isValid(s.get()));
    }
    // Without a collision checker, validity is bounds plus positive clearance.
    ompl_mav::MapValidityChecker alone(si, map, radius);
    s[0] = 1.5;
    s[1] = 2.5;
    s[2] = 1.0;
    EXPECT_TRUE(alone.isValid(s.get())); // 0.5 m from the first box
    s[0] = 1.75;
    EXPECT_FALSE(alone.isValid(s.get())); // 0.25 m < radius
    s[0] = -1.0;
    EXPECT_FALSE(alone.isValid(s.get())); // out of bounds
}

TEST(MapValidityChecker, MinimumAlongPathIsSampledAtFiveCentimetres)
{
    const ompl_mav::World w = twoBoxWorld();
    const double radius = 0.2;
    const auto si = ompl_mav::makeSpaceInformation(w, radius);
    auto map = std::make_shared<InstanceMap>();
    map->update(*w.tree, Eigen::Vector3d(3, 3, 2), 6.0);
    ompl_mav::MapValidityChecker adapter(si, map, radius);

    // A straight pass beside the first box's face x = 2 at 0.8 m, then a leg into the open.
    const auto pass = makePath(
        si, {Eigen::Vector3d(1.2, 0.5, 1.0), Eigen::Vector3d(1.2, 4.5, 1.0), Eigen::Vector3d(0.5, 5.5, 3.5)});
    EXPECT_NEAR(adapter.minimumClearance(pass), 0.8 - radius, 1e-9);

    // Against a dense (1 mm) reference: never below it, and within half a step of it (1-Lipschitz).
    const Eigen::Vector3d a(0.3, 0.2, 0.5), b(5.7, 5.1, 2.9);
    const auto diagonal = makePath(si, {a, b});
    double dense = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 10000; ++k)
        dense = std::min(dense, map->distance(a + (b - a) * (k / 10000.0)) - radius);
    const double sampled = adapter.minimumClearance(diagonal);
    EXPECT_GE(sampled, dense - 1e-12);
    EXPECT_LE(sampled, dense + 0.025 + 1e-9);
    EXPECT_LE(adapter.minimumClearance(diagonal, 0.001), dense + 1e-3);
    EXPECT_THROW(adapter.minimumClearance(diagonal, 0.0), std::invalid_argument);
    EXPECT_EQ(adapter.minimumClearance(ompl::geometric::PathGeometric(si)),
              std::numeric_limits<double>::infinity());
}

} // namespace
