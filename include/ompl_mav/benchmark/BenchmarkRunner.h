#pragma once

#include <ompl_mav/benchmark/BenchmarkConfig.h>
#include <ompl_mav/environment/World.h>

#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>

#include <cstdint>
#include <string>
#include <vector>

namespace ompl_mav
{

/** World `index` (0-based) of a problem file: generated from seed `config.seed + index` with the file's
 *  resolution and robot radius, or the map file with the file's volume; start and goal from the file
 *  when it sets them, then the file's scan_noise (applyScanNoise seeded by the world seed) if it is set.
 *  Throws std::runtime_error naming the map on a load failure. */
World makeConfigWorld(const BenchmarkConfig& config, unsigned index);

/** The SpaceInformation of a world for this problem file (makeSpaceInformation with the file's robot
 *  radius and motion step, and the file's checker). */
ompl::base::SpaceInformationPtr makeConfigSpace(const BenchmarkConfig& config, const World& world);

/** Planner `index` of the file on `si`, parameters set, named `name` (its name in makeConfigPlanners()).
 *  Throws like makeConfigPlanners(). */
ompl::base::PlannerPtr makeConfigPlanner(const BenchmarkConfig& config, unsigned index,
                                         const ompl::base::SpaceInformationPtr& si, const World& world,
                                         const std::string& name);

/** The names of the file's planner instances (registry name or `name =`, duplicates suffixed _2, _3, ...),
 *  without a world. */
std::vector<std::string> configPlannerNames(const BenchmarkConfig& config);

/** The file's planners on `si`, parameters set; duplicate names get suffixes _2, _3, ... Throws
 *  ConfigError naming the file, line and key of an unknown parameter or rejected value. */
std::vector<ompl::base::PlannerPtr> makeConfigPlanners(const BenchmarkConfig& config,
                                                       const ompl::base::SpaceInformationPtr& si,
                                                       const World& world);

/** The experiment of world `index` with config.checker: NAME-seedK, or NAME-CHECKER-seedK when the file
 *  lists several checkers. */
std::string experimentName(const BenchmarkConfig& config, unsigned index);

/** Where that experiment's log goes: `OUTPUT/EXPERIMENT.log`, EXPERIMENT being experimentName(). */
std::string benchmarkLogPath(const BenchmarkConfig& config, unsigned index);

/** Part `index` of `count` (0 <= index < count) of a problem file's runs; 0/1 is the whole file. */
struct Shard
{
    unsigned index{0};
    unsigned count{1};
    bool whole() const { return count == 1; }
};

/** Parses "K/N" (0 <= K < N); throws std::invalid_argument naming the shard and the text otherwise. */
Shard parseShard(const std::string& text);

/** The seed of one run, in [1, 2147483562]: 1 + (h mod 2147483562), h the FNV-1a 64-bit hash of the text
 *  "WORLDSEED/PLANNER/RUN" (PLANNER the planner instance's name, RUN its 0-based run index) passed through
 *  splitmix64's finaliser (h ^= h >> 30; h *= 0xbf58476d1ce4e5b9; h ^= h >> 27; h *= 0x94d049bb133111eb;
 *  h ^= h >> 31; arithmetic modulo 2^64). The checker does not
 *  enter: the runs of one planner on one world draw the same samples with every checker. */
std::uint32_t runSeed(std::uint64_t worldSeed, const std::string& planner, unsigned run);

/** One run of a problem file, the unit of its split into shards. */
struct BenchmarkUnit
{
    unsigned shard{0};          ///< the shard that runs it
    unsigned world{0};          ///< world index (world seed - config.seed)
    std::uint64_t worldSeed{0}; ///< config.seed + world
    std::string checker;        ///< the checker of its experiment
    std::string experiment;     ///< experimentName() of (world, checker)
    unsigned planner{0};        ///< index in config.planners
    std::string plannerName;    ///< the instance's name (as in the log, without "geometric_")
    unsigned run{0};            ///< 0-based run index of the planner in its experiment
    std::uint32_t seed{0};      ///< runSeed(worldSeed, plannerName, run)
};

/**
 * Every run of the problem file in the order of the whole run (world, then checker in file order, then
 * planner in file order, then run index), each with its shard of `count`: run u of U goes to shard
 * floor(u * count / U), so the shards are consecutive blocks whose sizes differ by at most one.
 */
std::vector<BenchmarkUnit> benchmarkUnits(const BenchmarkConfig& config, unsigned count);

/** The split as text, one tab-separated line per run after a header line
 *  (`shard experiment world_seed checker planner run run_seed`). */
std::string shardPlanText(const std::vector<BenchmarkUnit>& units);

/** The log of experiment `index` in shard `shard`: benchmarkLogPath() for the whole file, else
 *  `OUTPUT/EXPERIMENT.shard-K-of-N.log`. */
std::string benchmarkLogPath(const BenchmarkConfig& config, unsigned index, const Shard& shard);

/** The (planner, run index, run seed) of every run in an OMPL benchmark log written by runBenchmark (planner
 *  names as in the log, "geometric_NAME"); empty when the file is missing or is not a whole log (every
 *  planner block, every run row and the closing "." line). */
std::vector<BenchmarkUnit> readLogRuns(const std::string& path);

/** How runBenchmark() runs a problem file. */
struct BenchmarkOptions
{
    Shard shard;          ///< the part to run (the file's `shard` key when the caller does not override it)
    bool force{false};    ///< rerun experiments whose log is complete
    bool progress{false}; ///< a progress bar on stderr
};

/** What runBenchmark() did: the logs of the shard (written now or kept), and those it kept. */
struct BenchmarkResult
{
    std::vector<std::string> logs;
    std::vector<std::string> kept;
};

/**
 * Runs the problem file: one ompl::tools::Benchmark per world (time limit, memory limit and run count of
 * the file; first_solution = cost threshold +inf), writing one OMPL benchmark log per world with the real
 * OMPL version on its first line, loadable by ompl_benchmark_statistics. Per run it adds the properties
 * `time to first solution REAL` (s; from the planner's intermediate-solution reports, else from its
 * `best cost` progress samples, else the run's time when it solved in first-solution mode),
 * `first solution cost REAL`, `cost at 100 ms REAL`, `cost at 1 s REAL` (best cost reported by then; when
 * the time limit reaches that far), `collision checks INTEGER` (OctoMapValidityChecker queries), and, with
 * stage timing on, the stage times of StageTiming.h. A progress bar goes to stderr when `progress` is set.
 * Returns the log paths.
 */
std::vector<std::string> runBenchmark(const BenchmarkConfig& config, bool progress);

/**
 * The same for one shard, resumable. Every run is seeded alone before it starts: ompl::RNG::setSeed(run
 * seed), then a new planner instance is made (so its own RNG and samplers draw their seeds after it), and
 * the log records `run index INTEGER` and `run seed INTEGER` per run and `ompl_mav_version` per experiment.
 * Each log is written to a temporary name in the output directory and renamed once whole. An experiment
 * whose log exists and is complete (it holds exactly the runs, run indices and run seeds this shard has
 * to run for it) is kept, not rerun, unless options.force. Throws std::runtime_error naming the path when
 * the output directory cannot be created or written, or a log cannot be written.
 */
BenchmarkResult runBenchmark(const BenchmarkConfig& config, const BenchmarkOptions& options);

} // namespace ompl_mav
