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
#include <cstring>
#include <iostream>

namespace
{

int usage(std::ostream& out, int code)
{
    out << "usage: mav_benchmark PROBLEM.cfg\n"
           "       mav_benchmark --planners   (list the planner names a problem file may use)\n";
    return code;
}

} // namespace

int main(int argc, char** argv)
{
    if (argc != 2)
        return usage(std::cerr, 2);
    if (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)
        return usage(std::cout, 0);
    if (std::strcmp(argv[1], "--planners") == 0)
    {
        for (const std::string& name : ompl_mav::PlannerRegistry::defaults().names())
            std::cout << name << "  " << ompl_mav::PlannerRegistry::defaults().get(name).description << '\n';
        return 0;
    }
    try
    {
        const ompl_mav::BenchmarkConfig config = ompl_mav::parseBenchmarkConfig(argv[1]);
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
