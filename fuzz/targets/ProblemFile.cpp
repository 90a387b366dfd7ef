// The problem_file target: the bytes are a problem file (docs/benchmarks.md), parsed from a stream as
// mav_benchmark reads one. A ConfigError is the expected answer to a bad file; any other exception is a
// finding.
#include "../common/Targets.h"

#include <ompl_mav/benchmark/BenchmarkConfig.h>

#include <sstream>
#include <string>

namespace ompl_mav::fuzz
{

int problemFile(const std::uint8_t* data, std::size_t size)
{
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    try
    {
        const BenchmarkConfig config = parseBenchmarkConfig(in, "/nonexistent/fuzz/problem.cfg");
        (void)config.isMapFile();
    }
    catch (const ConfigError&)
    {
    }
    return 0;
}

} // namespace ompl_mav::fuzz
