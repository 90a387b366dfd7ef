// mav_benchmark PROBLEM.cfg: runs the planners of a problem file (OMPL.app's benchmark-config format,
// extended for MAV worlds; see include/ompl_mav/benchmark/BenchmarkConfig.h and docs/benchmarks.md) through
// ompl::tools::Benchmark and writes one OMPL benchmark log per world. Convert the logs with
//   ompl_benchmark_statistics OUTPUT/*.log -d results.db
// and plot them with scripts/plot_benchmark.py results.db. --shard K/N runs one part of the runs (same
// seeds), --list-shards N prints the split; scripts/merge_benchmark.py merges the shards' logs.
#include <ompl_mav/benchmark/BenchmarkConfig.h>
#include <ompl_mav/benchmark/BenchmarkRunner.h>
#include <ompl_mav/planners/PlannerRegistry.h>

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <optional>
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

/** The shard of the command line (or of the file's `shard` key when the command line has none). */
ompl_mav::Shard chooseShard(const std::string& option, const ompl_mav::BenchmarkConfig& config)
{
    if (!option.empty())
        return ompl_mav::parseShard(option);
    return config.shard.empty() ? ompl_mav::Shard{} : ompl_mav::parseShard(config.shard);
}

int runProblem(const std::string& problem, const std::string& shardOption, unsigned listShards, bool force)
{
    const ompl_mav::BenchmarkConfig config = ompl_mav::parseBenchmarkConfig(problem);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    if (listShards > 0)
    {
        std::cout << ompl_mav::shardPlanText(ompl_mav::benchmarkUnits(config, listShards));
        return 0;
    }
    ompl_mav::BenchmarkOptions options;
    options.shard = chooseShard(shardOption, config);
    options.force = force;
    options.progress = isatty(fileno(stderr)) != 0;
    // Runs before the first (warm-up, set-up) draw their seeds from this one; every run is seeded alone.
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(config.seed + 1));
    const ompl_mav::BenchmarkResult result = ompl_mav::runBenchmark(config, options);
    const std::string output = config.output.empty() ? "." : config.output;
    for (const std::string& log : result.kept)
        std::cout << "kept " << log << " (complete; --force reruns it)\n";
    std::cout << "wrote " << result.logs.size() - result.kept.size() << " log(s) to " << output;
    if (!options.shard.whole())
        std::cout << " (shard " << options.shard.index << "/" << options.shard.count
                  << "; merge every shard's with scripts/merge_benchmark.py " << output << " "
                  << options.shard.count << ")\n";
    else
        std::cout << "; convert with\n  ompl_benchmark_statistics " << output << "/*.log -d " << output << "/"
                  << config.name << ".db\n";
    return 0;
}

/** The command line. */
struct Options
{
    std::vector<std::string> problem;
    bool planners = false, force = false;
    std::string shard;
    unsigned listShards = 0;
};

/** Parses the command line into `o`; an exit status when the program should stop (help, a bad option). */
std::optional<int> parse(int argc, char** argv, Options& o)
{
    namespace cli = ompl_mav::cli;
    cli::CommandLine commandLine("mav_benchmark", "usage: mav_benchmark [--shard K/N] [--force] PROBLEM.cfg\n"
                                                  "       mav_benchmark --list-shards N PROBLEM.cfg\n"
                                                  "       mav_benchmark --planners\n"
                                                  "Runs the planners of a problem file; writes one OMPL "
                                                  "benchmark log per world.\n");
    commandLine.group("Options")
        .flag("planners", o.planners, "list the planner names a problem file may use")
        .text("shard", o.shard,
              "run only shard K of N (0 <= K < N) of the file's runs, same seeds as the whole run; "
              "overrides the file's `shard` key",
              "K/N")
        .integer("list-shards", o.listShards, 1, 1000000,
                 "print which shard of N runs each run (shard, experiment, world seed, checker, planner, "
                 "run, run seed) and exit")
        .flag("force", o.force, "rerun experiments whose log is already complete");
    commandLine.positional("problem", o.problem, 1, "the problem file");
    commandLine.check(
        [&]
        {
            if (o.planners == !o.problem.empty())
                throw cli::UsageError(o.planners ? "'--planners' takes no problem file"
                                                 : "a problem file (PROBLEM.cfg) is needed");
            if (o.shard.empty())
                return;
            try
            {
                ompl_mav::parseShard(o.shard);
            }
            catch (const std::invalid_argument&)
            {
                throw cli::UsageError("option '--shard' expects K/N with 0 <= K < N, got '" + o.shard + "'");
            }
            if (o.listShards > 0)
                throw cli::UsageError("'--shard' and '--list-shards' exclude each other");
        });
    return commandLine.parseOrExit(argc, argv);
}
} // namespace

int main(int argc, char** argv)
{
    Options o;
    if (const auto exit = parse(argc, argv, o))
        return *exit;
    if (o.planners)
    {
        listPlanners();
        return 0;
    }
    try
    {
        return runProblem(o.problem.front(), o.shard, o.listShards, o.force);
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
