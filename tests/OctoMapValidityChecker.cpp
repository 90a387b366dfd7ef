#include "support/BruteForce.h"
#include "support/States.h"

#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/util/Console.h>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/ellipsoid.h>
#include <fcl/geometry/shape/sphere.h>
#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

using namespace ompl_mav;
namespace ob = ompl::base;
using ompl_mav::test::positionOf;
using ompl_mav::test::setPosition;

namespace
{
constexpr double kRadius = 0.3;

// Half the states uniform in the bounds, half within 0.5 m of an obstacle's surface, where it matters.
std::vector<Eigen::Vector3d> sampleStates(const World& w, std::size_t n, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0), near(-0.5, 0.5);
    std::vector<Eigen::Vector3d> out;
    while (out.size() < n)
    {
        Eigen::Vector3d p =
            w.lower + (w.upper - w.lower).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
        if (out.size() % 2 == 1)
        {
            if (!w.boxes.empty())
            {
                const Box& b = w.boxes[rng() % w.boxes.size()];
                p = b.min + (b.max - b.min).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
                const int axis = static_cast<int>(rng() % 3);
                p[axis] = (rng() % 2 ? b.min[axis] : b.max[axis]) + near(rng);
            }
            else
            {
                const Cylinder& c = w.cylinders[rng() % w.cylinders.size()];
                const double angle = 2 * ompl_mav::kPi * u(rng), r = c.radius + near(rng);
                p = Eigen::Vector3d(c.centre.x() + r * std::cos(angle), c.centre.y() + r * std::sin(angle),
                                    c.zMin + (c.zMax - c.zMin) * u(rng));
            }
            p = p.cwiseMax(w.lower).cwiseMin(w.upper);
        }
        out.push_back(p);
    }
    return out;
}

std::shared_ptr<OctoMapValidityChecker> checkerOf(const ob::SpaceInformationPtr& si)
{
    return std::static_pointer_cast<OctoMapValidityChecker>(si->getStateValidityChecker());
}

class ValidityWorlds : public ::testing::TestWithParam<const char*>
{
};
} // namespace

// isValid against the true shapes and against the voxels, 10,000 states per world. The voxels cover the
// shapes conservatively, so: a sphere touching a true shape is always invalid, and an invalid sphere is
// within one voxel diagonal of a true shape. Against the voxels themselves the answer is exact, except
// for states whose brute-force voxel distance is within 1e-6 m of the radius (FCL's contact tolerance).
TEST_P(ValidityWorlds, IsValidAgreesWithBruteForce)
{
    const World w = makeWorld(GetParam(), 11, 0.1, kRadius);
    const auto si = makeSpaceInformation(w, kRadius);
    const auto checker = checkerOf(si);
    const auto voxels = test::occupiedBoxes(*w.tree);
    const double diagonal = std::sqrt(3.0) * w.tree->getResolution();
    ob::State* s = si->allocState();
    int invalid = 0;
    for (const Eigen::Vector3d& p : sampleStates(w, 10000, 5))
    {
        setPosition(s, p);
        const bool valid = checker->isValid(s);
        invalid += !valid;
        const double trueDistance = w.distanceToObstacles(p);
        const double voxelDistance = test::bruteDistance(voxels, p);
        if (trueDistance <= kRadius)
        {
            EXPECT_FALSE(valid) << p.transpose();
        }
        if (!valid)
        {
            EXPECT_LE(trueDistance, kRadius + diagonal) << p.transpose();
        }
        if (std::abs(voxelDistance - kRadius) > 1e-6)
        {
            EXPECT_EQ(valid, voxelDistance > kRadius) << p.transpose() << " voxel distance " << voxelDistance;
        }
    }
    EXPECT_GT(invalid, 1000); // the sample really probes the obstacles
    si->freeState(s);
}

