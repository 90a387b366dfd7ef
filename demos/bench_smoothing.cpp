// Benchmark of ILQRSmoother against OMPL's PathSimplifier::smoothBSpline on the same planner paths
// (docs/smoothing.md). For each world of each kind: plan with AdaptiveRRTstar (or OMPL's RRTstar)
// for a fixed time (the raw, unsimplified path), build the InstanceMap over the path's region once (timed
// apart), then smooth copies of the path with both smoothers and measure time, validity against the true
// shapes, clearance, rotor forces, OMPL's smoothness() at 5 cm spacing and length ratio. A second part times
// iLQR iterations for windows of 50 and 100 steps.
//
//   bench_smoothing [--worlds N] [--plan-time s] [--planner adaptive|rrtstar] [--kinds paper-boxes forest]
//                   [--paths FILE (cache of planner paths)] [--default-distance (the default configuration
//                   builds its own corridor InstanceMaps, timed in its smooth())] ... (see --help)

#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/smoothing/ILQRSmoother.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "common/CommandLine.h"
#include "common/Percentile.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using namespace ompl_mav;

namespace
{
using cli::percentile;

/** Vehicle radius (m) of every world and check. */
constexpr double kRadius = 0.3;

double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b)
{
    return std::chrono::duration<double>(b - a).count();
}

std::vector<Eigen::Vector3d> positions(const og::PathGeometric& path)
{
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
    {
        const double* v = path.getState(i)->as<ob::RealVectorStateSpace::StateType>()->values;
        out.emplace_back(v[0], v[1], v[2]);
    }
    return out;
}

/** Minimum clearance (m) of the polyline from the true shapes, sampled every 1 cm. */
double minClearance(const World& world, const og::PathGeometric& path, double radius)
{
    const auto p = positions(path);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < p.size(); ++i)
    {
        const int n = std::max(1, static_cast<int>(std::ceil((p[i] - p[i - 1]).norm() / 0.01)));
        for (int j = 0; j <= n; ++j)
            best = std::min(best, world.distanceToObstacles(p[i - 1] + (p[i] - p[i - 1]) * (double(j) / n)) -
                                      radius);
    }
    return best;
}

double smoothnessAt(og::PathGeometric path, double spacing)
{
    path.interpolate(static_cast<unsigned>(std::ceil(path.length() / spacing)) + 1);
    return path.smoothness();
}

struct Sample
{
    double timeMs, cpuMs, length, clearance, smoothness;
    bool valid;
};

struct KindResult
{
    std::string kind;
    int worlds{0}, solved{0};
    std::vector<double> mapMs, mapBoxes;
    std::vector<Sample> input, ilqr, ilqrShortcut, bspline;
    std::vector<double> iterationsPerWindow, iterationsPerWindowShortcut;
    std::size_t windows{0}, accepted{0}, windowsShortcut{0}, acceptedShortcut{0};
    double maxForce{0.0};
    bool forcesWithinBounds{true};
};

