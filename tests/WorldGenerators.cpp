#include <ompl_mav/environment/WorldGenerators.h>

#include "support/Throws.h"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>

using namespace ompl_mav;

namespace
{
std::string serialise(const octomap::OcTree& tree)
{
    std::ostringstream out;
    tree.writeBinaryConst(out);
    return out.str();
}

bool voxelOccupied(const octomap::OcTree& tree, const Eigen::Vector3d& p)
{
    const octomap::OcTreeNode* n = tree.search(p.x(), p.y(), p.z());
    return n && tree.isNodeOccupied(n);
}
} // namespace

TEST(WorldGenerators, PaperBoxesMatchesTheBenchmarkDefinition)
{
    for (std::uint64_t seed : {0u, 1u, 7u})
    {
        const World w = makePaperBoxes(seed, 0.2, 0.3);
        EXPECT_EQ(w.name, "paper-boxes");
        ASSERT_EQ(w.boxes.size(), 50u);
        EXPECT_TRUE(w.cylinders.empty());
        EXPECT_EQ(w.start, Eigen::Vector3d::Constant(1.0));
        EXPECT_EQ(w.goal, Eigen::Vector3d::Constant(19.0));
        for (const Box& b : w.boxes)
        {
            for (int a = 0; a < 3; ++a)
            {
                EXPECT_GE(b.min[a], 0.0);
                EXPECT_LE(b.max[a], 20.0);
                const double half = 0.5 * (b.max[a] - b.min[a]);
                EXPECT_LE(half, 2.0 + 1e-12);
                // a box clipped by the cube can be thinner; an unclipped one has half-edge >= 0.2
                if (b.min[a] > 0.0 && b.max[a] < 20.0)
                {
                    EXPECT_GE(half, 0.2 - 1e-12);
                }
            }
            EXPECT_GT(b.distance(w.start), 0.3);
            EXPECT_GT(b.distance(w.goal), 0.3);
        }
        EXPECT_FALSE(w.sphereCollides(w.start, 0.3));
        EXPECT_FALSE(w.sphereCollides(w.goal, 0.3));
    }
}

TEST(WorldGenerators, ForestMatchesTheBenchmarkDefinition)
{
    const World w = makeForest(3, 0.2, 0.3);
    EXPECT_EQ(w.name, "forest");
    ASSERT_EQ(w.cylinders.size(), 150u);
    EXPECT_EQ(w.lower, Eigen::Vector3d(-20, -10, 0));
    EXPECT_EQ(w.upper, Eigen::Vector3d(20, 10, 5));
    for (const Cylinder& c : w.cylinders)
    {
        EXPECT_GE(2 * c.radius, 0.5);
        EXPECT_LE(2 * c.radius, 0.7);
        EXPECT_EQ(c.zMin, 0.0);
        EXPECT_EQ(c.zMax, 5.0);
        EXPECT_GE(c.centre.x(), -20.0);
        EXPECT_LE(c.centre.x(), 20.0);
        EXPECT_GE(c.centre.y(), -10.0);
        EXPECT_LE(c.centre.y(), 10.0);
        EXPECT_GT(c.distance(w.start), 2.0);
        EXPECT_GT(c.distance(w.goal), 2.0);
    }
}

TEST(WorldGenerators, ADenserForestAddsPillarsToTheDefaultOnesOfItsSeed)
{
    const World base = makeForest(5, 0.2, 0.3);
    const World dense = makeForest(5, 0.2, 0.3, 2.0 * kForestDensity);
    ASSERT_EQ(dense.cylinders.size(), 300u);
    for (std::size_t i = 0; i < base.cylinders.size(); ++i)
    {
        EXPECT_EQ(dense.cylinders[i].centre, base.cylinders[i].centre) << i;
        EXPECT_EQ(dense.cylinders[i].radius, base.cylinders[i].radius) << i;
    }
    for (const Cylinder& c : dense.cylinders)
    {
        EXPECT_GT(c.distance(dense.start), 2.3);
        EXPECT_GT(c.distance(dense.goal), 2.3);
    }
    EXPECT_EQ(makeForest(5, 0.2, 0.3, 0.5).cylinders.size(), 400u);
    for (const double bad : {0.0, -0.1, 1.5, std::numeric_limits<double>::quiet_NaN()})
        EXPECT_THROW(makeForest(5, 0.2, 0.3, bad), std::invalid_argument) << bad;
}

TEST(WorldGenerators, SameSeedGivesTheSameTreeNodeForNode)
{
    for (const char* name : {"paper-boxes", "forest"})
    {
        const World a = makeWorld(name, 42, 0.1), b = makeWorld(name, 42, 0.1), c = makeWorld(name, 43, 0.1);
        EXPECT_EQ(serialise(*a.tree), serialise(*b.tree)) << name;
        EXPECT_NE(serialise(*a.tree), serialise(*c.tree)) << name;
        ASSERT_EQ(a.boxes.size(), b.boxes.size());
        for (std::size_t i = 0; i < a.boxes.size(); ++i)
            EXPECT_TRUE(a.boxes[i].min == b.boxes[i].min && a.boxes[i].max == b.boxes[i].max);
        for (std::size_t i = 0; i < a.cylinders.size(); ++i)
            EXPECT_EQ(a.cylinders[i].centre, b.cylinders[i].centre);
    }
}

