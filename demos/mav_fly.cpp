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

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

using namespace ompl_mav;

namespace
{
const char* kUsage = R"(usage: mav_fly [options]
World (default: forest, seed 0, start (-19, 0, 1), goal (19, 0, 1)):
  --world NAME            forest | paper-boxes
  --seed N                world seed (non-negative integer)
  --map FILE.bt           fly in a loaded OctoMap instead (needs --start and --goal)
  --start X Y Z           start position (m)
  --goal X Y Z            goal position (m)
  --radius R              vehicle radius (m, default 0.3)
Flight:
  --vmax V --amax A       trajectory limits (m/s, m/s^2; default 1.5, 2.0)
  --horizon H             planning horizon (m, default 6)
  --planning-time S       MultiRRTstar budget per Gen cycle (s, default 0.03)
  --smoothing-time S      iLQR budget per Gen cycle (s, default 0.03; 0 = off)
  --instances N           MultiRRTstar instances (default 2)
  --time-constant S       vehicle velocity lag (s, default 0.2)
  --max-time S            simulated time limit (s, default 120)
  --map-resolution M      OctoMap resolution of the built map (m, default 0.2)
  --clock C               clock of the planning budgets and latency: thread_cpu (default: each
                          planning thread's CPU time, independent of other load) or wall
Faults:
  --dropout-length S      sensor drop-out length (s)
  --dropout-period S      one drop-out every S seconds
  --odom-noise M          odometry position noise, std dev (m)
  --odom-velocity-noise V odometry velocity noise, std dev (m/s)
Output:
  --json FILE             JSON summary (default: printed to stdout)
  --csv FILE              CSV of the flown trajectory
  --svg FILE              SVG picture of the flight
  --quiet                 no live status line
  --verbose               OMPL's informational messages
)";

struct Args
{
    std::vector<std::string> v;
    std::size_t i{1};
};

double number(const std::string& option, const std::string& text)
{
    std::size_t used = 0;
    double value = 0.0;
    try
    {
        value = std::stod(text, &used);
    }
    catch (const std::exception&)
    {
        used = 0;
    }
    if (used != text.size() || text.empty() || !std::isfinite(value))
        throw std::invalid_argument("option " + option + " expects a number, got '" + text + "'");
    return value;
}

std::vector<double> numbers(Args& a, const std::string& option, std::size_t count)
{
    std::vector<double> out;
    for (std::size_t k = 0; k < count; ++k)
    {
        if (a.i >= a.v.size())
            throw std::invalid_argument("option " + option + " expects " + std::to_string(count) + " number" +
                                        (count > 1 ? "s" : "") + ", got " + std::to_string(k));
        out.push_back(number(option, a.v[a.i++]));
    }
    return out;
}

std::string text(Args& a, const std::string& option)
{
    if (a.i >= a.v.size())
        throw std::invalid_argument("option " + option + " expects a value");
    return a.v[a.i++];
}

double positive(Args& a, const std::string& option, bool allowZero = false)
{
    const double v = numbers(a, option, 1)[0];
    if (v < 0.0 || (!allowZero && v == 0.0))
        throw std::invalid_argument("option " + option + " must be " + (allowZero ? ">= 0" : "> 0") +
                                    ", got " + a.v[a.i - 1]);
    return v;
}
} // namespace