/** ms per iLQR iteration on a corner window of `steps` steps in world 0 (obstacle term on). */
void timeIterations(const World& world, const ob::SpaceInformationPtr& si, unsigned steps)
{
    InstanceMap map;
    map.update(*world.tree, 0.5 * (world.lower + world.upper), 0.5 * (world.upper - world.lower).norm());
    QuadrotorModel model;
    ILQRSolver::Options options;
    ILQRSolver solver(model, options);
    const double v = 1.0, dt = 0.05;
    const double half = 0.5 * steps * v * dt;
    // A right-angle corner in free space near the middle of the world: x then y.
    Eigen::Vector3d corner = 0.5 * (world.lower + world.upper);
    for (int tries = 0; tries < 1000 && world.distanceToObstacles(corner) < half + 0.5; ++tries)
        corner += Eigen::Vector3d(0.37, 0.21, 0.0);
    double fin = 0.0, fout = 0.0;
    QuadrotorModel::State x0 = model.trimState(Eigen::Vector3d(v, 0, 0), fin);
    x0.head<3>() = corner - Eigen::Vector3d(half, 0, 0);
    QuadrotorModel::State goal = model.trimState(Eigen::Vector3d(0, v, 0), fout);
    goal.head<3>() = corner + Eigen::Vector3d(0, half, 0);
    ILQRSolver::States ref(steps + 1);
    for (unsigned k = 0; k <= steps; ++k)
    {
        const double s = 2.0 * half * k / steps;
        ref[k] = s < half ? x0 : goal;
        ref[k].head<3>() = s < half ? Eigen::Vector3d(x0.head<3>() + Eigen::Vector3d(s, 0, 0))
                                    : Eigen::Vector3d(corner + Eigen::Vector3d(0, s - half, 0));
    }
    ref[steps] = goal;
    SmoothingCost cost;
    cost.setProblem(ref, QuadrotorModel::Control::Constant(model.hoverForce()), SmoothingCost::Weights{});
    cost.setObstacles(&map, 0.3);
    std::vector<double> perIteration, perIterationCpu;
    for (int trial = 0; trial < 30; ++trial)
    {
        ILQRSolver::Controls u(steps, QuadrotorModel::Control::Constant(fin));
        ILQRSolver::States x;
        const auto t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();
        const auto r = solver.solve(x0, dt, cost, u, x, ob::plannerNonTerminatingCondition());
        const double cpu = 1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC;
        const auto t1 = std::chrono::steady_clock::now();
        if (r.iterations > 0)
        {
            perIteration.push_back(1e3 * seconds(t0, t1) / r.iterations);
            perIterationCpu.push_back(cpu / r.iterations);
        }
    }
    std::printf("| %u | %.4f | %.4f | %.4f | %zu |\n", steps, percentile(perIteration, 0.5),
                percentile(perIteration, 0.95), percentile(perIterationCpu, 0.5), perIteration.size());
    (void)si;
}

struct Options
{
    unsigned worlds = 100;
    double planTime = 0.5;
    std::vector<std::string> kinds{"paper-boxes", "forest"};
    SmoothingCost::Weights weights;
    double speed = 1.0, dt = 0.0; // 0: the smoother's default
    unsigned substeps = 0;        // 0: the smoother's default
    double maxHalfLength = 0.0;   // 0: the smoother's default
    std::string planner = "adaptive";
    std::string pathsFile, dumpFile;
    bool curvedJoins = true, trackingGuess = true;
    unsigned subdivisions = 1;
    bool defaultDistance = false; // the default configuration builds its own obstacle distances (timed)
    double safety = 0.0;          // m, ILQRSmoother::setSafetyClearance of both configurations
    double tolerance = ILQRSolver::Options{}.relativeTolerance;
    unsigned maxIterations = ILQRSolver::Options{}.maxIterations;
};

void addCostOptions(cli::CommandLine& commandLine, Options& o)
{
    const cli::Range weight = cli::Range::nonNegative(1e9);
    SmoothingCost::Weights& w = o.weights;
    commandLine.group("Cost weights (default: SmoothingCost's)")
        .number("position-weight", w.position, weight, "position tracking (default 0.01)")
        .number("velocity-weight", w.velocity, weight, "velocity tracking (default 0)")
        .number("attitude-weight", w.attitude, weight, "attitude (default 1)")
        .number("rate-weight", w.angularVelocity, weight, "angular velocity (default 0.1)")
        .number("control-weight", w.control, weight, "rotor forces (default 0.1)")
        .number("obstacle-weight", w.obstacle, weight, "obstacle term q (default 0.002)")
        .number("obstacle-sharpness", w.obstacleSharpness, weight,
                "obstacle term sharpness (1/m, default 10)")
        .number("obstacle-cutoff", w.obstacleCutoff, weight, "obstacles farther are ignored (m, default 0.5)")
        .number("safety-band", w.safetyBand, weight,
                "weight of the band below the safety clearance (default 1000)");
}

