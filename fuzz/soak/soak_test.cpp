// soak_test [--solves N] [--flights M]: one MultiRRTstar solving N times in a row (default 10000, a small
// world, a budget of 100 iterations or 10 ms each) and one Replanner flying M flights (default 50) in one
// process: a mission of M legs, back and forth between the world's start and goal, each leg's goal set
// once the one before is reached. After each tenth of a phase it prints the resident memory (VmRSS), the
// threads and the open file descriptors (/proc/self/status, /proc/self/fd). It fails (exit 1) when, after the
// warm-up (the first tenth; at least one solve, at least two flights when there are more: a mission's second
// leg, flown back, still maps space the first did not see), the resident memory grows by more than 10 % or
// the threads or descriptors grow at all. docs/fuzzing.md has the figures.
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/World.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/MultiRRTstar.h>
#include <ompl_mav/replanning/FlightSimulation.h>

#include "../../tests/support/SmallForest.h"
#include "common/CommandLine.h"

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

/** Usage after each tenth of `count` runs, through the warm-up (the first tenth, at least `leastWarmUp` runs
 *  when there are more); true when flat. */
class UsageTrack
{
public:
    UsageTrack(const char* phase, unsigned count, unsigned leastWarmUp = 1)
        : phase_(phase), tenth_(std::max(count >= 10 ? count / 10 : 1, count > leastWarmUp ? leastWarmUp : 1))
    {
        std::printf("%s: %u runs\n%10s %10s %8s %4s\n", phase, count, "runs", "rss_kb", "threads", "fds");
    }
    void after(unsigned runs)
    {
        const Usage u = usage();
        std::printf("%10u %10ld %8ld %4ld\n", runs, u.rssKb, u.threads, u.fds);
        std::fflush(stdout);
        if (runs == tenth_)
            warm_ = peak_ = u;
        peak_.rssKb = std::max(peak_.rssKb, u.rssKb);
        peak_.threads = std::max(peak_.threads, u.threads);
        peak_.fds = std::max(peak_.fds, u.fds);
    }
    bool due(unsigned runs, unsigned count) const { return runs % tenth_ == 0 || runs == count; }
    bool report() const
    {
        const bool flat =
            peak_.rssKb <= warm_.rssKb * 11 / 10 && peak_.threads <= warm_.threads && peak_.fds <= warm_.fds;
        std::printf(
            "%s: after warm-up rss %ld -> peak %ld kB (%+.1f %%), threads %ld -> %ld, fds %ld -> %ld: %s\n",
            phase_, warm_.rssKb, peak_.rssKb, 100.0 * (peak_.rssKb - warm_.rssKb) / std::max(1L, warm_.rssKb),
            warm_.threads, peak_.threads, warm_.fds, peak_.fds, flat ? "flat" : "GROWS");
        return flat;
    }

private:
    const char* phase_;
    unsigned tenth_;
    Usage warm_{}, peak_{};
};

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
    UsageTrack track("MultiRRTstar solves", solves);
    for (unsigned i = 1; i <= solves; ++i)
    {
        planner->clear();
        pdef->clearSolutionPaths();
        auto count = std::make_shared<std::atomic<unsigned>>(0);
        const auto ptc = ob::plannerOrTerminationCondition(
            ob::PlannerTerminationCondition([count] { return ++*count > 100; }),
            ob::timedPlannerTerminationCondition(0.01));
        if (planner->solve(ptc))
            ++solved;
        if (track.due(i, solves))
            track.after(i);
    }
    std::printf("MultiRRTstar solves: %u of %u found a path\n", solved, solves);
    return track.report();
}

/** One FlightSimulation, hence one Replanner, flies `flights` legs back and forth; usage after each tenth
 *  of the legs reached. */
bool soakFlights(const World& world, unsigned flights)
{
    FlightSettings s = demoFlightSettings();
    s.start = world.start;
    s.goal = world.goal;
    for (unsigned k = 1; k < flights; ++k)
        s.nextGoals.push_back(k % 2 == 0 ? world.goal : world.start);
    s.maxFlightTime = 60.0 * flights;
    s.camera.width = 106;
    s.camera.height = 60;
    s.seed = 1;
    // A long-lived Replanner keeps its last records only, and the mission's report keeps no samples (both
    // grow with the flight by design: the soak looks for what else does).
    s.replanner.historyLimit = 100;
    s.recordRate = 1e-6;
    UsageTrack track("flights (legs of one Replanner's mission)", flights, 2);
    unsigned seen = 0;
    const FlightResult result = FlightSimulation(world, s).run(
        [&](const FlightStatus& status)
        {
            for (; seen < status.leg; ++seen)
                if (track.due(seen + 1, flights))
                    track.after(seen + 1);
        });
    if (seen < result.legsReached && track.due(result.legsReached, flights))
        track.after(result.legsReached);
    std::printf("flights: %u of %u legs reached the goal (%s), %u plans, %.0f s flown\n", result.legsReached,
                flights, result.reached ? "mission complete" : result.failure.c_str(), result.plans,
                result.flightTime);
    return track.report() && result.reached;
}
} // namespace

int main(int argc, char** argv)
{
    namespace cli = ompl_mav::cli;
    unsigned solves = 10000, flights = 50;
    cli::CommandLine commandLine("soak_test", "usage: soak_test [--solves N] [--flights M]\n"
                                              "Memory, threads and descriptors over many solves and one "
                                              "Replanner's many flights.\n");
    commandLine.group("Options")
        .integer("solves", solves, 0, 100000000, "MultiRRTstar solves in a row (default 10000)")
        .integer("flights", flights, 0, 100000, "legs flown by one Replanner (default 50)");
    if (const auto exit = commandLine.parseOrExit(argc, argv))
        return *exit;
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(1);
    const World world = smallForest();
    bool flat = solves == 0 || soakSolves(world, solves);
    flat = (flights == 0 || soakFlights(world, flights)) && flat;
    return flat ? 0 : 1;
}
