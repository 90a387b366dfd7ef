// What OMPL's benchmark harness adds to the `time` of every run, measured with planners that do no work.
//
// ompl::tools::Benchmark times each run around `planner->solve(fn, 0.1)`. That call builds a
// PlannerTerminationCondition with a 0.1 s check interval, which starts a thread evaluating the condition
// in 1 ms sleeps and joins it when solve() returns; with progress properties, the harness also starts and
// joins a sampling thread. A planner that returns at once therefore still shows a `time` of thread start +
// join: that floor is what this program measures, for a planner without and with a progress property, and
// beside it the same empty solve() called directly with a plain termination condition.
//
//   build/demos/bench_harness [--runs N]     (default 1000 runs of each)
//
// Output: median, p10 and p90 of `time` per variant, in ms. Used to read the `time` column of sub-ms
// planners (docs/benchmarks.md, "What OMPL's time column contains").
#include <ompl/base/Planner.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/Time.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/CommandLine.h"
#include "common/Percentile.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace cli = ompl_mav::cli;

namespace
{
// Returns at once: no sampling, no checks. With `progress`, declares one progress property, as every
// ompl_mav planner does, so that the harness also runs its sampling thread.
class EmptyPlanner : public ob::Planner
{
public:
    EmptyPlanner(const ob::SpaceInformationPtr& si, bool progress)
        : ob::Planner(si, progress ? "EmptyWithProgress" : "Empty")
    {
        if (progress)
            addPlannerProgressProperty("iterations INTEGER", [] { return std::string("0"); });
    }
    ob::PlannerStatus solve(const ob::PlannerTerminationCondition&) override
    {
        return ob::PlannerStatus::TIMEOUT;
    }
};

/** "| NAME | runs | median | p10 | p90 |" of the times `t` (ms), with `digits` decimals. */
void printRow(const std::string& name, const std::vector<double>& t, int digits)
{
    std::printf("| %s | %zu | %.*f | %.*f | %.*f |\n", name.c_str(), t.size(), digits,
                cli::percentile(t, 0.5), digits, cli::percentile(t, 0.1), digits, cli::percentile(t, 0.9));
}

/** Both empty planners through ompl::tools::Benchmark, `runs` runs each; prints their rows. */
void timeInHarness(og::SimpleSetup& ss, unsigned runs)
{
    ompl::tools::Benchmark bench(ss, "harness");
    bench.addPlanner(std::make_shared<EmptyPlanner>(ss.getSpaceInformation(), false));
    bench.addPlanner(std::make_shared<EmptyPlanner>(ss.getSpaceInformation(), true));
    ompl::tools::Benchmark::Request req;
    req.maxTime = 1.0;
    req.maxMem = 4096.0;
    req.runCount = runs;
    req.timeBetweenUpdates = 0.05;
    req.displayProgress = false;
    req.saveConsoleOutput = false;
    req.simplify = false;
    bench.benchmark(req);
    for (const auto& planner : bench.getRecordedExperimentData().planners)
    {
        std::vector<double> t;
        for (const auto& run : planner.runs)
            t.push_back(1e3 * std::stod(run.at("time REAL")));
        printRow(planner.name + " in ompl::tools::Benchmark", t, 3);
    }
}

/** The same empty solve() called directly with a condition that has no thread. */
void timeDirect(og::SimpleSetup& ss, unsigned runs)
{
    EmptyPlanner direct(ss.getSpaceInformation(), false);
    direct.setProblemDefinition(ss.getProblemDefinition());
    direct.setup();
    std::vector<double> t;
    for (unsigned i = 0; i < runs; ++i)
    {
        const ompl::time::point t0 = ompl::time::now();
        direct.solve(ob::PlannerTerminationCondition([] { return false; }));
        t.push_back(1e3 * ompl::time::seconds(ompl::time::now() - t0));
    }
    printRow("Empty, solve(ptc) called directly", t, 4);
}

/** Parses the command line (--runs); an exit status when the program should stop (help, a bad option). */
std::optional<int> parse(int argc, char** argv, unsigned& runs)
{
    cli::CommandLine commandLine("bench_harness", "usage: bench_harness [--runs N]\n"
                                                  "What ompl::tools::Benchmark adds to the time of a run; "
                                                  "prints the table.\n");
    commandLine.group("Options").integer("runs", runs, 10, 1000000, "runs of each variant (default 1000)");
    return commandLine.parseOrExit(argc, argv);
}
} // namespace

int main(int argc, char** argv)
{
    unsigned runs = 1000;
    if (const auto exit = parse(argc, argv, runs))
        return *exit;
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(0.0, 10.0);
    og::SimpleSetup ss(space);
    ss.setStateValidityChecker([](const ob::State*) { return true; });
    ob::ScopedState<> start(space), goal(space);
    start = std::vector<double>{1.0, 1.0, 1.0};
    goal = std::vector<double>{9.0, 9.0, 9.0};
    ss.setStartAndGoalStates(start, goal);
    ss.setup();

    std::printf("| variant | runs | median time (ms) | p10 | p90 |\n| --- | --- | --- | --- | --- |\n");
    timeInHarness(ss, runs);
    timeDirect(ss, runs);
    return 0;
}