TEST(WorldGenerators, KnownFirstObstacleOfSeedZero)
{
    // Golden values: pins the generator (engine and its portable mapping to reals) on every machine.
    const World boxes = makePaperBoxes(0, 0.2);
    const Box& b = boxes.boxes.front();
    EXPECT_DOUBLE_EQ(b.min.x(), 1.920376874558807);
    EXPECT_DOUBLE_EQ(b.min.y(), 18.666791246609886);
    EXPECT_DOUBLE_EQ(b.min.z(), 0.48849289225973069);
    EXPECT_DOUBLE_EQ(b.max.x(), 4.471357660259625);
    EXPECT_DOUBLE_EQ(b.max.y(), 20.0);
    EXPECT_DOUBLE_EQ(b.max.z(), 1.0942681415348956);
    const World forest = makeForest(0, 0.2);
    const Cylinder& c = forest.cylinders.front();
    EXPECT_DOUBLE_EQ(c.centre.x(), 19.685808385193148);
    EXPECT_DOUBLE_EQ(c.centre.y(), -6.8041327325907837);
    EXPECT_DOUBLE_EQ(c.radius, 0.25395690258448655);
}

TEST(WorldGenerators, VoxelsCoverTheShapesAndOnlyThem)
{
    for (const char* name : {"paper-boxes", "forest"})
    {
        const World w = makeWorld(name, 5, 0.1);
        const double res = w.tree->getResolution();
        std::mt19937_64 rng(9);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        int inside = 0;
        for (int i = 0; i < 20000; ++i)
        {
            const Eigen::Vector3d p =
                w.lower + (w.upper - w.lower).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
            const double d = w.distanceToObstacles(p);
            const bool occupied = voxelOccupied(*w.tree, p);
            if (d == 0.0)
            {
                ++inside;
                EXPECT_TRUE(occupied) << name << " point inside a shape, voxel free: " << p.transpose();
            }
            if (occupied) // the voxel overlaps a shape, so p is within the voxel's diagonal of one
            {
                EXPECT_LE(d, std::sqrt(3.0) * res + 1e-9) << name << " " << p.transpose();
            }
        }
        EXPECT_GT(inside, 10) << name;
    }
}

TEST(WorldGenerators, UnknownWorldAndBadResolutionAreErrors)
{
    EXPECT_THROW_MESSAGE(makeWorld("moon", 0), std::invalid_argument, "moon");
    EXPECT_THROW(makePaperBoxes(0, 0.0), std::invalid_argument);
    EXPECT_THROW(makeForest(0, -1.0), std::invalid_argument);
}

TEST(WorldGenerators, VoxeliseEqualsTheVoxelByVoxelReference)
{
    // voxelise fills boxes with the largest aligned cubes; the tree must be the one of marking every voxel
    // that overlaps a shape's interior one by one and pruning.
    for (const char* name : {"paper-boxes", "office", "storeys"})
    {
        World w = makeWorld(name, 4, 0.1);
        octomap::OcTree reference(0.1);
        for (const Box& b : w.boxes)
        {
            long lo[3], hi[3];
            for (int a = 0; a < 3; ++a)
            {
                lo[a] = static_cast<long>(std::floor(b.min[a] / 0.1 + 1e-9));
                hi[a] = static_cast<long>(std::ceil(b.max[a] / 0.1 - 1e-9)) - 1;
            }
            for (long i = lo[0]; i <= hi[0]; ++i)
                for (long j = lo[1]; j <= hi[1]; ++j)
                    for (long k = lo[2]; k <= hi[2]; ++k)
                        reference.updateNode(octomap::point3d(static_cast<float>((i + 0.5) * 0.1),
                                                              static_cast<float>((j + 0.5) * 0.1),
                                                              static_cast<float>((k + 0.5) * 0.1)),
                                             reference.getClampingThresMaxLog(), true);
        }
        reference.updateInnerOccupancy();
        reference.prune();
        EXPECT_EQ(serialise(*w.tree), serialise(reference)) << name;
        EXPECT_EQ(w.tree->size(), reference.size()) << name;
    }
}

// A radius that leaves no room, or a voxel size outside the generators' range, is an error at once (it
// used to draw obstacles without end); the largest radius still gives the full world.
TEST(WorldGenerators, RadiusAndResolutionOutsideTheirRangeAreErrors)
{
    using ompl_mav::makeWorld;
    for (const char* name : {"paper-boxes", "forest", "office", "storeys"})
    {
        for (const double radius : {25.0, 2.01, -0.1, std::nan(""), 1e308})
            EXPECT_THROW(makeWorld(name, 0, 0.1, radius), std::invalid_argument) << name << " " << radius;
        for (const double resolution : {1e308, 1e-9, 0.0, 2.5, std::nan("")})
            EXPECT_THROW(makeWorld(name, 0, resolution, 0.3), std::invalid_argument)
                << name << " " << resolution;
    }
    EXPECT_EQ(ompl_mav::makePaperBoxes(0, 0.2, 2.0).boxes.size(), 50u);
    EXPECT_EQ(ompl_mav::makeForest(0, 0.2, 2.0).cylinders.size(), 150u);
}
