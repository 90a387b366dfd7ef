#include "support/BruteForce.h"
#include "support/DoorWorld.h"
#include "support/States.h"
#include "support/Throws.h"

#include <ompl_mav/collision/PathCentring.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/MultiRRTstar.h>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/RandomNumbers.h>

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <limits>
#include <memory>
#include <stdexcept>

using namespace ompl_mav;
namespace ob = ompl::base;
namespace og = ompl::geometric;
using ompl_mav::test::positionOf;
using ompl_mav::test::setPosition;

namespace
{
constexpr double kRadius = 0.3;
constexpr double kSafety = 0.1;

World doorWorld(double door)
{
    return test::doorWorld(door, Eigen::Vector3d(1.0, 1.5, 1.0), Eigen::Vector3d(9.0, -1.5, 1.0));
}

double bruteClearance(const World& w, const og::PathGeometric& path)
{
    return test::bruteClearance(w, path, kRadius);
}

// One post (0.2 x 0.2 m, full height) in open space at (5, 0).
World postWorld()
{
    World w;
    w.name = "post";
    w.lower = Eigen::Vector3d(0.0, -3.0, 0.0);
    w.upper = Eigen::Vector3d(10.0, 3.0, 2.0);
    w.start = Eigen::Vector3d(1.0, 0.43, 1.0);
    w.goal = Eigen::Vector3d(9.0, 0.43, 1.0);
    w.boxes.push_back({Eigen::Vector3d(4.9, -0.1, 0.0), Eigen::Vector3d(5.1, 0.1, 2.0)});
    w.tree = voxelise(w, 0.05);
    return w;
}

og::PathGeometric pathThrough(const ob::SpaceInformationPtr& si,
                              std::initializer_list<Eigen::Vector3d> points)
{
    og::PathGeometric path(si);
    ob::State* s = si->allocState();
    for (const Eigen::Vector3d& p : points)
    {
        setPosition(s, p);
        path.append(s);
    }
    si->freeState(s);
    return path;
}

// Straight through a door close to its upper jamb (0.12 m off the centre line), from one room to the other.
og::PathGeometric hugTheJamb(const ob::SpaceInformationPtr& si)
{
    return pathThrough(si, {Eigen::Vector3d(1.0, 1.5, 1.0), Eigen::Vector3d(4.0, 0.12, 1.0),
                            Eigen::Vector3d(6.0, 0.12, 1.0), Eigen::Vector3d(9.0, -1.5, 1.0)});
}
} // namespace

// A 0.9 m door leaves 0.15 m on either side of the 0.3 m sphere: the centred path keeps the 0.1 m margin
// (brute force against the true walls), is valid, keeps its ends, and is barely longer.
TEST(PathCentring, MovesAPathOffADoorJambUntilItKeepsTheMargin)
{
    const World w = doorWorld(0.9);
    for (CollisionBackend backend : {CollisionBackend::DistanceField, CollisionBackend::Fcl})
    {
        const auto si = makeSpaceInformation(w, kRadius, 0.05, backend);
        og::PathGeometric path = hugTheJamb(si);
        ASSERT_TRUE(path.check());
        const double before = bruteClearance(w, path);
        ASSERT_LT(before, 0.04);
        ASSERT_GT(before, 0.0);
        const double length = path.length();

        const PathClearance profile = centrePath(path, kSafety);
        EXPECT_TRUE(profile.safe()) << "minimum " << profile.minimum;
        EXPECT_TRUE(path.check());
        EXPECT_GE(bruteClearance(w, path), kSafety - 0.005);
        EXPECT_NEAR(profile.minimum, bruteClearance(w, path), 0.005);
        EXPECT_LT(path.length(), length + 0.2);
        EXPECT_TRUE(positionOf(path.getState(0)).isApprox(w.start));
        EXPECT_TRUE(positionOf(path.getState(path.getStateCount() - 1)).isApprox(w.goal));
    }
}

