#include <ompl_mav/benchmark/StageTiming.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>

#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <queue>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

namespace ob = ompl::base;
namespace og = ompl::geometric;
using ompl_mav::AdaptiveRRTstar;

namespace
{
const double kInf = std::numeric_limits<double>::infinity();

struct Problem
{
    ompl_mav::World world;
    ob::SpaceInformationPtr si;
    ob::ProblemDefinitionPtr pdef;
    std::shared_ptr<ob::PathLengthOptimizationObjective> opt;
};

ob::ScopedState<> stateAt(const ob::SpaceInformationPtr& si, const Eigen::Vector3d& p)
{
    ob::ScopedState<> s(si);
    for (int i = 0; i < 3; ++i)
        s[i] = p[i];
    return s;
}

// The FCL checker by default; tests that run thousands of iterations after the first solution (each with
// k_RRT log n rewiring candidates) use the distance-field checker, whose answers agree
// (FastSphereValidityChecker's tests) at a fraction of the cost.
Problem makeProblem(const std::string& name, std::uint64_t seed, double threshold = kInf,
                    ompl_mav::CollisionBackend backend = ompl_mav::CollisionBackend::Fcl)
{
    Problem p{ompl_mav::makeWorld(name, seed, 0.2), nullptr, nullptr, nullptr};
    p.si = ompl_mav::makeSpaceInformation(p.world, 0.3, 0.05, backend);
    p.pdef = std::make_shared<ob::ProblemDefinition>(p.si);
    p.pdef->setStartAndGoalStates(stateAt(p.si, p.world.start), stateAt(p.si, p.world.goal));
    p.opt = std::make_shared<ob::PathLengthOptimizationObjective>(p.si);
    p.opt->setCostThreshold(ob::Cost(threshold));
    p.pdef->setOptimizationObjective(p.opt);
    return p;
}

Eigen::Vector3d pos(const ob::State* s)
{
    const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    return {v[0], v[1], v[2]};
}

// Every state valid, every edge motion-valid, ends at start and goal, cost >= straight line.
void expectValidPath(const Problem& p, bool exact = true)
{
    ASSERT_TRUE(p.pdef->hasSolution());
    auto* path = p.pdef->getSolutionPath()->as<og::PathGeometric>();
    ASSERT_GE(path->getStateCount(), 2u);
    for (std::size_t i = 0; i < path->getStateCount(); ++i)
        EXPECT_TRUE(p.si->isValid(path->getState(i)));
    for (std::size_t i = 0; i + 1 < path->getStateCount(); ++i)
        EXPECT_TRUE(p.si->checkMotion(path->getState(i), path->getState(i + 1))) << "edge " << i;
    EXPECT_LT((pos(path->getState(0)) - p.world.start).norm(), 1e-9);
    if (exact)
    {
        EXPECT_LT((pos(path->getState(path->getStateCount() - 1)) - p.world.goal).norm(), 1e-9);
        EXPECT_GE(path->length(), (p.world.goal - p.world.start).norm() - 1e-9);
    }
}

// Tree vertices x with |x - start| + |x - goal| >= bound (outside the informed ellipsoid of `bound`).
unsigned verticesOutside(const AdaptiveRRTstar& planner, const Problem& p, double bound)
{
    ob::PlannerData data(p.si);
    planner.getPlannerData(data);
    unsigned count = 0;
    for (unsigned v = 0; v < data.numVertices(); ++v)
    {
        const Eigen::Vector3d q = pos(data.getVertex(v).getState());
        count += (q - p.world.start).norm() + (q - p.world.goal).norm() >= bound ? 1 : 0;
    }
    return count;
}

// Stop at the first solution (OMPL's convention: cost threshold +inf).
ob::OptimizationObjectivePtr firstSolution(const ob::SpaceInformationPtr& si)
{
    auto opt = std::make_shared<ob::PathLengthOptimizationObjective>(si);
    opt->setCostThreshold(ob::Cost(kInf));
    return opt;
}

ob::PlannerTerminationCondition iterationLimit(const AdaptiveRRTstar& planner, std::uint64_t n)
{
    return ob::PlannerTerminationCondition([&planner, n] { return planner.iterations() >= n; });
}

// Solves in steps of `step` iterations until an exact solution, at most 10 steps (each solve() continues the
// tree). Returns the iteration count reached, 0 when no exact solution came.
std::uint64_t solveUntilExact(AdaptiveRRTstar& planner, std::uint64_t step)
{
    for (std::uint64_t limit = step; limit <= 10 * step; limit += step)
        if (planner.solve(iterationLimit(planner, limit)) == ob::PlannerStatus::EXACT_SOLUTION)
            return limit;
    return 0;
}

class Quiet : public ::testing::Environment
{
public:
    void SetUp() override { ompl::msg::setLogLevel(ompl::msg::LOG_ERROR); }
};
const auto* const kQuiet = ::testing::AddGlobalTestEnvironment(new Quiet);
} // namespace

TEST(AdaptiveRRTstar, FindsValidPathsInBothWorlds)
{
    for (const std::string name : {"paper-boxes", "forest"})
        for (std::uint64_t seed : {0u, 1u, 2u})
        {
            auto p = makeProblem(name, seed);
            auto planner = std::make_shared<AdaptiveRRTstar>(p.si);
            planner->setProblemDefinition(p.pdef);
            planner->setup();
            ASSERT_EQ(planner->solve(ob::timedPlannerTerminationCondition(30.0)),
                      ob::PlannerStatus::EXACT_SOLUTION)
                << name << " " << seed;
            expectValidPath(p);
            ASSERT_NE(planner->lattice(), nullptr);
            EXPECT_TRUE(planner->lattice()->insideEllipsoid(p.world.start));
            EXPECT_NEAR(planner->bestCostValue(),
                        p.pdef->getSolutionPath()->as<og::PathGeometric>()->length(), 1e-6);
        }
}

