// bench_flight: closed-loop flights of the whole system (mav_fly's pipeline) over `forest` worlds, nominal
// and with sensor drop-outs, reporting success, collisions against the true shapes, minimum clearance,
// replans and the planning-cycle time (map update + plan + smooth + trajectory) p50/p95 pooled over all Gen
// cycles.
//   bench_flight [--seeds N] [--first K] [--budget SECONDS] [--csv FILE] [--clock thread_cpu|wall]
//                [--conditions both|nominal|dropouts] [--json-dir DIR] [--json-all 0|1]
// --json-dir: write mav_fly's JSON summary (transitions and their reasons) of every flight that failed or
// collided to DIR/<nominal|dropouts>_seed<N>.json, to diagnose it without flying it again; --json-all 1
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
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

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

double parse(const std::string& option, const char* text)
{
    std::size_t used = 0;
    double v = 0.0;
    try
    {
        v = std::stod(text, &used);
    }
    catch (const std::exception&)
    {
        used = 0;
    }
    if (used == 0 || text[used] != '\0' || !(v >= 0.0))
        throw std::invalid_argument("option " + option + " expects a non-negative number, got '" + text +
                                    "'");
    return v;
}
} // namespace

int main(int argc, char** argv)
{
    unsigned seeds = 100, first = 0;
    double budget = 1500.0;
    std::string csvFile, conditionsWanted = "both", jsonDir;
    LatencyClock clock = LatencyClock::ThreadCpu;
    bool jsonAll = false;
    try
    {
        for (int i = 1; i < argc; ++i)
        {
            const std::string o = argv[i];
            if (i + 1 >= argc)
                throw std::invalid_argument("option " + o + " expects a value (or unknown option)");
            if (o == "--seeds")
                seeds = static_cast<unsigned>(parse(o, argv[++i]));
            else if (o == "--first")
                first = static_cast<unsigned>(parse(o, argv[++i]));
            else if (o == "--budget")
                budget = parse(o, argv[++i]);
            else if (o == "--csv")
                csvFile = argv[++i];
            else if (o == "--clock")
            {
                const std::string c = argv[++i];
                try
                {
                    clock = latencyClockFromString(c);
                }
                catch (const std::exception& e)
                {
                    throw std::invalid_argument("option --clock: " + std::string(e.what()));
                }
            }
            else if (o == "--json-dir")
                jsonDir = argv[++i];
            else if (o == "--json-all")
                jsonAll = parse(o, argv[++i]) != 0.0;
            else if (o == "--conditions")
            {
                conditionsWanted = argv[++i];
                if (conditionsWanted != "both" && conditionsWanted != "nominal" &&
                    conditionsWanted != "dropouts")
                    throw std::invalid_argument(
                        "option --conditions expects both, nominal or dropouts, got '" + conditionsWanted +
                        "'");
            }
            else
                throw std::invalid_argument("unknown option '" + o + "'");
        }
    }
    catch (const std::exception& e)
    {
        std::fprintf(stderr, "bench_flight: %s\n", e.what());
        return 2;
    }
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    if (!jsonDir.empty())
    {
        // (session 5's second final run lost its failed flights' JSON to a directory that did not exist)
        std::error_code error;
        std::filesystem::create_directories(jsonDir, error);
        if (error || !std::filesystem::is_directory(jsonDir))
        {
            std::fprintf(stderr, "bench_flight: cannot create the --json-dir '%s'\n", jsonDir.c_str());
            return 2;
        }
    }
    std::ofstream csv;
    if (!csvFile.empty())
    {
        csv.open(csvFile);
        if (!csv)
        {
            std::fprintf(stderr, "bench_flight: cannot write '%s'\n", csvFile.c_str());
            return 2;
        }
        csv << "condition,seed,reached,collisions,min_clearance,flight_time,path_length,replans,gen_cycles,"
               "cycle_p50_ms,cycle_p95_ms,wall_s,failure\n";
    }

    Condition conditions[2];
    conditions[0].name = "nominal";
    conditions[1].name = "dropouts 0.5 s / 5 s";
    conditions[1].faults.dropoutLength = 0.5;
    conditions[1].faults.dropoutPeriod = 5.0;

    const auto start = std::chrono::steady_clock::now();
    unsigned flown = 0;
    for (unsigned seed = first; seed < first + seeds; ++seed)
    {
        const double used = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (used > budget)
            break;
        const World world = makeForest(seed, 0.1, 0.3);
        for (Condition& c : conditions)
        {
            if ((conditionsWanted == "nominal" && c.faults.dropoutLength > 0.0) ||
                (conditionsWanted == "dropouts" && c.faults.dropoutLength == 0.0))
                continue;
            FlightSettings settings = demoFlightSettings();
            settings.replanner.clock = clock;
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
                         c.name, seed, r.reached ? "reached" : "FAILED", r.collisions, r.minClearance,
                         r.flightTime, r.replans, 1e3 * st.p95, r.wallTime, r.reached ? "" : ": ",
                         r.failure.c_str());
            if (!jsonDir.empty() && (jsonAll || !r.reached || r.collisions > 0))
            {
                const std::string file = jsonDir + "/" +
                                         (c.faults.dropoutLength > 0.0 ? "dropouts" : "nominal") + "_seed" +
                                         std::to_string(seed) + ".json";
                std::ofstream j(file);
                if (!j)
                    std::fprintf(stderr, "bench_flight: cannot write '%s'\n", file.c_str());
                j << flightSummaryJson(r, "\"seed\": " + std::to_string(seed) + ", ") << '\n';
            }
            if (csv)
                csv << '"' << c.name << "\"," << seed << ',' << (r.reached ? 1 : 0) << ',' << r.collisions
                    << ',' << r.minClearance << ',' << r.flightTime << ',' << r.pathLength << ',' << r.replans
                    << ',' << r.cycles.size() << ',' << 1e3 * st.p50 << ',' << 1e3 * st.p95 << ','
                    << r.wallTime << ",\"" << r.failure << "\"\n"
                    << std::flush;
        }
        ++flown;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    std::printf("forest flights, seeds %u-%u (%u of %u requested, %.0f s wall), planning budgets and latency "
                "on the %s clock\n\n",
                first, first + flown - 1, flown, seeds, wall, toString(clock));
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
    return 0;
}