// A 0.8 m door leaves exactly the margin on its centre line: centring brings the path to it, within a few
// millimetres below, and the profile still says the path is closer than the margin there.
TEST(PathCentring, BringsAPathToTheCentreOfADoorAsWideAsTheMargin)
{
    const World w = doorWorld(0.8);
    const auto si = makeSpaceInformation(w, kRadius, 0.05, CollisionBackend::DistanceField);
    og::PathGeometric path =
        pathThrough(si, {Eigen::Vector3d(1.0, 1.5, 1.0), Eigen::Vector3d(4.0, 0.06, 1.0),
                         Eigen::Vector3d(6.0, 0.06, 1.0), Eigen::Vector3d(9.0, -1.5, 1.0)});
    ASSERT_TRUE(path.check());
    ASSERT_LT(bruteClearance(w, path), 0.05);
    const PathClearance profile = centrePath(path, kSafety);
    EXPECT_TRUE(path.check());
    const double after = bruteClearance(w, path);
    EXPECT_GT(after, kSafety - 0.005);
    EXPECT_LE(after, kSafety + 1e-9);
    EXPECT_LE(profile.minimum, kSafety + 1e-9);
}

// Past a post in open space 0.03 m off: the centred path goes round at the margin or more.
TEST(PathCentring, TakesAPathRoundAPostAtTheMargin)
{
    const World w = postWorld();
    const auto si = makeSpaceInformation(w, kRadius, 0.05, CollisionBackend::DistanceField);
    og::PathGeometric path = pathThrough(si, {w.start, w.goal});
    ASSERT_NEAR(bruteClearance(w, path), 0.03, 1e-6);
    const PathClearance profile = centrePath(path, kSafety);
    EXPECT_TRUE(profile.safe());
    EXPECT_TRUE(path.check());
    EXPECT_GE(bruteClearance(w, path), kSafety - 0.005);
}

// A path that keeps the margin, and a space whose checker is not an OctoMapValidityChecker, are left as
// they are.
TEST(PathCentring, LeavesSafePathsAndOtherCheckersAlone)
{
    const World w = doorWorld(0.9);
    const auto si = makeSpaceInformation(w, kRadius, 0.05, CollisionBackend::DistanceField);
    og::PathGeometric centred =
        pathThrough(si, {Eigen::Vector3d(1.0, 1.5, 1.0), Eigen::Vector3d(4.8, 0.0, 1.0),
                         Eigen::Vector3d(5.2, 0.0, 1.0), Eigen::Vector3d(9.0, -1.5, 1.0)});
    const og::PathGeometric copy = centred;
    EXPECT_TRUE(centrePath(centred, kSafety).safe());
    ASSERT_EQ(centred.getStateCount(), copy.getStateCount());
    for (std::size_t i = 0; i < copy.getStateCount(); ++i)
        EXPECT_TRUE(si->equalStates(centred.getState(i), copy.getState(i)));

    const auto other = std::make_shared<ob::SpaceInformation>(si->getStateSpace());
    other->setStateValidityChecker([](const ob::State*) { return true; });
    other->setup();
    og::PathGeometric free = hugTheJamb(other);
    const og::PathGeometric freeCopy = free;
    centrePath(free, kSafety);
    for (std::size_t i = 0; i < freeCopy.getStateCount(); ++i)
        EXPECT_TRUE(other->equalStates(free.getState(i), freeCopy.getState(i)));
    EXPECT_THROW_MESSAGE(centrePath(free, std::nan("")), std::invalid_argument, "margin");
}

// MultiRRTstar with the length objective pulls its paths against the 0.9 m door's frame; with centring
// (the default) the selected path keeps the margin, by brute force.
TEST(PathCentring, MultiRRTstarSelectsACentredSafePath)
{
    const World w = doorWorld(0.9);
    const auto si = makeSpaceInformation(w, kRadius, 0.05, CollisionBackend::DistanceField);
    ompl::RNG::setSeed(5);
    auto planner = std::make_shared<MultiRRTstar>(si, 2);
    planner->setSafetyClearance(kSafety);
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::State* s = si->allocState();
    setPosition(s, w.start);
    pdef->addStartState(s);
    setPosition(s, w.goal);
    pdef->setGoalState(s, 1e-3);
    si->freeState(s);
    pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
    planner->setProblemDefinition(pdef);
    planner->setup();
    const auto iterations = planner->getPlannerProgressProperties().at("iterations INTEGER");
    planner->solve(ob::PlannerTerminationCondition([&] { return std::stoull(iterations()) >= 6000; }));
    ASSERT_GE(planner->selectedIndex(), 0);
    EXPECT_TRUE(planner->selectionSafe());
    const auto& chosen = planner->candidates()[planner->selectedIndex()];
    EXPECT_TRUE(chosen.exact);
    EXPECT_GE(bruteClearance(w, *chosen.path), kSafety - 0.005);
    EXPECT_NEAR(chosen.length, chosen.path->length(), 1e-9);
}
