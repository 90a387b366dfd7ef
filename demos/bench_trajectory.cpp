// Benchmark of BSplineTrajectory on planner paths in both benchmark worlds (BENCHMARKS.md):
// build time per path, and the duration against the rest-to-rest lower bound of the path's length
// (L / vMax + vMax / aMax), for the cubic, the quintic and the jerk-limited cubic fits. Baseline in the
// same run: the same control points spacing with ONE global knot interval scaled until the derivative
// control points meet the limits (control points every 0.3 m along the path, EGO-Planner's initial fit).
//
//   bench_trajectory [--worlds N] [--plan-time S] [--resolution M] [--repeats R] [--smoothed 1] [--tolerance
//   M]
//                    [--joins J] [--save-paths FILE] [--load-paths FILE] [--seeds-from S]
// --save-paths FILE writes every path (after smoothing) to FILE; --load-paths FILE fits those paths instead
// of planning (the worlds are rebuilt from kind and seed for the collision check), so fits can be compared on
// the same paths (with --smooth-loaded 1 they are smoothed by ILQRSmoother first, e.g. raw planner paths);
// --seeds-from S starts at world seed S.
// --joins J (default 3): per path and fit, J replanning joins: the trajectory is flown to a time tj (the
// first at a knot, the others mid-span), and a new one is built from the state there (p, v, a) along the rest
// of the path; reported: joins built, refused (by reason), the largest jump in p, v, a at the join, the
// longest duration (an absurd time allocation would show), how often the knot interval was halved. Paths:
// OMPL's RRTstar (path length objective), run for --plan-time s on world seeds 0..N-1 of each kind; with
// --smoothed 1 the pipeline's paths instead: AdaptiveRRTstar, then ILQRSmoother (the input).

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
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;
using ompl_mav::BSplineTrajectory;
using Vec3 = Eigen::Vector3d;

