// bench_flight: closed-loop flights of the whole system (mav_fly's pipeline) over `forest` worlds, nominal
// and with sensor drop-outs, reporting success, collisions against the true shapes, minimum clearance,
// replans and the planning-cycle time (map update + plan + smooth + trajectory) p50/p95 pooled over all Gen
// cycles.
//   bench_flight [--worlds N] [--first-seed K] [--budget SECONDS] [--csv FILE] [--clock thread_cpu|wall]
//                [--conditions both|nominal|dropouts] [--json-dir DIR] [--json-all]      (--help)
// --json-dir: write mav_fly's JSON summary (transitions and their reasons) of every flight that failed or
// collided to DIR/<nominal|dropouts>_seed<N>.json, to diagnose it without flying it again; --json-all
// writes every flight's.
// --clock: the clock of the planning budgets and of the planning latency the simulation charges
// (default thread_cpu, the CPU-time latency model; see LatencyClock.h).
// Seeds are flown in order, each nominal then with 0.5 s drop-outs every 5 s, until N seeds or the wall-clock
// budget is used up; the report says how many were flown.
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/replanning/FlightSimulation.h>

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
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
};

struct Options
{
    unsigned worlds = 100, first = 0;
    double budget = 1500.0;
    std::string csvFile, conditions = "both", jsonDir, clock = "thread_cpu";
    bool jsonAll = false;
};

/** Reads the command line into `o`; an exit status when the program must stop (--help, a bad value). */
std::optional<int> parse(int argc, char** argv, Options& o)
{
    cli::CommandLine commandLine("bench_flight", "usage: bench_flight [options]\n"
                                                 "Closed-loop flights over forest worlds, nominal and with "
                                                 "sensor drop-outs; prints the table.\n");
    cli::OptionGroup& g = commandLine.group("Flights");
    cli::addWorlds(g, o.worlds, "forest world seeds to fly (default 100)");
    cli::addFirstSeed(g, o.first, "first world seed (default 0)");
    g.number("budget", o.budget, cli::Range::nonNegative(1e6),
             "wall-clock budget (s, default 1500): no new seed is started after it");
    g.choice("conditions", o.conditions, {"both", "nominal", "dropouts"},
             "which flights: both (default), nominal or dropouts (0.5 s every 5 s)");
    cli::addClock(
        g, o.clock,
        "clock of the planning budgets and latency: thread_cpu (default, the CPU-time latency model) "
        "or wall");
    commandLine.group("Output")
        .text("csv", o.csvFile, "one row per flight")
        .text("json-dir", o.jsonDir, "mav_fly's JSON summary of every failed or colliding flight", "DIR")
        .flag("json-all", o.jsonAll, "with --json-dir: every flight's JSON");
    return commandLine.parseOrExit(argc, argv);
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
        csv << "condition,seed,reached,collisions,min_clearance,flight_time,path_length,replans,gen_cycles,"
               "cycle_p50_ms,cycle_p95_ms,wall_s,failure\n";
    }
    return true;
}

/** One flight of `world` (seed `seed`) under condition `c`: counted into `c`, reported, written out. */
void fly(const Options& o, const World& world, unsigned seed, Condition& c, std::ofstream& csv)
{
    FlightSettings settings = demoFlightSettings();
    settings.replanner.clock = latencyClockFromString(o.clock);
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
    const DurationStatistics st = DurationStatistics::of(mine);
    std::fprintf(stderr,
                 "%-22s seed %3u: %s, %u collisions, clearance %.2f m, %.1f s, %u replans, cycle p95 "
                 "%.1f ms (%.1f s wall)%s%s\n",
                 c.name, seed, r.reached ? "reached" : "FAILED", r.collisions, r.minClearance, r.flightTime,
                 r.replans, 1e3 * st.p95, r.wallTime, r.reached ? "" : ": ", r.failure.c_str());
    if (!o.jsonDir.empty() && (o.jsonAll || !r.reached || r.collisions > 0))
    {
        const std::string file = o.jsonDir + "/" + (c.faults.dropoutLength > 0.0 ? "dropouts" : "nominal") +
                                 "_seed" + std::to_string(seed) + ".json";
        std::ofstream j(file);
        if (!j)
            std::fprintf(stderr, "bench_flight: cannot write '%s'\n", file.c_str());
        j << flightSummaryJson(r, "\"seed\": " + std::to_string(seed) + ", ") << '\n';
    }
    if (csv)
        csv << '"' << c.name << "\"," << seed << ',' << (r.reached ? 1 : 0) << ',' << r.collisions << ','
            << r.minClearance << ',' << r.flightTime << ',' << r.pathLength << ',' << r.replans << ','
            << r.cycles.size() << ',' << 1e3 * st.p50 << ',' << 1e3 * st.p95 << ',' << r.wallTime << ",\""
            << r.failure << "\"\n"
            << std::flush;
}

void printTable(const Options& o, const Condition (&conditions)[2], unsigned flown, double wall)
{
    std::printf("forest flights, seeds %u-%u (%u of %u requested, %.0f s wall), planning budgets and latency "
                "on the %s clock\n\n",
                o.first, o.first + flown - 1, flown, o.worlds, wall,
                toString(latencyClockFromString(o.clock)));
    std::printf(
        "| condition | flights | success | collisions (flights) | min clearance (m) | median flight time (s) "
        "| median replans | planning cycle p50 (ms) | p95 (ms) | max (ms) | wall p95 (ms) |\n");
    std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for (const Condition& c : conditions)
    {
        if (c.flights == 0)
            continue;
        const DurationStatistics cyc = DurationStatistics::of(c.cycles);
        const DurationStatistics cycWall = DurationStatistics::of(c.cyclesWall);
        const DurationStatistics ft = DurationStatistics::of(c.flightTimes);
        const DurationStatistics rp = DurationStatistics::of(c.replans);
        std::printf("| %s | %u | %.1f %% | %u (%u) | %.3f | %.1f | %.0f | %.1f | %.1f | %.1f | %.1f |\n",
                    c.name, c.flights, c.flights ? 100.0 * c.reached / c.flights : 0.0, c.collisions,
                    c.collidingFlights, c.minClearance, ft.p50, rp.p50, 1e3 * cyc.p50, 1e3 * cyc.p95,
                    1e3 * cyc.max, 1e3 * cycWall.p95);
    }
}
} // namespace

int main(int argc, char** argv)
{
    Options o;
    if (const auto exit = parse(argc, argv, o))
        return *exit;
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
    unsigned flown = 0;
    for (unsigned seed = o.first; seed < o.first + o.worlds; ++seed)
    {
        const double used = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (used > o.budget)
            break;
        const World world = makeForest(seed, 0.1, 0.3);
        for (Condition& c : conditions)
        {
            if ((o.conditions == "nominal" && c.faults.dropoutLength > 0.0) ||
                (o.conditions == "dropouts" && c.faults.dropoutLength == 0.0))
                continue;
            fly(o, world, seed, c, csv);
        }
        ++flown;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    printTable(o, conditions, flown, wall);
    return 0;
}