TEST_P(ValidityWorlds, ClearanceEqualsBruteForceVoxelDistance)
{
    const World w = makeWorld(GetParam(), 12, 0.1, kRadius);
    const auto si = makeSpaceInformation(w, kRadius);
    const auto checker = checkerOf(si);
    const auto voxels = test::occupiedBoxes(*w.tree);
    ob::State* s = si->allocState();
    for (const Eigen::Vector3d& p : sampleStates(w, 3000, 6))
    {
        setPosition(s, p);
        const double expected = test::bruteDistance(voxels, p) - kRadius;
        EXPECT_NEAR(checker->clearance(s), expected, 1e-9) << p.transpose();
        if (expected < 0.0)
        {
            EXPECT_FALSE(checker->isValid(s));
        }
    }
    si->freeState(s);
}

INSTANTIATE_TEST_SUITE_P(BothWorlds, ValidityWorlds, ::testing::Values("paper-boxes", "forest"));

TEST(OctoMapValidityChecker, OutOfBoundsAndNonFiniteStatesAreInvalid)
{
    const World w = makePaperBoxes(0, 0.2);
    const auto si = makeSpaceInformation(w, kRadius);
    ob::State* s = si->allocState();
    setPosition(s, w.start);
    EXPECT_TRUE(si->isValid(s));
    setPosition(s, Eigen::Vector3d(-0.1, 1, 1));
    EXPECT_FALSE(si->isValid(s));
    setPosition(s, Eigen::Vector3d(1, 20.01, 1));
    EXPECT_FALSE(si->isValid(s));
    for (double bad : {std::nan(""), std::numeric_limits<double>::infinity()})
    {
        setPosition(s, Eigen::Vector3d(1, bad, 1));
        EXPECT_FALSE(si->isValid(s));
    }
    si->freeState(s);
}

TEST(OctoMapValidityChecker, UnknownSpaceSetting)
{
    // A tree that knows only a small free region around the origin and one occupied voxel.
    auto tree = std::make_shared<octomap::OcTree>(0.1);
    for (double x = -1.0; x <= 1.0; x += 0.05)
        for (double y = -1.0; y <= 1.0; y += 0.05)
            for (double z = -1.0; z <= 1.0; z += 0.05)
                tree->updateNode(octomap::point3d(x, y, z), false);
    for (int hit = 0; hit < 10; ++hit) // enough hits to outweigh the misses above
        tree->updateNode(octomap::point3d(0.55f, 0.55f, 0.55f), true);
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(-5, 5);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    auto checker = std::make_shared<OctoMapValidityChecker>(si, tree, 0.2);
    si->setStateValidityChecker(checker);
    si->setup();
    ob::State* s = si->allocState();
    setPosition(s, Eigen::Vector3d(0, 0, 0));
    EXPECT_TRUE(checker->isValid(s));
    setPosition(s, Eigen::Vector3d(3, 3, 3)); // never observed
    EXPECT_TRUE(checker->isValid(s));
    checker->setUnknownIsOccupied(true);
    EXPECT_FALSE(checker->isValid(s));
    setPosition(s, Eigen::Vector3d(0, 0, 0));
    EXPECT_TRUE(checker->isValid(s));
    setPosition(s, Eigen::Vector3d(1.0, 0, 0)); // sphere reaches past the known region, which ends at x = 1.1
    EXPECT_FALSE(checker->isValid(s));
    setPosition(s, Eigen::Vector3d(0.55, 0.55, 0.55));
    EXPECT_FALSE(checker->isValid(s));
    si->freeState(s);
}

