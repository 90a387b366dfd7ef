// Benchmark of BSplineTrajectory on planner paths in both benchmark worlds (docs/trajectory.md):
// build time per path, and the duration against the rest-to-rest lower bound of the path's length
// (L / vMax + vMax / aMax), for the cubic, the quintic and the jerk-limited cubic fits. Baseline in the
// same run: the same control points spacing with ONE global knot interval scaled until the derivative
// control points meet the limits (control points every 0.3 m along the path, EGO-Planner's initial fit).
//
//   bench_trajectory [--worlds N] [--plan-time S] [--resolution M] [--repeats R] [--smoothed] [--tolerance M]
//                    [--joins J] [--save-paths FILE] [--load-paths FILE] [--smooth-loaded] [--first-seed S]
// --save-paths FILE writes every path (after smoothing) to FILE; --load-paths FILE fits those paths instead
// of planning (the worlds are rebuilt from kind and seed for the collision check), so fits can be compared on
// the same paths (with --smooth-loaded they are smoothed by ILQRSmoother first, e.g. raw planner paths);
// --first-seed S starts at world seed S.
// --joins J (default 3): per path and fit, J replanning joins: the trajectory is flown to a time tj (the
// first at a knot, the others mid-span), and a new one is built from the state there (p, v, a) along the rest
// of the path; reported: joins built, refused (by reason), the largest jump in p, v, a at the join, the
// longest duration (an absurd time allocation would show), how often the knot interval was halved. Paths:
// OMPL's RRTstar (path length objective), run for --plan-time s on world seeds 0..N-1 of each kind; with
// --smoothed the pipeline's paths instead: AdaptiveRRTstar, then ILQRSmoother (the pipeline's input).

#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/smoothing/ILQRSmoother.h>
#include <ompl_mav/trajectory/BSplineTrajectory.h>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/Time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/CommandLine.h"
#include "common/Percentile.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using ompl_mav::BSplineTrajectory;
using Vec3 = Eigen::Vector3d;