TEST(AdaptiveRRTstar, DeclaresItsParametersWithRanges)
{
    auto p = makeProblem("paper-boxes", 0);
    AdaptiveRRTstar planner(p.si);
    for (const char* name :
         {"range", "goal_bias", "rewire_factor", "delay_collision_checking", "horizon", "min_radius",
          "lattice_order", "use_lattice", "fallback_threshold", "informed_sampling", "ompl_k_constant",
          "neighbour_radius_factor", "pre_solution_range_factor"})
    {
        ASSERT_TRUE(planner.params().hasParam(name)) << name;
        EXPECT_FALSE(planner.params()[name].getRangeSuggestion().empty()) << name;
    }
    EXPECT_TRUE(planner.params().setParam("goal_bias", "0.25"));
    EXPECT_DOUBLE_EQ(planner.getGoalBias(), 0.25);
    EXPECT_TRUE(planner.params().setParam("lattice_order", "6"));
    EXPECT_EQ(planner.getLatticeOrder(), 6u);
    EXPECT_FALSE(planner.params().setParam("min_radius", "-1"));
    EXPECT_FALSE(planner.params().setParam("neighbour_radius_factor", "-0.5"));
    EXPECT_DOUBLE_EQ(planner.getNeighbourRadiusFactor(), 0.5); // the default, unchanged by the bad value
    EXPECT_TRUE(planner.getPlannerProgressProperties().count("iterations INTEGER"));
    EXPECT_TRUE(planner.getPlannerProgressProperties().count("best cost REAL"));
}

TEST(AdaptiveRRTstar, BadInputGivesAStatusNotAnException)
{
    auto p = makeProblem("paper-boxes", 0);
    const auto& box = p.world.boxes.front();
    const Eigen::Vector3d inside = 0.5 * (box.min + box.max);
    {
        auto pdef = std::make_shared<ob::ProblemDefinition>(p.si);
        pdef->setStartAndGoalStates(stateAt(p.si, inside), stateAt(p.si, p.world.goal));
        AdaptiveRRTstar planner(p.si);
        planner.setProblemDefinition(pdef);
        EXPECT_EQ(planner.solve(ob::timedPlannerTerminationCondition(1.0)), ob::PlannerStatus::INVALID_START);
    }
    {
        auto pdef = std::make_shared<ob::ProblemDefinition>(p.si);
        pdef->setGoalState(stateAt(p.si, p.world.goal)); // no start at all
        AdaptiveRRTstar planner(p.si);
        planner.setProblemDefinition(pdef);
        EXPECT_EQ(planner.solve(ob::timedPlannerTerminationCondition(1.0)), ob::PlannerStatus::INVALID_START);
    }
    {
        auto pdef = std::make_shared<ob::ProblemDefinition>(p.si);
        pdef->setStartAndGoalStates(stateAt(p.si, Eigen::Vector3d(-5, 1, 1)), stateAt(p.si, p.world.goal));
        AdaptiveRRTstar planner(p.si);
        planner.setProblemDefinition(pdef);
        EXPECT_EQ(planner.solve(ob::timedPlannerTerminationCondition(1.0)), ob::PlannerStatus::INVALID_START);
    }
    {
        auto pdef = std::make_shared<ob::ProblemDefinition>(p.si);
        pdef->setStartAndGoalStates(stateAt(p.si, p.world.start), stateAt(p.si, inside));
        AdaptiveRRTstar planner(p.si);
        planner.setProblemDefinition(pdef);
        EXPECT_EQ(planner.solve(ob::timedPlannerTerminationCondition(1.0)), ob::PlannerStatus::INVALID_GOAL);
    }
    {
        auto pdef = std::make_shared<ob::ProblemDefinition>(p.si);
        pdef->addStartState(stateAt(p.si, p.world.start)); // no goal
        AdaptiveRRTstar planner(p.si);
        planner.setProblemDefinition(pdef);
        EXPECT_EQ(planner.solve(ob::timedPlannerTerminationCondition(1.0)), ob::PlannerStatus::INVALID_GOAL);
    }
}

TEST(AdaptiveRRTstar, TerminationConditionAlreadyTrueDoesNoWork)
{
    auto p = makeProblem("forest", 0);
    AdaptiveRRTstar planner(p.si);
    planner.setProblemDefinition(p.pdef);
    planner.setup();
    EXPECT_EQ(planner.solve(ob::plannerAlwaysTerminatingCondition()), ob::PlannerStatus::TIMEOUT);
    EXPECT_EQ(planner.iterations(), 0u);
    EXPECT_EQ(planner.motionChecks(), 0u);
    EXPECT_EQ(planner.numVertices(), 1u); // the start only
}

// Stage timing (Fig. 8): off by default (all zero); on, the stages add up to solve()'s wall time, each
// stage is seen, and the collision-checking stage encloses the checker's own time measured by the
// benchmark's timing wrappers around the validity checker and motion validator.
TEST(AdaptiveRRTstar, StageTimingAddsUpToSolveTime)
{
    using Stage = AdaptiveRRTstar::Stage;
    const Stage stages[] = {Stage::Sampling, Stage::NearestNeighbours, Stage::CollisionChecking,
                            Stage::Rewiring, Stage::Other};
    auto p = makeProblem("forest", 1);
    ompl_mav::installStageTiming(p.si);
    AdaptiveRRTstar planner(p.si);
    planner.setProblemDefinition(p.pdef);
    planner.setup();
    EXPECT_FALSE(planner.getStageTiming());
    ASSERT_TRUE(planner.solve(iterationLimit(planner, 1500)));
    for (Stage s : stages)
        EXPECT_EQ(planner.stageSeconds(s), 0.0);

    planner.clear();
    p.pdef->clearSolutionPaths();
    planner.setStageTiming(true);
    ompl_mav::StageTimers::global().reset();
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(planner.solve(iterationLimit(planner, 1500)));
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double sum = 0.0;
    for (Stage s : stages)
    {
        EXPECT_GT(planner.stageSeconds(s), 0.0) << static_cast<int>(s);
        sum += planner.stageSeconds(s);
    }
    EXPECT_LE(sum, wall + 1e-6);
    EXPECT_GE(sum, 0.95 * wall - 2e-4);
    const double wrapped = ompl_mav::StageTimers::global().seconds(ompl_mav::Stage::CollisionChecking);
    const double own = planner.stageSeconds(Stage::CollisionChecking);
    EXPECT_GE(own, wrapped);
    EXPECT_GE(wrapped, 0.5 * own);

    ompl_mav::PlannerStageTimes times;
    ASSERT_TRUE(ompl_mav::plannerStageTimes(planner, times));
    EXPECT_EQ(times.rewiring, planner.stageSeconds(Stage::Rewiring));
    EXPECT_EQ(times.collisionChecking, own);
    planner.clear(); // resets the totals
    for (Stage s : stages)
        EXPECT_EQ(planner.stageSeconds(s), 0.0);
}

