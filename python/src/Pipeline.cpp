#include "Pipeline.h"

#include <ompl_mav/benchmark/BenchmarkConfig.h>
#include <ompl_mav/benchmark/BenchmarkRunner.h>
#include <ompl_mav/environment/OctoMapIO.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/ClearanceObjective.h>
#include <ompl_mav/planners/ParallelPlan.h>
#include <ompl_mav/smoothing/ILQRSmoother.h>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/RandomNumbers.h>

#include <octomap/OcTree.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ompl_mav::python
{
namespace
{
double seconds(std::chrono::steady_clock::time_point since)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string format(const Eigen::Vector3d& p)
{
    char text[96];
    std::snprintf(text, sizeof text, "(%.3f, %.3f, %.3f)", p.x(), p.y(), p.z());
    return text;
}

void setPosition(ob::State* state, const Eigen::Vector3d& p)
{
    auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    for (int a = 0; a < 3; ++a)
        s->values[a] = p[a];
}

Eigen::Vector3d positionOf(const ob::State* state)
{
    const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    return {s->values[0], s->values[1], s->values[2]};
}

Points pointsOf(const og::PathGeometric& path)
{
    Points points(static_cast<Eigen::Index>(path.getStateCount()), 3);
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
        points.row(static_cast<Eigen::Index>(i)) = positionOf(path.getState(i)).transpose();
    return points;
}

og::PathGeometric pathOf(const ob::SpaceInformationPtr& si, const std::vector<Eigen::Vector3d>& points)
{
    og::PathGeometric path(si);
    ob::ScopedState<ob::RealVectorStateSpace> state(si->getStateSpace());
    for (const Eigen::Vector3d& p : points)
    {
        setPosition(state.get(), p);
        path.append(state.get());
    }
    return path;
}

/** Least clearance (m) of the path interpolated at most 5 cm apart (as mav_plan reports it). */
double minClearance(const og::PathGeometric& path)
{
    og::PathGeometric dense(path);
    dense.interpolate(static_cast<unsigned>(path.length() / 0.05) + 2);
    const auto& checker = *path.getSpaceInformation()->getStateValidityChecker();
    double c = std::numeric_limits<double>::infinity();
    for (const ob::State* s : dense.getStates())
        c = std::min(c, checker.clearance(s));
    return c;
}

std::string lowerCase(std::string text)
{
    for (char& c : text)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return text;
}

ob::PlannerPtr makePlanner(const PlanRequest& request, const ob::SpaceInformationPtr& si)
{
    ob::PlannerPtr planner = PlannerRegistry::defaults().allocate(lowerCase(request.planner), si);
    if (auto* parallel = dynamic_cast<ParallelPlan*>(planner.get()))
    {
        parallel->setSafetyClearance(request.safety);
        if (request.instances)
            parallel->setInstanceCount(*request.instances);
    }
    PlannerRegistry::setParameters(*planner, request.parameters);
    return planner;
}

ob::PlannerTerminationCondition terminationOf(const PlanRequest& request, const std::atomic<bool>& cancel)
{
    const ob::PlannerTerminationCondition cancelled([&cancel] { return cancel.load(); });
    if (request.iterations)
        return ob::plannerOrTerminationCondition(ob::IterationTerminationCondition(*request.iterations),
                                                 cancelled);
    return ob::plannerOrTerminationCondition(ob::timedPlannerTerminationCondition(request.time), cancelled);
}

void collectCandidates(const ParallelPlan& parallel, PlanResult& result)
{
    const auto& candidates = parallel.candidates();
    for (std::size_t i = 0; i < candidates.size(); ++i)
    {
        const auto& c = candidates[i];
        PlanCandidate out;
        out.instance = c.instance;
        if (c.path)
            out.path = pointsOf(*c.path);
        out.cost = c.cost;
        out.length = c.length;
        out.clearance = c.clearance;
        out.exact = c.exact;
        out.safe = c.safe;
        out.selected = static_cast<int>(i) == parallel.selectedIndex();
        if (out.selected)
            result.cost = c.cost;
        result.candidates.push_back(std::move(out));
    }
}

void collectSolution(const ob::Planner& planner, const ob::ProblemDefinition& pdef, PlanResult& result)
{
    result.path = Points(0, 3);
    const auto solution = pdef.getSolutionPath();
    if (!solution)
        return;
    const auto& path = static_cast<const og::PathGeometric&>(*solution);
    result.path = pointsOf(path);
    result.length = path.length();
    result.clearance = minClearance(path);
    result.exact = pdef.hasExactSolution();
    result.cost = path.cost(pdef.getOptimizationObjective()).value();
    if (const auto* parallel = dynamic_cast<const ParallelPlan*>(&planner))
        collectCandidates(*parallel, result);
}
} // namespace

WorldHandle::WorldHandle(World world, std::uint64_t seed, double resolution)
    : world_(std::move(world)), seed_(seed), resolution_(resolution)
{
}

std::shared_ptr<WorldHandle> WorldHandle::generate(const std::string& name, std::uint64_t seed,
                                                   double resolution, double robotRadius)
{
    return std::make_shared<WorldHandle>(makeWorld(name, seed, resolution, robotRadius), seed, resolution);
}

std::shared_ptr<WorldHandle> WorldHandle::load(const std::string& path)
{
    if (!std::filesystem::exists(path))
        throw MissingFile("World.load: no such file: '" + path + "'");
    World w;
    w.name = path;
    try
    {
        w.tree = loadOctoMap(path);
    }
    catch (const std::runtime_error& e)
    {
        throw UnreadableMap(e.what());
    }
    double x0, y0, z0, x1, y1, z1;
    w.tree->getMetricMin(x0, y0, z0);
    w.tree->getMetricMax(x1, y1, z1);
    w.lower = Eigen::Vector3d(x0, y0, z0);
    w.upper = Eigen::Vector3d(x1, y1, z1);
    w.start = w.goal = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    const double resolution = w.tree->getResolution();
    return std::make_shared<WorldHandle>(std::move(w), 0, resolution);
}

ob::SpaceInformationPtr WorldHandle::space(double radius, CollisionBackend backend) const
{
    std::lock_guard<std::mutex> lock(mutex_);
    auto& si = spaces_[{radius, backend}];
    if (!si)
        si = makeSpaceInformation(world_, radius, 0.05, backend);
    return si;
}

Points WorldHandle::occupiedVoxels() const
{
    const octomap::OcTree& tree = *world_.tree;
    const double res = tree.getResolution();
    std::vector<Eigen::Vector3d> centres;
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    {
        if (!tree.isNodeOccupied(*it))
            continue;
        const int n = static_cast<int>(std::lround(it.getSize() / res));
        const octomap::point3d c = it.getCoordinate();
        const Eigen::Vector3d corner =
            Eigen::Vector3d(c.x(), c.y(), c.z()) - Eigen::Vector3d::Constant(0.5 * it.getSize() - 0.5 * res);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                for (int k = 0; k < n; ++k)
                    centres.push_back(corner + res * Eigen::Vector3d(i, j, k));
    }
    return toPoints(centres);
}

void requirePlannable(const char* what, const Eigen::Vector3d& p, const World& world,
                      const ob::SpaceInformation& si, double radius)
{
    if ((p.array() < world.lower.array()).any() || (p.array() > world.upper.array()).any())
        throw std::invalid_argument(std::string("plan: ") + what + " " + format(p) +
                                    " is outside the world's bounds " + format(world.lower) + "-" +
                                    format(world.upper));
    ob::ScopedState<ob::RealVectorStateSpace> s(si.getStateSpace());
    setPosition(s.get(), p);
    if (!si.isValid(s.get()))
        throw std::invalid_argument(std::string("plan: ") + what + " " + format(p) +
                                    " is inside an obstacle (or within the vehicle radius " +
                                    std::to_string(radius) + " m of one)");
}

PlanResult plan(const WorldHandle& world, const PlanRequest& request, const std::atomic<bool>& cancel)
{
    const auto si = world.space(request.vehicle.radius, request.vehicle.backend);
    requirePlannable("start", request.start, world.world(), *si, request.vehicle.radius);
    requirePlannable("goal", request.goal, world.world(), *si, request.vehicle.radius);
    if (request.seed)
        ompl::RNG::setSeed(*request.seed);
    const ob::PlannerPtr planner = makePlanner(request, si);
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<ob::RealVectorStateSpace> start(si->getStateSpace()), goal(si->getStateSpace());
    setPosition(start.get(), request.start);
    setPosition(goal.get(), request.goal);
    pdef->setStartAndGoalStates(start, goal);
    pdef->setOptimizationObjective(
        makeObjective(request.objective, si, request.safety, request.clearanceWeight));
    planner->setProblemDefinition(pdef);
    planner->setup();

    PlanResult result;
    result.planner = planner->getName();
    const auto t0 = std::chrono::steady_clock::now();
    const ob::PlannerStatus status = planner->solve(terminationOf(request, cancel));
    result.time = seconds(t0);
    result.status = status.asString();
    result.solved =
        status == ob::PlannerStatus::EXACT_SOLUTION || status == ob::PlannerStatus::APPROXIMATE_SOLUTION;
    collectSolution(*planner, *pdef, result);
    return result;
}

SmoothResult smooth(const WorldHandle& world, const std::vector<Eigen::Vector3d>& points,
                    const Vehicle& vehicle, double safety, double time, const std::atomic<bool>& cancel)
{
    const auto si = world.space(vehicle.radius, vehicle.backend);
    og::PathGeometric path = pathOf(si, points);
    ILQRSmoother smoother(si);
    smoother.setSafetyClearance(safety);
    const ob::PlannerTerminationCondition ptc = ob::plannerOrTerminationCondition(
        ob::timedPlannerTerminationCondition(time),
        ob::PlannerTerminationCondition([&cancel] { return cancel.load(); }));
    SmoothResult result;
    result.changed = smoother.smooth(path, ptc);
    result.path = pointsOf(path);
    result.iterations = smoother.totalIterations();
    for (const auto& window : smoother.windows())
    {
        Eigen::MatrixXd states(static_cast<Eigen::Index>(window.states.size()), 12);
        for (std::size_t i = 0; i < window.states.size(); ++i)
            states.row(static_cast<Eigen::Index>(i)) = window.states[i].transpose();
        Eigen::MatrixXd controls(static_cast<Eigen::Index>(window.controls.size()), 4);
        for (std::size_t i = 0; i < window.controls.size(); ++i)
            controls.row(static_cast<Eigen::Index>(i)) = window.controls[i].transpose();
        result.states.push_back(std::move(states));
        result.controls.push_back(std::move(controls));
        result.accepted.push_back(window.statistics.accepted);
        result.rejections.push_back(window.statistics.rejection);
    }
    return result;
}

FlightRun fly(const WorldHandle& world, const FlightSettings& settings, std::uint64_t seed,
              const std::atomic<bool>& cancel)
{
    FlightSimulation simulation(world.world(), settings);
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed + 1));
    FlightRun run;
    run.result = simulation.run(
        [&cancel](const FlightStatus&)
        {
            if (cancel.load())
                throw Cancelled();
        });
    char extra[512];
    std::snprintf(extra, sizeof extra,
                  "\"world\": \"%s\", \"seed\": %llu, \"start\": [%g, %g, %g], \"goal\": [%g, %g, %g], ",
                  world.world().name.c_str(), static_cast<unsigned long long>(seed), settings.start.x(),
                  settings.start.y(), settings.start.z(), settings.goal.x(), settings.goal.y(),
                  settings.goal.z());
    run.summaryJson = flightSummaryJson(run.result, extra);
    return run;
}

std::vector<std::string> benchmark(const std::string& problemFile, bool progress)
{
    const BenchmarkConfig config = parseBenchmarkConfig(problemFile);
    // As mav_benchmark: OMPL derives every planner's random stream from this one seed (0 is not allowed).
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(config.seed + 1));
    return runBenchmark(config, progress);
}

std::vector<Eigen::Vector3d> toVector(const Points& points)
{
    std::vector<Eigen::Vector3d> out;
    out.reserve(static_cast<std::size_t>(points.rows()));
    for (Eigen::Index i = 0; i < points.rows(); ++i)
        out.emplace_back(points.row(i).transpose());
    return out;
}

Points toPoints(const std::vector<Eigen::Vector3d>& points)
{
    Points out(static_cast<Eigen::Index>(points.size()), 3);
    for (std::size_t i = 0; i < points.size(); ++i)
        out.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
    return out;
}

} // namespace ompl_mav::python
