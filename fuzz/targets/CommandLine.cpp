// The command_line target: the bytes are one executable's command line, one word per line; the first line
// names the program (any other first line picks one by its first byte). The programs' own parse()
// functions run (targets/cli/), with stdout and stderr discarded; a bad command line must end in
// parse's exit status, never in an exception.
#include "../common/Targets.h"

#include "common/CommandLine.h"

#include <cstdlib>
#include <iostream>
#include <optional>
#include <streambuf>
#include <string>
#include <vector>

std::optional<int> fuzzParse_bench_flight(int argc, char** argv);
std::optional<int> fuzzParse_bench_harness(int argc, char** argv);
std::optional<int> fuzzParse_bench_mapping(int argc, char** argv);
std::optional<int> fuzzParse_bench_smoothing(int argc, char** argv);
std::optional<int> fuzzParse_bench_trajectory(int argc, char** argv);
std::optional<int> fuzzParse_make_storey_map(int argc, char** argv);
std::optional<int> fuzzParse_mav_benchmark(int argc, char** argv);
std::optional<int> fuzzParse_mav_fly(int argc, char** argv);
std::optional<int> fuzzParse_mav_plan(int argc, char** argv);
std::optional<int> fuzzParse_parallel_plan_compare(int argc, char** argv);

namespace ompl_mav::fuzz
{
namespace
{
struct Program
{
    const char* name;
    std::optional<int> (*parse)(int, char**);
};

const Program kPrograms[] = {{"bench_flight", &fuzzParse_bench_flight},
                             {"bench_harness", &fuzzParse_bench_harness},
                             {"bench_mapping", &fuzzParse_bench_mapping},
                             {"bench_smoothing", &fuzzParse_bench_smoothing},
                             {"bench_trajectory", &fuzzParse_bench_trajectory},
                             {"make_storey_map", &fuzzParse_make_storey_map},
                             {"mav_benchmark", &fuzzParse_mav_benchmark},
                             {"mav_fly", &fuzzParse_mav_fly},
                             {"mav_plan", &fuzzParse_mav_plan},
                             {"parallel_plan_compare", &fuzzParse_parallel_plan_compare}};

class NullBuffer : public std::streambuf
{
protected:
    int overflow(int c) override { return traits_type::not_eof(c); }
    std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

/** Discards std::cout and std::cerr while alive. */
class Silence
{
public:
    Silence() : out_(std::cout.rdbuf(&null_)), err_(std::cerr.rdbuf(&null_)) {}
    ~Silence()
    {
        std::cout.rdbuf(out_);
        std::cerr.rdbuf(err_);
    }
    Silence(const Silence&) = delete;
    Silence& operator=(const Silence&) = delete;

private:
    NullBuffer null_;
    std::streambuf* out_;
    std::streambuf* err_;
};

std::vector<std::string> words(const std::uint8_t* data, std::size_t size)
{
    std::vector<std::string> result(1);
    for (std::size_t i = 0; i < size; ++i)
    {
        if (data[i] == '\n')
            result.emplace_back();
        else
            result.back().push_back(static_cast<char>(data[i]));
    }
    return result;
}

const Program& programFor(const std::string& first, const std::uint8_t* data, std::size_t size)
{
    for (const Program& p : kPrograms)
        if (first == p.name)
            return p;
    constexpr std::size_t count = sizeof(kPrograms) / sizeof(kPrograms[0]);
    return kPrograms[size > 0 ? data[0] % count : 0];
}
} // namespace

int commandLine(const std::uint8_t* data, std::size_t size)
{
    std::vector<std::string> argument = words(data, size);
    const Program& program = programFor(argument.front(), data, size);
    argument.front() = program.name;
    std::vector<char*> argv;
    for (std::string& a : argument)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    const Silence silence;
    const std::optional<int> exit = program.parse(static_cast<int>(argument.size()), argv.data());
    if (exit && *exit != 0 && *exit != cli::kUsageError)
        std::abort();
    return 0;
}

} // namespace ompl_mav::fuzz