// In SE3 a box vehicle's orientation decides whether it fits beside an obstacle.
TEST(OctoMapValidityChecker, SE3OrientationMattersForABox)
{
    auto tree = std::make_shared<octomap::OcTree>(0.1);
    for (double z = 0.05; z < 2.0; z += 0.1) // a thin vertical column at x, y in [1.0, 1.1]
        tree->updateNode(octomap::point3d(1.05f, 1.05f, static_cast<float>(z)), true);
    auto space = std::make_shared<ob::SE3StateSpace>();
    ob::RealVectorBounds bounds(3);
    bounds.setLow(-5);
    bounds.setHigh(5);
    space->setBounds(bounds);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    auto geometry = std::make_shared<fcl::Boxd>(1.2, 0.1, 0.1); // a long thin bar along its x axis
    auto checker = std::make_shared<OctoMapValidityChecker>(si, tree, geometry);
    si->setStateValidityChecker(checker);
    si->setup();
    ob::ScopedState<ob::SE3StateSpace> s(space);
    s->setXYZ(0.6, 1.05, 1.0); // bar along x reaches x = 1.2: through the column
    s->rotation().setIdentity();
    EXPECT_FALSE(checker->isValid(s.get()));
    s->rotation().setAxisAngle(0, 0, 1, ompl_mav::kPi / 2); // bar along y at x = 0.6: clear of it
    EXPECT_TRUE(checker->isValid(s.get()));
    EXPECT_FALSE(checker->isSphere());
}

// The FCL distance path (used for non-spherical vehicles) against brute force, with a shape FCL
// handles exactly against OcTrees: a sphere given as an ellipsoid of equal axes.
TEST(OctoMapValidityChecker, FclDistancePathMatchesBruteForceForRoundShapes)
{
    const World w = makePaperBoxes(3, 0.2, kRadius);
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(0, 20);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    auto checker = std::make_shared<OctoMapValidityChecker>(
        si, w.tree, std::make_shared<fcl::Ellipsoidd>(kRadius, kRadius, kRadius));
    si->setStateValidityChecker(checker);
    si->setup();
    const auto voxels = test::occupiedBoxes(*w.tree);
    ob::State* s = si->allocState();
    int checked = 0;
    for (const Eigen::Vector3d& p : sampleStates(w, 200, 8))
    {
        setPosition(s, p);
        const double expected = test::bruteDistance(voxels, p) - kRadius;
        if (expected <= 0.0)
            continue;
        ++checked;
        EXPECT_NEAR(checker->clearance(s), expected, 1e-3) << p.transpose();
    }
    EXPECT_GT(checked, 50);
    si->freeState(s);
}

TEST(OctoMapValidityChecker, BadConstructionIsAnError)
{
    const World w = makePaperBoxes(0, 0.4);
    auto si = std::make_shared<ob::SpaceInformation>(std::make_shared<ob::RealVectorStateSpace>(2));
    EXPECT_THROW(OctoMapValidityChecker(si, w.tree, 0.3), std::invalid_argument);
    auto si3 = std::make_shared<ob::SpaceInformation>(std::make_shared<ob::RealVectorStateSpace>(3));
    EXPECT_THROW(OctoMapValidityChecker(si3, w.tree, 0.0), std::invalid_argument);
    EXPECT_THROW(OctoMapValidityChecker(si3, nullptr, 0.3), std::invalid_argument);
    EXPECT_THROW(OctoMapValidityChecker(si3, w.tree, std::shared_ptr<fcl::CollisionGeometryd>()),
                 std::invalid_argument);
}

