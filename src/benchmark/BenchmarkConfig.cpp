#include <ompl_mav/benchmark/BenchmarkConfig.h>

#include <ompl_mav/planners/ClearanceObjective.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <boost/filesystem/path.hpp>
#include <boost/program_options.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

namespace ompl_mav
{
namespace po = boost::program_options;

namespace
{

std::string trim(const std::string& s)
{
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos)
        return {};
    const auto e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}

/** A `key = value` line of the file with its full key (section.key) and line number. */
struct Entry
{
    std::string key;
    std::string value;
    int line;
};

/**
 * Boost.Program_options parses the file but reports no line numbers, so this scan reads the same syntax
 * (sections, `key = value`, `#` comments) to map each option to its line and to reject what the parser
 * would reject, with the line.
 */
struct Scan
{
    std::vector<Entry> entries;
    std::map<std::string, int> sectionLines;
    std::string text; ///< the file with its section headers written `[name]` (the parser reads spaces)
};

Scan scan(const std::string& text, const std::string& file)
{
    static const std::set<std::string> sections{"problem", "benchmark", "planner"};
    Scan out;
    std::istringstream in(text);
    std::string raw, section;
    int line = 0;
    while (std::getline(in, raw))
    {
        ++line;
        const std::string s = trim(raw.substr(0, raw.find('#')));
        out.text +=
            (s.empty() || s.front() != '[' ? raw : "[" + trim(s.substr(1, s.size() - 2)) + "]") + "\n";
        if (s.empty())
            continue;
        if (s.front() == '[')
        {
            if (s.back() != ']')
                throw ConfigError(file, line, "", "malformed section header '" + s + "'");
            section = trim(s.substr(1, s.size() - 2));
            if (sections.count(section) == 0)
                throw ConfigError(file, line, "",
                                  "unknown section [" + section +
                                      "] (expected [problem], [benchmark] or [planner])");
            if (out.sectionLines.count(section) != 0)
                throw ConfigError(file, line, "",
                                  "section [" + section + "] repeated (first at line " +
                                      std::to_string(out.sectionLines[section]) + ")");
            out.sectionLines[section] = line;
            continue;
        }
        const auto eq = s.find('=');
        if (eq == std::string::npos)
            throw ConfigError(file, line, "", "malformed line '" + s + "' (expected key = value)");
        const std::string key = trim(s.substr(0, eq));
        if (key.empty())
            throw ConfigError(file, line, "", "empty key in '" + s + "'");
        if (section.empty())
            throw ConfigError(file, line, key, "key outside a section");
        out.entries.push_back({section + "." + key, trim(s.substr(eq + 1)), line});
    }
    return out;
}

enum class Kind
{
    Text,
    Real,
    Count,
    Seed,
    Flag
};

const char* describe(Kind kind)
{
    switch (kind)
    {
    case Kind::Text:
        return "a string";
    case Kind::Real:
        return "a real number";
    case Kind::Count:
        return "a positive integer";
    case Kind::Seed:
        return "a non-negative integer";
    case Kind::Flag:
        return "true or false";
    }
    return "";
}

const std::map<std::string, Kind>& keyKinds()
{
    static const std::map<std::string, Kind> kinds = []
    {
        std::map<std::string, Kind> k{{"problem.name", Kind::Text},
                                      {"problem.world", Kind::Text},
                                      {"problem.seed", Kind::Seed},
                                      {"problem.worlds", Kind::Count},
                                      {"problem.robot_radius", Kind::Real},
                                      {"problem.resolution", Kind::Real},
                                      {"problem.motion_step", Kind::Real},
                                      {"problem.checker", Kind::Text},
                                      {"problem.objective", Kind::Text},
                                      {"problem.safety_clearance", Kind::Real},
                                      {"problem.clearance_weight", Kind::Real},
                                      {"problem.scan_noise", Kind::Real},
                                      {"benchmark.time_limit", Kind::Real},
                                      {"benchmark.mem_limit", Kind::Real},
                                      {"benchmark.run_count", Kind::Count},
                                      {"benchmark.output", Kind::Text},
                                      {"benchmark.shard", Kind::Text},
                                      {"benchmark.first_solution", Kind::Flag},
                                      {"benchmark.stage_timing", Kind::Flag}};
        for (const char* point : {"start", "goal", "volume.min", "volume.max"})
            for (const char* axis : {"x", "y", "z"})
                k[std::string("problem.") + point + "." + axis] = Kind::Real;
        return k;
    }();
    return kinds;
}

/** The values a real-valued key accepts: [lo, hi], or (lo, hi] when `openLow`, and why the bound is there. */
struct Bounds
{
    double lo;
    double hi;
    bool openLow;
    const char* why;
};

/** Largest |coordinate| (m) of a start, goal or volume corner. */
constexpr double kMaxCoordinate = 1e6;
/** Most runs of one experiment (run_count x planners): OMPL's Benchmark keeps every run in memory. */
constexpr unsigned long long kMaxRunsPerExperiment = 1000000;

const std::map<std::string, Bounds>& realBounds()
{
    static const std::map<std::string, Bounds> bounds{
        {"problem.robot_radius",
         {0.0, 2.0, true, "the generated worlds leave room for their obstacles up to 2 m"}},
        {"problem.resolution", {0.02, 1.0, false, "voxel size of the generated worlds"}},
        {"problem.motion_step", {1e-3, 2.0, false, "collision checks per metre are bounded"}},
        {"problem.safety_clearance", {0.0, 5.0, true, "the planners' declared safety_clearance range"}},
        {"problem.clearance_weight", {0.0, 1e6, false, ""}},
        {"benchmark.time_limit", {0.0, 3600.0, true, "at most an hour per run"}},
        {"benchmark.mem_limit", {0.0, 1048576.0, true, "MB"}}};
    return bounds;
}

std::string boundsText(const Bounds& b)
{
    return (b.openLow ? "(" : "[") + args::text(b.lo) + ", " + args::text(b.hi) + "]";
}

po::options_description makeDescription()
{
    po::options_description desc("mav_benchmark problem file");
    for (const auto& [key, kind] : keyKinds())
    {
        switch (kind)
        {
        case Kind::Text:
            desc.add_options()(key.c_str(), po::value<std::string>());
            break;
        case Kind::Real:
            desc.add_options()(key.c_str(), po::value<double>());
            break;
        case Kind::Count:
        case Kind::Seed:
            desc.add_options()(key.c_str(), po::value<long long>());
            break;
        case Kind::Flag:
            desc.add_options()(key.c_str(), po::value<bool>());
            break;
        }
    }
    return desc;
}

std::string directoryOf(const std::string& file)
{
    const boost::filesystem::path dir = boost::filesystem::path(file).parent_path();
    return dir.empty() ? std::string(".") : dir.string();
}

} // namespace

