#pragma once

#include <ompl_mav/benchmark/BenchmarkConfig.h>
#include <ompl_mav/environment/World.h>

#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>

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

} // namespace ompl_mav