TEST(AdaptiveRRTstar, EnclosedGoalHasNoExactSolution)
{
    ompl_mav::World w;
    w.name = "shell";
    w.lower = Eigen::Vector3d::Zero();
    w.upper = Eigen::Vector3d::Constant(10.0);
    w.start = Eigen::Vector3d(1, 1, 1);
    w.goal = Eigen::Vector3d(7, 7, 7);
    const double in = 1.2, out = 1.8; // a closed box shell around the goal, 0.6 m thick
    for (int axis = 0; axis < 3; ++axis)
        for (double side : {-1.0, 1.0})
        {
            ompl_mav::Box b{w.goal.array() - out, w.goal.array() + out};
            b.min[axis] = side < 0 ? w.goal[axis] - out : w.goal[axis] + in;
            b.max[axis] = side < 0 ? w.goal[axis] - in : w.goal[axis] + out;
            w.boxes.push_back(b);
        }
    w.tree = ompl_mav::voxelise(w, 0.2);
    auto si = ompl_mav::makeSpaceInformation(w);
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->setStartAndGoalStates(stateAt(si, w.start), stateAt(si, w.goal));
    AdaptiveRRTstar planner(si);
    planner.setProblemDefinition(pdef);
    const auto status = planner.solve(iterationLimit(planner, 3000));
    EXPECT_NE(status, ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_FALSE(pdef->hasExactSolution());
    EXPECT_EQ(planner.bestCostValue(), kInf);
    ob::PlannerData data(si);
    planner.getPlannerData(data);
    for (unsigned i = 0; i < data.numVertices(); ++i) // nothing ever got inside the shell
        EXPECT_GT((pos(data.getVertex(i).getState()) - w.goal).cwiseAbs().maxCoeff(), in);
}

TEST(AdaptiveRRTstar, ProgressPropertiesAreSafeToReadDuringSolve)
{
    auto p = makeProblem("paper-boxes", 3);
    auto planner = std::make_shared<AdaptiveRRTstar>(p.si);
    planner->setProblemDefinition(p.pdef);
    planner->setup();
    const auto props = planner->getPlannerProgressProperties();
    std::atomic<bool> stop{false};
    std::atomic<long> reads{0}, bad{0};
    const double straight = (p.world.goal - p.world.start).norm();
    std::thread reader(
        [&]
        {
            while (!stop)
            {
                const long long it = std::stoll(props.at("iterations INTEGER")());
                const double cost = std::stod(props.at("best cost REAL")());
                if (it < 0 || !(cost == kInf || cost >= straight - 1e-9))
                    ++bad;
                ++reads;
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            }
        });
    for (int i = 0; i < 100; ++i)
    {
        planner->clear();
        p.pdef->clearSolutionPaths();
        EXPECT_EQ(planner->solve(ob::timedPlannerTerminationCondition(10.0)),
                  ob::PlannerStatus::EXACT_SOLUTION);
    }
    stop = true;
    reader.join();
    EXPECT_EQ(bad, 0);
    EXPECT_GT(reads, 0);
}

TEST(AdaptiveRRTstar, PlannerDataIsTheTree)
{
    auto p = makeProblem("paper-boxes", 1);
    AdaptiveRRTstar planner(p.si);
    planner.setProblemDefinition(p.pdef);
    ASSERT_EQ(planner.solve(ob::timedPlannerTerminationCondition(10.0)), ob::PlannerStatus::EXACT_SOLUTION);
    ob::PlannerData data(p.si);
    planner.getPlannerData(data);
    EXPECT_EQ(data.numVertices(), planner.numVertices());
    EXPECT_EQ(data.numEdges(), planner.numVertices() - 1);
    EXPECT_EQ(data.numStartVertices(), 1u);
    EXPECT_GE(data.numGoalVertices(), 1u);
    // Every vertex but the start has exactly one parent and every edge is motion-valid.
    std::vector<int> inDegree(data.numVertices(), 0);
    for (unsigned v = 0; v < data.numVertices(); ++v)
    {
        std::vector<unsigned> out;
        data.getEdges(v, out);
        for (unsigned w : out)
        {
            ++inDegree[w];
            EXPECT_TRUE(p.si->checkMotion(data.getVertex(v).getState(), data.getVertex(w).getState()));
        }
    }
    for (unsigned v = 0; v < data.numVertices(); ++v)
        EXPECT_EQ(inDegree[v], data.isStartVertex(v) ? 0 : 1);
}

TEST(AdaptiveRRTstar, ClearResetsAndRepeatedSolveContinues)
{
    // threshold 0: never satisfied, runs to the limit
    auto p = makeProblem("forest", 1, 0.0, ompl_mav::CollisionBackend::DistanceField);
    AdaptiveRRTstar planner(p.si);
    planner.setProblemDefinition(p.pdef);
    // The RNG is not seeded: a few runs in a thousand need more than 5000 iterations for the first path.
    std::uint64_t limit = solveUntilExact(planner, 5000);
    ASSERT_GT(limit, 0u);
    double cost = planner.bestCostValue();
    std::size_t vertices = planner.numVertices();
    // OMPL's planner-test manner: the cost never increases over repeated solves, and the tree grows.
    for (int i = 0; i < 5; ++i)
    {
        limit += 200;
        ASSERT_EQ(planner.solve(iterationLimit(planner, limit)), ob::PlannerStatus::EXACT_SOLUTION);
        EXPECT_LE(planner.bestCostValue(), cost + 1e-12);
        EXPECT_GE(planner.numVertices(), vertices);
        EXPECT_LE(p.pdef->getSolutionPath()->as<og::PathGeometric>()->length(), cost + 1e-9);
        cost = planner.bestCostValue();
        vertices = planner.numVertices();
    }
    expectValidPath(p);
    planner.clear();
    EXPECT_EQ(planner.iterations(), 0u);
    EXPECT_EQ(planner.numVertices(), 0u);
    EXPECT_EQ(planner.bestCostValue(), kInf);
    EXPECT_EQ(planner.motionChecks(), 0u);
    p.pdef->clearSolutionPaths();
    ASSERT_GT(solveUntilExact(planner, 5000), 0u);
    expectValidPath(p);
}

TEST(AdaptiveRRTstar, StopsWhenTheCostThresholdIsMet)
{
    auto p = makeProblem("paper-boxes", 2, 0.0, ompl_mav::CollisionBackend::DistanceField);
    // A threshold that some solution meets: 3 % above what 4000 iterations reach.
    double reachable = 0.0;
    {
        AdaptiveRRTstar probe(p.si);
        probe.setProblemDefinition(p.pdef);
        ASSERT_EQ(probe.solve(iterationLimit(probe, 4000)), ob::PlannerStatus::EXACT_SOLUTION);
        reachable = probe.bestCostValue();
    }
    p.opt->setCostThreshold(ob::Cost(1.03 * reachable));
    p.pdef->clearSolutionPaths();
    AdaptiveRRTstar planner(p.si);
    planner.setProblemDefinition(p.pdef);
    const std::uint64_t cap = 1000000;
    ASSERT_EQ(planner.solve(iterationLimit(planner, cap)), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_LT(planner.iterations(), cap); // it stopped by itself
    EXPECT_LE(planner.bestCostValue(), 1.03 * reachable);
    EXPECT_TRUE(p.pdef->hasOptimizedSolution());
    expectValidPath(p);
}

TEST(AdaptiveRRTstar, HorizonGivesTheBestEq3PointWithinIt)
{
    auto p = makeProblem("forest", 2, 0.0);
    const double horizon = 9.0;
    AdaptiveRRTstar planner(p.si);
    planner.setHorizon(horizon);
    planner.setProblemDefinition(p.pdef);
    ASSERT_EQ(planner.solve(iterationLimit(planner, 1500)), ob::PlannerStatus::APPROXIMATE_SOLUTION);
    ASSERT_TRUE(p.pdef->hasApproximateSolution());
    expectValidPath(p, false);
    auto* path = p.pdef->getSolutionPath()->as<og::PathGeometric>();
    for (std::size_t i = 0; i < path->getStateCount(); ++i)
        EXPECT_LE((pos(path->getState(i)) - p.world.start).norm(), horizon + 1e-9);
    const double eq3 =
        path->length() + (pos(path->getState(path->getStateCount() - 1)) - p.world.goal).norm();

    // Brute force over the tree: cost-to-come by breadth-first search over PlannerData, then eq. (3).
    ob::PlannerData data(p.si);
    planner.getPlannerData(data);
    std::vector<double> cost(data.numVertices(), kInf);
    std::queue<unsigned> open;
    for (unsigned v = 0; v < data.numVertices(); ++v)
        if (data.isStartVertex(v))
        {
            cost[v] = 0.0;
            open.push(v);
        }
    double best = kInf;
    while (!open.empty())
    {
        const unsigned v = open.front();
        open.pop();
        std::vector<unsigned> out;
        data.getEdges(v, out);
        for (unsigned w : out)
        {
            cost[w] = cost[v] + p.si->distance(data.getVertex(v).getState(), data.getVertex(w).getState());
            best = std::min(best, cost[w] + (pos(data.getVertex(w).getState()) - p.world.goal).norm());
            open.push(w);
        }
    }
    // The end point's eq. (3) cost ties with the lowest (within horizon_tie_tolerance), and no tying vertex
    // is nearer the goal (the tie rule; HorizonTieGoesToThePointFarthestAlong tests it where it matters).
    const double tol = planner.getHorizonTieTolerance();
    EXPECT_GE(eq3, best - 1e-6);
    EXPECT_LE(eq3, best + tol + 1e-6);
    const double endToGoal = (pos(path->getState(path->getStateCount() - 1)) - p.world.goal).norm();
    for (unsigned v = 0; v < data.numVertices(); ++v)
        if (!data.isStartVertex(v) &&
            cost[v] + (pos(data.getVertex(v).getState()) - p.world.goal).norm() <= best + tol - 1e-6)
        {
            EXPECT_GE((pos(data.getVertex(v).getState()) - p.world.goal).norm(), endToGoal - 1e-9);
        }
    EXPECT_LT(eq3, (p.world.goal - p.world.start).norm() + 3.0); // it really moved towards the goal

    // Within the horizon it plans to the goal itself.
    auto q = makeProblem("paper-boxes", 0);
    AdaptiveRRTstar full(q.si);
    full.setHorizon(100.0);
    full.setProblemDefinition(q.pdef);
    ASSERT_EQ(full.solve(ob::timedPlannerTerminationCondition(20.0)), ob::PlannerStatus::EXACT_SOLUTION);
    expectValidPath(q);
}

// Eq. (3) ties along the straight line from the start towards the goal: every point on it costs
// |goal - start|. In free space with goal bias 1 every extension is along that line, so every vertex ties;
// the planner must return the one farthest along (nearest the goal), within one range of the horizon, not
// whichever tying vertex came first (the nearest the start).
TEST(AdaptiveRRTstar, HorizonTieGoesToThePointFarthestAlong)
{
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds bounds(3);
    bounds.setLow(-5.0);
    bounds.setHigh(5.0);
    bounds.setHigh(0, 45.0);
    space->setBounds(bounds);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State*) { return true; });
    si->setup();
    const Eigen::Vector3d start(0, 0, 0), goal(40, 0, 0);
    const double horizon = 9.0, range = 1.0;
    for (double tol : {0.0, 0.05})
    {
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        pdef->setStartAndGoalStates(stateAt(si, start), stateAt(si, goal));
        auto opt = std::make_shared<ob::PathLengthOptimizationObjective>(si);
        pdef->setOptimizationObjective(opt);
        AdaptiveRRTstar planner(si);
        planner.setHorizon(horizon);
        planner.setRange(range);
        planner.setGoalBias(1.0);
        planner.setHorizonTieTolerance(tol);
        planner.setProblemDefinition(pdef);
        ASSERT_EQ(planner.solve(iterationLimit(planner, 50)), ob::PlannerStatus::APPROXIMATE_SOLUTION);
        auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
        const Eigen::Vector3d end = pos(path->getState(path->getStateCount() - 1));
        const double endEq3 = path->length() + (end - goal).norm();

        // Brute force over the exported tree (cost-to-come by breadth-first search).
        ob::PlannerData data(si);
        planner.getPlannerData(data);
        std::vector<double> cost(data.numVertices(), kInf);
        std::queue<unsigned> open;
        for (unsigned v = 0; v < data.numVertices(); ++v)
            if (data.isStartVertex(v))
            {
                cost[v] = 0.0;
                open.push(v);
            }
        while (!open.empty())
        {
            const unsigned v = open.front();
            open.pop();
            std::vector<unsigned> out;
            data.getEdges(v, out);
            for (unsigned w : out)
            {
                cost[w] = cost[v] + si->distance(data.getVertex(v).getState(), data.getVertex(w).getState());
                open.push(w);
            }
        }
        double best = kInf;
        unsigned ties = 0, firstTie = data.numVertices();
        double farthest = 0.0;
        for (unsigned v = 0; v < data.numVertices(); ++v)
        {
            if (data.isStartVertex(v))
                continue;
            best = std::min(best, cost[v] + (pos(data.getVertex(v).getState()) - goal).norm());
        }
        for (unsigned v = 0; v < data.numVertices(); ++v)
        {
            const Eigen::Vector3d q = pos(data.getVertex(v).getState());
            if (data.isStartVertex(v) || cost[v] + (q - goal).norm() > best + tol + 1e-9)
                continue;
            ++ties;
            if (firstTie == data.numVertices())
                firstTie = v;
            farthest = std::max(farthest, (q - start).norm());
        }
        ASSERT_NEAR(best, (goal - start).norm(), 1e-9); // the straight line towards the goal is in the tree
        EXPECT_GE(ties, 3u) << "tol " << tol;           // so the ranking really is tied
        EXPECT_LE(endEq3, best + tol + 1e-9);
        EXPECT_NEAR((end - start).norm(), farthest, 1e-9) << "tol " << tol;
        EXPECT_GT((end - start).norm(), horizon - range - 1e-9) << "tol " << tol;
        // The first tying vertex (what a strict "lowest eq. (3)" keeps) is nearer the start.
        EXPECT_LT((pos(data.getVertex(firstTie).getState()) - start).norm(), (end - start).norm());
    }
}

