// Benchmark of ILQRSmoother against OMPL's PathSimplifier::smoothBSpline on the same planner paths
// (BENCHMARKS.md, "smoothing"). For each world of each kind: plan with AdaptiveRRTstar (or OMPL's RRTstar)
// for a fixed time (the raw, unsimplified path), build the InstanceMap over the path's region once (timed
// apart), then smooth copies of the path with both smoothers and measure time, validity against the true
// shapes, clearance, rotor forces, OMPL's smoothness() at 5 cm spacing and length ratio. A second part times
// iLQR iterations for windows of 50 and 100 steps.
//
//   bench_smoothing [--worlds N] [--plan-time s] [--planner adaptive|rrtstar] [--kinds paper-boxes,forest]
//                   [--paths FILE (cache of planner paths)] [--default-distance 1 (the default configuration
//                   builds its own corridor InstanceMaps, timed in its smooth())] ... (see --help)

#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/smoothing/ILQRSmoother.h>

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
#include <cstring>
#include <ctime>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;
using namespace ompl_mav;

namespace
{

double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b)
{
    return std::chrono::duration<double>(b - a).count();
}

double quantile(std::vector<double> v, double q)
{
    if (v.empty())
        return std::nan("");
    std::sort(v.begin(), v.end());
    const double pos = q * (v.size() - 1);
    const std::size_t i = static_cast<std::size_t>(pos);
    const double f = pos - i;
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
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
    std::printf("| %u | %.4f | %.4f | %.4f | %zu |\n", steps, quantile(perIteration, 0.5),
                quantile(perIteration, 0.95), quantile(perIterationCpu, 0.5), perIteration.size());
    (void)si;
}

} // namespace