namespace
{

/** The q-quantile of `v`, 0 for no values (the tables print 0 for an empty column). */
double quantile(const std::vector<double>& v, double q)
{
    return v.empty() ? 0.0 : ompl_mav::cli::percentile(v, q);
}

std::vector<Vec3> positions(const og::PathGeometric& path)
{
    std::vector<Vec3> out;
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
    {
        const double* x = path.getState(i)->as<ob::RealVectorStateSpace::StateType>()->values;
        out.emplace_back(x[0], x[1], x[2]);
    }
    return out;
}

/** Baseline: cubic B-spline, control points every `spacing` m along the polyline, 3 copies at each end,
 *  one global knot interval: the smallest for which every derivative control point meets the limits. */
double globalIntervalDuration(const std::vector<Vec3>& w, double spacing, double vMax, double aMax)
{
    std::vector<Vec3> cp(2, w.front());
    for (std::size_t i = 0; i + 1 < w.size(); ++i)
    {
        const double len = (w[i + 1] - w[i]).norm();
        const int steps = std::max(1, static_cast<int>(std::ceil(len / spacing)));
        for (int j = 0; j < steps; ++j)
            cp.push_back(w[i] + (w[i + 1] - w[i]) * (static_cast<double>(j) / steps));
    }
    for (int c = 0; c < 3; ++c)
        cp.push_back(w.back());
    double v = 0.0, a = 0.0;
    for (std::size_t i = 0; i + 1 < cp.size(); ++i)
        v = std::max(v, (cp[i + 1] - cp[i]).norm());
    for (std::size_t i = 0; i + 2 < cp.size(); ++i)
        a = std::max(a, (cp[i + 2] - 2.0 * cp[i + 1] + cp[i]).norm());
    const double dt = std::max(v / vMax, std::sqrt(a / aMax));
    return static_cast<double>(cp.size() - 3) * dt;
}

struct Variant
{
    std::string name;
    BSplineTrajectory::Options options;
    std::vector<double> ratio, buildMs, buildCpuMs, refinements, maxV, maxA, maxJ;
    unsigned failures{0};
    unsigned joins{0}, joinsBuilt{0}, joinsHalved{0};
    std::map<std::string, unsigned> refusals;
    double jumpP{0.0}, jumpV{0.0}, jumpA{0.0}, longestJoin{0.0};
};

/** Replanning joins on `traj` (fitted to `path`): fly to tj, then build from p, v, a there along the rest of
 *  the path (collision-checked against the path's SpaceInformation). */
void joinTrials(const BSplineTrajectory& traj, const og::PathGeometric& path, Variant& var, unsigned count,
                unsigned seed)
{
    const auto w = positions(path);
    std::mt19937 rng(seed * 7919u + static_cast<unsigned>(var.options.degree) * 31u +
                     (var.options.limitJerk ? 1u : 0u));
    std::uniform_real_distribution<double> fraction(0.1, 0.8);
    const auto knots = traj.knotTimes();
    for (unsigned j = 0; j < count; ++j)
    {
        double tj = fraction(rng) * traj.duration();
        if (j == 0) // at a knot
            tj = knots[std::min(knots.size() - 1,
                                static_cast<std::size_t>(std::lround(tj / traj.knotInterval())))];
        const Vec3 p0 = traj.position(tj), v0 = traj.velocity(tj), a0 = traj.acceleration(tj);
        // The rest of the path: from the waypoint after the segment nearest to p0.
        std::size_t next = 1;
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i + 1 < w.size(); ++i)
        {
            const Vec3 d = w[i + 1] - w[i];
            const double u = std::clamp((p0 - w[i]).dot(d) / std::max(d.squaredNorm(), 1e-12), 0.0, 1.0);
            const double dist = (w[i] + u * d - p0).norm();
            if (dist < best)
            {
                best = dist;
                next = i + 1;
            }
        }
        std::vector<Vec3> rest{p0};
        for (std::size_t i = next; i < w.size(); ++i)
            if ((w[i] - rest.back()).norm() > 0.01)
                rest.push_back(w[i]);
        if (rest.size() < 2)
            continue;
        ++var.joins;
        try
        {
            const BSplineTrajectory second(rest, path.getSpaceInformation(), var.options, v0, a0);
            ++var.joinsBuilt;
            if (second.knotInterval() < traj.knotInterval() - 1e-12)
                ++var.joinsHalved;
            var.jumpP = std::max(var.jumpP, (second.position(0) - p0).norm());
            var.jumpV = std::max(var.jumpV, (second.velocity(0) - v0).norm());
            var.jumpA = std::max(var.jumpA, (second.acceleration(0) - a0).norm());
            var.longestJoin = std::max(var.longestJoin, second.duration());
        }
        catch (const std::exception& e)
        {
            std::string reason = e.what();
            const auto cut = reason.find_first_of("0123456789(");
            ++var.refusals[reason.substr(0, std::min<std::size_t>(cut, 80))];
            std::fprintf(stderr, "join refused (%s, tj %.2f s, |v0| %.2f, |a0| %.2f): %s\n", var.name.c_str(),
                         tj, v0.norm(), a0.norm(), e.what());
        }
    }
}

struct Options
{
    unsigned worlds = 10;
    double planTime = 1.0;
    double resolution = 0.1;
    unsigned repeats = 3;
    bool smoothed = false;
    double tolerance = BSplineTrajectory::Options{}.simplifyTolerance;
    unsigned joins = 3;
    unsigned firstSeed = 0;
    bool smoothLoaded = false;
    std::string savePaths, loadPaths;
};