// A shared cost bound (the cooperating instances' best cost, here a fixed value no path reaches yet): no
// vertex outside its informed ellipsoid, |x - start| + |x - goal| < bound, and the planner says how many
// samples and states it rejected. Without the bound the same problem grows vertices outside it.
TEST(AdaptiveRRTstar, SharedCostBoundKeepsTheTreeInsideItsEllipsoid)
{
    auto p = makeProblem("paper-boxes", 3);
    const double straight = (p.world.goal - p.world.start).norm();
    const double bound = 1.01 * straight; // its minor semi-axis (2.7 m) inside the lattice's 4 m tube
    auto outside = [&](const AdaptiveRRTstar& planner) { return verticesOutside(planner, p, bound); };
    // Without the bound the tree leaves the ellipsoid (in about 1 run of 300 a tree does not within 1,500
    // iterations: the first of up to three that does shows it).
    unsigned freeOutside = 0;
    for (int attempt = 0; attempt < 3 && freeOutside == 0; ++attempt)
    {
        AdaptiveRRTstar free(p.si);
        free.setInformedSampling(false); // its own solution's bound would reject samples too
        p.pdef->clearSolutionPaths();
        free.setProblemDefinition(p.pdef);
        free.solve(iterationLimit(free, 1500));
        freeOutside = outside(free);
        EXPECT_EQ(free.boundRejections(), 0u);
    }
    EXPECT_GT(freeOutside, 0u);

    auto q = makeProblem("paper-boxes", 3);
    std::atomic<double> shared{bound};
    AdaptiveRRTstar bounded(q.si);
    bounded.setSharedCostBound(&shared);
    bounded.setProblemDefinition(q.pdef);
    bounded.solve(iterationLimit(bounded, 1500)); // most samples are rejected, and the tree still grows
    EXPECT_GT(bounded.numVertices(), 3u);
    EXPECT_EQ(outside(bounded), 0u);
    EXPECT_GT(bounded.boundRejections(), 0u);
}

