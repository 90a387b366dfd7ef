#include "support/BruteForce.h"
#include "support/DoorWorld.h"
#include "support/States.h"
#include "support/Throws.h"

#include <ompl_mav/collision/DistanceField.h>
#include <ompl_mav/collision/PathClearance.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/planners/ClearanceObjective.h>
#include <ompl_mav/planners/MultiRRTstar.h>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/RandomNumbers.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

using namespace ompl_mav;
namespace ob = ompl::base;
namespace og = ompl::geometric;
using ompl_mav::test::positionOf;
using ompl_mav::test::setPosition;

namespace
{
constexpr double kRadius = 0.3;
constexpr double kSafety = 0.1;
constexpr double kBand = 1.5 * kSafety; // the objective's default band

World doorWorld(double door)
{
    return test::doorWorld(door, Eigen::Vector3d(1.0, 2.0, 1.0), Eigen::Vector3d(9.0, -2.0, 1.0));
}

double bruteClearance(const World& w, const og::PathGeometric& path)
{
    return test::bruteClearance(w, path, kRadius);
}

Box post(double x, double y0, double y1, double zMax)
{
    return {Eigen::Vector3d(x - 0.05, y0, 0.0), Eigen::Vector3d(x + 0.05, y1, zMax)};
}

// A corridor 2 m high between walls at y = -2.5 and y = 2, crossed at x = 5 by two full-height posts that
// leave a gap of 0.7 m between them: radius 0.3 + clearance 0.05 on either side. Start and goal lie on the
// gap's centre line, so the shortest path passes both posts at 0.05 m; going round either post at 0.3 m
// is about 0.2 m longer (the detour's lateral offset is 1.05 m over 10 m).
World gapWorld()
{
    World w;
    w.name = "gap";
    w.lower = Eigen::Vector3d(0.0, -2.5, 0.0);
    w.upper = Eigen::Vector3d(10.0, 2.0, 2.0);
    w.start = Eigen::Vector3d(0.3, -0.4, 1.0);
    w.goal = Eigen::Vector3d(9.7, -0.4, 1.0);
    w.boxes.push_back(post(5.0, -0.05, 0.05, 2.0));  // post A above the gap
    w.boxes.push_back(post(5.0, -0.85, -0.75, 2.0)); // post B below it
    w.tree = voxelise(w, 0.05);
    return w;
}

ob::ProblemDefinitionPtr makeProblem(const ob::SpaceInformationPtr& si, const World& w,
                                     const ob::OptimizationObjectivePtr& objective)
{
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::State* s = si->allocState();
    setPosition(s, w.start);
    pdef->addStartState(s);
    setPosition(s, w.goal);
    pdef->setGoalState(s, 1e-3);
    si->freeState(s);
    pdef->setOptimizationObjective(objective);
    return pdef;
}

// The reference penalty: w * integral of phi over the segment by a 1 mm Riemann sum of brute-force clearances
// to the occupied voxel boxes.
double brutePenalty(const std::vector<test::VoxelBox>& boxes, const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b, double weight)
{
    const double length = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / 0.001)));
    double sum = 0.0;
    for (int i = 0; i < n; ++i)
    {
        const Eigen::Vector3d p = a + (i + 0.5) / n * (b - a);
        const double c = test::bruteDistance(boxes, p) - kRadius;
        sum += std::clamp((kBand - c) / kBand, 0.0, 1.0) * length / n;
    }
    return weight * sum;
}

// Where the path crosses the plane x = 5: the y of that point (paths here cross it once).
double crossingY(const og::PathGeometric& path)
{
    for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i)
    {
        const Eigen::Vector3d a = positionOf(path.getState(i)), b = positionOf(path.getState(i + 1));
        if ((a.x() - 5.0) * (b.x() - 5.0) <= 0.0 && a.x() != b.x())
            return a.y() + (5.0 - a.x()) / (b.x() - a.x()) * (b.y() - a.y());
    }
    return std::numeric_limits<double>::quiet_NaN();
}

// The arc length (m) at which the path crosses x = 5.
double crossingArc(const og::PathGeometric& path)
{
    double arc = 0.0;
    for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i)
    {
        const Eigen::Vector3d a = positionOf(path.getState(i)), b = positionOf(path.getState(i + 1));
        if ((a.x() - 5.0) * (b.x() - 5.0) <= 0.0 && a.x() != b.x())
            return arc + std::abs(5.0 - a.x()) / std::abs(b.x() - a.x()) * (b - a).norm();
        arc += (b - a).norm();
    }
    return std::numeric_limits<double>::quiet_NaN();
}

