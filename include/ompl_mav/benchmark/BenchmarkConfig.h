#pragma once

#include <ompl_mav/planners/PlannerRegistry.h>

#include <ompl/base/SpaceInformation.h>

#include <Eigen/Core>

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ompl_mav
{

/** A problem-file error: what() reads "FILE:LINE: key 'KEY': MESSAGE" (LINE is the section header's line,
 *  or 0, for a key that is missing). */
class ConfigError : public std::runtime_error
{
public:
    ConfigError(const std::string& file, int line, const std::string& key, const std::string& message);
    const std::string& file() const { return file_; }
    int line() const { return line_; }
    const std::string& key() const { return key_; }

private:
    std::string file_;
    int line_;
    std::string key_;
};

/** One planner instance of the `[planner]` section: its registry name, the line of `name =`, and the
 *  `name.parameter = value` lines that followed it, in file order. */
struct PlannerConfig
{
    std::string type;
    int line{0};
    std::vector<PlannerParameter> parameters;
};

/**
 * A benchmark problem file: the INI format of OMPL.app's benchmark configurations (sections [problem],
 * [benchmark], [planner]; `#` starts a comment), extended for MAV worlds. Units: metres, seconds, MB.
 *
 * [problem]   name, world (paper-boxes | forest | office | storeys | path to a .bt/.ot map, relative to
 *             the file),
 *             seed (first world seed, default 0), worlds (how many seeds, default 1), robot_radius (0.3),
 *             resolution (voxel size of generated worlds, 0.1), motion_step (0.05), checker (fcl |
 * distance-field, or several separated by spaces or commas: each world then runs once per checker, in one
 * process, its experiment and log named NAME-CHECKER-seedN), objective (length | clearance:
 * ClearanceObjective, default length), safety_clearance (m: the clearance objective's band, 0.1 when not
 * given; when given, also the safety_clearance of every planner that declares one and does not set it),
 * clearance_weight (10: the clearance objective's weight), start.x/y/z and goal.x/y/z (default: the generated
 * world's; required for a map), volume.min.x/y/z and volume.max.x/y/z (required for a map; not allowed
 * otherwise), scan_noise (fraction in [0, 1), default 0: applyScanNoise on each world's OcTree, seeded by the
 * world seed; the start and goal given or the world's are kept clear of speckle). [benchmark] time_limit
 * (required), mem_limit (4096), run_count (required), output (directory of the logs, relative to the file;
 * default the file's directory), shard (K/N: only shard K of N of the runs, see BenchmarkRunner.h; the
 * command line overrides it), first_solution (false; true = cost threshold +inf), stage_timing (false;
 * true = time collision checking, sampling, nearest neighbours). [planner]   `rrtstar =` adds an instance;
 * `rrtstar.range = 2` sets a declared parameter of the latest rrtstar instance; `rrtstar.name = X` renames
 * it. At least one planner. Unknown sections and keys, duplicate keys, missing required keys and malformed or
 * out-of-range values throw ConfigError naming the file, the line and the key. Ranges: robot_radius (0, 2],
 * resolution [0.02, 1], motion_step [0.001, 2] and at most robot_radius, safety_clearance (0, 5],
 * clearance_weight [0, 1e6], time_limit (0, 3600], mem_limit (0, 1048576], worlds 1..100000, run_count
 * 1..1000000 (and run_count x planners at most 1e6), coordinates within 1e6 m; a given goal equal to the
 * given start is an error; every planner parameter is set on a planner of its type while parsing, so a
 * value its planner refuses is an error of its line. A UTF-8 byte order mark before the first line and
 * spaces inside a section header (`[ problem ]`) are accepted.
 */
struct BenchmarkConfig
{
    std::string file;
    std::string name;
    std::string world;
    std::uint64_t seed{0};
    unsigned worlds{1};
    double robotRadius{0.3};
    double resolution{0.1};
    double motionStep{0.05};
    std::string checker{"fcl"};               ///< the checker of this experiment (the first listed)
    std::vector<std::string> checkers{"fcl"}; ///< every checker listed, in file order
    std::string objective{"length"};          ///< optimization objective: length | clearance
    std::optional<double> safetyClearance;    ///< m: the clearance objective's band (0.1 unset)
    double clearanceWeight{10.0};             ///< the clearance objective's weight
    std::optional<Eigen::Vector3d> start;
    std::optional<Eigen::Vector3d> goal;
    std::optional<Eigen::Vector3d> volumeMin;
    std::optional<Eigen::Vector3d> volumeMax;
    int startLine{0};      ///< line of start.x/y/z (or of world when the world's start is used)
    int goalLine{0};       ///< line of goal.x/y/z (or of world)
    double scanNoise{0.0}; ///< fraction of surface voxels removed (and speckle added), see applyScanNoise

    double timeLimit{0.0};
    double memLimit{4096.0};
    unsigned runCount{0};
    std::string output;
    std::string shard; ///< "K/N" (0 <= K < N): run only shard K of N of the file's runs (BenchmarkRunner.h)
    bool firstSolution{false};
    bool stageTiming{false};

    std::vector<PlannerConfig> planners;

    /** Whether `world` names a map file rather than a generated world. */
    bool isMapFile() const;
};

/** Parses and validates a problem file; throws ConfigError (also when the file cannot be read). */
BenchmarkConfig parseBenchmarkConfig(const std::string& path);
/** The same from a stream; `file` names it in errors and anchors relative paths. */
BenchmarkConfig parseBenchmarkConfig(std::istream& in, const std::string& file);

/** Throws ConfigError naming the start (or goal) key and its line when `start` (or `goal`) lies outside the
 *  bounds of `si` or is invalid there (inside an obstacle for the vehicle's radius); the benchmark checks
 *  each world's start and goal so before it runs, and writes no log for an impossible problem. */
void checkProblemStates(const BenchmarkConfig& config, const ompl::base::SpaceInformation& si,
                        const Eigen::Vector3d& start, const Eigen::Vector3d& goal);

/** Worlds the benchmark generates by name. */
const std::vector<std::string>& generatedWorldNames();
/** Validity checkers the `checker` key accepts. */
const std::vector<std::string>& checkerNames();

} // namespace ompl_mav
