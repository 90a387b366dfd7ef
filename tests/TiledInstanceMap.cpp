#include "support/BruteForce.h"

#include <ompl_mav/environment/TiledInstanceMap.h>

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

namespace
{
using ompl_mav::ObstacleProximity;
using ompl_mav::TiledInstanceMap;

/** 150 random occupied voxels (0.1 m) in [0, 3]^3 m. */
std::shared_ptr<octomap::OcTree> randomTree(unsigned seed)
{
    auto tree = std::make_shared<octomap::OcTree>(0.1);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> uni(0.0, 3.0);
    for (int i = 0; i < 150; ++i)
        tree->updateNode(octomap::point3d(static_cast<float>(uni(rng)), static_cast<float>(uni(rng)),
                                          static_cast<float>(uni(rng))),
                         true);
    return tree;
}

std::vector<Eigen::Vector3d> randomPoints(unsigned seed, std::size_t count)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> uni(-0.5, 3.5);
    std::vector<Eigen::Vector3d> out(count);
    for (auto& p : out)
        p = Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    return out;
}

/** Half the diagonal of a 0.1 m voxel: cells hold the voxels whose centres are within reach. */
constexpr double kVoxelHalfDiagonal = 0.5 * 0.1 * 1.7320508075688772;
} // namespace

TEST(TiledInstanceMap, DistanceMatchesBruteForceWithinReach)
{
    const auto tree = randomTree(3);
    const auto boxes = ompl_mav::test::occupiedBoxes(*tree);
    ASSERT_GT(boxes.size(), 100u);
    for (double reach : {0.4, 1.5})
    {
        const TiledInstanceMap map(tree, reach);
        for (const auto& p : randomPoints(11, 400))
        {
            const double truth = ompl_mav::test::bruteDistance(boxes, p);
            const double d = map.distance(p);
            EXPECT_LE(d, reach) << p.transpose();
            EXPECT_GE(d, std::min(truth, reach) - 1e-9) << p.transpose();
            if (truth <= reach - kVoxelHalfDiagonal)
            {
                EXPECT_NEAR(d, truth, 1e-9) << p.transpose() << " reach " << reach;
            }
            if (truth >= reach)
            {
                EXPECT_DOUBLE_EQ(d, reach) << p.transpose();
            }
        }
        EXPECT_GT(map.cells(), 0u);
        EXPECT_GT(map.boxes(), 0u);
    }
}

TEST(TiledInstanceMap, NearestListsTheObstaclesWithinReach)
{
    const auto tree = randomTree(5);
    const auto boxes = ompl_mav::test::occupiedBoxes(*tree);
    const double reach = 0.6;
    const TiledInstanceMap map(tree, reach);
    std::array<ObstacleProximity, 8> out{};
    std::size_t empty = 0;
    for (const auto& p : randomPoints(13, 400))
    {
        const double truth = ompl_mav::test::bruteDistance(boxes, p);
        const std::size_t n = map.nearest(p, out.size(), out.data());
        ASSERT_GE(n, 1u);
        ASSERT_LE(n, out.size());
        if (truth <= reach - kVoxelHalfDiagonal)
        {
            EXPECT_NEAR(out[0].distance, truth, 1e-9) << p.transpose();
        }
        if (truth >= reach)
        {
            // None within reach: one entry at distance reach, its closest point that far from p.
            ++empty;
            EXPECT_EQ(n, 1u);
            EXPECT_DOUBLE_EQ(out[0].distance, reach);
            EXPECT_NEAR((out[0].closestPoint - p).norm(), reach, 1e-12);
            continue;
        }
        for (std::size_t i = 0; i < n; ++i)
        {
            EXPECT_LE(out[i].distance, reach);
            if (i > 0)
            {
                EXPECT_LE(out[i - 1].distance, out[i].distance);
            }
            // The closest point lies on an occupied voxel, at the reported distance from p.
            EXPECT_NEAR((out[i].closestPoint - p).norm(), out[i].distance, 1e-9);
            EXPECT_LT(ompl_mav::test::bruteDistance(boxes, out[i].closestPoint), 1e-9);
        }
    }
    EXPECT_GT(empty, 0u); // the points outside the map's region exercise the empty case
    EXPECT_EQ(map.nearest(Eigen::Vector3d(1, 1, 1), 0, out.data()), 0u);
}

TEST(TiledInstanceMap, ResetForgetsTheCells)
{
    const auto first = randomTree(3), second = randomTree(4);
    const auto boxes = ompl_mav::test::occupiedBoxes(*second);
    TiledInstanceMap map(first, 1.0);
    const auto points = randomPoints(17, 100);
    for (const auto& p : points)
        map.distance(p);
    map.reset(second, 1.0);
    EXPECT_EQ(map.cells(), 0u);
    EXPECT_EQ(map.boxes(), 0u);
    for (const auto& p : points)
    {
        const double truth = ompl_mav::test::bruteDistance(boxes, p);
        if (truth <= 1.0 - kVoxelHalfDiagonal)
        {
            EXPECT_NEAR(map.distance(p), truth, 1e-9) << p.transpose();
        }
    }
    EXPECT_THROW(map.reset(second, -1.0), std::invalid_argument);
}

// A non-finite point (a fuzz finding: the smoother's diverged rollout asked for NaN) is at distance 0 and
// has no nearest obstacle; a point far outside every voxel gets a cell of its own and the reach.
TEST(TiledInstanceMap, NonFiniteAndFarPoints)
{
    TiledInstanceMap map(randomTree(3), 1.0);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    ompl_mav::ObstacleProximity out[4];
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(0, -INFINITY, 0)})
    {
        EXPECT_EQ(map.distance(p), 0.0);
        EXPECT_EQ(map.nearest(p, 4, out), 0u);
    }
    EXPECT_EQ(map.distance(Eigen::Vector3d(1e300, -1e300, 1e300)), 1.0);
    EXPECT_EQ(map.nearest(Eigen::Vector3d(1e300, 0, 0), 4, out), 1u);
    EXPECT_EQ(out[0].distance, 1.0);
}

TEST(TiledInstanceMap, ConcurrentQueriesAgreeWithSequentialOnes)
{
    const auto tree = randomTree(7);
    const auto points = randomPoints(19, 300);
    const TiledInstanceMap reference(tree, 0.8);
    std::vector<double> expected;
    for (const auto& p : points)
        expected.push_back(reference.distance(p));
    const TiledInstanceMap shared(tree, 0.8);
    std::vector<std::vector<double>> got(4);
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < got.size(); ++t)
        threads.emplace_back(
            [&, t]()
            {
                // Each thread walks the points in its own order, so cells are built by different threads.
                for (std::size_t i = 0; i < points.size(); ++i)
                    got[t].push_back(shared.distance(points[(i * (2 * t + 1)) % points.size()]));
            });
    for (auto& th : threads)
        th.join();
    for (std::size_t t = 0; t < got.size(); ++t)
        for (std::size_t i = 0; i < points.size(); ++i)
            EXPECT_EQ(got[t][i], expected[(i * (2 * t + 1)) % points.size()]) << "thread " << t;
}