TEST(AdaptiveRRTstar, InformedSamplingAddsNoVertexOutsideTheSolutionsEllipsoid)
{
    // Once a solution of cost c exists, every new vertex x has |x - start| + |x - goal| < c (the bound
    // only falls). Brute force over the exported tree: the count outside the c-ellipsoid does not grow.
    // (After 1,000 iterations c is within a few % of the straight line, so the ellipsoid is thinner than
    // the lattice's 4 m tube and uninformed sampling does add vertices outside it.)
    for (bool informed : {true, false})
    {
        auto p = makeProblem("paper-boxes", 3, 0.0, ompl_mav::CollisionBackend::DistanceField);
        AdaptiveRRTstar planner(p.si);
        planner.setInformedSampling(informed);
        planner.setProblemDefinition(p.pdef);
        ASSERT_EQ(planner.solve(iterationLimit(planner, 1000)), ob::PlannerStatus::EXACT_SOLUTION);
        const double c = planner.bestCostValue();
        auto outside = [&] { return verticesOutside(planner, p, c); };
        const unsigned before = outside();
        const std::size_t vertices = planner.numVertices();
        planner.solve(iterationLimit(planner, planner.iterations() + 1500));
        EXPECT_GT(planner.numVertices(), vertices + 50);
        if (informed)
        {
            EXPECT_EQ(outside(), before);
            EXPECT_GT(planner.boundRejections(), 0u);
        }
        else
        {
            EXPECT_GT(outside(), before); // the lattice tube and the uniform share reach beyond it
            EXPECT_EQ(planner.boundRejections(), 0u);
        }
    }
}

