// fuzz_replay TARGET PATH...: runs one fuzz target's function (Targets.h) over every file given and every
// file in each folder given, built with the normal compiler. A crash or an unexpected exception ends it
// with a non-zero status (ctest's FuzzReplay.* tests run the seed corpora and fuzz/regressions/ so).
#include "Targets.h"

#include <ompl/util/Console.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace
{
std::vector<std::filesystem::path> inputs(int argc, char** argv)
{
    std::vector<std::filesystem::path> files;
    for (int i = 2; i < argc; ++i)
    {
        const std::filesystem::path p(argv[i]);
        if (std::filesystem::is_directory(p))
        {
            for (const auto& entry : std::filesystem::directory_iterator(p))
                if (entry.is_regular_file())
                    files.push_back(entry.path());
        }
        else if (std::filesystem::exists(p))
            files.push_back(p);
    }
    std::sort(files.begin(), files.end());
    return files;
}
} // namespace

int main(int argc, char** argv)
{
    const auto target = argc > 1 ? ompl_mav::fuzz::targetByName(argv[1]) : nullptr;
    if (!target)
    {
        std::fprintf(stderr, "usage: fuzz_replay problem_file|octomap|command_line|planning FILE|DIR...\n");
        return 2;
    }
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    const auto files = inputs(argc, argv);
    for (const auto& file : files)
    {
        std::printf("%s\n", file.c_str()); // the last name printed is the input of a crash
        std::fflush(stdout);
        std::ifstream in(file, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        target(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    }
    std::printf("%s: %zu inputs replayed\n", argv[1], files.size());
    return 0;
}
