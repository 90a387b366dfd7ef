#pragma once

// The fuzz targets' bodies, one function each taking the bytes of one input. The libFuzzer entry points
// (entry.cpp, built with OMPL_MAV_FUZZ) call them, and so does fuzz_replay (replay.cpp, built with the
// normal compiler) over the seed corpora and the regression inputs. Each returns 0 after a handled input
// (a result or a documented error); a crash, an unexpected exception type or a sanitizer report is a
// finding. docs/fuzzing.md describes each input format.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ompl_mav::fuzz
{

/** The bytes as a problem file given to parseBenchmarkConfig(std::istream&, ...). */
int problemFile(const std::uint8_t* data, std::size_t size);
/** The bytes as a map file given to loadOctoMapFromBytes (.bt when they start with the binary header,
 *  .ot otherwise), then the loaded tree's bounds and a lookup. */
int octoMap(const std::uint8_t* data, std::size_t size);
/** The bytes as one executable's command line: lines are words, the first names the program. */
int commandLine(const std::uint8_t* data, std::size_t size);
/** The bytes as a planning problem on a tiny world, run through AdaptiveRRTstar, MultiRRTstar,
 *  ILQRSmoother and BSplineTrajectory with a tiny budget. */
int planning(const std::uint8_t* data, std::size_t size);

/** One target by name ("problem_file", "octomap", "command_line", "planning"), or null. */
using Target = int (*)(const std::uint8_t*, std::size_t);
Target targetByName(const std::string& name);
/** The names of every target. */
const std::vector<std::string>& targetNames();

} // namespace ompl_mav::fuzz