namespace
{

double quantile(std::vector<double> v, double q)
{
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    const auto i = static_cast<std::size_t>(pos);
    const double f = pos - static_cast<double>(i);
    return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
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

} // namespace

int main(int argc, char** argv)
{
    unsigned worlds = 10;
    double planTime = 1.0;
    double resolution = 0.1;
    unsigned repeats = 3;
    bool smoothed = false;
    double tolerance = BSplineTrajectory::Options{}.simplifyTolerance;
    unsigned joins = 3;
    unsigned seedsFrom = 0;
    bool smoothLoaded = false;
    std::string savePaths, loadPaths;
    for (int i = 1; i < argc; i += 2)
    {
        const std::string flag = argv[i];
        if (i + 1 >= argc || flag == "--help")
        {
            std::fprintf(
                stderr,
                "usage: %s [--worlds N] [--plan-time S] [--resolution M] [--repeats R] [--smoothed 0|1] "
                "[--tolerance M] [--joins J] [--save-paths FILE] [--load-paths FILE] [--smooth-loaded 0|1] "
                "[--seeds-from S]\n",
                argv[0]);
            return flag == "--help" ? 0 : 2;
        }
        if (flag == "--joins")
            joins = static_cast<unsigned>(std::atoi(argv[i + 1]));
        else if (flag == "--worlds")
            worlds = static_cast<unsigned>(std::atoi(argv[i + 1]));
        else if (flag == "--plan-time")
            planTime = std::atof(argv[i + 1]);
        else if (flag == "--resolution")
            resolution = std::atof(argv[i + 1]);
        else if (flag == "--repeats")
            repeats = static_cast<unsigned>(std::max(1, std::atoi(argv[i + 1])));
        else if (flag == "--smoothed")
            smoothed = std::atoi(argv[i + 1]) != 0;
        else if (flag == "--tolerance")
            tolerance = std::atof(argv[i + 1]);
        else if (flag == "--save-paths")
            savePaths = argv[i + 1];
        else if (flag == "--load-paths")
            loadPaths = argv[i + 1];
        else if (flag == "--smooth-loaded")
            smoothLoaded = std::atoi(argv[i + 1]) != 0;
        else if (flag == "--seeds-from")
            seedsFrom = static_cast<unsigned>(std::atoi(argv[i + 1]));
        else
        {
            std::fprintf(stderr, "unknown flag %s\n", flag.c_str());
            return 2;
        }
    }
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(1);
    // Cached paths: "path KIND SEED N" then N lines "x y z" (an unsolved world has N = 0).
    std::map<std::pair<std::string, unsigned>, std::vector<Vec3>> cached;
    if (!loadPaths.empty())
    {
        std::ifstream in(loadPaths);
        if (!in)
        {
            std::fprintf(stderr, "cannot read %s\n", loadPaths.c_str());
            return 2;
        }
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
    }
    std::ofstream save;
    if (!savePaths.empty())
        save.open(savePaths);
    save.precision(17);
    std::printf("# bench_trajectory: %u worlds per kind, %s %.2f s per path, OctoMap %.2f m, vehicle 0.3 m, "
                "%u builds per path (median), waypoints simplified to %.3f m\n",
                worlds, smoothed ? "AdaptiveRRTstar + ILQRSmoother" : "RRTstar", planTime, resolution,
                repeats, tolerance);
    for (const std::string kind : {"paper-boxes", "forest"})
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
        std::vector<double> baseline, lengths;
        unsigned noPath = 0;
        for (unsigned seed = seedsFrom; seed < seedsFrom + worlds; ++seed)
        {
            const auto world = ompl_mav::makeWorld(kind, seed, resolution, 0.3);
            const auto si = ompl_mav::makeSpaceInformation(world, 0.3);
            og::SimpleSetup ss(si);
            ob::ScopedState<> start(si), goal(si);
            for (int a = 0; a < 3; ++a)
            {
                start[a] = world.start[a];
                goal[a] = world.goal[a];
            }
            og::PathGeometric path(si);
            if (!loadPaths.empty())
            {
                const auto it = cached.find({kind, seed});
                if (it == cached.end() || it->second.size() < 2)
                {
                    ++noPath;
                    continue;
                }
                for (const Vec3& x : it->second)
                {
                    ob::ScopedState<> s(si);
                    for (int a = 0; a < 3; ++a)
                        s[a] = x[a];
                    path.append(s.get());
                }
                if (smoothLoaded)
                    ompl_mav::ILQRSmoother(si).smooth(path, ob::timedPlannerTerminationCondition(2.0));
            }
            else
            {
                ss.setStartAndGoalStates(start, goal);
                ss.setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
                if (smoothed)
                    ss.setPlanner(std::make_shared<ompl_mav::AdaptiveRRTstar>(si));
                else
                    ss.setPlanner(std::make_shared<og::RRTstar>(si));
                if (ss.solve(planTime) != ob::PlannerStatus::EXACT_SOLUTION)
                {
                    ++noPath;
                    if (save.is_open())
                        save << "path " << kind << " " << seed << " 0\n";
                    continue;
                }
                path = ss.getSolutionPath();
                if (smoothed)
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
            const double length = path.length();
            lengths.push_back(length);
            const double lb = BSplineTrajectory::restToRestLowerBound(length, 2.0, 3.0);
            baseline.push_back(globalIntervalDuration(positions(path), 0.3, 2.0, 3.0) / lb);
            for (auto& var : variants)
            {
                try
                {
                    std::vector<double> times;
                    double duration = 0.0;
                    unsigned refinements = 0;
                    BSplineTrajectory::Bounds sampled{0, 0, 0};
                    std::vector<double> cpuTimes;
                    for (unsigned r = 0; r < repeats; ++r)
                    {
                        const ompl::time::point t0 = ompl::time::now();
                        const std::clock_t c0 = std::clock();
                        const BSplineTrajectory traj(path, var.options);
                        cpuTimes.push_back(1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
                        times.push_back(1e3 * ompl::time::seconds(ompl::time::now() - t0));
                        if (r == 0)
                            joinTrials(traj, path, var, joins, seed);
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
                    var.ratio.push_back(duration / lb);
                    var.refinements.push_back(refinements);
                    var.maxV.push_back(sampled.velocity);
                    var.maxA.push_back(sampled.acceleration);
                    var.maxJ.push_back(sampled.jerk);
                }
                catch (const std::exception& e)
                {
                    ++var.failures;
                    std::fprintf(stderr, "%s seed %u %s: %s\n", kind.c_str(), seed, var.name.c_str(),
                                 e.what());
                }
            }
        }
        std::printf("\n## %s: %zu paths (no RRTstar path in %u worlds), path length median %.2f m\n\n",
                    kind.c_str(), lengths.size(), noPath, quantile(lengths, 0.5));
        std::printf("| fit | duration / lower bound: median | p90 | max | build ms: median | p90 | build CPU "
                    "ms: median | "
                    "refinements: median | max sampled abs v, a, jerk (1 kHz) | failures |\n");
        std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
        for (const auto& var : variants)
        {
            const double mv = var.maxV.empty() ? 0.0 : *std::max_element(var.maxV.begin(), var.maxV.end());
            const double ma = var.maxA.empty() ? 0.0 : *std::max_element(var.maxA.begin(), var.maxA.end());
            const double mj = var.maxJ.empty() ? 0.0 : *std::max_element(var.maxJ.begin(), var.maxJ.end());
            std::printf("| %s | %.3f | %.3f | %.3f | %.2f | %.2f | %.2f | %.0f | %.3f, %.3f, %.2f | %u |\n",
                        var.name.c_str(), quantile(var.ratio, 0.5), quantile(var.ratio, 0.9),
                        var.ratio.empty() ? 0.0 : *std::max_element(var.ratio.begin(), var.ratio.end()),
                        quantile(var.buildMs, 0.5), quantile(var.buildMs, 0.9), quantile(var.buildCpuMs, 0.5),
                        quantile(var.refinements, 0.5), mv, ma, mj, var.failures);
        }
        std::printf(
            "| baseline: one global knot interval, 0.3 m control points | %.3f | %.3f | %.3f | - | - | - | "
            "- | - |\n",
            quantile(baseline, 0.5), quantile(baseline, 0.9),
            baseline.empty() ? 0.0 : *std::max_element(baseline.begin(), baseline.end()));
        if (joins > 0)
        {
            std::printf(
                "\nReplanning joins (%u per path and fit; the first at a knot):\n\n| fit | joins | built | "
                "knot interval halved | max jump p (m), v (m/s), a (m/s^2) at t = 0 | longest duration (s) | "
                "refused (reason: count) |\n| --- | --- | --- | --- | --- | --- | --- |\n",
                joins);
            for (const auto& var : variants)
            {
                std::string refused;
                for (const auto& [reason, n] : var.refusals)
                    refused += (refused.empty() ? "" : "; ") + reason + ": " + std::to_string(n);
                std::printf("| %s | %u | %u | %u | %.1e, %.1e, %.1e | %.1f | %s |\n", var.name.c_str(),
                            var.joins, var.joinsBuilt, var.joinsHalved, var.jumpP, var.jumpV, var.jumpA,
                            var.longestJoin, refused.empty() ? "-" : refused.c_str());
            }
        }
        std::fflush(stdout);
    }
    return 0;
}