ConfigError::ConfigError(const std::string& file, int line, const std::string& key,
                         const std::string& message)
    : std::runtime_error(file + ":" + std::to_string(line) + ": " +
                         (key.empty() ? "" : "key '" + key + "': ") + message),
      file_(file), line_(line), key_(key)
{
}

const std::vector<std::string>& generatedWorldNames()
{
    static const std::vector<std::string> names{"paper-boxes", "forest", "office", "storeys"};
    return names;
}

const std::vector<std::string>& checkerNames()
{
    static const std::vector<std::string> names{"fcl", "distance-field"};
    return names;
}

bool BenchmarkConfig::isMapFile() const
{
    return std::find(generatedWorldNames().begin(), generatedWorldNames().end(), world) ==
           generatedWorldNames().end();
}

BenchmarkConfig parseBenchmarkConfig(const std::string& path)
{
    std::ifstream in(path);
    if (!in)
        throw ConfigError(path, 0, "", "cannot read the problem file");
    return parseBenchmarkConfig(in, path);
}

namespace
{

/** The values of one problem file, key by key (options in file order), then the checks across keys. */
class Parser
{
public:
    Parser(const std::string& file, const Scan& scanned) : file_(file), scanned_(scanned)
    {
        config_.file = file;
    }

    void option(const po::options_description& desc, const po::option& option, const Entry& entry);
    BenchmarkConfig finish();

private:
    [[noreturn]] void bad(int line, const std::string& key, const std::string& why) const
    {
        throw ConfigError(file_, line, key, why);
    }
    int sectionLine(const std::string& key) const
    {
        const auto it = scanned_.sectionLines.find(key.substr(0, key.find('.')));
        return it == scanned_.sectionLines.end() ? 0 : it->second;
    }
    std::optional<Eigen::Vector3d> point(const std::string& stem) const
    {
        const auto it = points_.find("problem." + stem);
        return it == points_.end() ? std::nullopt : std::optional<Eigen::Vector3d>(it->second);
    }