void addSmootherOptions(cli::CommandLine& commandLine, Options& o)
{
    commandLine.group("Smoother (0: the smoother's default)")
        .number("tolerance", o.tolerance, cli::Range::positive(1.0), "iLQR relative tolerance (default 1e-4)")
        .integer("max-iterations", o.maxIterations, 1, 100000, "iLQR iterations per window (default 30)")
        .number("speed", o.speed, cli::Range::positive(20.0), "cruise speed (m/s, default 1)")
        .number("dt", o.dt, cli::Range::nonNegative(1.0), "time step (s)")
        .integer("substeps", o.substeps, 0, 1000, "output states per step")
        .number("max-half-length", o.maxHalfLength, cli::Range::nonNegative(1000.0),
                "window half length of the shortcut-first configuration (m)")
        .negatedFlag("curved-joins", o.curvedJoins, "straight joins between windows")
        .negatedFlag("tracking-guess", o.trackingGuess, "no tracking initial guess")
        .integer("subdivisions", o.subdivisions, 0, 64, "shortcut subdivisions (default 1)")
        .flag("default-distance", o.defaultDistance,
              "the shortcut-first configuration builds its own corridor InstanceMaps (timed in its smooth())")
        .number("safety", o.safety, cli::Range::nonNegative(10.0), "safety clearance of both (m, default 0)");
}

/** Reads the command line into `o`; an exit status when the program must stop (--help, a bad value). */
std::optional<int> parse(int argc, char** argv, Options& o)
{
    cli::CommandLine commandLine("bench_smoothing",
                                 "usage: bench_smoothing [options]\n"
                                 "ILQRSmoother against PathSimplifier::smoothBSpline on the "
                                 "same planner paths; prints the tables.\n");
    cli::OptionGroup& g = commandLine.group("Paths");
    cli::addKinds(g, o.kinds, "generated world kinds (default paper-boxes forest)");
    cli::addWorlds(g, o.worlds, "world seeds 0..N-1 of each kind (default 100)");
    cli::addPlanTime(g, o.planTime, cli::kMaxBudget, "planning time per world (s, default 0.5)");
    g.choice("planner", o.planner, {"adaptive", "rrtstar"},
             "AdaptiveRRTstar (adaptive, default) or OMPL's RRTstar");
    g.text("paths", o.pathsFile, "cache of planner paths: read when it has them, appended to otherwise");
    g.text("dump", o.dumpFile, "append every smoothed path's states and smoothness terms to FILE");
    addCostOptions(commandLine, o);
    addSmootherOptions(commandLine, o);
    return commandLine.parseOrExit(argc, argv);
}

using PathCache = std::map<std::string, std::vector<double>>;

/** --paths FILE: "kind seed x y z x y z ..." per line; empty when the file cannot be read. */
PathCache readPaths(const std::string& file)
{
    PathCache cachedPaths;
    std::FILE* f = file.empty() ? nullptr : std::fopen(file.c_str(), "r");
    if (!f)
        return cachedPaths;
    char kindName[64];
    int seed;
    while (std::fscanf(f, "%63s %d", kindName, &seed) == 2)
    {
        auto& c = cachedPaths[std::string(kindName) + " " + std::to_string(seed)];
        double x;
        int ch;
        while ((ch = std::fgetc(f)) != EOF && ch != '\n')
        {
            std::ungetc(ch, f);
            if (std::fscanf(f, "%lf", &x) != 1)
                break;
            c.push_back(x);
        }
    }
    std::fclose(f);
    return cachedPaths;
}

/** The planner path of `key` ("kind seed"): from the cache, or planned (and appended to --paths); false
 *  when the planner found no exact path. */