// Runs AdaptiveRRTstar for a fixed number of iterations (the same work on every machine; ctest runs each
// test in a process of its own, so the seed set at a test's start makes it deterministic).
og::PathGeometric planIterations(const ob::SpaceInformationPtr& si, const World& w,
                                 const ob::OptimizationObjectivePtr& objective, std::uint64_t iterations)
{
    auto planner = std::make_shared<AdaptiveRRTstar>(si);
    planner->setProblemDefinition(makeProblem(si, w, objective));
    planner->setup();
    const ob::PlannerStatus status =
        planner->solve(ob::PlannerTerminationCondition([&] { return planner->iterations() >= iterations; }));
    EXPECT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION);
    return *planner->getProblemDefinition()->getSolutionPath()->as<og::PathGeometric>();
}

class BruteDistance : public ObstacleDistance
{
public:
    explicit BruteDistance(std::vector<test::VoxelBox> boxes) : boxes_(std::move(boxes)) {}
    double distance(const Eigen::Vector3d& p) const override { return test::bruteDistance(boxes_, p); }
    std::size_t nearest(const Eigen::Vector3d&, std::size_t, ObstacleProximity*) const override { return 0; }

private:
    std::vector<test::VoxelBox> boxes_;
};
} // namespace

TEST(ClearanceObjective, PenaltyMatchesBruteForceIntegral)
{
    const World w = gapWorld();
    const auto si = makeSpaceInformation(w, kRadius, 0.05, CollisionBackend::DistanceField);
    const auto boxes = test::occupiedBoxes(*w.tree);
    auto objective =
        std::dynamic_pointer_cast<ClearanceObjective>(makeObjective("clearance", si, kSafety, 10.0));
    ASSERT_TRUE(objective);
    auto brute = ClearanceObjective(si, std::make_shared<BruteDistance>(boxes),
                                    ClearanceObjective::Settings{kRadius, kSafety, 1.5, 10.0, 0.0});
    ompl::RNG rng(3);
    int penalised = 0;
    for (int trial = 0; trial < 200; ++trial)
    {
        // Segments through the posts' neighbourhood, some through the gap, some far from everything.
        const Eigen::Vector3d a(rng.uniformReal(3.5, 4.8), rng.uniformReal(-1.6, 1.0),
                                rng.uniformReal(0.4, 1.6));
        const Eigen::Vector3d b(rng.uniformReal(5.2, 6.5), rng.uniformReal(-1.6, 1.0),
                                rng.uniformReal(0.4, 1.6));
        ob::State* s1 = si->allocState();
        ob::State* s2 = si->allocState();
        setPosition(s1, a);
        setPosition(s2, b);
        const double expected = brutePenalty(boxes, a, b, 10.0);
        const double cost = objective->motionCost(s1, s2).value();
        // Midpoint rule on 5 cm steps of a function that is (w / s)-Lipschitz along the segment: the error
        // is second order except where the segment enters and leaves the band.
        EXPECT_NEAR(cost - (b - a).norm(), expected, 0.02 + 0.02 * expected) << "segment " << trial;
        EXPECT_NEAR(brute.motionCost(s1, s2).value(), cost, 0.02 + 0.02 * expected);
        EXPECT_GE(cost, (b - a).norm()); // never below the length: length heuristics stay admissible
        EXPECT_EQ(objective->motionCost(s2, s1).value(), cost); // symmetric, as the objective says
        penalised += expected > 0.0;
        si->freeState(s1);
        si->freeState(s2);
    }
    EXPECT_GT(penalised, 20); // the test exercises the band
}

TEST(ClearanceObjective, OpenSpaceCostsItsLength)
{
    const World w = gapWorld();
    const auto si = makeSpaceInformation(w, kRadius, 0.05, CollisionBackend::Fcl);
    const auto objective = makeObjective("clearance", si, kSafety);
    ob::State* s1 = si->allocState();
    ob::State* s2 = si->allocState();
    setPosition(s1, Eigen::Vector3d(0.5, 1.2, 1.0));
    setPosition(s2, Eigen::Vector3d(9.5, 1.2, 1.0)); // 1.15 m from post A: no penalty
    EXPECT_DOUBLE_EQ(objective->motionCost(s1, s2).value(), 9.0);
    si->freeState(s1);
    si->freeState(s2);
}