/** Reads the command line into `o`; an exit status when the program must stop (--help, a bad value). */
std::optional<int> parse(int argc, char** argv, Options& o)
{
    namespace cli = ompl_mav::cli;
    cli::CommandLine commandLine("bench_trajectory",
                                 "usage: bench_trajectory [options]\n"
                                 "BSplineTrajectory fits on planner paths in paper-boxes and "
                                 "forest worlds; prints the tables.\n");
    cli::OptionGroup& w = commandLine.group("Paths");
    cli::addWorlds(w, o.worlds, "world seeds of each kind (default 10)");
    cli::addFirstSeed(w, o.firstSeed, "first world seed (default 0)");
    cli::addResolution(w, o.resolution, "OctoMap resolution (m, default 0.1)");
    cli::addPlanTime(w, o.planTime, cli::kMaxBudget, "planning time per path (s, default 1)");
    w.flag("smoothed", o.smoothed,
           "the pipeline's paths: AdaptiveRRTstar, then ILQRSmoother (default RRTstar)");
    w.text("save-paths", o.savePaths, "write every path (after smoothing) to FILE");
    w.text("load-paths", o.loadPaths, "fit the paths of FILE instead of planning");
    w.flag("smooth-loaded", o.smoothLoaded, "smooth the loaded paths with ILQRSmoother first");
    cli::OptionGroup& f = commandLine.group("Fits");
    f.integer("repeats", o.repeats, 1, 1000, "builds per path and fit, the median timed (default 3)");
    f.number("tolerance", o.tolerance, cli::Range::nonNegative(10.0),
             "waypoint simplification tolerance (m, default 0.05)");
    f.integer("joins", o.joins, 0, 1000, "replanning joins per path and fit (default 3)");
    return commandLine.parseOrExit(argc, argv);
}

using PathCache = std::map<std::pair<std::string, unsigned>, std::vector<Vec3>>;

/** Cached paths: "path KIND SEED N" then N lines "x y z" (an unsolved world has N = 0). */
PathCache loadPaths(const std::string& file)
{
    PathCache cached;
    std::ifstream in(file);
    if (!in)
        throw std::runtime_error("cannot read " + file);
    std::string tag, kind;
    unsigned seed = 0;
    std::size_t count = 0;
    while (in >> tag >> kind >> seed >> count)
    {
        std::vector<Vec3> w(count);
        for (auto& x : w)
            in >> x.x() >> x.y() >> x.z();
        cached[{kind, seed}] = w;
    }
    return cached;
}

std::vector<Variant> makeVariants(double tolerance)
{
    std::vector<Variant> variants(4);
    variants[0].name = "cubic";
    variants[1].name = "quintic";
    variants[1].options.degree = 5;
    variants[2].name = "cubic+jerk";
    variants[2].options.limitJerk = true;
    variants[3].name = "quintic+jerk";
    variants[3].options.limitJerk = true;
    variants[3].options.degree = 5;
    for (auto& var : variants)
        var.options.simplifyTolerance = tolerance;
    return variants;
}

/** The path of world `seed` of `kind`: loaded (--load-paths) or planned (and saved with --save-paths);
 *  false when there is none. */
