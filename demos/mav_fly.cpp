// mav_fly: the closed-loop flight of the paper's system (Fig. 2) in a `forest` (or `paper-boxes`) world or a
// .bt map: depth camera -> OctoMap -> Replanner (Wait/Gen/Exec) -> PD regulator -> vehicle. Writes a JSON
// summary, a CSV of the flown trajectory and an SVG of the flight. Run with --help for the options.
#include <ompl_mav/environment/OctoMapIO.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/replanning/FlightSimulation.h>
#include <ompl_mav/visualization/SvgWriter.h>

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <octomap/OcTree.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/CommandLine.h"

using namespace ompl_mav;

namespace
{
struct Options
{
    cli::WorldOptions world;
    FlightSettings settings = demoFlightSettings();
    double mapResolution = 0.0; ///< 0: flightMapResolution() of the world
    std::string clock = "thread_cpu";
    std::string jsonFile, csvFile, svgFile;
    bool quiet = false, verbose = false;
};

void addFlightOptions(cli::CommandLine& commandLine, Options& o)
{
    FlightSettings& s = o.settings;
    cli::OptionGroup& g = commandLine.group("Flight");
    g.number("vmax", s.replanner.trajectory.vMax, cli::Range::positive(20.0),
             "trajectory speed limit (m/s, default 1.5)");
    g.number("amax", s.replanner.trajectory.aMax, cli::Range::positive(50.0),
             "trajectory acceleration limit (m/s^2, default 2)");
    g.number("horizon", s.replanner.target.horizon, cli::Range::positive(100.0),
             "planning horizon (m, default 6)");
    cli::addPlanTime(g, s.replanner.gen.planningTime, 10.0,
                     "MultiRRTstar budget per Gen cycle (s, default 0.03)");
    cli::addSmoothTime(g, s.replanner.gen.smoothingTime, 10.0,
                       "iLQR budget per Gen cycle (s, default 0.03; 0 = off)");
    cli::addInstances(g, s.replanner.gen.instances, "MultiRRTstar instances (default 2)");
    g.integer("convergence", s.replanner.gen.convergenceIterations, 0, 1000000,
              "end a cycle's planning once the best cost fell by less than 1 % over N iterations (0: the "
              "whole budget; default 300)");
    g.number("time-constant", s.timeConstant, cli::Range::positive(10.0),
             "vehicle velocity lag (s, default 0.2)");
    g.number("max-time", s.maxFlightTime, cli::Range::positive(cli::kMaxBudget),
             "simulated time limit (s, default 120)");
    g.number("map-resolution", o.mapResolution, cli::Range::closed(0.02, 1.0),
             "OctoMap resolution of the built map (m, default 0.1 for office and storeys, 0.2 otherwise; a "
             "--map file's own resolution)");
    cli::addClock(
        g, o.clock,
        "clock of the planning budgets and latency: thread_cpu (default: each planning thread's CPU "
        "time, independent of other load), wall, or deterministic (iteration budgets and a modelled "
        "latency: the same flight on any machine)");
}

void addFaultAndOutputOptions(cli::CommandLine& commandLine, Options& o)
{
    FlightFaults& f = o.settings.faults;
    commandLine.group("Faults")
        .number("dropout-length", f.dropoutLength, cli::Range::nonNegative(cli::kMaxBudget),
                "sensor drop-out length (s; with --dropout-period)")
        .number("dropout-period", f.dropoutPeriod, cli::Range::nonNegative(cli::kMaxBudget),
                "time between drop-out starts (s)")
        .number("odom-noise", f.odometryPositionNoise, cli::Range::nonNegative(10.0),
                "odometry position noise, std dev (m)")
        .number("odom-velocity-noise", f.odometryVelocityNoise, cli::Range::nonNegative(10.0),
                "odometry velocity noise, std dev (m/s)");
    commandLine.group("Output")
        .text("json", o.jsonFile, "JSON summary (default: printed to stdout)")
        .text("csv", o.csvFile, "CSV of the flown trajectory")
        .text("svg", o.svgFile, "SVG picture of the flight")
        .flag("quiet", o.quiet, "no live status line")
        .flag("verbose", o.verbose, "OMPL's informational messages");
    commandLine.check(
        [&f]
        {
            if ((f.dropoutLength > 0.0) != (f.dropoutPeriod > 0.0))
                throw cli::UsageError(
                    "options '--dropout-length' and '--dropout-period' must be given together");
        });
}

/** Reads the command line into `o`; an exit status when the program must stop (--help, a bad value). */
std::optional<int> parse(int argc, char** argv, Options& o)
{
    cli::CommandLine commandLine("mav_fly",
                                 "usage: mav_fly [options]\n"
                                 "Flies the closed loop in a generated world or a .bt map (default: "
                                 "forest, seed 0, start (-19, 0, 1), goal (19, 0, 1)).\n");
    o.world.world = "forest";
    o.world.radius = o.settings.robotRadius;
    cli::addWorldOptions(commandLine, o.world, {"forest", "paper-boxes", "office", "storeys"}, false);
    addFlightOptions(commandLine, o);
    addFaultAndOutputOptions(commandLine, o);
    const auto exit = commandLine.parseOrExit(argc, argv);
    o.settings.robotRadius = o.world.radius;
    o.settings.replanner.clock = latencyClockFromString(o.clock);
    return exit;
}

/** The world to fly in, and the flight's start, goal, map resolution and seed from the options. */
World prepare(Options& o)
{
    FlightSettings& settings = o.settings;
    World world = cli::loadWorld(o.world, 0.1);
    settings.start = world.start;
    settings.goal = world.goal;
    settings.mapper.resolution = !o.world.map.empty()    ? world.tree->getResolution()
                                 : o.mapResolution > 0.0 ? o.mapResolution
                                                         : flightMapResolution(world);
    settings.seed = static_cast<std::uint32_t>(o.world.seed);
    return world;
}

void writePicture(const Options& o, const World& world, const FlightResult& result)
{
    SvgWriter svg(world);
    // a loaded map has no seed: its file names it
    svg.setTitle((o.world.map.empty() ? world.name + " seed " + std::to_string(o.world.seed) : o.world.map) +
                 (result.reached ? ": reached" : ": not reached"));
    // Indoor worlds and loaded maps: the top view shows the obstacles at the heights flown (0.3 m beyond
    // the flown path's lowest and highest points), so floors and ceilings do not hide the storey.
    if (world.name == "office" || world.name == "storeys" || !o.world.map.empty())
    {
        double zMin = o.settings.start.z(), zMax = zMin;
        for (const auto& s : result.samples)
        {
            zMin = std::min(zMin, s.position.z());
            zMax = std::max(zMax, s.position.z());
        }
        svg.setTopBand(zMin - 0.3, zMax + 0.3);
    }
    if (world.boxes.empty() && world.cylinders.empty())
        svg.addVoxels(*world.tree);
    bool first = true;
    for (const auto& planned : result.planned)
    {
        svg.addPolyline(planned, "#1f77b4", 1.0, first ? "planned trajectories" : "", 0.45);
        first = false;
    }
    std::vector<Eigen::Vector3d> flown;
    for (const auto& s : result.samples)
        flown.push_back(s.position);
    svg.addPolyline(flown, "#d62728", 2.0, "flown");
    svg.addPoint(o.settings.start, "#2ca02c", 5.0, "start");
    svg.addPoint(o.settings.goal, "#ff7f0e", 5.0, "goal");
    svg.write(o.svgFile);
}

void writeOutputs(const Options& o, const World& world, const FlightResult& result)
{
    const FlightSettings& settings = o.settings;
    char extra[512];
    std::snprintf(extra, sizeof extra,
                  "\"world\": \"%s\", \"seed\": %llu, \"start\": [%g, %g, %g], \"goal\": [%g, %g, %g], ",
                  world.name.c_str(), static_cast<unsigned long long>(o.world.seed), settings.start.x(),
                  settings.start.y(), settings.start.z(), settings.goal.x(), settings.goal.y(),
                  settings.goal.z());
    const std::string json = flightSummaryJson(result, extra);
    if (o.jsonFile.empty())
        std::cout << json << '\n';
    else
    {
        std::ofstream out(o.jsonFile);
        if (!(out << json << '\n'))
            throw std::runtime_error("cannot write the JSON summary to '" + o.jsonFile + "'");
    }
    if (!o.csvFile.empty())
    {
        std::ofstream out(o.csvFile);
        writeFlightCsv(result, out);
        if (!out)
            throw std::runtime_error("cannot write the CSV to '" + o.csvFile + "'");
    }
    if (!o.svgFile.empty())
        writePicture(o, world, result);
}

/** The flight, with a live status line on a terminal unless --quiet. */
FlightResult fly(const Options& o, const World& world)
{
    FlightSimulation sim(world, o.settings);
    const bool live = !o.quiet && isatty(STDOUT_FILENO);
    std::function<void(const FlightStatus&)> status;
    if (live)
        status = [](const FlightStatus& s)
        {
            std::printf("\r t %6.2f s  %-4s  at (%6.2f, %6.2f, %5.2f)  %5.1f m to goal  plans %3u  min "
                        "clearance %5.2f m ",
                        s.time, toString(s.state), s.position.x(), s.position.y(), s.position.z(),
                        s.distanceToGoal, s.plans, s.minClearance);
            std::fflush(stdout);
        };
    const FlightResult result = sim.run(status);
    if (live)
        std::printf("\n");
    return result;
}
} // namespace

int main(int argc, char** argv)
{
    Options o;
    if (const auto exit = parse(argc, argv, o))
        return *exit;
    try
    {
        ompl::msg::setLogLevel(o.verbose ? ompl::msg::LOG_INFO : ompl::msg::LOG_NONE);
        const World world = prepare(o);
        ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(o.world.seed + 1));
        const FlightResult result = fly(o, world);
        writeOutputs(o, world, result);
        if (!o.quiet)
            std::fprintf(
                stderr,
                "%s: %s, %u collisions, min clearance %.2f m, %.1f s, %.1f m, %u replans (%.1f s wall)\n",
                world.name.c_str(), result.reached ? "reached" : ("NOT reached: " + result.failure).c_str(),
                result.collisions, result.minClearance, result.flightTime, result.pathLength, result.replans,
                result.wallTime);
        return result.reached && result.collisions == 0 ? 0 : 1;
    }
    catch (const std::exception& e)
    {
        std::fprintf(stderr, "mav_fly: %s\n", e.what());
        return 1;
    }
}