TEST(ClearanceObjective, RejectsBadSettings)
{
    const World w = gapWorld();
    const auto si = makeSpaceInformation(w, kRadius);
    EXPECT_THROW(makeObjective("clearance", si, 0.0), std::invalid_argument);
    EXPECT_THROW(makeObjective("clearance", si, kSafety, -1.0), std::invalid_argument);
    EXPECT_THROW(makeObjective("clearance", si, std::nan("")), std::invalid_argument);
    EXPECT_THROW_MESSAGE(makeObjective("safest", si, kSafety), std::invalid_argument, "'safest'");
}

// The length objective takes the gap (0.05 m from the posts); the clearance objective goes round a post,
// where 0.3 m of clearance is to be had for about 0.2 m more, and keeps at least the safety clearance there.
TEST(ClearanceObjective, TakesTheLongerSaferWayRoundThePost)
{
    ompl::RNG::setSeed(7);
    const World w = gapWorld();
    for (CollisionBackend backend : {CollisionBackend::DistanceField, CollisionBackend::Fcl})
    {
        const auto si = makeSpaceInformation(w, kRadius, 0.05, backend);
        const std::uint64_t iterations = backend == CollisionBackend::Fcl ? 3000 : 6000;
        const og::PathGeometric shortest =
            planIterations(si, w, std::make_shared<ob::PathLengthOptimizationObjective>(si), iterations);
        const og::PathGeometric safe =
            planIterations(si, w, makeObjective("clearance", si, kSafety), iterations);

        const double yShort = crossingY(shortest), ySafe = crossingY(safe);
        EXPECT_GT(yShort, -0.75) << "the length objective passes through the gap";
        EXPECT_LT(yShort, -0.05);
        EXPECT_LT(bruteClearance(w, shortest), 0.06);
        EXPECT_TRUE(ySafe > 0.05 || ySafe < -0.85)
            << "the clearance objective goes round a post, y " << ySafe;
        EXPECT_GT(bruteClearance(w, safe), kSafety - 0.01);
        EXPECT_GT(safe.length(), shortest.length() + 0.1);
        EXPECT_LT(safe.length(), shortest.length() + 0.45);
    }
}

// A door narrower than radius + 2 x safety: the clearance objective still goes through it, and MultiRRTstar's
// report says where the path is closer than the margin: around the door.
TEST(ClearanceObjective, PassesADoorNarrowerThanTheMarginAndSaysWhere)
{
    const World w = doorWorld(0.7); // 0.05 m clearance at the door's centre
    const auto si = makeSpaceInformation(w, kRadius, 0.05, CollisionBackend::DistanceField);
    ompl::RNG::setSeed(11);
    auto planner = std::make_shared<MultiRRTstar>(si, 2);
    planner->setSafetyClearance(kSafety);
    auto pdef = makeProblem(si, w, makeObjective("clearance", si, kSafety));
    planner->setProblemDefinition(pdef);
    planner->setup();
    const auto iterations = planner->getPlannerProgressProperties().at("iterations INTEGER");
    planner->solve(ob::PlannerTerminationCondition([&] { return std::stoull(iterations()) >= 8000; }));
    ASSERT_GE(planner->selectedIndex(), 0);
    EXPECT_FALSE(planner->selectionSafe());
    const auto& chosen = planner->candidates()[planner->selectedIndex()];
    EXPECT_TRUE(chosen.exact);
    ASSERT_FALSE(chosen.belowSafety.empty());
    const og::PathGeometric& path = *chosen.path;
    EXPECT_NEAR(std::abs(crossingY(path)), 0.0, 0.06) << "through the door";
    const double arc = crossingArc(path);
    bool covered = false;
    for (const auto& [from, to] : chosen.belowSafety)
    {
        covered = covered || (from - 0.05 <= arc && arc <= to + 0.05);
        // every reported stretch lies at the door: within 0.5 m of the wall along the path
        EXPECT_LT(std::abs(0.5 * (from + to) - arc), 0.5);
    }
    EXPECT_TRUE(covered) << "the stretch below the margin contains the door crossing at arc " << arc;
    const PathClearance profile = pathClearance(path, kSafety);
    EXPECT_NEAR(profile.minimum, bruteClearance(w, path), 0.01);
}
