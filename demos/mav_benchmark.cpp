// mav_benchmark PROBLEM.cfg: runs the planners of a problem file (OMPL.app's benchmark-config format,
// extended for MAV worlds; see include/ompl_mav/benchmark/BenchmarkConfig.h and docs/benchmarks.md) through
// ompl::tools::Benchmark and writes one OMPL benchmark log per world. Convert the logs with
//   ompl_benchmark_statistics OUTPUT/*.log -d results.db
// and plot them with scripts/plot_benchmark.py results.db.
#include <ompl_mav/benchmark/BenchmarkConfig.h>
#include <ompl_mav/benchmark/BenchmarkRunner.h>
#include <ompl_mav/planners/PlannerRegistry.h>

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "common/CommandLine.h"

namespace
{
void listPlanners()
{
    for (const std::string& name : ompl_mav::PlannerRegistry::defaults().names())
        std::cout << name << "  " << ompl_mav::PlannerRegistry::defaults().get(name).description << '\n';
}
} // namespace

int main(int argc, char** argv)
{
    namespace cli = ompl_mav::cli;
    std::vector<std::string> problem;
    bool planners = false;
    cli::CommandLine commandLine("mav_benchmark", "usage: mav_benchmark PROBLEM.cfg\n"
                                                  "       mav_benchmark --planners\n"
                                                  "Runs the planners of a problem file; writes one OMPL "
                                                  "benchmark log per world.\n");
    commandLine.group("Options").flag("planners", planners, "list the planner names a problem file may use");
    commandLine.positional("problem", problem, 1, "the problem file");
    commandLine.check(
        [&]
        {
            if (planners == !problem.empty())
                throw cli::UsageError(planners ? "'--planners' takes no problem file"
                                               : "a problem file (PROBLEM.cfg) is needed");
        });
    if (const auto exit = commandLine.parseOrExit(argc, argv))
        return *exit;
    if (planners)
    {
        listPlanners();
        return 0;
    }
    try
    {
        const ompl_mav::BenchmarkConfig config = ompl_mav::parseBenchmarkConfig(problem.front());
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        // OMPL derives every planner's random stream from this one seed; seed 0 is not allowed there.
        ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(config.seed + 1));
        const auto logs = ompl_mav::runBenchmark(config, isatty(fileno(stderr)) != 0);
        std::cout << "wrote " << logs.size() << " log(s) to " << config.output << "; convert with\n"
                  << "  ompl_benchmark_statistics " << config.output << "/*.log -d " << config.output << "/"
                  << config.name << ".db\n";
        return 0;
    }
    catch (const ompl_mav::ConfigError& e)
    {
        std::cerr << "mav_benchmark: " << e.what() << '\n';
        return 2;
    }
    catch (const std::exception& e)
    {
        std::cerr << "mav_benchmark: " << e.what() << '\n';
        return 1;
    }
}