bool pathOf(const Options& o, const PathCache& cached, const std::string& kind, unsigned seed,
            const ob::SpaceInformationPtr& si, const ompl_mav::World& world, std::ofstream& save,
            og::PathGeometric& path)
{
    if (!o.loadPaths.empty())
    {
        const auto it = cached.find({kind, seed});
        if (it == cached.end() || it->second.size() < 2)
            return false;
        for (const Vec3& x : it->second)
        {
            ob::ScopedState<> s(si);
            for (int a = 0; a < 3; ++a)
                s[a] = x[a];
            path.append(s.get());
        }
        if (o.smoothLoaded)
            ompl_mav::ILQRSmoother(si).smooth(path, ob::timedPlannerTerminationCondition(2.0));
    }
    else
    {
        og::SimpleSetup ss(si);
        ob::ScopedState<> start(si), goal(si);
        for (int a = 0; a < 3; ++a)
        {
            start[a] = world.start[a];
            goal[a] = world.goal[a];
        }
        ss.setStartAndGoalStates(start, goal);
        ss.setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
        if (o.smoothed)
            ss.setPlanner(std::make_shared<ompl_mav::AdaptiveRRTstar>(si));
        else
            ss.setPlanner(std::make_shared<og::RRTstar>(si));
        if (ss.solve(o.planTime) != ob::PlannerStatus::EXACT_SOLUTION)
        {
            if (save.is_open())
                save << "path " << kind << " " << seed << " 0\n";
            return false;
        }
        path = ss.getSolutionPath();
        if (o.smoothed)
            ompl_mav::ILQRSmoother(si).smooth(path, ob::timedPlannerTerminationCondition(2.0));
    }
    if (save.is_open())
    {
        const auto w = positions(path);
        save << "path " << kind << " " << seed << " " << w.size() << "\n";
        for (const Vec3& x : w)
            save << x.x() << " " << x.y() << " " << x.z() << "\n";
        save.flush();
    }
    return true;
}