int main(int argc, char** argv)
{
    World world;
    FlightSettings settings = demoFlightSettings();
    std::string jsonFile, csvFile, svgFile, mapFile, worldName = "forest";
    std::uint64_t seed = 0;
    bool haveStart = false, haveGoal = false, quiet = false, verbose = false;
    double mapResolution = settings.mapper.resolution;
    try
    {
        Args a{std::vector<std::string>(argv, argv + argc)};
        while (a.i < a.v.size())
        {
            const std::string o = a.v[a.i++];
            if (o == "--help" || o == "-h")
            {
                std::cout << kUsage;
                return 0;
            }
            else if (o == "--world")
                worldName = text(a, o);
            else if (o == "--seed")
            {
                const std::string s = text(a, o);
                if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 18)
                    throw std::invalid_argument("option --seed expects a non-negative integer, got '" + s +
                                                "'");
                seed = std::stoull(s);
            }
            else if (o == "--map")
                mapFile = text(a, o);
            else if (o == "--start")
            {
                const auto v = numbers(a, o, 3);
                settings.start = {v[0], v[1], v[2]};
                haveStart = true;
            }
            else if (o == "--goal")
            {
                const auto v = numbers(a, o, 3);
                settings.goal = {v[0], v[1], v[2]};
                haveGoal = true;
            }
            else if (o == "--radius")
                settings.robotRadius = positive(a, o);
            else if (o == "--vmax")
                settings.replanner.trajectory.vMax = positive(a, o);
            else if (o == "--amax")
                settings.replanner.trajectory.aMax = positive(a, o);
            else if (o == "--horizon")
                settings.replanner.target.horizon = positive(a, o);
            else if (o == "--planning-time")
                settings.replanner.gen.planningTime = positive(a, o);
            else if (o == "--smoothing-time")
                settings.replanner.gen.smoothingTime = positive(a, o, true);
            else if (o == "--instances")
                settings.replanner.gen.instances = static_cast<unsigned>(positive(a, o));
            else if (o == "--time-constant")
                settings.timeConstant = positive(a, o);
            else if (o == "--max-time")
                settings.maxFlightTime = positive(a, o);
            else if (o == "--clock")
            {
                const std::string c = text(a, o);
                try
                {
                    settings.replanner.clock = latencyClockFromString(c);
                }
                catch (const std::exception& e)
                {
                    throw std::invalid_argument("option --clock: " + std::string(e.what()));
                }
            }
            else if (o == "--map-resolution")
                mapResolution = positive(a, o);
            else if (o == "--dropout-length")
                settings.faults.dropoutLength = positive(a, o, true);
            else if (o == "--dropout-period")
                settings.faults.dropoutPeriod = positive(a, o, true);
            else if (o == "--odom-noise")
                settings.faults.odometryPositionNoise = positive(a, o, true);
            else if (o == "--odom-velocity-noise")
                settings.faults.odometryVelocityNoise = positive(a, o, true);
            else if (o == "--json")
                jsonFile = text(a, o);
            else if (o == "--csv")
                csvFile = text(a, o);
            else if (o == "--svg")
                svgFile = text(a, o);
            else if (o == "--quiet")
                quiet = true;
            else if (o == "--verbose")
                verbose = true;
            else
                throw std::invalid_argument("unknown option '" + o + "' (see --help)");
        }
        if ((settings.faults.dropoutLength > 0.0) != (settings.faults.dropoutPeriod > 0.0))
            throw std::invalid_argument(
                "options --dropout-length and --dropout-period must be given together");
        ompl::msg::setLogLevel(verbose ? ompl::msg::LOG_INFO : ompl::msg::LOG_NONE);

        if (!mapFile.empty())
        {
            if (!haveStart || !haveGoal)
                throw std::invalid_argument("option --map needs --start X Y Z and --goal X Y Z");
            world.name = mapFile;
            world.tree = loadOctoMap(mapFile);
            double x0, y0, z0, x1, y1, z1;
            world.tree->getMetricMin(x0, y0, z0);
            world.tree->getMetricMax(x1, y1, z1);
            world.lower = {x0, y0, z0};
            world.upper = {x1, y1, z1};
            world.start = settings.start;
            world.goal = settings.goal;
            settings.mapper.resolution = world.tree->getResolution();
        }
        else
        {
            if (worldName != "forest" && worldName != "paper-boxes")
                throw std::invalid_argument("option --world expects forest or paper-boxes, got '" +
                                            worldName + "'");
            world = makeWorld(worldName, seed, 0.1, settings.robotRadius);
            if (!haveStart)
                settings.start = world.start;
            if (!haveGoal)
                settings.goal = world.goal;
            settings.mapper.resolution = mapResolution;
        }
        settings.seed = static_cast<std::uint32_t>(seed);
        ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed + 1));

        FlightSimulation sim(world, settings);
        const bool live = !quiet && isatty(STDOUT_FILENO);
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

        char extra[512];
        std::snprintf(extra, sizeof extra,
                      "\"world\": \"%s\", \"seed\": %llu, \"start\": [%g, %g, %g], \"goal\": [%g, %g, %g], ",
                      world.name.c_str(), static_cast<unsigned long long>(seed), settings.start.x(),
                      settings.start.y(), settings.start.z(), settings.goal.x(), settings.goal.y(),
                      settings.goal.z());
        const std::string json = flightSummaryJson(result, extra);
        if (jsonFile.empty())
            std::cout << json << '\n';
        else
        {
            std::ofstream out(jsonFile);
            if (!(out << json << '\n'))
                throw std::runtime_error("cannot write the JSON summary to '" + jsonFile + "'");
        }
        if (!csvFile.empty())
        {
            std::ofstream out(csvFile);
            writeFlightCsv(result, out);
            if (!out)
                throw std::runtime_error("cannot write the CSV to '" + csvFile + "'");
        }
        if (!svgFile.empty())
        {
            SvgWriter svg(world);
            svg.setTitle(world.name + " seed " + std::to_string(seed) +
                         (result.reached ? ": reached" : ": not reached"));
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
            svg.addPoint(settings.start, "#2ca02c", 5.0, "start");
            svg.addPoint(settings.goal, "#ff7f0e", 5.0, "goal");
            svg.write(svgFile);
        }
        if (!quiet)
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
        return 2;
    }
}
