// bench_flight: closed-loop flights of the whole system (mav_fly's pipeline) over `forest` worlds (or
// `office`, `storeys` with --world), nominal and with sensor drop-outs, reporting success, collisions against
// the true shapes, minimum clearance, replans and the planning-cycle time (map update + plan + smooth +
// trajectory) p50/p95 pooled over all Gen cycles; for the indoor worlds also the flown path's length over the
// shortest path in the true map (GridAStar at 0.1 m for the same sphere), over the flights that reached.
//   bench_flight [--world forest|office|storeys] [--worlds N] [--first-seed K] [--budget SECONDS] [--csv
//   FILE]
//                [--clock thread_cpu|wall] [--conditions both|nominal|dropouts] [--json-dir DIR] [--json-all]
//                [--vmax X] [--amax X] [--forest-density X] [--convergence N] [--hover-without-odometry]
// Indoor worlds are mapped at 0.1 m (flightMapResolution) and flown for at most 180 s, forest for 120 s.
// --json-dir: write mav_fly's JSON summary (transitions and their reasons) of every flight that failed or
// collided to DIR/<world>_<nominal|dropouts>_seed<N>.json, to diagnose it without flying it again; --json-all
// writes every flight's.
// --clock: the clock of the planning budgets and of the planning latency the simulation charges
// (default thread_cpu, the CPU-time latency model; see LatencyClock.h).
// Seeds are flown in order, each nominal then with 0.5 s drop-outs every 5 s, until N seeds or the wall-clock
// budget is used up; the report says how many were flown.
// --shard K/N flies only the K-th of N consecutive blocks of the seeds (seed i of the W requested is in
// shard floor(i * N / W)), each flight seeded as in the whole run; with --csv each shard writes its rows, and
//   bench_flight --merge A.csv B.csv ...
// prints the table of their flights (the figures of the whole run's table from the same flights; its wall
// figure is the flights' summed wall time), naming the seeds missing from --worlds/--first-seed.
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/GridAStar.h>
#include <ompl_mav/replanning/FlightSimulation.h>

#include <ompl/base/ScopedState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/geometric/PathGeometric.h>

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/CommandLine.h"

using namespace ompl_mav;