/** `repeats` builds of `var`'s fit on `path` (the median timed), its joins and sampled bounds. */
void fitVariant(const Options& o, const og::PathGeometric& path, double lowerBound, unsigned seed,
                const std::string& kind, Variant& var)
{
    try
    {
        std::vector<double> times;
        double duration = 0.0;
        unsigned refinements = 0;
        BSplineTrajectory::Bounds sampled{0, 0, 0};
        std::vector<double> cpuTimes;
        for (unsigned r = 0; r < o.repeats; ++r)
        {
            const ompl::time::point t0 = ompl::time::now();
            const std::clock_t c0 = std::clock();
            const BSplineTrajectory traj(path, var.options);
            cpuTimes.push_back(1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
            times.push_back(1e3 * ompl::time::seconds(ompl::time::now() - t0));
            if (r == 0)
                joinTrials(traj, path, var, o.joins, seed);
            duration = traj.duration();
            refinements = traj.refinements();
            if (r == 0)
                for (const auto& s : traj.sample(1000.0))
                {
                    sampled.velocity = std::max(sampled.velocity, s.velocity.norm());
                    sampled.acceleration = std::max(sampled.acceleration, s.acceleration.norm());
                    sampled.jerk = std::max(sampled.jerk, s.jerk.norm());
                }
        }
        var.buildMs.push_back(quantile(times, 0.5));
        var.buildCpuMs.push_back(quantile(cpuTimes, 0.5));
        var.ratio.push_back(duration / lowerBound);
        var.refinements.push_back(refinements);
        var.maxV.push_back(sampled.velocity);
        var.maxA.push_back(sampled.acceleration);
        var.maxJ.push_back(sampled.jerk);
    }
    catch (const std::exception& e)
    {
        ++var.failures;
        std::fprintf(stderr, "%s seed %u %s: %s\n", kind.c_str(), seed, var.name.c_str(), e.what());
    }
}

double maxOf(const std::vector<double>& v)
{
    return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

void printKind(const Options& o, const std::string& kind, const std::vector<Variant>& variants,
               const std::vector<double>& baseline, const std::vector<double>& lengths, unsigned noPath)
{
    std::printf("\n## %s: %zu paths (no RRTstar path in %u worlds), path length median %.2f m\n\n",
                kind.c_str(), lengths.size(), noPath, quantile(lengths, 0.5));
    std::printf("| fit | duration / lower bound: median | p90 | max | build ms: median | p90 | build CPU "
                "ms: median | "
                "refinements: median | max sampled abs v, a, jerk (1 kHz) | failures |\n");
    std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for (const auto& var : variants)
        std::printf("| %s | %.3f | %.3f | %.3f | %.2f | %.2f | %.2f | %.0f | %.3f, %.3f, %.2f | %u |\n",
                    var.name.c_str(), quantile(var.ratio, 0.5), quantile(var.ratio, 0.9), maxOf(var.ratio),
                    quantile(var.buildMs, 0.5), quantile(var.buildMs, 0.9), quantile(var.buildCpuMs, 0.5),
                    quantile(var.refinements, 0.5), maxOf(var.maxV), maxOf(var.maxA), maxOf(var.maxJ),
                    var.failures);
    std::printf(
        "| baseline: one global knot interval, 0.3 m control points | %.3f | %.3f | %.3f | - | - | - | "
        "- | - |\n",
        quantile(baseline, 0.5), quantile(baseline, 0.9), maxOf(baseline));
    if (o.joins == 0)
        return;
    std::printf("\nReplanning joins (%u per path and fit; the first at a knot):\n\n| fit | joins | built | "
                "knot interval halved | max jump p (m), v (m/s), a (m/s^2) at t = 0 | longest duration (s) | "
                "refused (reason: count) |\n| --- | --- | --- | --- | --- | --- | --- |\n",
                o.joins);
    for (const auto& var : variants)
    {
        std::string refused;
        for (const auto& [reason, n] : var.refusals)
            refused += (refused.empty() ? "" : "; ") + reason + ": " + std::to_string(n);
        std::printf("| %s | %u | %u | %u | %.1e, %.1e, %.1e | %.1f | %s |\n", var.name.c_str(), var.joins,
                    var.joinsBuilt, var.joinsHalved, var.jumpP, var.jumpV, var.jumpA, var.longestJoin,
                    refused.empty() ? "-" : refused.c_str());
    }
}

/** Every world of `kind`: its path and every fit of it; prints the kind's tables. */
void benchmarkKind(const Options& o, const PathCache& cached, const std::string& kind, std::ofstream& save)
{
    std::vector<Variant> variants = makeVariants(o.tolerance);
    std::vector<double> baseline, lengths;
    unsigned noPath = 0;
    for (unsigned seed = o.firstSeed; seed < o.firstSeed + o.worlds; ++seed)
    {
        const auto world = ompl_mav::makeWorld(kind, seed, o.resolution, 0.3);
        const auto si = ompl_mav::makeSpaceInformation(world, 0.3);
        og::PathGeometric path(si);
        if (!pathOf(o, cached, kind, seed, si, world, save, path))
        {
            ++noPath;
            continue;
        }
        const double length = path.length();
        lengths.push_back(length);
        const double lb = BSplineTrajectory::restToRestLowerBound(length, 2.0, 3.0);
        baseline.push_back(globalIntervalDuration(positions(path), 0.3, 2.0, 3.0) / lb);
        for (auto& var : variants)
            fitVariant(o, path, lb, seed, kind, var);
    }
    printKind(o, kind, variants, baseline, lengths, noPath);
    std::fflush(stdout);
}
} // namespace

int main(int argc, char** argv)
{
    Options o;
    if (const auto exit = parse(argc, argv, o))
        return *exit;
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(1);
    try
    {
        const PathCache cached = o.loadPaths.empty() ? PathCache{} : loadPaths(o.loadPaths);
        std::ofstream save;
        if (!o.savePaths.empty())
        {
            save.open(o.savePaths);
            if (!save)
                throw std::runtime_error("cannot write " + o.savePaths);
        }
        save.precision(17);
        std::printf(
            "# bench_trajectory: %u worlds per kind, %s %.2f s per path, OctoMap %.2f m, vehicle 0.3 m, "
            "%u builds per path (median), waypoints simplified to %.3f m\n",
            o.worlds, o.smoothed ? "AdaptiveRRTstar + ILQRSmoother" : "RRTstar", o.planTime, o.resolution,
            o.repeats, o.tolerance);
        for (const std::string kind : {"paper-boxes", "forest"})
            benchmarkKind(o, cached, kind, save);
        return 0;
    }
    catch (const std::exception& e)
    {
        std::fprintf(stderr, "bench_trajectory: %s\n", e.what());
        return 1;
    }
}
