#include "support/BruteForce.h"
#include "support/BusyThreads.h"
#include "support/States.h"

#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/planners/MultiRRTstar.h>
#include <ompl_mav/planners/ParallelPlan.h>

#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/Time.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

using namespace ompl_mav;
namespace ob = ompl::base;
using ompl_mav::test::positionOf;
using ompl_mav::test::setPosition;
namespace og = ompl::geometric;

namespace
{
constexpr double kRadius = 0.3;

ob::ProblemDefinitionPtr makeProblem(const ob::SpaceInformationPtr& si, const Eigen::Vector3d& start,
                                     const Eigen::Vector3d& goal)
{
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::State* s = si->allocState();
    setPosition(s, start);
    pdef->addStartState(s);
    setPosition(s, goal);
    pdef->setGoalState(s, 0.05);
    si->freeState(s);
    return pdef;
}

// A pillar in the middle of the straight line from start to goal: the routes below pass it at
// different distances.
World pillarWorld()
{
    World w;
    w.name = "pillar";
    w.lower = {0, 0, 0};
    w.upper = {10, 10, 3};
    w.start = {1, 5, 1.5};
    w.goal = {9, 5, 1.5};
    w.boxes.push_back({{4.6, 4.6, 0.0}, {5.4, 5.4, 3.0}});
    w.tree = voxelise(w, 0.2);
    return w;
}

// Routes from start to goal over a waypoint at (5, y, 1.5): y = 6 passes the pillar's corner with
// about 0.19 m of clearance, y = 7 with about 0.95 m, y = 8.5 with about 2.4 m; cost grows with y.
std::vector<Eigen::Vector3d> route(const World& w, double y)
{
    return {w.start, {5.0, y, 1.5}, w.goal};
}

/** A planner that returns a fixed path (when its termination condition is not already true). */
class FixedPathPlanner : public ob::Planner
{
public:
    FixedPathPlanner(const ob::SpaceInformationPtr& si, std::vector<Eigen::Vector3d> waypoints,
                     std::shared_ptr<std::atomic<int>> solves)
        : ob::Planner(si, "FixedPath"), waypoints_(std::move(waypoints)), solves_(std::move(solves))
    {
    }

    ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override
    {
        checkValidity();
        if (ptc())
            return ob::PlannerStatus::TIMEOUT;
        ++*solves_;
        auto path = std::make_shared<og::PathGeometric>(si_);
        ob::State* s = si_->allocState();
        for (const auto& p : waypoints_)
        {
            setPosition(s, p);
            path->append(s);
        }
        si_->freeState(s);
        pdef_->addSolutionPath(path, false, 0.0, getName());
        return ob::PlannerStatus::EXACT_SOLUTION;
    }

private:
    std::vector<Eigen::Vector3d> waypoints_;
    std::shared_ptr<std::atomic<int>> solves_;
};

/** A planner that spins until its termination condition and records when it saw it true. */
class BusyPlanner : public ob::Planner
{
public:
    explicit BusyPlanner(const ob::SpaceInformationPtr& si) : ob::Planner(si, "Busy") {}

    ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override
    {
        checkValidity();
        loops = 0;
        while (!ptc())
            ++loops;
        stoppedAt = ompl::time::now();
        return ob::PlannerStatus::TIMEOUT;
    }

    std::uint64_t loops{0};
    ompl::time::point stoppedAt;
};

/** OMPL's RRTstar stopped after a fixed number of iterations, so runs do not depend on timing. */
class CappedRRTstar : public og::RRTstar
{
public:
    CappedRRTstar(const ob::SpaceInformationPtr& si, unsigned cap) : og::RRTstar(si), cap_(cap)
    {
        setRange(2.0);
    }

    ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override
    {
        unsigned count = 0;
        return og::RRTstar::solve(ob::PlannerTerminationCondition([&] { return ptc() || ++count > cap_; }));
    }

private:
    unsigned cap_;
};

std::vector<Eigen::Vector3d> positions(const og::PathGeometric& path)
{
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
        out.push_back(positionOf(path.getState(i)));
    return out;
}

// Reference: minimum over 1 cm samples of the exact distance to the occupied voxel boxes, minus the
// radius. Only boxes within 3 m of a segment are searched (clearances in these tests are smaller).
double bruteClearance(const std::vector<test::VoxelBox>& boxes, const std::vector<Eigen::Vector3d>& waypoints)
{
    double best = std::numeric_limits<double>::infinity();
    std::vector<test::VoxelBox> near;
    for (std::size_t k = 0; k + 1 < waypoints.size(); ++k)
    {
        const Eigen::Vector3d lo = waypoints[k].cwiseMin(waypoints[k + 1]).array() - 3.0;
        const Eigen::Vector3d hi = waypoints[k].cwiseMax(waypoints[k + 1]).array() + 3.0;
        near.clear();
        for (const auto& b : boxes)
            if ((b.max.array() >= lo.array()).all() && (b.min.array() <= hi.array()).all())
                near.push_back(b);
        const double length = (waypoints[k + 1] - waypoints[k]).norm();
        const int samples = std::max(1, static_cast<int>(std::ceil(length / 0.01)));
        for (int j = 0; j <= samples; ++j)
        {
            const Eigen::Vector3d p =
                waypoints[k] + (waypoints[k + 1] - waypoints[k]) * (double(j) / samples);
            best = std::min(best, test::bruteDistance(near, p) - kRadius);
        }
    }
    return best;
}

double pathLength(const std::vector<Eigen::Vector3d>& w)
{
    double l = 0.0;
    for (std::size_t k = 0; k + 1 < w.size(); ++k)
        l += (w[k + 1] - w[k]).norm();
    return l;
}

struct FixedRoutes
{
    World world = pillarWorld();
    ob::SpaceInformationPtr si = makeSpaceInformation(world, kRadius);
    std::shared_ptr<std::atomic<int>> solves = std::make_shared<std::atomic<int>>(0);
    // instance order deliberately not the cost order
    std::vector<double> ys{8.5, 6.0, 7.0};