namespace
{
struct Condition
{
    const char* name{""};
    FlightFaults faults{};
    unsigned flights{0}, reached{0}, collisions{0}, collidingFlights{0};
    double minClearance{1e9};
    std::vector<double> cycles, cyclesWall, flightTimes, replans, wall;
    std::vector<double> pathRatios; ///< flown / shortest path length, reached indoor flights
    std::vector<double> averageSpeeds, peakSpeeds, holdTimes, brakingTimes; ///< of the flights that reached
};

struct Options
{
    unsigned worlds = 100, first = 0;
    double budget = 1500.0;
    double vMax = 1.5, aMax = 2.0, forestDensity = kForestDensity;      ///< demoFlightSettings()' limits
    unsigned convergence = GenPipelineSettings{}.convergenceIterations; ///< --convergence
    std::string world = "forest", csvFile, conditions = "both", jsonDir, clock = "thread_cpu", shard;
    bool jsonAll = false, merge = false, seedsGiven = false, hoverBlind = false;
    std::vector<std::string> mergeFiles;
    unsigned shardIndex = 0, shardCount = 1;
};

/** Reads "K/N" (0 <= K < N) into o; false when it is not that. */
bool parseShard(const std::string& text, Options& o)
{
    unsigned k = 0, n = 0;
    char rest = 0;
    if (text.empty() || text[0] == '-' || std::sscanf(text.c_str(), "%u/%u%c", &k, &n, &rest) != 2 || n < 1 ||
        k >= n)
        return false;
    o.shardIndex = k;
    o.shardCount = n;
    return true;
}

/** The shard of seed number i (0-based) of `worlds`: consecutive blocks whose sizes differ by at most one. */
unsigned shardOf(unsigned i, unsigned worlds, unsigned count)
{
    return static_cast<unsigned>(static_cast<unsigned long long>(i) * count / worlds);
}

/** Reads the command line into `o`; an exit status when the program must stop (--help, a bad value). */
std::optional<int> parse(int argc, char** argv, Options& o)
{
    cli::CommandLine commandLine("bench_flight",
                                 "usage: bench_flight [options]\n"
                                 "Closed-loop flights over generated worlds, nominal and with "
                                 "sensor drop-outs; prints the table.\n");
    cli::OptionGroup& g = commandLine.group("Flights");
    g.choice("world", o.world, {"forest", "office", "storeys"},
             "the worlds to fly: forest (default), office or storeys");
    cli::addWorlds(g, o.worlds, "world seeds to fly (default 100)");
    cli::addFirstSeed(g, o.first, "first world seed (default 0)");
    g.number("budget", o.budget, cli::Range::nonNegative(1e6),
             "wall-clock budget (s, default 1500): no new seed is started after it");
    g.choice("conditions", o.conditions, {"both", "nominal", "dropouts"},
             "which flights: both (default), nominal or dropouts (0.5 s every 5 s)");
    cli::addClock(
        g, o.clock,
        "clock of the planning budgets and latency: thread_cpu (default, the CPU-time latency model), "
        "wall or deterministic (iteration budgets, modelled latency)");
    g.number("vmax", o.vMax, cli::Range::positive(20.0), "trajectory speed limit (m/s, default 1.5)");
    g.number("amax", o.aMax, cli::Range::positive(50.0), "trajectory acceleration limit (m/s^2, default 2)");
    cli::addForestDensity(g, o.forestDensity);
    g.integer("convergence", o.convergence, 0, 1000000,
              "end a cycle's planning once the best cost fell by less than 1 % over N iterations (0: the "
              "whole budget; default 300)");
    g.flag("hover-without-odometry", o.hoverBlind,
           "in a drop-out, hover and hold straight ahead instead of flying and braking along the plan");
    g.text("shard", o.shard, "fly only shard K of N of the seeds (same flights as the whole run)", "K/N");
    commandLine.group("Output")
        .text("csv", o.csvFile, "one row per flight")
        .flag("merge", o.merge, "print the table of the flights in the CSV files given (the shards' --csv)")
        .text("json-dir", o.jsonDir, "mav_fly's JSON summary of every failed or colliding flight", "DIR")
        .flag("json-all", o.jsonAll, "with --json-dir: every flight's JSON");
    commandLine.positional("csv-files", o.mergeFiles, 1000000, "with --merge: the shards' CSV files");
    commandLine.check(
        [&]
        {
            if (!o.shard.empty() && !parseShard(o.shard, o))
                throw cli::UsageError("option '--shard' expects K/N with 0 <= K < N, got '" + o.shard + "'");
            if (o.merge && o.mergeFiles.empty())
                throw cli::UsageError("'--merge' needs the CSV files to merge");
            if (!o.merge && !o.mergeFiles.empty())
                throw cli::UsageError("unexpected value '" + o.mergeFiles.front() +
                                      "' (no option takes it; flags take no value)");
        });
    const std::optional<int> exit = commandLine.parseOrExit(argc, argv);
    for (int i = 1; i < argc; ++i)
        o.seedsGiven = o.seedsGiven || std::string(argv[i]).rfind("--worlds", 0) == 0;
    return exit;
}

/** The --json-dir, created, and the --csv with its header; false (after saying why) if either fails. */
bool openOutputs(const Options& o, std::ofstream& csv)
{
    if (!o.jsonDir.empty())
    {
        // A directory that does not exist would lose the failed flights' JSON at the end of a long run.
        std::error_code error;
        std::filesystem::create_directories(o.jsonDir, error);
        if (error || !std::filesystem::is_directory(o.jsonDir))
        {
            std::fprintf(stderr, "bench_flight: cannot create the --json-dir '%s'\n", o.jsonDir.c_str());
            return false;
        }
    }
    if (!o.csvFile.empty())
    {
        csv.open(o.csvFile);
        if (!csv)
        {
            std::fprintf(stderr, "bench_flight: cannot write '%s'\n", o.csvFile.c_str());
            return false;
        }
        csv.precision(17); // the merge of shards' rows reproduces the table's figures exactly
        csv << "condition,seed,reached,collisions,min_clearance,flight_time,path_length,replans,gen_cycles,"
               "cycle_p50_ms,cycle_p95_ms,wall_s,failure,clock,cycles_s,cycles_wall_s,shortest_path,"
               "average_speed,peak_speed,hold_time,braking_time\n";
    }
    return true;
}

/** The length (m) of the shortest path from the world's start to its goal in its true map for a sphere of
 *  `radius` (GridAStar on the map's 0.1 m voxels, octile heuristic, 60 s at most); 0 when none was found. */
double shortestPath(const World& world, double radius)
{
    const auto si = makeSpaceInformation(world, radius, 0.05, CollisionBackend::DistanceField);
    ompl::base::ProblemDefinitionPtr pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
    ompl::base::ScopedState<> start(si), goal(si);
    for (int i = 0; i < 3; ++i)
    {
        start[i] = world.start[i];
        goal[i] = world.goal[i];
    }
    pdef->setStartAndGoalStates(start, goal);
    pdef->setOptimizationObjective(std::make_shared<ompl::base::PathLengthOptimizationObjective>(si));
    GridAStar astar(si);
    astar.params().setParam("heuristic", "octile");
    astar.setProblemDefinition(pdef);
    astar.setup();
    if (astar.solve(ompl::base::timedPlannerTerminationCondition(60.0)) !=
        ompl::base::PlannerStatus::EXACT_SOLUTION)
        return 0.0;
    return pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>()->length();
}

/** One flight of `world` (seed `seed`) under condition `c`: counted into `c`, reported, written out.
 *  `shortest`: the shortest path's length (m; 0 when not measured). */
void fly(const Options& o, const World& world, unsigned seed, double shortest, Condition& c,
         std::ofstream& csv)
{
    FlightSettings settings = demoFlightSettings();
    settings.mapper.resolution = flightMapResolution(world);
    settings.maxFlightTime = o.world == "forest" ? settings.maxFlightTime : 180.0;
    settings.replanner.clock = latencyClockFromString(o.clock);
    settings.replanner.trajectory.vMax = o.vMax;
    settings.replanner.trajectory.aMax = o.aMax;
    settings.replanner.gen.convergenceIterations = o.convergence;
    settings.feedForwardWithoutOdometry = !o.hoverBlind;
    settings.replanner.brakeAlongTrajectory = !o.hoverBlind;
    settings.start = world.start;
    settings.goal = world.goal;
    settings.seed = seed;
    settings.faults = c.faults;
    ompl::RNG::setSeed(seed + 1);
    FlightSimulation sim(world, settings);
    const FlightResult r = sim.run();
    ++c.flights;
    c.reached += r.reached ? 1 : 0;
    c.collisions += r.collisions;
    c.collidingFlights += r.collisions > 0 ? 1 : 0;
    c.minClearance = std::min(c.minClearance, r.minClearance);
    std::vector<double> mine;
    for (const auto& g : r.cycles)
    {
        c.cycles.push_back(g.total);
        c.cyclesWall.push_back(g.wall);
        mine.push_back(g.total);
    }
    c.flightTimes.push_back(r.flightTime);
    c.replans.push_back(r.replans);
    c.wall.push_back(r.wallTime);
    if (r.reached && shortest > 0.0)
        c.pathRatios.push_back(r.pathLength / shortest);
    const double averageSpeed = r.flightTime > 0.0 ? r.pathLength / r.flightTime : 0.0;
    if (r.reached)
    {
        c.averageSpeeds.push_back(averageSpeed);
        c.peakSpeeds.push_back(r.peakSpeed);
        c.holdTimes.push_back(r.holdTime);
        c.brakingTimes.push_back(r.brakingTime);
    }
    const DurationStatistics st = DurationStatistics::of(mine);
    std::fprintf(stderr,
                 "%-22s seed %3u: %s, %u collisions, clearance %.2f m, %.1f s, %u replans, cycle p95 "
                 "%.1f ms (%.1f s wall)%s%s\n",
                 c.name, seed, r.reached ? "reached" : "FAILED", r.collisions, r.minClearance, r.flightTime,
                 r.replans, 1e3 * st.p95, r.wallTime, r.reached ? "" : ": ", r.failure.c_str());
    if (!o.jsonDir.empty() && (o.jsonAll || !r.reached || r.collisions > 0))
    {
        const std::string file = o.jsonDir + "/" + o.world + "_" +
                                 (c.faults.dropoutLength > 0.0 ? "dropouts" : "nominal") + "_seed" +
                                 std::to_string(seed) + ".json";
        std::ofstream j(file);
        if (!j)
            std::fprintf(stderr, "bench_flight: cannot write '%s'\n", file.c_str());
        j << flightSummaryJson(r, "\"seed\": " + std::to_string(seed) + ", ") << '\n';
    }
    if (csv)
        csv << '"' << c.name << "\"," << seed << ',' << (r.reached ? 1 : 0) << ',' << r.collisions << ','
            << r.minClearance << ',' << r.flightTime << ',' << r.pathLength << ',' << r.replans << ','
            << r.cycles.size() << ',' << 1e3 * st.p50 << ',' << 1e3 * st.p95 << ',' << r.wallTime << ",\""
            << r.failure << "\"," << o.clock << ',';
    if (csv)
    {
        for (const auto& g : r.cycles)
            csv << g.total << ' ';
        csv << ',';
        for (const auto& g : r.cycles)
            csv << g.wall << ' ';
        csv << ',' << shortest << ',' << averageSpeed << ',' << r.peakSpeed << ',' << r.holdTime << ','
            << r.brakingTime << '\n'
            << std::flush;
    }
}

double minimum(const std::vector<double>& values)
{
    return values.empty() ? 0.0 : *std::min_element(values.begin(), values.end());
}

void printTable(const Options& o, const Condition (&conditions)[2], unsigned firstFlown, unsigned flown,
                double wall)
{
    std::printf("%s flights, seeds %u-%u (%u of %u requested, %.0f s wall), planning budgets and latency "
                "on the %s clock\n\n",
                o.world.c_str(), firstFlown, firstFlown + flown - 1, flown, o.worlds, wall,
                toString(latencyClockFromString(o.clock)));
    std::printf(
        "| condition | flights | success | collisions (flights) | min clearance (m) | median flight time (s) "
        "| median replans | planning cycle p50 (ms) | p95 (ms) | max (ms) | wall p95 (ms) | path / shortest "
        "median, max | average speed median, min (m/s) | peak speed max (m/s) | hold / braking time median "
        "(s) |\n");
    std::printf(
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for (const Condition& c : conditions)
    {
        if (c.flights == 0)
            continue;
        const DurationStatistics cyc = DurationStatistics::of(c.cycles);
        const DurationStatistics cycWall = DurationStatistics::of(c.cyclesWall);
        const DurationStatistics ft = DurationStatistics::of(c.flightTimes);
        const DurationStatistics rp = DurationStatistics::of(c.replans);
        const DurationStatistics ratio = DurationStatistics::of(c.pathRatios);
        char ratios[64] = "-", speeds[128] = "- | - | -";
        if (ratio.count > 0)
            std::snprintf(ratios, sizeof ratios, "%.2f, %.2f", ratio.p50, ratio.max);
        if (!c.averageSpeeds.empty())
            std::snprintf(speeds, sizeof speeds, "%.2f, %.2f | %.2f | %.1f / %.1f",
                          DurationStatistics::of(c.averageSpeeds).p50, minimum(c.averageSpeeds),
                          DurationStatistics::of(c.peakSpeeds).max, DurationStatistics::of(c.holdTimes).p50,
                          DurationStatistics::of(c.brakingTimes).p50);
        std::printf(
            "| %s | %u | %.1f %% | %u (%u) | %.3f | %.1f | %.0f | %.1f | %.1f | %.1f | %.1f | %s | %s |\n",
            c.name, c.flights, c.flights ? 100.0 * c.reached / c.flights : 0.0, c.collisions,
            c.collidingFlights, c.minClearance, ft.p50, rp.p50, 1e3 * cyc.p50, 1e3 * cyc.p95, 1e3 * cyc.max,
            1e3 * cycWall.p95, ratios, speeds);
    }
}
/** The fields of a CSV row as bench_flight writes it (text fields in double quotes, no quotes inside). */
std::vector<std::string> csvFields(const std::string& line)
{
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (const char c : line)
    {
        if (c == '"')
            quoted = !quoted;
        else if (c == ',' && !quoted)
            fields.emplace_back();
        else
            fields.back() += c;
    }
    return fields;
}

std::vector<double> numbers(const std::string& text)
{
    std::vector<double> out;
    std::istringstream in(text);
    for (double x; in >> x;)
        out.push_back(x);
    return out;
}

/** Adds one CSV row to its condition; false (after saying why) when the row cannot be read. */
bool addRow(const std::vector<std::string>& f, Condition (&conditions)[2], std::string& clock)
{
    Condition* c = nullptr;
    for (Condition& candidate : conditions)
        c = (f.size() == 16 || f.size() == 17 || f.size() == 20 || f.size() == 21) && f[0] == candidate.name
                ? &candidate
                : c;
    if (c == nullptr)
        return false;
    ++c->flights;
    c->reached += f[2] == "1" ? 1 : 0;
    const auto collisions = static_cast<unsigned>(std::stoul(f[3]));
    c->collisions += collisions;
    c->collidingFlights += collisions > 0 ? 1 : 0;
    c->minClearance = std::min(c->minClearance, std::stod(f[4]));
    c->flightTimes.push_back(std::stod(f[5]));
    c->replans.push_back(std::stod(f[7]));
    c->wall.push_back(std::stod(f[11]));
    clock = f[13];
    for (double x : numbers(f[14]))
        c->cycles.push_back(x);
    for (double x : numbers(f[15]))
        c->cyclesWall.push_back(x);
    const double shortest = f.size() >= 17 ? std::stod(f[16]) : 0.0;
    if (f[2] == "1" && shortest > 0.0)
        c->pathRatios.push_back(std::stod(f[6]) / shortest);
    if (f[2] == "1" && f.size() >= 20)
    {
        c->averageSpeeds.push_back(std::stod(f[17]));
        c->peakSpeeds.push_back(std::stod(f[18]));
        c->holdTimes.push_back(std::stod(f[19]));
    }
    if (f[2] == "1" && f.size() == 21)
        c->brakingTimes.push_back(std::stod(f[20]));
    return true;
}

/** bench_flight --merge: the table of the flights in `o.mergeFiles`; 1 when a file cannot be read, a flight
 *  appears twice or (with --worlds) a seed is missing. */
int mergeTables(Options& o)
{
    Condition conditions[2];
    conditions[0].name = "nominal";
    conditions[1].name = "dropouts 0.5 s / 5 s";
    std::set<std::pair<std::string, unsigned>> seen;
    std::set<unsigned> seeds;
    double wall = 0.0;
    for (const std::string& file : o.mergeFiles)
    {
        std::ifstream in(file);
        std::string line;
        if (!in || !std::getline(in, line) || line.rfind("condition,seed,", 0) != 0)
        {
            std::fprintf(stderr, "bench_flight: '%s' is not a bench_flight --csv file\n", file.c_str());
            return 1;
        }
        for (int row = 2; std::getline(in, line); ++row)
        {
            const std::vector<std::string> f = csvFields(line);
            try
            {
                const auto seed = static_cast<unsigned>(std::stoul(f.at(1)));
                if (!seen.emplace(f[0], seed).second)
                {
                    std::fprintf(stderr, "bench_flight: %s:%d: flight '%s' seed %u appears twice\n",
                                 file.c_str(), row, f[0].c_str(), seed);
                    return 1;
                }
                if (!addRow(f, conditions, o.clock))
                    throw std::invalid_argument("unknown condition or field count");
                seeds.insert(seed);
                wall += std::stod(f[11]);
            }
            catch (const std::exception&)
            {
                std::fprintf(stderr, "bench_flight: %s:%d: not a flight row\n", file.c_str(), row);
                return 1;
            }
        }
    }
    if (seeds.empty())
    {
        std::fprintf(stderr, "bench_flight: no flights in the files given\n");
        return 1;
    }
    std::string missing;
    if (o.seedsGiven)
        for (unsigned seed = o.first; seed < o.first + o.worlds; ++seed)
            missing += seeds.count(seed) == 0 ? " " + std::to_string(seed) : "";
    if (!missing.empty())
    {
        std::fprintf(stderr, "bench_flight: seeds missing from the files given:%s\n", missing.c_str());
        return 1;
    }
    if (!o.seedsGiven)
        o.worlds = static_cast<unsigned>(seeds.size());
    printTable(o, conditions, *seeds.begin(), static_cast<unsigned>(seeds.size()), wall);
    return 0;
}
} // namespace

int main(int argc, char** argv)
{
    Options o;
    if (const auto exit = parse(argc, argv, o))
        return *exit;
    if (o.merge)
        return mergeTables(o);
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    std::ofstream csv;
    if (!openOutputs(o, csv))
        return 1;

    Condition conditions[2];
    conditions[0].name = "nominal";
    conditions[1].name = "dropouts 0.5 s / 5 s";
    conditions[1].faults.dropoutLength = 0.5;
    conditions[1].faults.dropoutPeriod = 5.0;

    const auto start = std::chrono::steady_clock::now();
    unsigned flown = 0, firstFlown = 0;
    for (unsigned seed = o.first; seed < o.first + o.worlds; ++seed)
    {
        if (shardOf(seed - o.first, o.worlds, o.shardCount) != o.shardIndex)
            continue;
        firstFlown = flown == 0 ? seed : firstFlown;
        const double used = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (used > o.budget)
            break;
        const World world = o.world == "office"    ? makeOffice(seed, 0.1, 0.3)
                            : o.world == "storeys" ? makeStoreys(seed, 0.1, 0.3)
                                                   : makeForest(seed, 0.1, 0.3, o.forestDensity);
        const double shortest = o.world == "forest" ? 0.0 : shortestPath(world, 0.3);
        for (Condition& c : conditions)
        {
            if ((o.conditions == "nominal" && c.faults.dropoutLength > 0.0) ||
                (o.conditions == "dropouts" && c.faults.dropoutLength == 0.0))
                continue;
            fly(o, world, seed, shortest, c, csv);
        }
        ++flown;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    printTable(o, conditions, firstFlown, flown, wall);
    return 0;
}
