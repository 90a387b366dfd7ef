// soak_test [--solves N] [--flights M]: one MultiRRTstar solving N times in a row (default 10000, a small
// world, a budget of 100 iterations or 10 ms each) and M closed-loop flights (default 50) in one process.
// After each tenth of a phase it prints the resident memory (VmRSS), the threads and the open file
// descriptors (/proc/self/status, /proc/self/fd). It fails (exit 1) when, after the warm-up (the first
// tenth, at least one solve or flight), the resident memory grows by more than 10 % or the threads or
// descriptors grow at all. docs/fuzzing.md has the figures.
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/World.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/MultiRRTstar.h>
#include <ompl_mav/replanning/FlightSimulation.h>

#include "../../tests/support/SmallForest.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

namespace ob = ompl::base;
using namespace ompl_mav;

namespace
{
/** What the process holds: resident memory (kB), threads and open descriptors. */
struct Usage
{
    long rssKb{0};
    long threads{0};
    long fds{0};
};

long statusField(const std::string& name)
{
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.compare(0, name.size() + 1, name + ":") == 0)
            return std::strtol(line.c_str() + name.size() + 1, nullptr, 10);
    return -1;
}

Usage usage()
{
    Usage u;
    u.rssKb = statusField("VmRSS");
    u.threads = statusField("Threads");
    for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/self/fd"))
        ++u.fds;
    --u.fds; // the directory_iterator's own descriptor
    return u;
}

/** The tests' 12 x 6 x 3 m world with three pillars between start (1, 0, 1) and goal (11, 0, 1), voxelised at
 *  0.1 m. */
World smallForest()
{
    World w = test::smallForestShapes();
    w.name = "soak";
    w.tree = voxelise(w, 0.1);
    return w;
}

/** Runs `step` `count` times and checks the usage after the warm-up against the end; true when flat. */
bool soak(const char* phase, unsigned count, const std::function<void(unsigned)>& step)
{
    const unsigned tenth = count >= 10 ? count / 10 : 1;
    Usage warm{}, peak{};
    std::printf("%s: %u runs\n%10s %10s %8s %4s\n", phase, count, "runs", "rss_kb", "threads", "fds");
    for (unsigned i = 0; i < count; ++i)
    {
        step(i);
        if ((i + 1) % tenth != 0 && i + 1 != count)
            continue;
        const Usage u = usage();
        std::printf("%10u %10ld %8ld %4ld\n", i + 1, u.rssKb, u.threads, u.fds);
        std::fflush(stdout);
        if (i + 1 == tenth)
            warm = peak = u;
        peak.rssKb = std::max(peak.rssKb, u.rssKb);
        peak.threads = std::max(peak.threads, u.threads);
        peak.fds = std::max(peak.fds, u.fds);
    }
    const bool flat =
        peak.rssKb <= warm.rssKb * 11 / 10 && peak.threads <= warm.threads && peak.fds <= warm.fds;
    std::printf(
        "%s: after warm-up rss %ld -> peak %ld kB (%+.1f %%), threads %ld -> %ld, fds %ld -> %ld: %s\n",
        phase, warm.rssKb, peak.rssKb, 100.0 * (peak.rssKb - warm.rssKb) / warm.rssKb, warm.threads,
        peak.threads, warm.fds, peak.fds, flat ? "flat" : "GROWS");
    return flat;
}

bool soakSolves(const World& world, unsigned solves)
{
    const auto si = makeSpaceInformation(world, 0.3, 0.05, CollisionBackend::DistanceField);
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<ob::RealVectorStateSpace> start(si->getStateSpace()), goal(si->getStateSpace());
    for (unsigned i = 0; i < 3; ++i)
    {
        start[i] = world.start[static_cast<int>(i)];
        goal[i] = world.goal[static_cast<int>(i)];
    }
    pdef->setStartAndGoalStates(start, goal);
    auto planner = std::make_shared<MultiRRTstar>(si, 2);
    planner->setProblemDefinition(pdef);
    planner->setup();
    unsigned solved = 0;
    const bool flat = soak("MultiRRTstar solves", solves,
                           [&](unsigned)
                           {
                               planner->clear();
                               pdef->clearSolutionPaths();
                               auto count = std::make_shared<std::atomic<unsigned>>(0);
                               const auto ptc = ob::plannerOrTerminationCondition(
                                   ob::PlannerTerminationCondition([count] { return ++*count > 100; }),
                                   ob::timedPlannerTerminationCondition(0.01));
                               if (planner->solve(ptc))
                                   ++solved;
                           });
    std::printf("MultiRRTstar solves: %u of %u found a path\n", solved, solves);
    return flat;
}

bool soakFlights(const World& world, unsigned flights)
{
    FlightSettings s = demoFlightSettings();
    s.start = world.start;
    s.goal = world.goal;
    s.maxFlightTime = 60.0;
    s.camera.width = 106;
    s.camera.height = 60;
    unsigned reached = 0;
    const bool flat = soak("flights", flights,
                           [&](unsigned i)
                           {
                               s.seed = i;
                               FlightSimulation flight(world, s);
                               if (flight.run().reached)
                                   ++reached;
                           });
    std::printf("flights: %u of %u reached the goal\n", reached, flights);
    return flat;
}
} // namespace

int main(int argc, char** argv)
{
    unsigned solves = 10000, flights = 50;
    for (int i = 1; i + 1 < argc; i += 2)
    {
        if (std::strcmp(argv[i], "--solves") == 0)
            solves = static_cast<unsigned>(std::strtoul(argv[i + 1], nullptr, 10));
        else if (std::strcmp(argv[i], "--flights") == 0)
            flights = static_cast<unsigned>(std::strtoul(argv[i + 1], nullptr, 10));
        else
        {
            std::fprintf(stderr, "usage: soak_test [--solves N] [--flights M]\n");
            return 2;
        }
    }
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(1);
    const World world = smallForest();
    bool flat = solves == 0 || soakSolves(world, solves);
    flat = (flights == 0 || soakFlights(world, flights)) && flat;
    return flat ? 0 : 1;
}