TEST(AdaptiveRRTstar, OmplKConstantSetsTheRewiringNeighbourhood)
{
    // After the first solution OMPL's constant 2^(d+1) e (1 + 1/d) considers 16x more neighbours than
    // e (1 + 1/d) (off): the same iterations cost several times the motion checks, and reach a lower cost.
    std::uint64_t checks[2];
    double cost[2];
    for (int on = 0; on < 2; ++on)
    {
        auto p = makeProblem("paper-boxes", 6, 0.0, ompl_mav::CollisionBackend::DistanceField);
        AdaptiveRRTstar planner(p.si);
        planner.setOmplKConstant(on == 1);
        planner.setNeighbourRadiusFactor(0.0); // the plain k nearest, so that k alone sets the neighbourhood
        planner.setProblemDefinition(p.pdef);
        ASSERT_EQ(planner.solve(iterationLimit(planner, 2000)), ob::PlannerStatus::EXACT_SOLUTION);
        checks[on] = planner.motionChecks();
        cost[on] = planner.bestCostValue();
        expectValidPath(p);
    }
    EXPECT_GT(checks[1], 3 * checks[0]);
    EXPECT_LT(cost[1], cost[0]);
}

TEST(AdaptiveRRTstar, NeighbourRadiusBoundsTheEdgesAfterTheFirstSolution)
{
    // With pre_solution_range_factor 1 every extension and every pre-solution neighbour is within `range`.
    // After the first solution a tiny neighbour_radius_factor makes the radius max(range, tiny * free path)
    // = range, so no edge of the tree is longer than `range`. Without the radius (0) the k nearest reach
    // farther and rewiring makes longer edges, at more motion checks for the same iterations.
    double longest[2];
    std::uint64_t checks[2];
    for (int capped = 0; capped < 2; ++capped)
    {
        auto p = makeProblem("forest", 2, 0.0, ompl_mav::CollisionBackend::DistanceField);
        AdaptiveRRTstar planner(p.si);
        planner.setRange(2.0);
        planner.setPreSolutionRangeFactor(1.0);
        planner.setNeighbourRadiusFactor(capped == 1 ? 0.01 : 0.0);
        planner.setProblemDefinition(p.pdef);
        ASSERT_EQ(planner.solve(iterationLimit(planner, 3000)), ob::PlannerStatus::EXACT_SOLUTION);
        expectValidPath(p);
        EXPECT_EQ(planner.neighbourRadius(), capped == 1 ? 2.0 : kInf);
        ob::PlannerData data(p.si);
        planner.getPlannerData(data);
        longest[capped] = 0.0;
        for (unsigned v = 0; v < data.numVertices(); ++v)
        {
            std::vector<unsigned> out;
            data.getEdges(v, out);
            for (unsigned w : out)
                longest[capped] = std::max(longest[capped], p.si->distance(data.getVertex(v).getState(),
                                                                           data.getVertex(w).getState()));
        }
        checks[capped] = planner.motionChecks();
    }
    EXPECT_LE(longest[1], 2.0 + 1e-9);
    EXPECT_GT(longest[0], 2.5);
    EXPECT_LT(checks[1], checks[0]);
}