bool inputPath(const Options& o, const PathCache& cachedPaths, const std::string& key,
               const ob::ProblemDefinitionPtr& pdef, og::PathGeometric& input)
{
    const auto si = pdef->getSpaceInformation();
    if (const auto it = cachedPaths.find(key); it != cachedPaths.end())
    {
        ob::ScopedState<> s(si->getStateSpace());
        const auto& c = it->second;
        for (std::size_t j = 0; j + 2 < c.size(); j += 3)
        {
            s[0] = c[j];
            s[1] = c[j + 1];
            s[2] = c[j + 2];
            input.append(s.get());
        }
        return true;
    }
    ob::PlannerPtr planner;
    if (o.planner == "rrtstar")
        planner = std::make_shared<og::RRTstar>(si);
    else
        planner = std::make_shared<AdaptiveRRTstar>(si);
    planner->setProblemDefinition(pdef);
    planner->setup();
    const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(o.planTime));
    if (status != ob::PlannerStatus::EXACT_SOLUTION)
        return false;
    input = *pdef->getSolutionPath()->as<og::PathGeometric>();
    if (!o.pathsFile.empty())
        if (std::FILE* f = std::fopen(o.pathsFile.c_str(), "a"))
        {
            std::fprintf(f, "%s", key.c_str());
            for (const auto& q : positions(input))
                std::fprintf(f, " %.17g %.17g %.17g", q.x(), q.y(), q.z());
            std::fprintf(f, "\n");
            std::fclose(f);
        }
    return true;
}