    std::shared_ptr<ParallelPlan> planner(double safety)
    {
        auto next = std::make_shared<unsigned>(0);
        auto plan = std::make_shared<ParallelPlan>(
            si,
            [this, next](const ob::SpaceInformationPtr& s) -> ob::PlannerPtr {
                return std::make_shared<FixedPathPlanner>(s, route(world, ys[(*next)++ % ys.size()]), solves);
            },
            3);
        plan->setSafetyClearance(safety);
        // These tests check the selection among the routes as given; centring (which would move the route
        // at y = 6 off the pillar) has its own suite, PathCentring.
        plan->setCentrePaths(false);
        plan->setProblemDefinition(makeProblem(si, world.start, world.goal));
        plan->setup();
        return plan;
    }
};

double selectedY(const ParallelPlan& plan)
{
    const auto& c = plan.candidates()[plan.selectedIndex()];
    return positionOf(c.path->getState(1)).y();
}

} // namespace

TEST(ParallelPlan, CandidatesSortedByEq3CostWithBruteForceClearance)
{
    FixedRoutes f;
    auto plan = f.planner(0.3);
    ASSERT_EQ(plan->solve(ob::timedPlannerTerminationCondition(5.0)), ob::PlannerStatus::EXACT_SOLUTION);
    const auto boxes = test::occupiedBoxes(*f.world.tree);
    const auto& cands = plan->candidates();
    ASSERT_EQ(cands.size(), 3u);
    const std::vector<double> sortedYs{6.0, 7.0, 8.5};
    for (std::size_t k = 0; k < cands.size(); ++k)
    {
        const auto w = route(f.world, sortedYs[k]);
        EXPECT_DOUBLE_EQ(positionOf(cands[k].path->getState(1)).y(), sortedYs[k]);
        EXPECT_NEAR(cands[k].length, pathLength(w), 1e-9);
        // the goal is the path's last waypoint: eq. (3)'s second term is zero
        EXPECT_NEAR(cands[k].goalDistance, 0.0, 1e-9);
        EXPECT_NEAR(cands[k].cost, pathLength(w), 1e-9);
        EXPECT_TRUE(cands[k].exact);
        // samples every <= 5 cm: the reported minimum is at most the reference plus the curvature of
        // the distance over half a step, and never below the 1 cm reference by more than that either
        EXPECT_NEAR(cands[k].clearance, bruteClearance(boxes, w), 0.01) << "route y = " << sortedYs[k];
    }
    EXPECT_LT(cands[0].clearance, 0.3);
    EXPECT_FALSE(cands[0].safe);
    EXPECT_TRUE(cands[1].safe);
    EXPECT_TRUE(cands[2].safe);
}

TEST(ParallelPlan, ZeroSafetyClearanceSelectsByCostAndComputesClearancesOnRequest)
{
    FixedRoutes f;
    auto eager = f.planner(0.3);
    ASSERT_EQ(eager->solve(ob::timedPlannerTerminationCondition(5.0)), ob::PlannerStatus::EXACT_SOLUTION);
    const auto reference = eager->candidates();
    FixedRoutes g;
    auto lazy = g.planner(0.0);
    ASSERT_EQ(lazy->solve(ob::timedPlannerTerminationCondition(5.0)), ob::PlannerStatus::EXACT_SOLUTION);
    // without a margin the cheapest path is selected, even the one 0.19 m from the pillar
    EXPECT_EQ(lazy->selectedIndex(), 0);
    EXPECT_TRUE(lazy->selectionSafe());
    const auto& cands = lazy->candidates();
    ASSERT_EQ(cands.size(), reference.size());
    const auto boxes = test::occupiedBoxes(*g.world.tree);
    const std::vector<double> sortedYs{6.0, 7.0, 8.5};
    for (std::size_t k = 0; k < cands.size(); ++k)
    {
        EXPECT_TRUE(cands[k].safe);
        // the walk with a margin also samples where the path crosses it, so the minima agree to within the
        // sampling's precision, and with the brute-force one within 1 cm
        EXPECT_NEAR(cands[k].clearance, reference[k].clearance, 0.01);
        EXPECT_NEAR(cands[k].clearance, bruteClearance(boxes, route(g.world, sortedYs[k])), 0.01);
        EXPECT_GT(cands[k].evaluationTime, 0.0);
    }
}