TEST(AdaptiveRRTstar, FreePathLengthMatchesABruteForceEstimate)
{
    // The planner measures the mean free length of straight motions once, at its first solution, from 64
    // motions of 4 * range. Reference: the same maximum-likelihood estimate from 4,000 such motions. The
    // mean of 20 planners' estimates is within 20 % of it (one estimate's spread is about 15-20 %), and the
    // neighbourhood radius is max(range, 0.5 * estimate): `range` in the forest (about 3.6 m of free
    // path), several ranges among the paper's boxes (about 13 m).
    for (const char* world : {"forest", "paper-boxes"})
    {
        auto p = makeProblem(world, 1, kInf, ompl_mav::CollisionBackend::DistanceField);
        double sum = 0.0;
        double range = 0.0;
        const int planners = 20;
        for (int i = 0; i < planners; ++i)
        {
            AdaptiveRRTstar planner(p.si);
            p.pdef->clearSolutionPaths();
            planner.setProblemDefinition(p.pdef);
            EXPECT_EQ(planner.freePathLength(), kInf); // nothing measured yet
            ASSERT_EQ(planner.solve(ob::timedPlannerTerminationCondition(5.0)),
                      ob::PlannerStatus::EXACT_SOLUTION);
            // The cost threshold +inf stops it at the first solution; the next iteration measures (the
            // budget must not end during it: it would be measured again in the next solve).
            const std::uint64_t more = planner.iterations() + 2;
            p.opt->setCostThreshold(ob::Cost(0.0));
            planner.solve(iterationLimit(planner, more));
            p.opt->setCostThreshold(ob::Cost(kInf));
            ASSERT_TRUE(std::isfinite(planner.freePathLength())) << world;
            EXPECT_DOUBLE_EQ(planner.neighbourRadius(),
                             std::max(planner.getRange(), 0.5 * planner.freePathLength()));
            sum += planner.freePathLength();
            range = planner.getRange();
        }
        const double estimate = sum / planners;

        auto sampler = p.si->allocStateSampler();
        ob::ScopedState<> a(p.si), b(p.si), last(p.si);
        double free = 0.0;
        unsigned blocked = 0;
        for (int i = 0; i < 4000; ++i)
        {
            do
                sampler->sampleUniform(a.get());
            while (!p.si->isValid(a.get()));
            sampler->sampleUniform(b.get());
            const double d = p.si->distance(a.get(), b.get());
            const double l = std::min(d, 4.0 * range);
            p.si->getStateSpace()->interpolate(a.get(), b.get(), l / d, b.get());
            std::pair<ob::State*, double> lastValid(last.get(), 0.0);
            if (p.si->checkMotion(a.get(), b.get(), lastValid))
                free += l;
            else
            {
                free += lastValid.second * l;
                ++blocked;
            }
        }
        const double reference = free / blocked;
        EXPECT_NEAR(estimate, reference, 0.2 * reference) << world;
        if (std::string(world) == "forest")
            EXPECT_LT(0.5 * reference, range) << "the forest is the dense case: the radius is range";
        else
            EXPECT_GT(0.5 * reference, 2.0 * range) << "paper-boxes is the open case";
    }
}

TEST(AdaptiveRRTstar, LatticeFollowsTheGoal)
{
    auto p = makeProblem("paper-boxes", 0);
    AdaptiveRRTstar planner(p.si);
    planner.setProblemDefinition(p.pdef);
    ASSERT_EQ(planner.solve(ob::timedPlannerTerminationCondition(20.0)), ob::PlannerStatus::EXACT_SOLUTION);
    ASSERT_NE(planner.lattice(), nullptr);
    EXPECT_TRUE(planner.lattice()->centre().isApprox(0.5 * (p.world.start + p.world.goal)));
    const Eigen::Vector3d goal2(19, 1, 19);
    ASSERT_TRUE(p.si->isValid(stateAt(p.si, goal2).get()));
    p.pdef->setGoalState(stateAt(p.si, goal2));
    p.pdef->clearSolutionPaths();
    ASSERT_EQ(planner.solve(ob::timedPlannerTerminationCondition(20.0)), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_TRUE(planner.lattice()->centre().isApprox(0.5 * (p.world.start + goal2)));
    const Eigen::Vector3d d = (goal2 - p.world.start).normalized();
    EXPECT_LT((planner.lattice()->rotation() * Eigen::Vector3d::UnitZ() - d).norm(), 1e-9);
    auto* path = p.pdef->getSolutionPath()->as<og::PathGeometric>();
    EXPECT_LT((pos(path->getState(path->getStateCount() - 1)) - goal2).norm(), 1e-9);
    for (std::size_t i = 0; i + 1 < path->getStateCount(); ++i)
        EXPECT_TRUE(p.si->checkMotion(path->getState(i), path->getState(i + 1)));
    planner.setUseLattice(false); // the ablation: plain uniform sampling
    planner.clear();
    p.pdef->clearSolutionPaths();
    ASSERT_EQ(planner.solve(ob::timedPlannerTerminationCondition(20.0)), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(planner.lattice(), nullptr);
}

TEST(AdaptiveRRTstar, FindsPathsThatLeaveTheEllipsoid)
{
    // A wall between start and goal whose only opening lies 7.5 m to the side, outside the lattice (4 m).
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(0, 10);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State* s)
                                { return !(pos(s).x() > 4.5 && pos(s).x() < 5.5 && pos(s).y() < 8.5); });
    si->setStateValidityCheckingResolution(0.005);
    si->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->setStartAndGoalStates(stateAt(si, Eigen::Vector3d(1, 1, 5)), stateAt(si, Eigen::Vector3d(9, 1, 5)));
    pdef->setOptimizationObjective(firstSolution(si));
    AdaptiveRRTstar planner(si);
    planner.setProblemDefinition(pdef);
    ASSERT_EQ(planner.solve(ob::timedPlannerTerminationCondition(30.0)), ob::PlannerStatus::EXACT_SOLUTION);
    ASSERT_NE(planner.lattice(), nullptr);
    auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
    EXPECT_TRUE(path->check());
    double maxY = 0.0;
    for (auto* s : path->getStates())
        maxY = std::max(maxY, pos(s).y());
    EXPECT_GE(maxY, 8.5);
    EXPECT_FALSE(planner.lattice()->insideEllipsoid(Eigen::Vector3d(5, maxY, 5)));
}