// Many threads at once give exactly the single-threaded answers (and run race-free under TSan).
TEST(OctoMapValidityCheckerConcurrency, ManyThreadsAgreeWithOne)
{
    const World w = makePaperBoxes(4, 0.2, kRadius);
    const auto si = makeSpaceInformation(w, kRadius);
    const auto checker = checkerOf(si);
    const auto points = sampleStates(w, 2000, 10);
    std::vector<char> valid(points.size());
    std::vector<double> clearance(points.size());
    ob::State* s = si->allocState();
    for (std::size_t i = 0; i < points.size(); ++i)
    {
        setPosition(s, points[i]);
        valid[i] = checker->isValid(s);
        clearance[i] = checker->clearance(s);
    }
    si->freeState(s);
    checker->resetCounters();
    // More threads than the counter has shards (16), so that some threads share one.
    constexpr int kThreads = 20;
    std::uint64_t expectedChecks = 0;
    for (int t = 0; t < kThreads; ++t)
        for (std::size_t i = t; i < points.size(); i += 1 + t)
            expectedChecks += 2 * 2; // two repetitions of isValid and isValidInflated
    std::atomic<int> mismatches{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
        threads.emplace_back(
            [&, t]
            {
                ob::State* st = si->allocState();
                for (int rep = 0; rep < 2; ++rep)
                    for (std::size_t i = t; i < points.size(); i += 1 + t)
                    {
                        setPosition(st, points[i]);
                        if (checker->isValid(st) != static_cast<bool>(valid[i]) ||
                            checker->clearance(st) != clearance[i] ||
                            checker->isValidInflated(st, 0.0) != static_cast<bool>(valid[i]))
                            ++mismatches;
                    }
                si->freeState(st);
            });
    for (auto& th : threads)
        th.join();
    EXPECT_EQ(mismatches.load(), 0);
    // The per-thread counter shards add up to every query of every thread, none lost.
    EXPECT_EQ(checker->collisionChecks(), expectedChecks);
}

namespace
{

/** Collects OMPL's warnings. */
class WarningCollector : public ompl::msg::OutputHandler
{
public:
    void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override
    {
        if (level == ompl::msg::LOG_WARN)
            warnings.push_back(text);
    }
    std::vector<std::string> warnings;
};

} // namespace

// A checker in a SpaceInformation of one's own keeps OMPL's DiscreteMotionValidator at 1 % of the extent
// (0.346 m in paper-boxes' 20 m cube): the first isValid warns once, naming the spacing and the largest
// safe resolution; at that resolution, or with the project's motion validator, it does not warn.
TEST(OctoMapValidityChecker, WarnsOnceWhenOmplsMotionChecksAreTooCoarse)
{
    const ompl_mav::World w = ompl_mav::makePaperBoxes(0, 0.2);
    const auto userSpace = [&](double resolution)
    {
        auto space = std::make_shared<ompl::base::RealVectorStateSpace>(3);
        space->setBounds(0.0, 20.0);
        auto si = std::make_shared<ompl::base::SpaceInformation>(space);
        auto checker = std::make_shared<ompl_mav::OctoMapValidityChecker>(si, w.tree, 0.3);
        si->setStateValidityChecker(checker);
        if (resolution > 0.0)
            si->setStateValidityCheckingResolution(resolution);
        si->setup();
        return std::make_pair(si, checker);
    };
    auto [si, checker] = userSpace(0.0);
    const std::string warning = checker->motionResolutionWarning();
    EXPECT_NE(warning.find("every 0.346 m"), std::string::npos) << warning;
    EXPECT_NE(warning.find("setStateValidityCheckingResolution(0.00144)"), std::string::npos) << warning;

    WarningCollector collector;
    ompl::msg::OutputHandler* previous = ompl::msg::getOutputHandler();
    ompl::msg::useOutputHandler(&collector);
    ompl::base::ScopedState<> s(si);
    s[0] = s[1] = s[2] = 1.0;
    checker->isValid(s.get());
    checker->isValid(s.get());
    ASSERT_EQ(collector.warnings.size(), 1u);
    EXPECT_EQ(collector.warnings.front(), warning);

    const auto safe = userSpace(0.05 / si->getMaximumExtent());
    EXPECT_EQ(safe.second->motionResolutionWarning(), "");
    const auto project = ompl_mav::makeSpaceInformation(w, 0.3);
    const auto* projectChecker = ompl_mav::OctoMapValidityChecker::of(*project);
    ASSERT_NE(projectChecker, nullptr);
    EXPECT_EQ(projectChecker->motionResolutionWarning(), "");
    collector.warnings.clear();
    projectChecker->isValid(s.get());
    EXPECT_TRUE(collector.warnings.empty());
    ompl::msg::useOutputHandler(previous);
}