TEST(ParallelPlan, SelectionSkipsPathSqueezingPastObstacle)
{
    FixedRoutes f;
    auto plan = f.planner(0.3);
    auto pdef = plan->getProblemDefinition();
    ASSERT_EQ(plan->solve(ob::timedPlannerTerminationCondition(5.0)), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_TRUE(plan->selectionSafe());
    EXPECT_EQ(plan->selectedIndex(), 1);
    EXPECT_DOUBLE_EQ(selectedY(*plan), 7.0);
    // the caller's problem definition holds the selected path, as an exact solution, and only it
    EXPECT_EQ(pdef->getSolutionCount(), 1u);
    EXPECT_TRUE(pdef->hasExactSolution());
    auto solution = pdef->getSolutionPath()->as<og::PathGeometric>();
    EXPECT_DOUBLE_EQ(positionOf(solution->getState(1)).y(), 7.0);

    // with no safety margin the cheapest path is taken
    plan->setSafetyClearance(0.0);
    ASSERT_EQ(plan->solve(ob::timedPlannerTerminationCondition(5.0)), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_DOUBLE_EQ(selectedY(*plan), 6.0);
}

TEST(ParallelPlan, RejectSelectedMovesToNextAndNewSolveResets)
{
    FixedRoutes f;
    auto plan = f.planner(0.3);
    auto pdef = plan->getProblemDefinition();
    ASSERT_EQ(plan->solve(ob::timedPlannerTerminationCondition(5.0)), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_DOUBLE_EQ(selectedY(*plan), 7.0);
    EXPECT_TRUE(plan->rejectSelected());
    EXPECT_DOUBLE_EQ(selectedY(*plan), 8.5);
    EXPECT_DOUBLE_EQ(positionOf(pdef->getSolutionPath()->as<og::PathGeometric>()->getState(1)).y(), 8.5);
    // no safe candidate is left: the safest remaining (the squeezing one) is offered, as approximate
    EXPECT_FALSE(plan->rejectSelected());
    EXPECT_DOUBLE_EQ(selectedY(*plan), 6.0);
    EXPECT_FALSE(plan->selectionSafe());
    EXPECT_TRUE(pdef->hasApproximateSolution());
    EXPECT_FALSE(plan->rejectSelected());
    EXPECT_EQ(plan->selectedIndex(), -1);
    EXPECT_FALSE(pdef->hasSolution());

    ASSERT_EQ(plan->solve(ob::timedPlannerTerminationCondition(5.0)), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_DOUBLE_EQ(selectedY(*plan), 7.0);
    for (const auto& c : plan->candidates())
        EXPECT_FALSE(c.rejected);
}

TEST(ParallelPlan, NoSafeCandidateReturnsSafestAsApproximate)
{
    FixedRoutes f;
    auto plan = f.planner(3.0);
    auto pdef = plan->getProblemDefinition();
    EXPECT_EQ(plan->solve(ob::timedPlannerTerminationCondition(5.0)),
              ob::PlannerStatus::APPROXIMATE_SOLUTION);
    EXPECT_FALSE(plan->selectionSafe());
    EXPECT_DOUBLE_EQ(selectedY(*plan), 8.5);
    EXPECT_TRUE(pdef->hasApproximateSolution());
    for (const auto& c : plan->candidates())
        EXPECT_FALSE(c.safe);
}

TEST(ParallelPlan, AlreadyTrueTerminationConditionRunsNothing)
{
    FixedRoutes f;
    auto plan = f.planner(0.3);
    EXPECT_EQ(plan->solve(ob::plannerAlwaysTerminatingCondition()), ob::PlannerStatus::TIMEOUT);
    EXPECT_EQ(f.solves->load(), 0);
    EXPECT_TRUE(plan->candidates().empty());
}

TEST(ParallelPlan, InvalidStartIsAStatusNotAnException)
{
    FixedRoutes f;
    auto plan = std::make_shared<ParallelPlan>(
        f.si, [](const ob::SpaceInformationPtr& s) { return std::make_shared<og::RRTstar>(s); }, 2);
    // inside the pillar
    plan->setProblemDefinition(makeProblem(f.si, {5, 5, 1.5}, f.world.goal));
    EXPECT_EQ(plan->solve(ob::timedPlannerTerminationCondition(0.2)), ob::PlannerStatus::INVALID_START);
    EXPECT_EQ(plan->selectedIndex(), -1);
}

TEST(ParallelPlan, OneFinishedInstanceDoesNotStopTheOthers)
{
    FixedRoutes f;
    std::vector<std::shared_ptr<BusyPlanner>> busy;
    auto next = std::make_shared<unsigned>(0);
    auto plan = std::make_shared<ParallelPlan>(
        f.si,
        [&](const ob::SpaceInformationPtr& s) -> ob::PlannerPtr
        {
            if ((*next)++ == 0)
                return std::make_shared<FixedPathPlanner>(s, route(f.world, 7.0), f.solves);
            busy.push_back(std::make_shared<BusyPlanner>(s));
            return busy.back();
        },
        3);
    plan->setProblemDefinition(makeProblem(f.si, f.world.start, f.world.goal));
    plan->setup();
    const ompl::time::point start = ompl::time::now();
    EXPECT_EQ(plan->solve(ob::timedPlannerTerminationCondition(0.1)), ob::PlannerStatus::EXACT_SOLUTION);
    ASSERT_EQ(busy.size(), 2u);
    for (const auto& b : busy)
    {
        EXPECT_GT(b->loops, 0u);
        // they ran until the caller's condition fired, not until the first instance finished
        EXPECT_GE(ompl::time::seconds(b->stoppedAt - start), 0.1);
    }
    // the two planners that run until the end had a pool thread each at once
    const auto& ids = plan->lastSolveThreadIds();
    EXPECT_NE(ids[1], ids[2]);

    // `first` mode: one exact solution stops all, long before the caller's condition
    plan->setFirstSolutions(1);
    const auto callerPtc = ob::timedPlannerTerminationCondition(60.0);
    EXPECT_EQ(plan->solve(callerPtc), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_FALSE(callerPtc());
}

TEST(ParallelPlan, TerminationConditionHonouredWithin10ms)
{
    World w = makePaperBoxes(1, 0.2);
    auto si = makeSpaceInformation(w, kRadius);
    // a 1 m extension (the paper's steering step) keeps one RRT* iteration well under a millisecond
    auto plan = std::make_shared<ParallelPlan>(
        si,
        [](const ob::SpaceInformationPtr& s)
        {
            auto rrt = std::make_shared<og::RRTstar>(s);
            rrt->setRange(1.0);
            return rrt;
        },
        2);
    plan->setProblemDefinition(makeProblem(si, w.start, w.goal));
    plan->setup();
    std::vector<double> late;
    for (int run = 0; run < 5; ++run)
    {
        plan->clear();
        std::atomic<bool> fired{false};
        ompl::time::point firedAt;
        std::thread trigger(
            [&]
            {
                std::this_thread::sleep_for(std::chrono::milliseconds(300));
                firedAt = ompl::time::now();
                fired.store(true);
            });
        plan->solve(ob::PlannerTerminationCondition([&] { return fired.load(); }));
        const ompl::time::point returned = ompl::time::now();
        trigger.join();
        late.push_back(ompl::time::seconds(returned - firedAt));
        EXPECT_GE(plan->candidates().size(), 1u);
    }
    std::sort(late.begin(), late.end());
    std::printf("delay from the condition firing to solve() returning, sorted: %.2f %.2f %.2f %.2f %.2f ms\n",
                late[0] * 1e3, late[1] * 1e3, late[2] * 1e3, late[3] * 1e3, late[4] * 1e3);
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    const double bound = 0.1; // instrumented code: only the order of magnitude is meaningful
#else
    const double bound = 0.01;
#endif
    // the smallest of five: on a shared machine the others include time the threads waited for a core
    EXPECT_LT(late[0], bound) << "delay from the condition firing to solve() returning";
}

TEST(ParallelPlan, FixedSeedReproducesDistinctPaths)
{
    World w = makePaperBoxes(2, 0.2);
    auto si = makeSpaceInformation(w, kRadius);
    auto run = [&]
    {
        ompl::RNG::setSeed(4242);
        auto plan = std::make_shared<ParallelPlan>(
            si, [](const ob::SpaceInformationPtr& s) { return std::make_shared<CappedRRTstar>(s, 500); }, 3);
        plan->setProblemDefinition(makeProblem(si, w.start, w.goal));
        plan->setup();
        plan->solve(ob::plannerNonTerminatingCondition());
        std::vector<std::vector<Eigen::Vector3d>> paths(3);
        for (const auto& c : plan->candidates())
            paths[c.instance] = positions(*c.path);
        return paths;
    };
    const auto a = run();
    const auto b = run();
    for (int i = 0; i < 3; ++i)
    {
        ASSERT_FALSE(a[i].empty());
        EXPECT_EQ(a[i], b[i]) << "instance " << i;
        for (int j = 0; j < i; ++j)
            EXPECT_NE(a[i], a[j]) << "instances " << i << " and " << j;
    }
}

TEST(ParallelPlan, SingleInstanceBehavesLikeThePlannerItRuns)
{
    World w = makePaperBoxes(3, 0.2);
    auto si = makeSpaceInformation(w, kRadius);

    ompl::RNG::setSeed(777);
    auto single = std::make_shared<CappedRRTstar>(si, 500);
    auto pdef = makeProblem(si, w.start, w.goal);
    single->setProblemDefinition(pdef);
    single->setup();
    const auto singleStatus = single->solve(ob::plannerNonTerminatingCondition());
    ASSERT_TRUE(pdef->hasSolution());
    const auto expected = positions(*pdef->getSolutionPath()->as<og::PathGeometric>());

    ompl::RNG::setSeed(777);
    auto plan = std::make_shared<ParallelPlan>(
        si, [](const ob::SpaceInformationPtr& s) { return std::make_shared<CappedRRTstar>(s, 500); }, 1);
    auto pdef1 = makeProblem(si, w.start, w.goal);
    plan->setProblemDefinition(pdef1);
    plan->setup();
    const auto status = plan->solve(ob::plannerNonTerminatingCondition());
    EXPECT_EQ(ob::PlannerStatus::StatusType(status), ob::PlannerStatus::StatusType(singleStatus));
    ASSERT_TRUE(pdef1->hasSolution());
    EXPECT_EQ(positions(*pdef1->getSolutionPath()->as<og::PathGeometric>()), expected);
}

TEST(ParallelPlan, PlannerDataMergesEveryInstanceTree)
{
    World w = makePaperBoxes(4, 0.2);
    auto si = makeSpaceInformation(w, kRadius);
    auto plan = std::make_shared<ParallelPlan>(
        si, [](const ob::SpaceInformationPtr& s) { return std::make_shared<CappedRRTstar>(s, 300); }, 2);
    plan->setProblemDefinition(makeProblem(si, w.start, w.goal));
    plan->setup();
    plan->solve(ob::plannerNonTerminatingCondition());
    ob::PlannerData merged(si);
    plan->getPlannerData(merged);
    unsigned vertices = 0, edges = 0;
    for (const auto& inst : plan->instances())
    {
        ob::PlannerData one(si);
        inst->getPlannerData(one);
        vertices += one.numVertices();
        edges += one.numEdges();
    }
    EXPECT_EQ(merged.numVertices(), vertices);
    EXPECT_EQ(merged.numEdges(), edges);
    EXPECT_EQ(merged.numStartVertices(), 2u);
    std::set<int> tags;
    for (unsigned v = 0; v < merged.numVertices(); ++v)
        tags.insert(merged.getVertex(v).getTag());
    EXPECT_EQ(tags, (std::set<int>{0, 1}));
    EXPECT_TRUE(merged.properties.count("iterations INTEGER"));
}

TEST(ParallelPlanConcurrency, PoolThreadsAreReusedAcrossSolves)
{
    FixedRoutes f;
    auto plan = f.planner(0.3);
    // n = 3: instance 0 on the calling thread, instances 1 and 2 on a pool of two workers made in setup()
    const auto workers = plan->workerThreadIds();
    ASSERT_EQ(workers.size(), 2u);
    const std::set<std::thread::id> pool(workers.begin(), workers.end());
    EXPECT_EQ(pool.size(), 2u);
    EXPECT_EQ(pool.count(std::this_thread::get_id()), 0u);
    for (int k = 0; k < 20; ++k)
    {
        plan->solve(ob::timedPlannerTerminationCondition(5.0));
        EXPECT_EQ(plan->workerThreadIds(), workers);
        const auto& ids = plan->lastSolveThreadIds();
        ASSERT_EQ(ids.size(), 3u);
        EXPECT_EQ(ids[0], std::this_thread::get_id()) << "solve " << k;
        EXPECT_EQ(pool.count(ids[1]), 1u) << "solve " << k << " ran instance 1 outside the pool";
        EXPECT_EQ(pool.count(ids[2]), 1u) << "solve " << k << " ran instance 2 outside the pool";
    }
    EXPECT_EQ(f.solves->load(), 60);
}

TEST(ParallelPlanConcurrency, ManySolvesWithProgressSampledEveryMillisecond)
{
    World w = makePaperBoxes(5, 0.2);
    auto si = makeSpaceInformation(w, kRadius);
    auto checker = std::dynamic_pointer_cast<OctoMapValidityChecker>(si->getStateValidityChecker());
    auto plan = std::make_shared<ParallelPlan>(
        si, [](const ob::SpaceInformationPtr& s) { return std::make_shared<og::RRTstar>(s); }, 4);
    auto pdef = makeProblem(si, w.start, w.goal);
    plan->setProblemDefinition(pdef);
    plan->setSafetyClearance(0.05);
    plan->setup();
    const auto props = plan->getPlannerProgressProperties();
    std::atomic<bool> done{false};
    std::atomic<long> samples{0}, badSamples{0};
    std::thread sampler(
        [&]
        {
            while (!done.load())
            {
                for (const auto& [name, fn] : props)
                {
                    const std::string v = fn();
                    if (v.empty())
                        ++badSamples;
                }
                ++samples;
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            }
        });
    int solved = 0;
    for (int k = 0; k < 20; ++k)
    {
        if (k % 5 == 0)
            plan->clear();
        pdef->clearSolutionPaths();
        const auto status = plan->solve(ob::timedPlannerTerminationCondition(0.05));
        if (!pdef->hasSolution())
            continue;
        ++solved;
        const auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
        for (std::size_t i = 0; i < path->getStateCount(); ++i)
            EXPECT_TRUE(checker->isValid(path->getState(i)));
        EXPECT_TRUE(path->check());
        if (status == ob::PlannerStatus::EXACT_SOLUTION)
        {
            EXPECT_TRUE(plan->selectionSafe());
        }
    }
    done.store(true);
    sampler.join();
    EXPECT_GT(solved, 0);
    EXPECT_GT(samples.load(), 0);
    EXPECT_EQ(badSamples.load(), 0);
    EXPECT_GT(std::stoull(props.at("iterations INTEGER")()), 0u);
}

TEST(ParallelPlanConcurrency, RunsInOmplBenchmark)
{
    World w = makePaperBoxes(6, 0.2);
    auto si = makeSpaceInformation(w, kRadius);
    og::SimpleSetup ss(si);
    {
        const auto problem = makeProblem(si, w.start, w.goal);
        ss.getProblemDefinition()->addStartState(problem->getStartState(0));
        ss.getProblemDefinition()->setGoal(problem->getGoal());
    }
    ompl::tools::Benchmark bench(ss, "parallel-plan-test");
    bench.addPlanner(std::make_shared<ParallelPlan>(
        si, [](const ob::SpaceInformationPtr& s) { return std::make_shared<og::RRTstar>(s); }, 2));
    // 0.5 s: RRTstar must find a path in every run also under ThreadSanitizer (0.1 s failed once under load)
    ompl::tools::Benchmark::Request req(0.5, 1024.0, 3, 0.001, false, false, false);
    bench.benchmark(req);
    const auto& exp = bench.getRecordedExperimentData();
    ASSERT_EQ(exp.planners.size(), 1u);
    ASSERT_EQ(exp.planners[0].runs.size(), 3u);
    EXPECT_FALSE(exp.planners[0].runsProgressData.empty());
    for (const auto& run : exp.planners[0].runs)
        EXPECT_EQ(run.at("solved BOOLEAN"), "1");
}

TEST(MultiRRTstar, ForwardedParametersMatchAdaptiveRRTstarDefaults)
{
    World w = pillarWorld();
    auto si = makeSpaceInformation(w, kRadius);
    AdaptiveRRTstar single(si);
    MultiRRTstar multi(si, 2);
    std::map<std::string, std::string> a, m;
    single.params().getParams(a);
    multi.params().getParams(m);
    for (const auto& [name, value] : a)
    {
        ASSERT_TRUE(m.count(name)) << name;
        EXPECT_EQ(m[name], value) << name;
    }
    // a forwarded value reaches every instance, made before or after it was set
    multi.params().setParam("range", "1.5");
    multi.setProblemDefinition(makeProblem(si, w.start, w.goal));
    multi.setup();
    multi.params().setParam("goal_bias", "0.2");
    for (const auto& inst : multi.instances())
    {
        EXPECT_DOUBLE_EQ(inst->as<AdaptiveRRTstar>()->getRange(), 1.5);
        EXPECT_DOUBLE_EQ(inst->as<AdaptiveRRTstar>()->getGoalBias(), 0.2);
    }
    EXPECT_THROW(multi.setInstanceParameter("no_such_parameter", "1"), std::invalid_argument);
}

TEST(MultiRRTstar, SingleInstanceBehavesLikeAdaptiveRRTstar)
{
    World w = makePaperBoxes(7, 0.2);
    auto si = makeSpaceInformation(w, kRadius);
    constexpr unsigned kIterations = 1500;

    ompl::RNG::setSeed(99);
    auto single = std::make_shared<AdaptiveRRTstar>(si);
    auto pdef = makeProblem(si, w.start, w.goal);
    single->setProblemDefinition(pdef);
    single->setup();
    // MultiRRTstar evaluates the condition once on entry: start one ahead
    unsigned count = 1;
    single->solve(ob::PlannerTerminationCondition([&] { return ++count > kIterations; }));
    ASSERT_TRUE(pdef->hasSolution());
    const auto expected = positions(*pdef->getSolutionPath()->as<og::PathGeometric>());

    ompl::RNG::setSeed(99);
    auto multi = std::make_shared<MultiRRTstar>(si, 1);
    auto pdef1 = makeProblem(si, w.start, w.goal);
    multi->setProblemDefinition(pdef1);
    multi->setup();
    unsigned count1 = 0;
    multi->solve(ob::PlannerTerminationCondition([&] { return ++count1 > kIterations; }));
    ASSERT_TRUE(pdef1->hasSolution());
    EXPECT_EQ(positions(*pdef1->getSolutionPath()->as<og::PathGeometric>()), expected);
}

TEST(MultiRRTstar, CandidatesDifferAreSortedAndValid)
{
    World w = makePaperBoxes(8, 0.2);
    auto si = makeSpaceInformation(w, kRadius);
    auto multi = std::make_shared<MultiRRTstar>(si, 4);
    auto pdef = makeProblem(si, w.start, w.goal);
    multi->setProblemDefinition(pdef);
    multi->setup();
    multi->solve(ob::timedPlannerTerminationCondition(0.5));
    const auto& cands = multi->candidates();
    ASSERT_EQ(cands.size(), 4u);
    const auto boxes = test::occupiedBoxes(*w.tree);
    const double straight = (w.goal - w.start).norm();
    for (std::size_t k = 0; k < cands.size(); ++k)
    {
        if (k > 0 && cands[k].exact == cands[k - 1].exact)
        {
            EXPECT_LE(cands[k - 1].cost, cands[k].cost);
        }
        EXPECT_GE(cands[k].cost, straight - 1e-9);
        EXPECT_TRUE(cands[k].path->check());
        const auto p = positions(*cands[k].path);
        EXPECT_NEAR(cands[k].cost, pathLength(p) + cands[k].goalDistance, 1e-9);
        EXPECT_NEAR(cands[k].goalDistance, (p.back() - w.goal).norm(), 1e-9);
        // The clearance is the minimum over samples at most clearance_step (0.05 m) apart, and clearance is
        // 1-Lipschitz along the path: at least the true minimum, at most half a step above it. The brute
        // force samples every 0.01 m, so it is within 0.005 m above the true minimum.
        const double brute = bruteClearance(boxes, p);
        EXPECT_GE(cands[k].clearance, brute - 0.005 - 1e-9);
        EXPECT_LE(cands[k].clearance, brute + 0.5 * multi->getClearanceStep() + 1e-9);
        for (std::size_t j = 0; j < k; ++j)
            EXPECT_NE(p, positions(*cands[j].path));
    }
}

// Cooperation (share_cost_bound, on by default): every instance reads one bound, the lowest cost any of
// them reported (so it is at most each instance's own best cost and equals the lowest), and rejects samples
// outside its informed ellipsoid; off, none does. (TSan: the MultiRRTstarConcurrency tests run with it on.)
TEST(MultiRRTstar, SharedCostBoundIsUsedByEveryInstance)
{
    World w = makePaperBoxes(8, 0.2);
    auto si = makeSpaceInformation(w, kRadius);
    for (bool share : {true, false})
    {
        auto multi = std::make_shared<MultiRRTstar>(si, 2);
        EXPECT_TRUE(multi->getShareCostBound()); // the default
        ASSERT_TRUE(multi->params().setParam("share_cost_bound", share ? "1" : "0"));
        auto pdef = makeProblem(si, w.start, w.goal);
        multi->setProblemDefinition(pdef);
        multi->setup();
        // Each instance's own informed sampling (on by default) also rejects samples; off here, so that the
        // rejections counted are the shared bound's alone.
        for (const auto& instance : multi->instances())
            dynamic_cast<AdaptiveRRTstar&>(*instance).setInformedSampling(false);
        // Work, not wall time, ends the solve (a loaded machine gave 0.4 s runs too few iterations): every
        // instance 1,000 iterations (the first solution takes about 50), with 20 s as a backstop.
        const auto enough = [&multi]
        {
            for (const auto& instance : multi->instances())
                if (dynamic_cast<AdaptiveRRTstar*>(instance.get())->iterations() < 1000)
                    return false;
            return true;
        };
        multi->solve(ob::plannerOrTerminationCondition(ob::PlannerTerminationCondition(enough),
                                                       ob::timedPlannerTerminationCondition(20.0)));
        ASSERT_TRUE(pdef->hasExactSolution());
        double lowest = std::numeric_limits<double>::infinity();
        for (const auto& instance : multi->instances())
            lowest = std::min(lowest, dynamic_cast<AdaptiveRRTstar*>(instance.get())->bestCostValue());
        for (const auto& instance : multi->instances())
        {
            auto* adaptive = dynamic_cast<AdaptiveRRTstar*>(instance.get());
            ASSERT_NE(adaptive, nullptr);
            EXPECT_EQ(adaptive->getSharedCostBound() != nullptr, share);
            if (share)
            {
                EXPECT_NEAR(adaptive->getSharedCostBound()->load(), lowest, 0.05 + 1e-6); // eq. (3) selection
                EXPECT_GT(adaptive->boundRejections(), 0u);
            }
            else
            {
                EXPECT_EQ(adaptive->boundRejections(), 0u);
            }
        }
    }
}

// iteration_limit: each instance stops after its own count of iterations, so with a fixed seed and no
// shared cost bound the candidates are the same however the machine interleaves the threads (the second
// run beside two threads that spin).
TEST(MultiRRTstar, AnIterationLimitGivesTheSameCandidatesUnderLoad)
{
    World w = makePaperBoxes(2, 0.2);
    auto si = makeSpaceInformation(w, kRadius);
    auto run = [&]
    {
        ompl::RNG::setSeed(99);
        auto multi = std::make_shared<MultiRRTstar>(si, 2);
        multi->setShareCostBound(false);
        multi->setIterationLimit(1500);
        multi->setProblemDefinition(makeProblem(si, w.start, w.goal));
        multi->setup();
        const auto status = multi->solve(ob::plannerNonTerminatingCondition());
        EXPECT_EQ(ob::PlannerStatus::StatusType(status), ob::PlannerStatus::EXACT_SOLUTION);
        std::vector<std::vector<Eigen::Vector3d>> paths(2);
        for (const auto& c : multi->candidates())
            paths[c.instance] = positions(*c.path);
        return paths;
    };
    const auto quiet = run();
    const auto busy = [&]
    {
        const test::BusyThreads load(2);
        return run();
    }();
    for (int i = 0; i < 2; ++i)
    {
        ASSERT_FALSE(quiet[i].empty()) << "instance " << i;
        EXPECT_EQ(quiet[i], busy[i]) << "instance " << i;
    }
    EXPECT_NE(quiet[0], quiet[1]);
}

// convergence_iterations: the solve ends once every instance has a path and the best cost has improved by
// less than the tolerance over the last k iterations, long before a 60 s budget; the solve is exact and
// ran at least k iterations after its first solutions.
// (a Concurrency test: ThreadSanitizer runs it, the instances writing the convergence state at once)
TEST(MultiRRTstarConcurrency, ConvergenceEndsASolveLongBeforeItsBudget)
{
    World w = makePaperBoxes(4, 0.2);
    auto si = makeSpaceInformation(w, kRadius, 0.05, CollisionBackend::DistanceField);
    ompl::RNG::setSeed(5);
    auto multi = std::make_shared<MultiRRTstar>(si, 2);
    multi->setConvergenceIterations(1000);
    multi->setConvergenceTolerance(0.01);
    auto pdef = makeProblem(si, w.start, w.goal);
    std::vector<double> costs;
    std::mutex mutex;
    pdef->setIntermediateSolutionCallback(
        [&](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost c)
        {
            std::lock_guard<std::mutex> lock(mutex);
            costs.push_back(c.value());
        });
    multi->setProblemDefinition(pdef);
    multi->setup();
    const auto start = std::chrono::steady_clock::now();
    const auto status = multi->solve(ob::timedPlannerTerminationCondition(60.0));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(ob::PlannerStatus::StatusType(status), ob::PlannerStatus::EXACT_SOLUTION);
    ASSERT_EQ(multi->candidates().size(), 2u);
    for (const auto& c : multi->candidates())
        EXPECT_TRUE(c.exact);
    EXPECT_LT(seconds, 30.0);
    EXPECT_GE(std::stoull(multi->getPlannerProgressProperties().at("iterations INTEGER")()), 1000u);
    ASSERT_FALSE(costs.empty());
    EXPECT_THROW(multi->setConvergenceTolerance(0.0), std::invalid_argument);
    EXPECT_THROW(multi->setConvergenceIterations(2000000), std::invalid_argument);
}

TEST(MultiRRTstarConcurrency, ManySolvesWithProgressSampledEveryMillisecond)
{
    World w = makePaperBoxes(9, 0.2);
    auto si = makeSpaceInformation(w, kRadius);
    auto multi = std::make_shared<MultiRRTstar>(si, 4);
    auto pdef = makeProblem(si, w.start, w.goal);
    multi->setProblemDefinition(pdef);
    multi->setSafetyClearance(0.05);
    multi->setup();
    const auto props = multi->getPlannerProgressProperties();
    std::atomic<bool> done{false};
    std::atomic<long> samples{0};
    std::atomic<bool> costSeen{false};
    std::thread sampler(
        [&]
        {
            while (!done.load())
            {
                if (std::isfinite(std::stod(props.at("best cost REAL")())))
                    costSeen.store(true);
                std::stoull(props.at("iterations INTEGER")());
                ++samples;
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            }
        });
    int solved = 0;
    for (int k = 0; k < 20; ++k)
    {
        if (k % 5 == 0)
            multi->clear();
        if (multi->solve(ob::timedPlannerTerminationCondition(0.05)) == ob::PlannerStatus::EXACT_SOLUTION)
        {
            ++solved;
            EXPECT_TRUE(pdef->getSolutionPath()->as<og::PathGeometric>()->check());
        }
    }
    done.store(true);
    sampler.join();
    EXPECT_GT(solved, 0);
    EXPECT_GT(samples.load(), 0);
    EXPECT_TRUE(costSeen.load());
}