int main(int argc, char** argv)
{
    int worlds = 100;
    double planTime = 0.5;
    std::vector<std::string> kinds{"paper-boxes", "forest"};
    SmoothingCost::Weights weights;
    double speed = 1.0, dt = 0.0; // 0: the smoother's default
    unsigned substeps = 0;        // 0: the smoother's default
    double maxHalfLength = 0.0;   // 0: the smoother's default
    std::string plannerName = "adaptive";
    std::string pathsFile, dumpFile;
    bool curvedJoins = true, trackingGuess = true;
    unsigned subdivisions = 1;
    bool defaultDistance = false; // the default configuration builds its own obstacle distances (timed)
    double safety = 0.0;          // m, ILQRSmoother::setSafetyClearance of both configurations
    double tolerance = ILQRSolver::Options{}.relativeTolerance;
    int maxIterations = static_cast<int>(ILQRSolver::Options{}.maxIterations);
    for (int i = 1; i < argc; ++i)
    {
        const std::string a = argv[i];
        if (a == "--worlds" && i + 1 < argc)
            worlds = std::atoi(argv[++i]);
        else if (a == "--plan-time" && i + 1 < argc)
            planTime = std::atof(argv[++i]);
        else if (a == "--position-weight" && i + 1 < argc)
            weights.position = std::atof(argv[++i]);
        else if (a == "--velocity-weight" && i + 1 < argc)
            weights.velocity = std::atof(argv[++i]);
        else if (a == "--attitude-weight" && i + 1 < argc)
            weights.attitude = std::atof(argv[++i]);
        else if (a == "--rate-weight" && i + 1 < argc)
            weights.angularVelocity = std::atof(argv[++i]);
        else if (a == "--control-weight" && i + 1 < argc)
            weights.control = std::atof(argv[++i]);
        else if (a == "--obstacle-weight" && i + 1 < argc)
            weights.obstacle = std::atof(argv[++i]);
        else if (a == "--obstacle-sharpness" && i + 1 < argc)
            weights.obstacleSharpness = std::atof(argv[++i]);
        else if (a == "--obstacle-cutoff" && i + 1 < argc)
            weights.obstacleCutoff = std::atof(argv[++i]);
        else if (a == "--planner" && i + 1 < argc)
            plannerName = argv[++i];
        else if (a == "--tolerance" && i + 1 < argc)
            tolerance = std::atof(argv[++i]);
        else if (a == "--max-iterations" && i + 1 < argc)
            maxIterations = std::atoi(argv[++i]);
        else if (a == "--speed" && i + 1 < argc)
            speed = std::atof(argv[++i]);
        else if (a == "--dt" && i + 1 < argc)
            dt = std::atof(argv[++i]);
        else if (a == "--substeps" && i + 1 < argc)
            substeps = static_cast<unsigned>(std::atoi(argv[++i]));
        else if (a == "--max-half-length" && i + 1 < argc)
            maxHalfLength = std::atof(argv[++i]);
        else if (a == "--curved-joins" && i + 1 < argc)
            curvedJoins = std::atoi(argv[++i]) != 0;
        else if (a == "--tracking-guess" && i + 1 < argc)
            trackingGuess = std::atoi(argv[++i]) != 0;
        else if (a == "--subdivisions" && i + 1 < argc)
            subdivisions = static_cast<unsigned>(std::atoi(argv[++i]));
        else if (a == "--default-distance" && i + 1 < argc)
            defaultDistance = std::atoi(argv[++i]) != 0;
        else if (a == "--safety" && i + 1 < argc)
            safety = std::atof(argv[++i]);
        else if (a == "--safety-band" && i + 1 < argc)
            weights.safetyBand = std::atof(argv[++i]);
        else if (a == "--paths" && i + 1 < argc)
            pathsFile = argv[++i];
        else if (a == "--dump" && i + 1 < argc)
            dumpFile = argv[++i];
        else if (a == "--kinds" && i + 1 < argc)
        {
            kinds.clear();
            std::stringstream ss(argv[++i]);
            for (std::string k; std::getline(ss, k, ',');)
                kinds.push_back(k);
        }
        else
        {
            std::fprintf(
                stderr,
                "usage: %s [--worlds N] [--plan-time s] [--planner adaptive|rrtstar] [--kinds "
                "paper-boxes,forest] "
                "[--position-weight w] "
                "[--velocity-weight w] [--attitude-weight w] [--rate-weight w] [--control-weight w] "
                "[--obstacle-weight q] [--obstacle-sharpness a] [--obstacle-cutoff m] [--tolerance t] "
                "[--max-iterations n] [--speed m/s] [--dt s] [--substeps n] [--max-half-length m] "
                "[--curved-joins 0|1] [--tracking-guess 0|1] "
                "[--subdivisions n] [--default-distance 0|1] [--safety m] [--safety-band B] [--paths FILE] "
                "[--dump FILE]\n",
                argv[0]);
            return 2;
        }
    }
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(42);
    const double radius = 0.3;

    // --paths FILE: planner paths are read from FILE when it has them ("kind seed x y z x y z ..." per
    // line) and appended to it otherwise, so runs that compare smoother settings use the same paths.
    std::map<std::string, std::vector<double>> cachedPaths;
    if (!pathsFile.empty())
        if (std::FILE* f = std::fopen(pathsFile.c_str(), "r"))
        {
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
        }

    std::vector<KindResult> results;
    for (const std::string& kind : kinds)
    {
        KindResult res;
        res.kind = kind;
        for (int seed = 0; seed < worlds; ++seed)
        {
            ++res.worlds;
            const World world = makeWorld(kind, static_cast<std::uint64_t>(seed), 0.1, radius);
            auto si = makeSpaceInformation(world, radius, 0.05);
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
            const std::string key = kind + " " + std::to_string(seed);
            if (cachedPaths.count(key))
            {
                ob::ScopedState<> s(si->getStateSpace());
                const auto& c = cachedPaths[key];
                for (std::size_t j = 0; j + 2 < c.size(); j += 3)
                {
                    s[0] = c[j];
                    s[1] = c[j + 1];
                    s[2] = c[j + 2];
                    input.append(s.get());
                }
            }
            else
            {
                ob::PlannerPtr planner;
                if (plannerName == "rrtstar")
                    planner = std::make_shared<og::RRTstar>(si);
                else
                    planner = std::make_shared<AdaptiveRRTstar>(si);
                planner->setProblemDefinition(pdef);
                planner->setup();
                const ob::PlannerStatus status =
                    planner->solve(ob::timedPlannerTerminationCondition(planTime));
                if (status != ob::PlannerStatus::EXACT_SOLUTION)
                    continue;
                input = *pdef->getSolutionPath()->as<og::PathGeometric>();
                if (!pathsFile.empty())
                {
                    std::FILE* f = std::fopen(pathsFile.c_str(), "a");
                    if (f)
                    {
                        std::fprintf(f, "%s", key.c_str());
                        for (const auto& q : positions(input))
                            std::fprintf(f, " %.17g %.17g %.17g", q.x(), q.y(), q.z());
                        std::fprintf(f, "\n");
                        std::fclose(f);
                    }
                }
            }
            if (input.getStateCount() < 2)
                continue;
            ++res.solved;

            // The InstanceMap over the path's region, built once, as the pipeline's mapping stage does.
            auto map = std::make_shared<InstanceMap>();
            {
                const auto p = positions(input);
                Eigen::Vector3d lo = p.front(), hi = p.front();
                for (const auto& q : p)
                {
                    lo = lo.cwiseMin(q);
                    hi = hi.cwiseMax(q);
                }
                const auto t0 = std::chrono::steady_clock::now();
                const std::size_t boxes =
                    map->update(*world.tree, 0.5 * (lo + hi), 0.5 * (hi - lo).norm() + 4.0);
                res.mapMs.push_back(1e3 * seconds(t0, std::chrono::steady_clock::now()));
                res.mapBoxes.push_back(static_cast<double>(boxes));
            }

            auto measure = [&](const og::PathGeometric& p, double ms, double cpuMs)
            {
                Sample s;
                s.timeMs = ms;
                s.cpuMs = cpuMs;
                s.length = p.length() / input.length();
                s.clearance = minClearance(world, p, radius);
                s.smoothness = smoothnessAt(p, 0.05);
                s.valid = p.check() && s.clearance > 0.0;
                return s;
            };
            res.input.push_back(measure(input, 0.0, 0.0));

            og::PathGeometric smoothed(input);
            ILQRSmoother smoother(si);
            smoother.setShortcutFirst(false);
            smoother.setObstacleDistance(map);
            smoother.setWeights(weights);
            smoother.setCruiseSpeed(speed);
            if (dt > 0.0)
                smoother.setTimeStep(dt);
            if (substeps > 0)
                smoother.setOutputSubsteps(substeps);
            smoother.setCurvedJoins(curvedJoins);
            smoother.setTrackingGuess(trackingGuess);
            smoother.setSafetyClearance(safety);
            ILQRSolver::Options options = smoother.getSolverOptions();
            options.relativeTolerance = tolerance;
            options.maxIterations = static_cast<unsigned>(maxIterations);
            smoother.setSolverOptions(options);
            auto t0 = std::chrono::steady_clock::now();
            std::clock_t c0 = std::clock();
            smoother.smooth(smoothed, ob::plannerNonTerminatingCondition());
            const double ilqrCpu = 1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC;
            const double ilqrMs = 1e3 * seconds(t0, std::chrono::steady_clock::now());
            res.ilqr.push_back(measure(smoothed, ilqrMs, ilqrCpu));
            if (!dumpFile.empty())
            {
                // Per state of the smoothed path (after interpolation to 5 cm): position and the term
                // smoothness() adds at it, to see where the measure comes from.
                og::PathGeometric dense(smoothed);
                dense.interpolate(static_cast<unsigned>(std::ceil(dense.length() / 0.05)) + 1);
                og::PathGeometric denseB(input);
                og::PathSimplifier(si).smoothBSpline(denseB);
                denseB.interpolate(static_cast<unsigned>(std::ceil(denseB.length() / 0.05)) + 1);
                std::FILE* f = std::fopen(dumpFile.c_str(), "a");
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
                                const double k = 2.0 * (M_PI - std::acos(cosv)) / (a + b);
                                term = k * k;
                            }
                        }
                        std::fprintf(f, "%s %d %d %zu %.6f %.6f %.6f %.6g\n", kind.c_str(), seed, which, j,
                                     p[j].x(), p[j].y(), p[j].z(), term);
                    }
                }
                if (f)
                    std::fclose(f);
            }
            for (const auto& w : smoother.windows())
            {
                ++res.windows;
                res.accepted += w.statistics.accepted ? 1 : 0;
                if (w.statistics.attempts > 0)
                    res.iterationsPerWindow.push_back(w.statistics.iterations);
                if (w.statistics.accepted)
                    for (const auto& u : w.controls)
                    {
                        res.maxForce = std::max(res.maxForce, u.maxCoeff());
                        res.forcesWithinBounds = res.forcesWithinBounds && smoother.model().withinBounds(u);
                    }
            }

            // The same smoother after the greedy shortcut of waypoints (setShortcutFirst).
            {
                og::PathGeometric shortcut(input);
                ILQRSmoother second(si);
                if (!defaultDistance)
                    second.setObstacleDistance(map);
                second.setWeights(weights);
                second.setCruiseSpeed(speed);
                if (dt > 0.0)
                    second.setTimeStep(dt);
                if (substeps > 0)
                    second.setOutputSubsteps(substeps);
                if (maxHalfLength > 0.0)
                    second.setMaxWindowHalfLength(maxHalfLength);
                second.setCurvedJoins(curvedJoins);
                second.setTrackingGuess(trackingGuess);
                second.setSolverOptions(smoother.getSolverOptions());
                second.setShortcutFirst(true);
                second.setSafetyClearance(safety);
                second.setShortcutSubdivisions(subdivisions);
                const auto s0 = std::chrono::steady_clock::now();
                const std::clock_t sc0 = std::clock();
                second.smooth(shortcut, ob::plannerNonTerminatingCondition());
                const double cpu = 1e3 * double(std::clock() - sc0) / CLOCKS_PER_SEC;
                res.ilqrShortcut.push_back(
                    measure(shortcut, 1e3 * seconds(s0, std::chrono::steady_clock::now()), cpu));
                for (const auto& w : second.windows())
                {
                    ++res.windowsShortcut;
                    res.acceptedShortcut += w.statistics.accepted ? 1 : 0;
                    if (w.statistics.attempts > 0)
                        res.iterationsPerWindowShortcut.push_back(w.statistics.iterations);
                }
                for (const auto& w : second.windows())
                    if (w.statistics.accepted)
                        for (const auto& u : w.controls)
                        {
                            res.maxForce = std::max(res.maxForce, u.maxCoeff());
                            res.forcesWithinBounds = res.forcesWithinBounds && second.model().withinBounds(u);
                        }
            }

            og::PathGeometric bspline(input);
            og::PathSimplifier simplifier(si);
            t0 = std::chrono::steady_clock::now();
            c0 = std::clock();
            simplifier.smoothBSpline(bspline);
            const double bsCpu = 1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC;
            const double bsMs = 1e3 * seconds(t0, std::chrono::steady_clock::now());
            res.bspline.push_back(measure(bspline, bsMs, bsCpu));
            std::fprintf(stderr,
                         "%s %d: windows %zu accepted %zu, ilqr %.2f ms smooth %.1f vs bspline %.1f\n",
                         kind.c_str(), seed, smoother.windows().size(), smoother.acceptedWindows(), ilqrMs,
                         res.ilqr.back().smoothness, res.bspline.back().smoothness);
        }
        results.push_back(res);
    }

    std::printf("\nPaths: %s, %.2f s per world, raw (unsimplified); vehicle radius %.1f m; OcTree 0.1 m.\n",
                plannerName == "rrtstar" ? "OMPL RRTstar" : "AdaptiveRRTstar", planTime, radius);
    std::printf(
        "\n| world | worlds | solved | method | time median (ms) | time p95 (ms) | CPU median (ms) | CPU p95 "
        "(ms) | valid | min clearance (m) | "
        "smoothness@5cm median | smoothness ratio to B-spline (median) | length ratio median (max) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& r : results)
    {
        auto row = [&](const char* name, const std::vector<Sample>& s)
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
                        r.kind.c_str(), r.worlds, r.solved, name, quantile(t, 0.5), quantile(t, 0.95),
                        quantile(cpu, 0.5), quantile(cpu, 0.95), valid, s.size(),
                        c.empty() ? std::nan("") : *std::min_element(c.begin(), c.end()), quantile(sm, 0.5),
                        quantile(ratio, 0.5), quantile(l, 0.5),
                        l.empty() ? std::nan("") : *std::max_element(l.begin(), l.end()));
        };
        row("input (planner)", r.input);
        row("ILQRSmoother, every waypoint (no shortcut)", r.ilqr);
        row("ILQRSmoother, default (shortcut first)", r.ilqrShortcut);
        row("smoothBSpline", r.bspline);
    }
    std::printf("\n| world | configuration | windows | accepted | iterations/window median (p95) | max rotor "
                "force (N) | "
                "forces within [0, 2.5] N | InstanceMap build median (ms) | boxes median |\n"
                "|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& r : results)
    {
        std::printf("| %s | no shortcut | %zu | %.1f %% | %.0f (%.0f) | %.3f | %s | %.1f | %.0f |\n",
                    r.kind.c_str(), r.windows, r.windows ? 100.0 * r.accepted / r.windows : 0.0,
                    quantile(r.iterationsPerWindow, 0.5), quantile(r.iterationsPerWindow, 0.95), r.maxForce,
                    r.forcesWithinBounds ? "yes" : "NO", quantile(r.mapMs, 0.5), quantile(r.mapBoxes, 0.5));
        std::printf("| %s | default (shortcut first) | %zu | %.1f %% | %.0f (%.0f) | (both) | (both) | | |\n",
                    r.kind.c_str(), r.windowsShortcut,
                    r.windowsShortcut ? 100.0 * r.acceptedShortcut / r.windowsShortcut : 0.0,
                    quantile(r.iterationsPerWindowShortcut, 0.5),
                    quantile(r.iterationsPerWindowShortcut, 0.95));
    }

    std::printf("\niLQR iteration time (paper-boxes world 0, corner window, obstacle term on, default "
                "options, 30 trials)\n\n| steps | ms/iteration median (wall) | p95 (wall) | ms/iteration "
                "median (CPU) | "
                "trials |\n|---|---|---|---|---|\n");
    const World world = makeWorld("paper-boxes", 0, 0.1, radius);
    auto si = makeSpaceInformation(world, radius, 0.05);
    timeIterations(world, si, 50);
    timeIterations(world, si, 100);
    return 0;
}