/** The InstanceMap over the path's region, built once, as the pipeline's mapping stage does (timed). */
std::shared_ptr<InstanceMap> buildMap(const World& world, const og::PathGeometric& input, KindResult& res)
{
    auto map = std::make_shared<InstanceMap>();
    const auto p = positions(input);
    Eigen::Vector3d lo = p.front(), hi = p.front();
    for (const auto& q : p)
    {
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t boxes = map->update(*world.tree, 0.5 * (lo + hi), 0.5 * (hi - lo).norm() + 4.0);
    res.mapMs.push_back(1e3 * seconds(t0, std::chrono::steady_clock::now()));
    res.mapBoxes.push_back(static_cast<double>(boxes));
    return map;
}

/** What a smoothed path `p` of `input` is measured by. */
Sample measure(const World& world, const og::PathGeometric& input, const og::PathGeometric& p, double ms,
               double cpuMs, double radius)
{
    Sample s;
    s.timeMs = ms;
    s.cpuMs = cpuMs;
    s.length = p.length() / input.length();
    s.clearance = minClearance(world, p, radius);
    s.smoothness = smoothnessAt(p, 0.05);
    s.valid = p.check() && s.clearance > 0.0;
    return s;
}

/** Per state of the smoothed path and of the B-spline (after interpolation to 5 cm): position and the term
 *  smoothness() adds at it, to see where the measure comes from; appended to --dump. */
void dumpTerms(const std::string& file, const ob::SpaceInformationPtr& si, const og::PathGeometric& smoothed,
               const og::PathGeometric& input, const std::string& kind, int seed)
{
    og::PathGeometric dense(smoothed);
    dense.interpolate(static_cast<unsigned>(std::ceil(dense.length() / 0.05)) + 1);
    og::PathGeometric denseB(input);
    og::PathSimplifier(si).smoothBSpline(denseB);
    denseB.interpolate(static_cast<unsigned>(std::ceil(denseB.length() / 0.05)) + 1);
    std::FILE* f = std::fopen(file.c_str(), "a");
    for (int which = 0; f && which < 2; ++which)
    {
        const auto p = positions(which == 0 ? dense : denseB);
        for (std::size_t j = 0; j < p.size(); ++j)
        {
            double term = 0.0;
            if (j >= 1 && j + 1 < p.size())
            {
                const double a = (p[j] - p[j - 1]).norm(), b = (p[j + 1] - p[j]).norm();
                const double c = (p[j + 1] - p[j - 1]).norm();
                const double cosv = (a * a + b * b - c * c) / (2 * a * b);
                if (cosv > -1.0 && cosv < 1.0)
                {
                    const double k = 2.0 * (kPi - std::acos(cosv)) / (a + b);
                    term = k * k;
                }
            }
            std::fprintf(f, "%s %d %d %zu %.6f %.6f %.6f %.6g\n", kind.c_str(), seed, which, j, p[j].x(),
                         p[j].y(), p[j].z(), term);
        }
    }
    if (f)
        std::fclose(f);
}

/** The largest rotor force of the accepted windows, and whether all are within the model's bounds. */
void recordForces(const ILQRSmoother& smoother, KindResult& res)
{
    for (const auto& w : smoother.windows())
        if (w.statistics.accepted)
            for (const auto& u : w.controls)
            {
                res.maxForce = std::max(res.maxForce, u.maxCoeff());
                res.forcesWithinBounds = res.forcesWithinBounds && smoother.model().withinBounds(u);
            }
}

/** The smoother on every waypoint (no shortcut), with the shared InstanceMap. */
void smoothEveryWaypoint(const Options& o, const World& world, const ob::SpaceInformationPtr& si,
                         const std::shared_ptr<InstanceMap>& map, const og::PathGeometric& input,
                         const std::string& kind, int seed, KindResult& res,
                         ILQRSolver::Options& solverOptions)
{
    og::PathGeometric smoothed(input);
    ILQRSmoother smoother(si);
    smoother.setShortcutFirst(false);
    smoother.setObstacleDistance(map);
    smoother.setWeights(o.weights);
    smoother.setCruiseSpeed(o.speed);
    if (o.dt > 0.0)
        smoother.setTimeStep(o.dt);
    if (o.substeps > 0)
        smoother.setOutputSubsteps(o.substeps);
    smoother.setCurvedJoins(o.curvedJoins);
    smoother.setTrackingGuess(o.trackingGuess);
    smoother.setSafetyClearance(o.safety);
    ILQRSolver::Options options = smoother.getSolverOptions();
    options.relativeTolerance = o.tolerance;
    options.maxIterations = o.maxIterations;
    smoother.setSolverOptions(options);
    solverOptions = smoother.getSolverOptions();
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    smoother.smooth(smoothed, ob::plannerNonTerminatingCondition());
    const double cpu = 1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC;
    const double ms = 1e3 * seconds(t0, std::chrono::steady_clock::now());
    res.ilqr.push_back(measure(world, input, smoothed, ms, cpu, kRadius));
    if (!o.dumpFile.empty())
        dumpTerms(o.dumpFile, si, smoothed, input, kind, seed);
    for (const auto& w : smoother.windows())
    {
        ++res.windows;
        res.accepted += w.statistics.accepted ? 1 : 0;
        if (w.statistics.attempts > 0)
            res.iterationsPerWindow.push_back(w.statistics.iterations);
    }
    recordForces(smoother, res);
    std::fprintf(stderr, "%s %d: windows %zu accepted %zu, ilqr %.2f ms", kind.c_str(), seed,
                 smoother.windows().size(), smoother.acceptedWindows(), ms);
}

/** The same smoother after the greedy shortcut of waypoints (setShortcutFirst), its default. */
void smoothShortcutFirst(const Options& o, const World& world, const ob::SpaceInformationPtr& si,
                         const std::shared_ptr<InstanceMap>& map, const og::PathGeometric& input,
                         const ILQRSolver::Options& solverOptions, KindResult& res)
{
    og::PathGeometric shortcut(input);
    ILQRSmoother second(si);
    if (!o.defaultDistance)
        second.setObstacleDistance(map);
    second.setWeights(o.weights);
    second.setCruiseSpeed(o.speed);
    if (o.dt > 0.0)
        second.setTimeStep(o.dt);
    if (o.substeps > 0)
        second.setOutputSubsteps(o.substeps);
    if (o.maxHalfLength > 0.0)
        second.setMaxWindowHalfLength(o.maxHalfLength);
    second.setCurvedJoins(o.curvedJoins);
    second.setTrackingGuess(o.trackingGuess);
    second.setSolverOptions(solverOptions);
    second.setShortcutFirst(true);
    second.setSafetyClearance(o.safety);
    second.setShortcutSubdivisions(o.subdivisions);
    const auto s0 = std::chrono::steady_clock::now();
    const std::clock_t sc0 = std::clock();
    second.smooth(shortcut, ob::plannerNonTerminatingCondition());
    const double cpu = 1e3 * double(std::clock() - sc0) / CLOCKS_PER_SEC;
    res.ilqrShortcut.push_back(
        measure(world, input, shortcut, 1e3 * seconds(s0, std::chrono::steady_clock::now()), cpu, kRadius));
    for (const auto& w : second.windows())
    {
        ++res.windowsShortcut;
        res.acceptedShortcut += w.statistics.accepted ? 1 : 0;
        if (w.statistics.attempts > 0)
            res.iterationsPerWindowShortcut.push_back(w.statistics.iterations);
    }
    recordForces(second, res);
}

/** OMPL's PathSimplifier::smoothBSpline on the same path. */
void smoothBSpline(const World& world, const ob::SpaceInformationPtr& si, const og::PathGeometric& input,
                   KindResult& res)
{
    og::PathGeometric bspline(input);
    og::PathSimplifier simplifier(si);
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    simplifier.smoothBSpline(bspline);
    const double cpu = 1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC;
    const double ms = 1e3 * seconds(t0, std::chrono::steady_clock::now());
    res.bspline.push_back(measure(world, input, bspline, ms, cpu, kRadius));
}

/** World `seed` of `kind`: its planner path and every smoother on it, into `res`. */
void benchmarkWorld(const Options& o, const PathCache& cachedPaths, const std::string& kind, int seed,
                    KindResult& res)
{
    ++res.worlds;
    const World world = makeWorld(kind, static_cast<std::uint64_t>(seed), 0.1, kRadius);
    auto si = makeSpaceInformation(world, kRadius, 0.05);
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> start(si->getStateSpace()), goal(si->getStateSpace());
    for (int a = 0; a < 3; ++a)
    {
        start[a] = world.start[a];
        goal[a] = world.goal[a];
    }
    pdef->setStartAndGoalStates(start, goal);
    pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
    og::PathGeometric input(si);
    if (!inputPath(o, cachedPaths, kind + " " + std::to_string(seed), pdef, input) ||
        input.getStateCount() < 2)
        return;
    ++res.solved;
    const auto map = buildMap(world, input, res);
    res.input.push_back(measure(world, input, input, 0.0, 0.0, kRadius));
    ILQRSolver::Options solverOptions;
    smoothEveryWaypoint(o, world, si, map, input, kind, seed, res, solverOptions);
    smoothShortcutFirst(o, world, si, map, input, solverOptions, res);
    smoothBSpline(world, si, input, res);
    std::fprintf(stderr, " smooth %.1f vs bspline %.1f\n", res.ilqr.back().smoothness,
                 res.bspline.back().smoothness);
}

/** One row of the path table: the samples `s` of method `name` against the B-spline's. */
void printRow(const KindResult& r, const char* name, const std::vector<Sample>& s)
{
    std::vector<double> t, cpu, c, sm, l, ratio;
    int valid = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
    {
        t.push_back(s[i].timeMs);
        cpu.push_back(s[i].cpuMs);
        c.push_back(s[i].clearance);
        sm.push_back(s[i].smoothness);
        l.push_back(s[i].length);
        ratio.push_back(s[i].smoothness / r.bspline[i].smoothness);
        valid += s[i].valid ? 1 : 0;
    }
    std::printf("| %s | %d | %d | %s | %.2f | %.2f | %.2f | %.2f | %d/%zu | %.3f | %.2f | %.3f | "
                "%.3f (%.3f) |\n",
                r.kind.c_str(), r.worlds, r.solved, name, percentile(t, 0.5), percentile(t, 0.95),
                percentile(cpu, 0.5), percentile(cpu, 0.95), valid, s.size(),
                c.empty() ? std::nan("") : *std::min_element(c.begin(), c.end()), percentile(sm, 0.5),
                percentile(ratio, 0.5), percentile(l, 0.5),
                l.empty() ? std::nan("") : *std::max_element(l.begin(), l.end()));
}

void printPaths(const Options& o, const std::vector<KindResult>& results)
{
    std::printf("\nPaths: %s, %.2f s per world, raw (unsimplified); vehicle radius %.1f m; OcTree 0.1 m.\n",
                o.planner == "rrtstar" ? "OMPL RRTstar" : "AdaptiveRRTstar", o.planTime, kRadius);
    std::printf(
        "\n| world | worlds | solved | method | time median (ms) | time p95 (ms) | CPU median (ms) | CPU p95 "
        "(ms) | valid | min clearance (m) | "
        "smoothness@5cm median | smoothness ratio to B-spline (median) | length ratio median (max) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& r : results)
    {
        printRow(r, "input (planner)", r.input);
        printRow(r, "ILQRSmoother, every waypoint (no shortcut)", r.ilqr);
        printRow(r, "ILQRSmoother, default (shortcut first)", r.ilqrShortcut);
        printRow(r, "smoothBSpline", r.bspline);
    }
}

void printWindows(const std::vector<KindResult>& results)
{
    std::printf("\n| world | configuration | windows | accepted | iterations/window median (p95) | max rotor "
                "force (N) | "
                "forces within [0, 2.5] N | InstanceMap build median (ms) | boxes median |\n"
                "|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& r : results)
    {
        std::printf("| %s | no shortcut | %zu | %.1f %% | %.0f (%.0f) | %.3f | %s | %.1f | %.0f |\n",
                    r.kind.c_str(), r.windows, r.windows ? 100.0 * r.accepted / r.windows : 0.0,
                    percentile(r.iterationsPerWindow, 0.5), percentile(r.iterationsPerWindow, 0.95),
                    r.maxForce, r.forcesWithinBounds ? "yes" : "NO", percentile(r.mapMs, 0.5),
                    percentile(r.mapBoxes, 0.5));
        std::printf("| %s | default (shortcut first) | %zu | %.1f %% | %.0f (%.0f) | (both) | (both) | | |\n",
                    r.kind.c_str(), r.windowsShortcut,
                    r.windowsShortcut ? 100.0 * r.acceptedShortcut / r.windowsShortcut : 0.0,
                    percentile(r.iterationsPerWindowShortcut, 0.5),
                    percentile(r.iterationsPerWindowShortcut, 0.95));
    }
}
} // namespace

int main(int argc, char** argv)
{
    Options o;
    if (const auto exit = parse(argc, argv, o))
        return *exit;
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(42);
    const PathCache cachedPaths = readPaths(o.pathsFile);
    std::vector<KindResult> results;
    for (const std::string& kind : o.kinds)
    {
        KindResult res;
        res.kind = kind;
        for (int seed = 0; seed < static_cast<int>(o.worlds); ++seed)
            benchmarkWorld(o, cachedPaths, kind, seed, res);
        results.push_back(res);
    }
    printPaths(o, results);
    printWindows(results);
    std::printf("\niLQR iteration time (paper-boxes world 0, corner window, obstacle term on, default "
                "options, 30 trials)\n\n| steps | ms/iteration median (wall) | p95 (wall) | ms/iteration "
                "median (CPU) | "
                "trials |\n|---|---|---|---|---|\n");
    const World world = makeWorld("paper-boxes", 0, 0.1, kRadius);
    auto si = makeSpaceInformation(world, kRadius, 0.05);
    timeIterations(world, si, 50);
    timeIterations(world, si, 100);
    return 0;
}