TEST(AdaptiveRRTstar, SE3AndOtherSpaces)
{
    // SE(3), a wall with an opening inside the ellipsoid: the position comes from the lattice.
    auto se3 = std::make_shared<ob::SE3StateSpace>();
    ob::RealVectorBounds b(3);
    b.setLow(0);
    b.setHigh(10);
    se3->setBounds(b);
    auto si = std::make_shared<ob::SpaceInformation>(se3);
    si->setStateValidityChecker(
        [](const ob::State* s)
        {
            const auto* x = s->as<ob::SE3StateSpace::StateType>();
            return !(x->getX() > 4.5 && x->getX() < 5.5 && x->getY() < 3.0);
        });
    si->setStateValidityCheckingResolution(0.005);
    si->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<ob::SE3StateSpace> s(si), g(si);
    s->setXYZ(1, 1, 5);
    s->rotation().setIdentity();
    g->setXYZ(9, 1, 5);
    g->rotation().setIdentity();
    pdef->setStartAndGoalStates(s, g);
    pdef->setOptimizationObjective(firstSolution(si));
    AdaptiveRRTstar planner(si);
    planner.setProblemDefinition(pdef);
    ASSERT_EQ(planner.solve(ob::timedPlannerTerminationCondition(20.0)), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_NE(planner.lattice(), nullptr);
    auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
    EXPECT_TRUE(path->check());
    double maxY = 0.0;
    for (auto* st : path->getStates())
        maxY = std::max(maxY, st->as<ob::SE3StateSpace::StateType>()->getY());
    EXPECT_GE(maxY, 3.0); // around the wall
    EXPECT_TRUE(si->equalStates(path->getState(path->getStateCount() - 1), g.get()));

    // R^2: the default sampler, and one warning however often it is set up.
    struct Counter : ompl::msg::OutputHandler
    {
        void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override
        {
            if (level == ompl::msg::LOG_WARN && text.find("default sampler") != std::string::npos)
                ++warnings;
        }
        int warnings{0};
    } counter;
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::msg::useOutputHandler(&counter);
    auto r2 = std::make_shared<ob::RealVectorStateSpace>(2);
    r2->setBounds(0, 1);
    auto si2 = std::make_shared<ob::SpaceInformation>(r2);
    si2->setStateValidityChecker([](const ob::State*) { return true; });
    si2->setup();
    auto pdef2 = std::make_shared<ob::ProblemDefinition>(si2);
    ob::ScopedState<> s2(si2), g2(si2);
    s2[0] = s2[1] = 0.1;
    g2[0] = g2[1] = 0.9;
    pdef2->setStartAndGoalStates(s2, g2);
    pdef2->setOptimizationObjective(firstSolution(si2));
    AdaptiveRRTstar planner2(si2);
    planner2.setProblemDefinition(pdef2);
    EXPECT_EQ(planner2.solve(ob::timedPlannerTerminationCondition(5.0)), ob::PlannerStatus::EXACT_SOLUTION);
    planner2.setup();
    EXPECT_EQ(planner2.solve(ob::timedPlannerTerminationCondition(0.05)), ob::PlannerStatus::EXACT_SOLUTION);
    ompl::msg::restorePreviousOutputHandler();
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    EXPECT_EQ(counter.warnings, 1);
    EXPECT_EQ(planner2.lattice(), nullptr);
}

// Same seed, same path: ompl::RNG::setSeed works once per process, so the test runs itself twice.
TEST(AdaptiveRRTstar, SameSeedSamePathChild)
{
    const char* out = std::getenv("OMPL_MAV_SEED_CHILD_OUT");
    if (!out)
        GTEST_SKIP() << "helper of SameSeedSamePath";
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(std::atoi(std::getenv("OMPL_MAV_SEED_CHILD_SEED"))));
    auto p = makeProblem("paper-boxes", 4, 0.0, ompl_mav::CollisionBackend::DistanceField);
    AdaptiveRRTstar planner(p.si);
    planner.setProblemDefinition(p.pdef);
    ASSERT_EQ(planner.solve(iterationLimit(planner, 1500)), ob::PlannerStatus::EXACT_SOLUTION);
    std::ofstream f(out);
    f.precision(17);
    for (auto* s : p.pdef->getSolutionPath()->as<og::PathGeometric>()->getStates())
        f << pos(s).transpose() << "\n";
}

TEST(AdaptiveRRTstar, SameSeedSamePath)
{
    char exe[4096] = {0};
    ASSERT_GT(::readlink("/proc/self/exe", exe, sizeof(exe) - 1), 0);
    auto run = [&exe](int seed, const std::string& file)
    {
        const std::string cmd = "OMPL_MAV_SEED_CHILD_OUT=" + file +
                                " OMPL_MAV_SEED_CHILD_SEED=" + std::to_string(seed) + " " + std::string(exe) +
                                " --gtest_filter=AdaptiveRRTstar.SameSeedSamePathChild > /dev/null";
        EXPECT_EQ(std::system(cmd.c_str()), 0);
        std::ifstream f(file);
        std::stringstream ss;
        ss << f.rdbuf();
        std::remove(file.c_str());
        return ss.str();
    };
    const std::string base = ::testing::TempDir() + "ompl_mav_seed_" + std::to_string(::getpid());
    const std::string a = run(7, base + "a"), b = run(7, base + "b"), c = run(8, base + "c");
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
}

TEST(AdaptiveRRTstar, ReportsIntermediateSolutionsWithFallingCosts)
{
    auto p = makeProblem("paper-boxes", 5, 0.0, ompl_mav::CollisionBackend::DistanceField);
    std::vector<double> costs;
    std::size_t badPaths = 0;
    p.pdef->setIntermediateSolutionCallback(
        [&](const ob::Planner*, const std::vector<const ob::State*>& states, const ob::Cost cost)
        {
            double length = 0.0;
            for (std::size_t i = 0; i + 1 < states.size(); ++i)
                length += p.si->distance(states[i], states[i + 1]);
            if (states.size() < 2 || std::abs(length - cost.value()) > 1e-6 ||
                (pos(states.front()) - p.world.start).norm() > 1e-9 ||
                (pos(states.back()) - p.world.goal).norm() > 1e-9)
                ++badPaths;
            costs.push_back(cost.value());
        });
    AdaptiveRRTstar planner(p.si);
    planner.setProblemDefinition(p.pdef);
    ASSERT_EQ(planner.solve(iterationLimit(planner, 3000)), ob::PlannerStatus::EXACT_SOLUTION);
    ASSERT_FALSE(costs.empty());
    EXPECT_EQ(badPaths, 0u);
    for (std::size_t i = 1; i < costs.size(); ++i)
        EXPECT_LT(costs[i], costs[i - 1]);
    EXPECT_NEAR(costs.back(), planner.bestCostValue(), 1e-9);
}