    void plannerLine(const std::string& key, const std::string& value, int line);
    void real(const std::string& key, double x, const std::string& value, int line);
    void bounded(const std::string& key, double x, const std::string& value, int line);
    void text(const std::string& key, const std::string& s, int line);
    void checkers(const std::string& key, const std::string& s, int line);
    void checkPoints();
    void checkWorld();
    void checkVolume();
    void checkSizes();
    void checkPlanners();

    const std::string& file_;
    const Scan& scanned_;
    BenchmarkConfig config_;
    std::map<std::string, int> seen_;
    std::map<std::string, Eigen::Vector3d> points_;
    std::map<std::string, int> pointAxes_;
    std::map<std::string, int> pointLines_;
};

void Parser::plannerLine(const std::string& key, const std::string& value, int line)
{
    const std::string rest = key.substr(8);
    const auto dot = rest.find('.');
    const std::string type = rest.substr(0, dot);
    if (!PlannerRegistry::defaults().has(type))
    {
        std::string known;
        for (const std::string& name : PlannerRegistry::defaults().names())
            known += (known.empty() ? "" : ", ") + name;
        bad(line, key, "unknown planner '" + type + "' (known: " + known + ")");
    }
    if (dot == std::string::npos)
    {
        if (!value.empty())
            bad(line, key,
                "a planner line takes no value (write '" + type + " =' and set parameters as '" + type +
                    ".parameter = value')");
        config_.planners.push_back({type, line, {}});
        return;
    }
    const std::string parameter = rest.substr(dot + 1);
    auto instance = std::find_if(config_.planners.rbegin(), config_.planners.rend(),
                                 [&](const PlannerConfig& p) { return p.type == type; });
    if (instance == config_.planners.rend())
        bad(line, key, "parameter of planner '" + type + "' before any '" + type + " =' line");
    if (value.empty())
        bad(line, key, "empty value");
    instance->parameters.push_back({parameter, value, file_, line});
}

void Parser::real(const std::string& key, double x, const std::string& value, int line)
{
    if (!std::isfinite(x))
        bad(line, key, "value must be finite, got '" + value + "'");
    const auto axisDot = key.rfind('.');
    const std::string stem = key.substr(0, axisDot);
    if (stem == "problem.start" || stem == "problem.goal" || stem == "problem.volume.min" ||
        stem == "problem.volume.max")
    {
        if (std::abs(x) > kMaxCoordinate)
            bad(line, key, "value must be in [-1e+06, 1e+06] m, got '" + value + "'");
        const int axis = key.back() - 'x';
        points_.try_emplace(stem, Eigen::Vector3d::Zero());
        points_[stem][axis] = x;
        pointAxes_[stem] |= 1 << axis;
        pointLines_.try_emplace(stem, line);
    }
    else if (key == "problem.scan_noise")
    {
        if (!(x >= 0.0 && x < 1.0))
            bad(line, key, "value must be a fraction in [0, 1), got '" + value + "'");
        config_.scanNoise = x;
    }
    else
        bounded(key, x, value, line);
}

void Parser::bounded(const std::string& key, double x, const std::string& value, int line)
{
    const Bounds& b = realBounds().at(key);
    if ((b.openLow ? !(x > b.lo) : !(x >= b.lo)) || !(x <= b.hi))
        bad(line, key,
            "value must be in " + boundsText(b) + ", got '" + value + "'" +
                (*b.why ? std::string(" (") + b.why + ")" : std::string()));
    if (key == "problem.robot_radius")
        config_.robotRadius = x;
    else if (key == "problem.resolution")
        config_.resolution = x;
    else if (key == "problem.motion_step")
        config_.motionStep = x;
    else if (key == "benchmark.time_limit")
        config_.timeLimit = x;
    else if (key == "benchmark.mem_limit")
        config_.memLimit = x;
    else if (key == "problem.safety_clearance")
        config_.safetyClearance = x;
    else
        config_.clearanceWeight = x;
}

void Parser::checkers(const std::string& key, const std::string& s, int line)
{
    std::vector<std::string> listed;
    std::istringstream words(s);
    for (std::string word; std::getline(words, word, ',');)
    {
        std::istringstream names(word);
        for (std::string name; names >> name;)
        {
            if (std::find(checkerNames().begin(), checkerNames().end(), name) == checkerNames().end())
                bad(line, key, "unknown checker '" + name + "'");
            if (std::find(listed.begin(), listed.end(), name) != listed.end())
                bad(line, key, "checker '" + name + "' listed twice");
            listed.push_back(name);
        }
    }
    if (listed.empty())
        bad(line, key, "empty value");
    config_.checkers = listed;
    config_.checker = listed.front();
}

void Parser::text(const std::string& key, const std::string& s, int line)
{
    if (s.empty())
        bad(line, key, "empty value");
    if (key == "problem.name")
        config_.name = s;
    else if (key == "problem.world")
        config_.world = s;
    else if (key == "problem.objective")
    {
        if (std::find(objectiveNames().begin(), objectiveNames().end(), s) == objectiveNames().end())
            bad(line, key, "unknown objective '" + s + "' (known: length, clearance)");
        config_.objective = s;
    }
    else if (key == "problem.checker")
        checkers(key, s, line);
    else if (key == "benchmark.shard")
    {
        unsigned k = 0, n = 0;
        char rest = 0;
        if (std::sscanf(s.c_str(), "%u/%u%c", &k, &n, &rest) != 2 || s[0] == '-' || n < 1 || k >= n)
            bad(line, key, "expected K/N with 0 <= K < N, got '" + s + "'");
        config_.shard = s;
    }
    else
        config_.output = s;
}

void Parser::option(const po::options_description& desc, const po::option& option, const Entry& entry)
{
    const std::string& key = entry.key;
    const int line = entry.line;
    if (option.string_key != key)
        bad(line, key, "internal error: parser read '" + option.string_key + "'");
    const std::string value = option.value.empty() ? std::string() : option.value.front();
    if (key.rfind("planner.", 0) == 0)
    {
        plannerLine(key, value, line);
        return;
    }

    const auto kind = keyKinds().find(key);
    if (option.unregistered || kind == keyKinds().end())
        bad(line, key, "unknown key");
    if (seen_.count(key) != 0)
        bad(line, key, "duplicate key (first at line " + std::to_string(seen_[key]) + ")");
    seen_[key] = line;

    if (value.empty() && kind->second == Kind::Flag)
        bad(line, key, "empty value (expected true or false)");
    po::parsed_options single(&desc);
    single.options.push_back(option);
    po::variables_map vm;
    try
    {
        po::store(single, vm);
    }
    catch (const po::error&)
    {
        bad(line, key, "malformed value '" + value + "' (expected " + describe(kind->second) + ")");
    }
    const po::variable_value& v = vm[key];
    switch (kind->second)
    {
    case Kind::Real:
        real(key, v.as<double>(), value, line);
        break;
    case Kind::Count:
    {
        const long long x = v.as<long long>();
        const long long most = key == "problem.worlds" ? 100000 : 1000000;
        if (x < 1 || x > most)
            bad(line, key,
                "value must be an integer in [1, " + std::to_string(most) + "], got '" + value + "'");
        (key == "problem.worlds" ? config_.worlds : config_.runCount) = static_cast<unsigned>(x);
        break;
    }
    case Kind::Seed:
    {
        const long long x = v.as<long long>();
        if (x < 0)
            bad(line, key, "value must be a non-negative integer, got '" + value + "'");
        config_.seed = static_cast<std::uint64_t>(x);
        break;
    }
    case Kind::Flag:
        (key == "benchmark.first_solution" ? config_.firstSolution : config_.stageTiming) = v.as<bool>();
        break;
    case Kind::Text:
        text(key, v.as<std::string>(), line);
        break;
    }
}

void Parser::checkPoints()
{
    for (const auto& [stem, axes] : pointAxes_)
        for (int axis = 0; axis < 3; ++axis)
            if ((axes & (1 << axis)) == 0)
                bad(pointLines_[stem], stem + "." + static_cast<char>('x' + axis),
                    "missing required key (" + stem.substr(8) + " needs x, y and z)");
    config_.start = point("start");
    config_.goal = point("goal");
    config_.startLine = config_.start ? pointLines_["problem.start"] : seen_["problem.world"];
    config_.goalLine = config_.goal ? pointLines_["problem.goal"] : seen_["problem.world"];
    config_.volumeMin = point("volume.min");
    config_.volumeMax = point("volume.max");
}

void Parser::checkWorld()
{
    const int worldLine = seen_["problem.world"];
    if (config_.name.empty())
        config_.name = config_.world;
    if (config_.isMapFile())
    {
        const std::string& w = config_.world;
        const bool octomapFile = w.size() > 3 && (w.compare(w.size() - 3, 3, ".bt") == 0 ||
                                                  w.compare(w.size() - 3, 3, ".ot") == 0);
        if (!octomapFile)
            bad(worldLine, "problem.world",
                "unknown world '" + w +
                    "' (expected paper-boxes, forest, office, storeys or a .bt/.ot map file)");
        if (boost::filesystem::path(w).is_relative())
            config_.world = (boost::filesystem::path(directoryOf(file_)) / w).string();
        for (const char* stem : {"volume.min", "volume.max", "start", "goal"})
            if (!point(stem))
                bad(worldLine, std::string("problem.") + stem + ".x",
                    std::string("missing required key (a map file needs ") + stem + ".x/y/z)");
        if (config_.worlds != 1)
            bad(seen_["problem.worlds"], "problem.worlds",
                "a map file is one world: worlds must be 1 (use run_count for repetitions)");
    }
    else if (config_.volumeMin || config_.volumeMax)
    {
        const std::string key = config_.volumeMin ? "problem.volume.min" : "problem.volume.max";
        bad(pointLines_[key], key,
            "volume is set by the generated world '" + config_.world + "' (only maps take a volume)");
    }
}

void Parser::checkVolume()
{
    if (!config_.volumeMin || !config_.volumeMax)
        return;
    if (!((config_.volumeMin->array() < config_.volumeMax->array()).all()))
        bad(pointLines_["problem.volume.max"], "problem.volume.max",
            "volume.max must exceed volume.min on every axis");
    for (const char* stem : {"start", "goal"})
    {
        const Eigen::Vector3d p = *point(stem);
        if ((p.array() < config_.volumeMin->array()).any() || (p.array() > config_.volumeMax->array()).any())
            bad(pointLines_[std::string("problem.") + stem], std::string("problem.") + stem,
                std::string(stem) + " lies outside the volume");
    }
}

void Parser::checkSizes()
{
    if (config_.motionStep > config_.robotRadius)
        bad(seen_.count("problem.motion_step") ? seen_["problem.motion_step"] : seen_["problem.robot_radius"],
            "problem.motion_step",
            "motion_step (" + args::text(config_.motionStep) + " m) must not exceed robot_radius (" +
                args::text(config_.robotRadius) + " m): a longer step can pass through an obstacle");
    if (config_.start && config_.goal && (*config_.start - *config_.goal).norm() < 1e-6)
        bad(pointLines_["problem.goal"], "problem.goal",
            "goal coincides with start: there is no path to plan");
    const unsigned long long runs =
        static_cast<unsigned long long>(config_.runCount) * config_.planners.size();
    if (runs > kMaxRunsPerExperiment)
        bad(seen_["benchmark.run_count"], "benchmark.run_count",
            "run_count x planners = " + std::to_string(runs) + " runs per world, more than " +
                std::to_string(kMaxRunsPerExperiment));
}

/** Sets every planner's parameters on a planner of its type in a plain R^3 space, so that a bad value is
 *  an error of the file, with its line, before any world is made or log written. */
void Parser::checkPlanners()
{
    auto space = std::make_shared<ompl::base::RealVectorStateSpace>(3);
    space->setBounds(-1.0, 1.0);
    auto si = std::make_shared<ompl::base::SpaceInformation>(space);
    si->setStateValidityChecker([](const ompl::base::State*) { return true; });
    for (const PlannerConfig& pc : config_.planners)
    {
        if (pc.parameters.empty())
            continue;
        const ompl::base::PlannerPtr planner = PlannerRegistry::defaults().allocate(pc.type, si);
        for (const PlannerParameter& p : pc.parameters)
        {
            try
            {
                PlannerRegistry::setParameters(*planner, {{p.key, p.value, "", 0}});
            }
            catch (const std::exception& e)
            {
                const std::string what = e.what();
                const auto colon = what.find(": ");
                bad(p.line, "planner." + pc.type + "." + p.key,
                    colon == std::string::npos ? what : what.substr(colon + 2));
            }
        }
    }
}

BenchmarkConfig Parser::finish()
{
    for (const char* required : {"problem.world", "benchmark.time_limit", "benchmark.run_count"})
        if (seen_.count(required) == 0)
            bad(sectionLine(required), required, "missing required key");
    if (config_.planners.empty())
        bad(sectionLine("planner."), "planner", "no planner listed in [planner]");
    checkPoints();
    checkWorld();
    checkVolume();
    checkSizes();
    checkPlanners();
    if (config_.output.empty())
        config_.output = directoryOf(file_);
    else if (boost::filesystem::path(config_.output).is_relative())
        config_.output = (boost::filesystem::path(directoryOf(file_)) / config_.output).string();
    return config_;
}

} // namespace

