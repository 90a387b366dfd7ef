#pragma once

// The command line of every executable in demos/: one parser (Boost.Program_options) and one set of
// conventions, documented in docs/command-line.md.
// - Options are long only (`--name value` or `--name=value`); there are no short options, so a value may
//   start with '-': `--start 0 -2 1` gives three numbers. `-h` is read as `--help`.
// - Booleans are bare flags (`--quiet`); a default-on feature is turned off by `--no-NAME`.
// - Lists and points are several values after one option (`--kinds paper-boxes forest`, `--goal 1 2 3`).
// - Every value is checked when it is read: a number must parse whole and be finite, an integer is digits
//   only, and both must lie in the option's range; a choice must be one of its names.
// - `--help` prints the usage and the exit status is 0; a bad command line prints one line naming the
//   option and the value, "PROGRAM: MESSAGE (see --help)", and the exit status is kUsageError (2).

#include <ompl_mav/environment/World.h>
#include <ompl_mav/environment/WorldGenerators.h>

#include <boost/program_options.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ompl_mav::cli
{

/** Width of --help (characters). */
constexpr unsigned kLineLength = 110;

/** Exit status of a bad command line (an unknown option, a missing or bad value). */
constexpr int kUsageError = 2;

/** A bad command line; the message names the option and the value given. */
class UsageError : public std::invalid_argument
{
public:
    using std::invalid_argument::invalid_argument;
};

/** The values an option accepts: a number in [lo, hi], or (lo, hi] when `openLow`. */
struct Range
{
    double lo{-std::numeric_limits<double>::max()};
    double hi{std::numeric_limits<double>::max()};
    bool openLow{false};

    /** (0, hi] */
    static Range positive(double hi) { return {0.0, hi, true}; }
    /** [0, hi] */
    static Range nonNegative(double hi) { return {0.0, hi, false}; }
    /** [lo, hi] */
    static Range closed(double lo, double hi) { return {lo, hi, false}; }
    bool contains(double v) const { return (openLow ? v > lo : v >= lo) && v <= hi; }
    /** "(0, 2]" */
    std::string text() const;
};

/** `text` as a finite number (the whole text; "1e-3" is fine, "1x", "nan" and "inf" are not). */
double parseNumber(const std::string& option, const std::string& text);
/** `text` as a non-negative integer in [0, 2^64): digits only, no sign. */
std::uint64_t parseInteger(const std::string& option, const std::string& text);

/** One titled group of options in --help, each bound to the variable that receives its value (the
 *  variable's value before parsing is the default). Names are given without the leading "--". */
class OptionGroup
{
public:
    explicit OptionGroup(const std::string& caption) : description_(caption, kLineLength, kLineLength / 2) {}

    /** A bare flag: `target` becomes true when given. */
    OptionGroup& flag(const char* name, bool& target, const char* help);
    /** `--no-NAME` turns off a default-on `target`. */
    OptionGroup& negatedFlag(const char* name, bool& target, const char* help);
    /** Any text, the empty text included; `valueName` names it in --help. */
    OptionGroup& text(const char* name, std::string& target, const char* help,
                      const char* valueName = "FILE");
    /** One of `choices`. */
    OptionGroup& choice(const char* name, std::string& target, std::vector<std::string> choices,
                        const char* help);
    OptionGroup& number(const char* name, double& target, Range range, const char* help);
    OptionGroup& integer(const char* name, unsigned& target, unsigned lo, unsigned hi, const char* help);
    OptionGroup& integer(const char* name, std::uint64_t& target, std::uint64_t lo, std::uint64_t hi,
                         const char* help);
    /** Three numbers x y z, each within `range`. */
    OptionGroup& point(const char* name, std::optional<Eigen::Vector3d>& target, Range range,
                       const char* help);
    /** One or more names, each one of `choices` (if not empty); a value may also list names separated by
     *  commas. */
    OptionGroup& list(const char* name, std::vector<std::string>& target, std::vector<std::string> choices,
                      const char* help);

    const boost::program_options::options_description& description() const { return description_; }

private:
    boost::program_options::options_description description_;
};

/** An executable's command line: its usage line, its option groups, and parsing. */
class CommandLine
{
public:
    /** `usage`: the first lines of --help ("usage: mav_plan [options]\n" and a sentence). */
    CommandLine(std::string program, std::string usage);

    /** A new group shown under `caption` in --help (in the order of the calls). */
    OptionGroup& group(const std::string& caption);
    /** Words that are not options (mav_benchmark's problem file): at most `max` of them. */
    void positional(const char* name, std::vector<std::string>& target, unsigned max, const char* help);
    /** A check run after every value was read (options that need each other); throws UsageError. */
    void check(std::function<void()> validate) { checks_.push_back(std::move(validate)); }

    /** Parses argv into the bound variables. Returns false after printing --help (exit 0). Throws
     *  UsageError for a bad command line. */
    bool parse(int argc, const char* const argv[]);
    /** parse(), for main: an exit status when the program must stop now (0 after --help; kUsageError
     *  after printing the error to stderr), std::nullopt to go on. */
    std::optional<int> parseOrExit(int argc, const char* const argv[]);
    /** Whether the option was on the command line (not only its default). */
    bool given(const std::string& name) const { return given_.count(name) > 0; }
    std::string help() const;
    const std::string& program() const { return program_; }

private:
    std::string program_, usage_;
    std::deque<OptionGroup> groups_;
    boost::program_options::options_description positionalDescription_;
    boost::program_options::positional_options_description positionals_;
    std::string positionalName_;
    std::vector<std::function<void()>> checks_;
    std::map<std::string, int> given_;
};

// Options shared by several executables, defined once.

/** The world to fly or plan in: generated (--world, --seed) or an OctoMap file (--map with --start and
 *  --goal). A given --start or --goal replaces the generated world's. */
struct WorldOptions
{
    std::string world;
    std::uint64_t seed{0};
    std::string map;
    std::optional<Eigen::Vector3d> start, goal;
    double radius{0.3};                    ///< vehicle radius (m)
    std::string checker{"distance-field"}; ///< collision backend: "fcl" or "distance-field"
    double forestDensity{kForestDensity};  ///< `forest` pillars per m^2 (makeForest)
};

/** Largest --radius (m): the generated worlds leave room for their obstacles only up to about this. */
constexpr double kMaxRadius = 2.0;
/** Largest |coordinate| (m) of --start and --goal. */
constexpr double kMaxCoordinate = 1e6;

/** --world (one of `worlds`; the default is `options.world`), --seed, --map, --start, --goal, --radius,
 *  --forest-density (when `worlds` has forest) and, with `withChecker`, --checker; and the check that --map
 *  comes with --start and --goal. */
void addWorldOptions(CommandLine& commandLine, WorldOptions& options, const std::vector<std::string>& worlds,
                     bool withChecker);
/** --forest-density X: the `forest`'s pillars per m^2 (makeForest; default 0.1875, 150 pillars). */
OptionGroup& addForestDensity(OptionGroup& group, double& density);
/** --seed N alone (programs whose world kind is fixed). */
OptionGroup& addSeed(OptionGroup& group, std::uint64_t& seed, const char* help);
/** --checker fcl|distance-field: the collision backend (ompl_mav::parseCollisionBackend reads it). */
OptionGroup& addChecker(OptionGroup& group, std::string& checker, const char* help);
/** The generated world (at `resolution` m, radius from the options) with --start/--goal applied, or the
 *  OctoMap file with its metric bounds. */
World loadWorld(const WorldOptions& options, double resolution);

/** --plan-time S: the planning budget (s), in (0, max]. */
OptionGroup& addPlanTime(OptionGroup& group, double& seconds, double max, const char* help);
/** --smooth-time S: the smoothing budget (s), in [0, max] (0 turns smoothing off where the help says so). */
OptionGroup& addSmoothTime(OptionGroup& group, double& seconds, double max, const char* help);
/** --instances N: MultiRRTstar instances, 1..64 (MultiRRTstar's declared range). */
OptionGroup& addInstances(OptionGroup& group, unsigned& instances, const char* help);
/** --worlds N: how many world seeds of each kind, 1..100000. */
OptionGroup& addWorlds(OptionGroup& group, unsigned& worlds, const char* help);
/** --first-seed S: the first world seed of a sweep (the worlds are S..S+N-1). */
OptionGroup& addFirstSeed(OptionGroup& group, unsigned& seed, const char* help);
/** --kinds K...: generated world kinds (paper-boxes, forest, office, storeys). */
OptionGroup& addKinds(OptionGroup& group, std::vector<std::string>& kinds, const char* help);
/** --resolution M: OctoMap resolution of the generated worlds (m), in [0.02, 1]. */
OptionGroup& addResolution(OptionGroup& group, double& resolution, const char* help);
/** --clock thread_cpu|wall|deterministic: the clock of the flight's planning budgets and latency. */
OptionGroup& addClock(OptionGroup& group, std::string& clock, const char* help);
/** --out FILE: the program's single output. */
OptionGroup& addOut(OptionGroup& group, std::string& file, const char* help, const char* valueName = "FILE");

/** Largest planning or smoothing budget (s) any option accepts. */
constexpr double kMaxBudget = 3600.0;
/** The generated world kinds. */
const std::vector<std::string>& worldKinds();

} // namespace ompl_mav::cli