void checkProblemStates(const BenchmarkConfig& config, const ompl::base::SpaceInformation& si,
                        const Eigen::Vector3d& start, const Eigen::Vector3d& goal)
{
    const auto brief = [](double x)
    {
        std::ostringstream out;
        out << x;
        return out.str();
    };
    ompl::base::ScopedState<> state(si.getStateSpace());
    for (const bool isStart : {true, false})
    {
        const Eigen::Vector3d& p = isStart ? start : goal;
        const std::string name = isStart ? "start" : "goal";
        const std::string key = isStart && config.start   ? "problem.start"
                                : !isStart && config.goal ? "problem.goal"
                                                          : "problem.world";
        for (int i = 0; i < 3; ++i)
            state[i] = p[i];
        const std::string where = " (" + brief(p.x()) + ", " + brief(p.y()) + ", " + brief(p.z()) + ")";
        if (!si.satisfiesBounds(state.get()))
            throw ConfigError(config.file, isStart ? config.startLine : config.goalLine, key,
                              name + where + " lies outside the world's bounds");
        if (!si.isValid(state.get()))
            throw ConfigError(config.file, isStart ? config.startLine : config.goalLine, key,
                              name + where + " is in collision for robot_radius " +
                                  brief(config.robotRadius) + " m");
    }
}

BenchmarkConfig parseBenchmarkConfig(std::istream& in, const std::string& file)
{
    std::ostringstream buffer;
    buffer << in.rdbuf();
    std::string text = buffer.str();
    // A UTF-8 byte order mark (as some editors write) is not part of the first line.
    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0)
        text.erase(0, 3);
    const Scan scanned = scan(text, file);

    const po::options_description desc = makeDescription();
    std::istringstream poInput(scanned.text);
    po::parsed_options parsed(&desc);
    try
    {
        parsed = po::parse_config_file(poInput, desc, /*allow_unregistered=*/true);
    }
    catch (const po::error& e)
    {
        throw ConfigError(file, 0, "", std::string("unreadable problem file: ") + e.what());
    }
    if (parsed.options.size() != scanned.entries.size())
        throw ConfigError(file, 0, "", "internal error: scan and parser disagree on the number of keys");

    Parser parser(file, scanned);
    for (std::size_t n = 0; n < parsed.options.size(); ++n)
        parser.option(desc, parsed.options[n], scanned.entries[n]);
    return parser.finish();
}

} // namespace ompl_mav
