#include <ompl_mav/benchmark/BenchmarkRunner.h>
#include <ompl_mav/benchmark/StageTiming.h>
#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/PathClearance.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/OctoMapIO.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/ClearanceObjective.h>
#include <ompl_mav/planners/PlannerRegistry.h>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/config.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <octomap/OcTree.h>

#include <boost/filesystem.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>

#include <unistd.h>

namespace ompl_mav
{
namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace ot = ompl::tools;

namespace
{

std::string realString(double x)
{
    if (!std::isfinite(x))
        return "inf";
    std::ostringstream s;
    s.precision(9);
    s << x;
    return s.str();
}

/** Solutions (seconds since the run started, cost) reported through the problem definition's
 *  intermediate-solution callback; planners may report from several threads. */
class SolutionRecorder
{
public:
    void start()
    {
        std::lock_guard<std::mutex> lock(mutex_);
        start_ = std::chrono::steady_clock::now();
        cpuStart_ = processCpuSeconds();
        firstCpu_ = -1.0;
        solutions_.clear();
    }
    void record(double cost)
    {
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        const double cpu = processCpuSeconds();
        std::lock_guard<std::mutex> lock(mutex_);
        if (solutions_.empty())
            firstCpu_ = cpu - cpuStart_;
        solutions_.emplace_back(t, cost);
    }
    /** CPU time (s) of the whole process from start() to the first reported solution (< 0 if none): the
     *  planner's own work with the harness's sleeping threads, robust to the machine's load where the
     *  wall-clock times are not. */
    double cpuToFirstSolution() const
    {
        std::lock_guard<std::mutex> lock(mutex_);
        return firstCpu_;
    }
    std::vector<std::pair<double, double>> solutions() const
    {
        std::lock_guard<std::mutex> lock(mutex_);
        return solutions_;
    }

private:
    static double processCpuSeconds()
    {
        timespec ts{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
        return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    }

    mutable std::mutex mutex_;
    std::chrono::steady_clock::time_point start_{std::chrono::steady_clock::now()};
    double cpuStart_{0.0};
    double firstCpu_{-1.0};
    std::vector<std::pair<double, double>> solutions_;
};

/** Best cost among (time, cost) samples at or before `t`; +inf when there is none. */
double bestCostAt(const std::vector<std::pair<double, double>>& samples, double t)
{
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [time, cost] : samples)
        if (time <= t && cost < best)
            best = cost;
    return best;
}

/** The benchmark with the real OMPL version in its log, and run properties completed from the progress
 *  table for planners that do not report intermediate solutions. */
class MavBenchmark : public ot::Benchmark
{
public:
    MavBenchmark(og::SimpleSetup& setup, const std::string& name) : ot::Benchmark(setup, name) {}

    bool saveResultsToStream(std::ostream& out) const override
    {
        std::ostringstream text;
        if (!ot::Benchmark::saveResultsToStream(text))
            return false;
        std::string log = text.str();
        // Debian's OMPL 1.5.2 is built with an empty OMPL_VERSION: write the version from its parts.
        const std::string version = "OMPL version " + std::to_string(OMPL_MAJOR_VERSION) + "." +
                                    std::to_string(OMPL_MINOR_VERSION) + "." +
                                    std::to_string(OMPL_PATCH_VERSION);
        if (log.rfind("OMPL version", 0) == 0)
            log.replace(0, log.find('\n'), version);
        else
            log = version + "\n" + log;
        out << log;
        return static_cast<bool>(out);
    }

    /** Replaces the (only) planner, e.g. by a new instance made after its run's seed was set. */
    void replacePlanner(const ob::PlannerPtr& planner) { planners_.at(0) = planner; }

    /** Appends the planners and runs of `other` (the same experiment, other planners); the first one
     *  appended gives the header (host, start, setup). `runCount` is the problem file's run count. */
    void append(const MavBenchmark& other, unsigned runCount)
    {
        if (exp_.planners.empty())
            exp_ = other.exp_;
        else
        {
            exp_.planners.insert(exp_.planners.end(), other.exp_.planners.begin(), other.exp_.planners.end());
            exp_.totalDuration += other.exp_.totalDuration;
            // OMPL's setup text ends with the benchmarked planners' properties: add the other's.
            const std::string heading = "Properties of benchmarked planners:\n";
            const std::size_t at = other.exp_.setupInfo.find(heading);
            if (at != std::string::npos)
                exp_.setupInfo += other.exp_.setupInfo.substr(at + heading.size());
        }
        exp_.runCount = runCount;
    }

    void completeFromProgress(const std::vector<double>& costTimes, const std::vector<std::string>& costKeys,
                              bool firstSolution)
    {
        for (PlannerExperiment& planner : exp_.planners)
            for (std::size_t r = 0; r < planner.runs.size(); ++r)
            {
                RunProperties& run = planner.runs[r];
                std::vector<std::pair<double, double>> samples;
                if (r < planner.runsProgressData.size())
                    for (const auto& sample : planner.runsProgressData[r])
                    {
                        const auto t = sample.find("time REAL");
                        const auto c = sample.find("best cost REAL");
                        if (t == sample.end() || c == sample.end())
                            continue;
                        try
                        {
                            const double cost = std::stod(c->second);
                            if (std::isfinite(cost))
                                samples.emplace_back(std::stod(t->second), cost);
                        }
                        catch (const std::exception&)
                        {
                        }
                    }
                const bool solved = run["solved BOOLEAN"] == "1" || run["solved BOOLEAN"] == "true";
                if (run["time to first solution REAL"].empty() && solved)
                {
                    if (firstSolution)
                        run["time to first solution REAL"] = run["time REAL"];
                    else if (!samples.empty())
                        run["time to first solution REAL"] = realString(samples.front().first);
                    else
                        run.erase("time to first solution REAL");
                }
                else if (run["time to first solution REAL"].empty())
                    run.erase("time to first solution REAL");
                // Our clock starts in the pre-run event, OMPL's `time` a moment later, around solve(): a
                // first solution at the very end of a run can read later than the run's end by that gap (ms
                // under load). It cannot really come later, so it is capped at the run's time.
                if (run.count("time to first solution REAL") != 0 && !run["time REAL"].empty())
                {
                    try
                    {
                        const double first = std::stod(run["time to first solution REAL"]);
                        const double total = std::stod(run["time REAL"]);
                        if (first > total)
                            run["time to first solution REAL"] = run["time REAL"];
                    }
                    catch (const std::exception&)
                    {
                    }
                }
                for (std::size_t k = 0; k < costKeys.size(); ++k)
                    if (run.count(costKeys[k]) != 0 && run[costKeys[k]] == "inf" && !samples.empty())
                        run[costKeys[k]] = realString(bestCostAt(samples, costTimes[k]));
            }
    }
};

/** Progress on a terminal: worlds x planners x runs. */
class ProgressBar
{
public:
    ProgressBar(bool enabled, std::size_t total) : enabled_(enabled), total_(total) {}
    void step(unsigned world, unsigned worlds, const std::string& planner)
    {
        ++done_;
        if (!enabled_)
            return;
        const int width = 30;
        const auto filled = static_cast<int>(width * (done_ - 1) / std::max<std::size_t>(total_, 1));
        std::cerr << "\r[" << std::string(filled, '#') << std::string(width - filled, '-') << "] " << done_
                  << '/' << total_ << "  world " << world + 1 << '/' << worlds << "  " << planner
                  << "          " << std::flush;
    }
    void finish()
    {
        if (enabled_)
            std::cerr << "\r[" << std::string(30, '#') << "] " << done_ << '/' << total_ << " done"
                      << std::string(40, ' ') << '\n';
    }

private:
    bool enabled_;
    std::size_t total_;
    std::size_t done_{0};
};

std::string sanitise(const std::string& s)
{
    std::string out;
    for (char c : s)
        out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
    return out;
}

void setPosition(ob::ScopedState<>& state, const Eigen::Vector3d& p)
{
    for (unsigned a = 0; a < 3; ++a)
        state[a] = p[a];
}

} // namespace

World makeConfigWorld(const BenchmarkConfig& config, unsigned index)
{
    World world;
    if (config.isMapFile())
    {
        world.name = boost::filesystem::path(config.world).stem().string();
        world.tree = loadOctoMap(config.world);
        world.lower = *config.volumeMin;
        world.upper = *config.volumeMax;
    }
    else
        world = makeWorld(config.world, config.seed + index, config.resolution, config.robotRadius);
    if (config.start)
        world.start = *config.start;
    if (config.goal)
        world.goal = *config.goal;
    for (const auto& [key, p] :
         {std::make_pair("problem.start", world.start), std::make_pair("problem.goal", world.goal)})
        if ((p.array() < world.lower.array()).any() || (p.array() > world.upper.array()).any())
            throw ConfigError(config.file,
                              std::string(key) == "problem.start" ? config.startLine : config.goalLine, key,
                              "lies outside the world's bounds");
    if (config.scanNoise > 0.0) // after the start and goal are final, so speckle keeps clear of them
        applyScanNoise(world, config.scanNoise, config.seed + index, config.robotRadius);
    return world;
}

ob::SpaceInformationPtr makeConfigSpace(const BenchmarkConfig& config, const World& world)
{
    // The `checker` key chooses the validity checking here (checkerNames() lists the accepted values).
    ob::SpaceInformationPtr si = makeSpaceInformation(world, config.robotRadius, config.motionStep,
                                                      parseCollisionBackend(config.checker));
    if (config.stageTiming)
        installStageTiming(si);
    return si;
}

namespace
{
/** Planner `index` of the file on `si` with its parameters, not yet renamed. */
ob::PlannerPtr allocateConfigPlanner(const BenchmarkConfig& config, unsigned index,
                                     const ob::SpaceInformationPtr& si, const World* world)
{
    const PlannerConfig& pc = config.planners.at(index);
    ob::PlannerPtr planner = PlannerRegistry::defaults().allocate(pc.type, si);
    // A*'s default grid is the map's; say it explicitly, since timing wrappers hide the checker type.
    if (world && planner->params().hasParam("resolution") && pc.type == "astar" && world->tree)
        planner->params().setParam("resolution", realString(world->tree->getResolution()));
    // The problem's safety clearance is every planner's that selects by one, unless it sets its own.
    if (world && config.safetyClearance && planner->params().hasParam("safety_clearance"))
        planner->params().setParam("safety_clearance", realString(*config.safetyClearance));
    for (const PlannerParameter& p : pc.parameters)
    {
        if (!world && p.key != "name")
            continue;
        try
        {
            PlannerRegistry::setParameters(*planner, {{p.key, p.value, "", 0}});
        }
        catch (const std::exception& e)
        {
            throw ConfigError(config.file, p.line, "planner." + pc.type + "." + p.key,
                              std::string(e.what()).substr(std::string(e.what()).find(": ") + 2));
        }
    }
    return planner;
}

/** The names of `planners` with duplicates suffixed _2, _3, ... */
std::vector<std::string> uniqueNames(const std::vector<ob::PlannerPtr>& planners)
{
    std::vector<std::string> out;
    std::map<std::string, int> names;
    for (const ob::PlannerPtr& planner : planners)
    {
        const int count = ++names[planner->getName()];
        out.push_back(count > 1 ? planner->getName() + "_" + std::to_string(count) : planner->getName());
    }
    return out;
}
} // namespace

ob::PlannerPtr makeConfigPlanner(const BenchmarkConfig& config, unsigned index,
                                 const ob::SpaceInformationPtr& si, const World& world,
                                 const std::string& name)
{
    ob::PlannerPtr planner = allocateConfigPlanner(config, index, si, &world);
    planner->setName(name);
    if (config.stageTiming)
    {
        installTimedNearestNeighbors(*planner);
        enablePlannerStageTiming(*planner);
    }
    return planner;
}

std::vector<std::string> configPlannerNames(const BenchmarkConfig& config)
{
    // The names only: every planner on a unit cube with no obstacles, only its `name` parameter set.
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(0.0, 1.0);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State*) { return true; });
    si->setup();
    std::vector<ob::PlannerPtr> planners;
    for (unsigned i = 0; i < config.planners.size(); ++i)
        planners.push_back(allocateConfigPlanner(config, i, si, nullptr));
    return uniqueNames(planners);
}

std::vector<ob::PlannerPtr> makeConfigPlanners(const BenchmarkConfig& config,
                                               const ob::SpaceInformationPtr& si, const World& world)
{
    std::vector<ob::PlannerPtr> planners;
    for (unsigned i = 0; i < config.planners.size(); ++i)
        planners.push_back(allocateConfigPlanner(config, i, si, &world));
    const std::vector<std::string> names = uniqueNames(planners);
    for (unsigned i = 0; i < planners.size(); ++i)
    {
        planners[i]->setName(names[i]);
        if (config.stageTiming)
        {
            installTimedNearestNeighbors(*planners[i]);
            enablePlannerStageTiming(*planners[i]);
        }
    }
    return planners;
}

std::string experimentName(const BenchmarkConfig& config, unsigned index)
{
    const std::string checker = config.checkers.size() > 1 ? "-" + config.checker : "";
    return sanitise(config.name) + sanitise(checker) + "-seed" + std::to_string(config.seed + index);
}

std::string benchmarkLogPath(const BenchmarkConfig& config, unsigned index)
{
    return (boost::filesystem::path(config.output) / (experimentName(config, index) + ".log")).string();
}

Shard parseShard(const std::string& text)
{
    unsigned k = 0, n = 0;
    char rest = 0;
    if (text.empty() || text[0] == '-' || std::sscanf(text.c_str(), "%u/%u%c", &k, &n, &rest) != 2 || n < 1 ||
        k >= n)
        throw std::invalid_argument("mav_benchmark: shard must be K/N with 0 <= K < N, got '" + text + "'");
    return Shard{k, n};
}

std::uint32_t runSeed(std::uint64_t worldSeed, const std::string& planner, unsigned run)
{
    const std::string text = std::to_string(worldSeed) + "/" + planner + "/" + std::to_string(run);
    std::uint64_t h = 14695981039346656037ull; // FNV-1a 64-bit offset basis
    for (const char c : text)
    {
        h ^= static_cast<unsigned char>(c);
        h *= 1099511628211ull; // FNV-1a 64-bit prime
    }
    // The finaliser of splitmix64, so that texts differing in their last character give unrelated seeds.
    h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
    h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
    h ^= h >> 31;
    // OMPL's seed generator (std::ranlux24_base) reduces its seed modulo 2147483563 and refuses 0.
    return static_cast<std::uint32_t>(1 + h % 2147483562ull);
}

std::vector<BenchmarkUnit> benchmarkUnits(const BenchmarkConfig& config, unsigned count)
{
    const std::vector<std::string> names = configPlannerNames(config);
    std::vector<BenchmarkUnit> units;
    for (unsigned w = 0; w < config.worlds; ++w)
        for (const std::string& checker : config.checkers)
        {
            BenchmarkConfig withChecker = config;
            withChecker.checker = checker;
            const std::string experiment = experimentName(withChecker, w);
            for (unsigned p = 0; p < names.size(); ++p)
                for (unsigned r = 0; r < config.runCount; ++r)
                    units.push_back(BenchmarkUnit{0, w, config.seed + w, checker, experiment, p, names[p], r,
                                                  runSeed(config.seed + w, names[p], r)});
        }
    for (std::size_t u = 0; u < units.size(); ++u)
        units[u].shard = static_cast<unsigned>(u * count / units.size());
    return units;
}

std::string shardPlanText(const std::vector<BenchmarkUnit>& units)
{
    std::ostringstream out;
    out << "shard\texperiment\tworld_seed\tchecker\tplanner\trun\trun_seed\n";
    for (const BenchmarkUnit& u : units)
        out << u.shard << '\t' << u.experiment << '\t' << u.worldSeed << '\t' << u.checker << '\t'
            << u.plannerName << '\t' << u.run << '\t' << u.seed << '\n';
    return out.str();
}

std::string benchmarkLogPath(const BenchmarkConfig& config, unsigned index, const Shard& shard)
{
    if (shard.whole())
        return benchmarkLogPath(config, index);
    return (boost::filesystem::path(config.output) /
            (experimentName(config, index) + ".shard-" + std::to_string(shard.index) + "-of-" +
             std::to_string(shard.count) + ".log"))
        .string();
}

namespace
{
/** Splits an OMPL log run row ("v1; v2; ...; ") into its values. */
std::vector<std::string> rowValues(const std::string& row)
{
    std::vector<std::string> values;
    std::size_t begin = 0;
    for (std::size_t end; (end = row.find("; ", begin)) != std::string::npos; begin = end + 2)
        values.push_back(row.substr(begin, end - begin));
    return values;
}

/** The leading count of a line "N WORDS", when the line is that; else -1. */
long countOf(const std::string& line, const std::string& words)
{
    const std::size_t space = line.find(' ');
    if (space == std::string::npos || line.substr(space + 1) != words)
        return -1;
    try
    {
        return std::stol(line.substr(0, space));
    }
    catch (const std::exception&)
    {
        return -1;
    }
}

/** Reads the runs of one planner block (after its name line); false when the block is not whole. */
bool readPlannerBlock(std::istream& in, const std::string& planner, std::vector<BenchmarkUnit>& runs)
{
    std::string line;
    long n = 0;
    if (!std::getline(in, line) || (n = countOf(line, "common properties")) < 0)
        return false;
    for (long i = 0; i < n; ++i)
        if (!std::getline(in, line))
            return false;
    if (!std::getline(in, line) || (n = countOf(line, "properties for each run")) < 0)
        return false;
    long indexColumn = -1, seedColumn = -1;
    for (long i = 0; i < n; ++i)
    {
        if (!std::getline(in, line))
            return false;
        indexColumn = line == "run index INTEGER" ? i : indexColumn;
        seedColumn = line == "run seed INTEGER" ? i : seedColumn;
    }
    const long properties = n;
    if (!std::getline(in, line) || (n = countOf(line, "runs")) < 0)
        return false;
    for (long i = 0; i < n; ++i)
    {
        if (!std::getline(in, line))
            return false;
        const std::vector<std::string> values = rowValues(line);
        if (static_cast<long>(values.size()) != properties || indexColumn < 0 || seedColumn < 0)
            return false;
        BenchmarkUnit run;
        run.plannerName = planner;
        try
        {
            run.run = static_cast<unsigned>(std::stoul(values[indexColumn]));
            run.seed = static_cast<std::uint32_t>(std::stoul(values[seedColumn]));
        }
        catch (const std::exception&)
        {
            return false;
        }
        runs.push_back(run);
    }
    if (!std::getline(in, line))
        return false;
    if ((n = countOf(line, "progress properties for each run")) >= 0)
    {
        for (long i = 0; i < n + 1; ++i) // the names, then "R runs"
            if (!std::getline(in, line))
                return false;
        if ((n = countOf(line, "runs")) < 0)
            return false;
        for (long i = 0; i < n + 1; ++i) // the rows, then "."
            if (!std::getline(in, line))
                return false;
    }
    return line == ".";
}
} // namespace

std::vector<BenchmarkUnit> readLogRuns(const std::string& path)
{
    std::ifstream in(path);
    std::string line;
    long planners = -1;
    while (planners < 0 && std::getline(in, line))
    {
        if (line == "<<<|") // setup or CPU text: skipped whole
            while (std::getline(in, line) && line.rfind("|>>>", 0) != 0)
                ;
        else
            planners = countOf(line, "planners");
    }
    std::vector<BenchmarkUnit> runs;
    for (long p = 0; p < planners; ++p)
        if (!std::getline(in, line) || !readPlannerBlock(in, line, runs))
            return {};
    return planners > 0 ? runs : std::vector<BenchmarkUnit>{};
}

namespace
{

/** One experiment of a problem file: one world and one checker, every planner of the file, run_count runs
 *  each, written to one OMPL benchmark log. */
class Experiment
{
public:
    /** `units`: the runs of this experiment to make, in order. */
    Experiment(const BenchmarkConfig& file, const World& world, unsigned index,
               const std::string& checkerName, std::vector<BenchmarkUnit> units, ProgressBar& bar)
        : config_(withChecker(file, checkerName)), world_(world), index_(index), units_(std::move(units)),
          bar_(bar), si_(makeConfigSpace(config_, world)), checker_(innermostChecker(si_)), setup_(si_),
          start_(si_), goal_(si_), safety_(config_.safetyClearance.value_or(0.1))
    {
    }

    /** Runs the experiment and writes its log to `path` (through a temporary name in its directory). */
    void run(const std::string& path);

private:
    static BenchmarkConfig withChecker(const BenchmarkConfig& file, const std::string& checkerName)
    {
        BenchmarkConfig config = file;
        config.checker = checkerName;
        return config;
    }
    /** The space's OctoMapValidityChecker, also behind the stage-timing wrapper (nullptr when none). */
    static std::shared_ptr<OctoMapValidityChecker> innermostChecker(const ob::SpaceInformationPtr& si)
    {
        ob::StateValidityCheckerPtr innermost = si->getStateValidityChecker();
        if (const auto timed = std::dynamic_pointer_cast<TimedValidityChecker>(innermost))
            innermost = timed->inner();
        return std::dynamic_pointer_cast<OctoMapValidityChecker>(innermost);
    }

    void setUpProblem();
    void describe(MavBenchmark& benchmark) const;
    void preRun();
    void postRun(const ob::PlannerPtr& planner, ot::Benchmark::RunProperties& run);
    /** Replays the benchmark's two checks of the solution path (at the space's segment factor and at four
     *  times it); their collision checks and seconds. */
    std::pair<std::uint64_t, double> replayVerification();
    void recordSolutions(ot::Benchmark::RunProperties& run) const;
    void recordStages(const ob::Planner& planner, ot::Benchmark::RunProperties& run,
                      double verificationSeconds,
                      const double (&stageSeconds)[static_cast<int>(Stage::Count)], bool timedNearest) const;
    void warmUp();
    /** Runs `units` (consecutive runs of one planner) into `benchmark`. */
    void runPlanner(const std::vector<BenchmarkUnit>& units, MavBenchmark& benchmark);

    const std::vector<double> costTimes_{0.1, 1.0};
    const std::vector<std::string> costKeys_{"cost at 100 ms REAL", "cost at 1 s REAL"};
    const BenchmarkConfig config_;
    const World& world_;
    const unsigned index_;
    const std::vector<BenchmarkUnit> units_;
    ProgressBar& bar_;
    ob::SpaceInformationPtr si_;
    std::shared_ptr<OctoMapValidityChecker> checker_;
    og::SimpleSetup setup_;
    ob::ScopedState<> start_, goal_;
    const double safety_;
    std::shared_ptr<SolutionRecorder> recorder_ = std::make_shared<SolutionRecorder>();
};

void Experiment::setUpProblem()
{
    checkProblemStates(config_, *si_, world_.start, world_.goal);
    setPosition(start_, world_.start);
    setPosition(goal_, world_.goal);
    setup_.setStartAndGoalStates(start_, goal_);
    const ob::OptimizationObjectivePtr objective =
        checker_ ? makeObjective(config_.objective, si_, *checker_, safety_, config_.clearanceWeight)
                 : makeObjective(config_.objective, si_, safety_, config_.clearanceWeight);
    if (config_.firstSolution)
        objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
    setup_.setOptimizationObjective(objective);
    setup_.getProblemDefinition()->setIntermediateSolutionCallback(
        [recorder = recorder_](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost& cost)
        { recorder->record(cost.value()); });
}

void Experiment::describe(MavBenchmark& benchmark) const
{
    const std::uint64_t seed = config_.seed + index_;
    benchmark.addExperimentParameter("ompl_mav_version", "TEXT", OMPL_MAV_VERSION);
    benchmark.addExperimentParameter("world", "TEXT", config_.world);
    benchmark.addExperimentParameter("world_seed", "INTEGER", std::to_string(seed));
    benchmark.addExperimentParameter("robot_radius", "REAL", realString(config_.robotRadius));
    benchmark.addExperimentParameter("map_resolution", "REAL", realString(world_.tree->getResolution()));
    benchmark.addExperimentParameter("first_solution", "BOOLEAN", config_.firstSolution ? "1" : "0");
    benchmark.addExperimentParameter("checker", "TEXT", config_.checker);
    benchmark.addExperimentParameter("objective", "TEXT", config_.objective);
    benchmark.addExperimentParameter("safety_clearance", "REAL", realString(safety_));
    if (checker_)
    {
        // No path keeps more clearance than its ends have: worlds where the start or the goal is closer than
        // safety_clearance have no safe path.
        benchmark.addExperimentParameter("start_clearance", "REAL",
                                         realString(checker_->clearance(start_.get())));
        benchmark.addExperimentParameter("goal_clearance", "REAL",
                                         realString(checker_->clearance(goal_.get())));
    }
    if (config_.scanNoise > 0.0) // only then, so that logs without noise keep their columns
        benchmark.addExperimentParameter("scan_noise", "REAL", realString(config_.scanNoise));
}

void Experiment::preRun()
{
    if (checker_)
        checker_->resetCounters();
    StageTimers::global().reset();
    recorder_->start();
}

std::pair<std::uint64_t, double> Experiment::replayVerification()
{
    if (!setup_.haveSolutionPath())
        return {0, 0.0};
    if (checker_)
        checker_->resetCounters();
    StageTimers::global().reset();
    og::PathGeometric path = setup_.getSolutionPath();
    path.check();
    const unsigned factor = si_->getStateSpace()->getValidSegmentCountFactor();
    si_->getStateSpace()->setValidSegmentCountFactor(factor * 4);
    path.check();
    si_->getStateSpace()->setValidSegmentCountFactor(factor);
    return {checker_ ? checker_->collisionChecks() : 0,
            StageTimers::global().seconds(Stage::CollisionChecking)};
}

void Experiment::recordSolutions(ot::Benchmark::RunProperties& run) const
{
    const auto solutions = recorder_->solutions();
    if (!solutions.empty())
    {
        run["time to first solution REAL"] = realString(solutions.front().first);
        if (recorder_->cpuToFirstSolution() >= 0.0)
            run["cpu time to first solution REAL"] = realString(recorder_->cpuToFirstSolution());
        run["first solution cost REAL"] = realString(solutions.front().second);
    }
    for (std::size_t k = 0; k < costTimes_.size(); ++k)
        if (config_.timeLimit >= costTimes_[k])
            run[costKeys_[k]] = realString(bestCostAt(solutions, costTimes_[k]));
}

void Experiment::recordStages(const ob::Planner& planner, ot::Benchmark::RunProperties& run,
                              double verificationSeconds,
                              const double (&stageSeconds)[static_cast<int>(Stage::Count)],
                              bool timedNearest) const
{
    const double collisionSeconds =
        std::max(0.0, stageSeconds[static_cast<int>(Stage::CollisionChecking)] - verificationSeconds);
    const double planning = std::stod(run["time REAL"]);
    // A planner that times its own stages (AdaptiveRRTstar) replaces the wrappers' figures and adds
    // rewiring; "other" is the planning time none of the stages took.
    PlannerStageTimes own;
    const bool measuredInside = plannerStageTimes(planner, own);
    std::vector<std::pair<std::string, double>> stages;
    if (measuredInside)
        stages = {{"collision checking", own.collisionChecking},
                  {"sampling", own.sampling},
                  {"nearest neighbours", own.nearestNeighbours},
                  {"rewiring", own.rewiring}};
    else
    {
        stages = {{"collision checking", collisionSeconds},
                  {"sampling", stageSeconds[static_cast<int>(Stage::Sampling)]}};
        if (timedNearest)
            stages.emplace_back("nearest neighbours",
                                stageSeconds[static_cast<int>(Stage::NearestNeighbours)]);
    }
    double measured = 0.0;
    for (const auto& stage : stages)
        measured += stage.second;
    if (measuredInside)
    {
        // The planner's own rest, and what OMPL's harness adds around solve() (mostly joining its
        // termination-condition thread, which sleeps in 1 ms steps).
        stages.emplace_back("other", own.other);
        stages.emplace_back("outside solve", std::max(0.0, planning - measured - own.other));
    }
    else
        stages.emplace_back("other", std::max(0.0, planning - measured));
    for (const auto& [name, seconds] : stages)
    {
        run[name + " time REAL"] = realString(seconds);
        run[name + " share REAL"] = realString(planning > 0.0 ? seconds / planning : 0.0);
    }
}

void Experiment::postRun(const ob::PlannerPtr& planner, ot::Benchmark::RunProperties& run)
{
    const std::uint64_t checksAtEnd = checker_ ? checker_->collisionChecks() : 0;
    double stageSeconds[static_cast<int>(Stage::Count)];
    for (int s = 0; s < static_cast<int>(Stage::Count); ++s)
        stageSeconds[s] = StageTimers::global().seconds(static_cast<Stage>(s));
    const bool timedNearest = StageTimers::global().calls(Stage::NearestNeighbours) > 0;

    // Before this event the benchmark checked the solution path twice on the planning thread: replay those
    // checks and subtract their queries and time, so only the planner's own collision checking is reported.
    const auto [verificationChecks, verificationSeconds] = replayVerification();
    if (checker_)
        run["collision checks INTEGER"] =
            std::to_string(checksAtEnd > verificationChecks ? checksAtEnd - verificationChecks : 0);
    recordSolutions(run);
    if (setup_.haveSolutionPath())
    {
        // After the counters are read: these exact clearance queries are not the planner's.
        const PathClearance profile = pathClearance(setup_.getSolutionPath(), safety_, 0.05);
        run["solution min clearance REAL"] = realString(profile.minimum);
        run["solution keeps safety BOOLEAN"] = profile.safe() ? "1" : "0";
    }
    if (config_.stageTiming)
        recordStages(*planner, run, verificationSeconds, stageSeconds, timedNearest);
}

// Warm-up: one untimed solve per experiment (OMPL's RRTstar on a copy of the problem, at most 50 ms). A fresh
// world's first solve pays 3-14 ms of wall time beyond its CPU time (time_to_first_solution >>
// cpu_time_to_first_solution, for whichever planner runs first, and never after), which with run_count = 1
// would fall on the same planner in every world.
void Experiment::warmUp()
{
    og::RRTstar warmUp(si_);
    const ob::ProblemDefinitionPtr copy = setup_.getProblemDefinition()->clone();
    copy->setIntermediateSolutionCallback({});
    warmUp.setProblemDefinition(copy);
    warmUp.solve(ob::timedPlannerTerminationCondition(std::min(0.05, config_.timeLimit)));
}

/** Seeds OMPL's seed generator for one run; OMPL reports a reseeding after its first seed as an error,
 *  which here is the intent, so its console is quiet meanwhile. */
void seedRun(std::uint32_t seed)
{
    const ompl::msg::LogLevel level = ompl::msg::getLogLevel();
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(seed);
    ompl::msg::setLogLevel(level);
}

void Experiment::runPlanner(const std::vector<BenchmarkUnit>& units, MavBenchmark& benchmark)
{
    const BenchmarkUnit& first = units.front();
    benchmark.addPlanner(makeConfigPlanner(config_, first.planner, si_, world_, first.plannerName));
    // The benchmark's run counter (set before either event) picks the unit, also after a failed run.
    const auto current = [&]() -> const BenchmarkUnit&
    { return units.at(std::min<std::size_t>(benchmark.getStatus().activeRun, units.size() - 1)); };
    benchmark.setPreRunEvent(
        [&](const ob::PlannerPtr&)
        {
            const BenchmarkUnit& unit = current();
            // A new instance after the seed: its own RNG and its samplers draw their seeds from it.
            seedRun(unit.seed);
            ob::PlannerPtr planner = makeConfigPlanner(config_, unit.planner, si_, world_, unit.plannerName);
            planner->setProblemDefinition(setup_.getProblemDefinition());
            planner->setup();
            benchmark.replacePlanner(planner);
            bar_.step(index_, config_.worlds, unit.plannerName);
            preRun();
        });
    benchmark.setPostRunEvent(
        [&](const ob::PlannerPtr& planner, ot::Benchmark::RunProperties& run)
        {
            const BenchmarkUnit& unit = current();
            run["run index INTEGER"] = std::to_string(unit.run);
            run["run seed INTEGER"] = std::to_string(unit.seed);
            postRun(planner, run);
        });
    ot::Benchmark::Request request(config_.timeLimit, config_.memLimit, static_cast<unsigned>(units.size()));
    request.displayProgress = false;
    request.saveConsoleOutput = false;
    request.simplify = false;
    benchmark.benchmark(request);
    benchmark.completeFromProgress(costTimes_, costKeys_, config_.firstSolution);
}

void Experiment::run(const std::string& path)
{
    setUpProblem();
    warmUp();
    const std::string name = experimentName(config_, index_);
    MavBenchmark log(setup_, name);
    for (std::size_t begin = 0; begin < units_.size();)
    {
        std::size_t end = begin;
        while (end < units_.size() && units_[end].planner == units_[begin].planner)
            ++end;
        MavBenchmark benchmark(setup_, name);
        describe(benchmark);
        runPlanner({units_.begin() + static_cast<long>(begin), units_.begin() + static_cast<long>(end)},
                   benchmark);
        log.append(benchmark, config_.runCount);
        begin = end;
    }
    const std::string temporary = path + ".tmp-" + std::to_string(getpid());
    {
        std::ofstream out(temporary);
        if (!out || !log.saveResultsToStream(out) || !out.flush())
            throw std::runtime_error("cannot write the log '" + temporary + "'");
    }
    boost::system::error_code error;
    boost::filesystem::rename(temporary, path, error);
    if (error)
        throw std::runtime_error("cannot rename '" + temporary + "' to '" + path + "': " + error.message());
}

/** The output directory, created; throws std::runtime_error naming it when it cannot be created or written,
 *  or when a file named like its longest log cannot be made in it. */
void prepareOutput(const std::string& output, const std::vector<std::string>& logs)
{
    const boost::filesystem::path dir(output.empty() ? "." : output);
    boost::system::error_code error;
    if (!boost::filesystem::is_directory(dir, error))
    {
        boost::filesystem::create_directories(dir, error);
        if (error || !boost::filesystem::is_directory(dir))
            throw std::runtime_error("cannot create the output directory '" + dir.string() + "'" +
                                     (error ? ": " + error.message() : std::string()));
    }
    std::string longest = (dir / "probe").string();
    for (const std::string& log : logs)
        longest = log.size() > longest.size() ? log : longest;
    const std::string probe = longest + ".tmp-" + std::to_string(getpid());
    {
        std::ofstream out(probe);
        if (!out)
            throw std::runtime_error("cannot write '" + probe + "' in the output directory '" + dir.string() +
                                     "': " + std::strerror(errno));
    }
    boost::filesystem::remove(probe, error);
}

/** Writes `text` to `path` whole (a temporary name, then a rename); `tag` tells writers apart that may
 *  share the directory from several machines. */
void writeWhole(const std::string& path, const std::string& text, const std::string& tag)
{
    const std::string temporary = path + ".tmp-" + tag + "-" + std::to_string(getpid());
    {
        std::ofstream out(temporary);
        if (!out || !(out << text) || !out.flush())
            throw std::runtime_error("cannot write '" + temporary + "'");
    }
    boost::system::error_code error;
    boost::filesystem::rename(temporary, path, error);
    if (error)
        throw std::runtime_error("cannot rename '" + temporary + "' to '" + path + "'");
}

/** Whether the log at `path` holds exactly `units` (planner, run index and run seed). */
bool logComplete(const std::string& path, const std::vector<BenchmarkUnit>& units)
{
    using Key = std::tuple<std::string, unsigned, std::uint32_t>;
    std::vector<Key> expected, found;
    for (const BenchmarkUnit& u : units)
        expected.emplace_back("geometric_" + u.plannerName, u.run, u.seed);
    for (const BenchmarkUnit& u : readLogRuns(path))
        found.emplace_back(u.plannerName, u.run, u.seed);
    std::sort(expected.begin(), expected.end());
    std::sort(found.begin(), found.end());
    return !expected.empty() && expected == found;
}

} // namespace

BenchmarkResult runBenchmark(const BenchmarkConfig& file, const BenchmarkOptions& options)
{
    const Shard shard = options.shard;
    const std::vector<BenchmarkUnit> all = benchmarkUnits(file, shard.count);
    // The runs of this shard by experiment (world index, checker), in the order of the whole run.
    std::map<std::pair<unsigned, std::size_t>, std::vector<BenchmarkUnit>> work;
    for (const BenchmarkUnit& u : all)
        if (u.shard == shard.index)
        {
            const auto checker = static_cast<std::size_t>(
                std::find(file.checkers.begin(), file.checkers.end(), u.checker) - file.checkers.begin());
            work[{u.world, checker}].push_back(u);
        }
    std::vector<std::string> paths;
    for (const auto& [key, units] : work)
    {
        BenchmarkConfig withChecker = file;
        withChecker.checker = file.checkers[key.second];
        paths.push_back(benchmarkLogPath(withChecker, key.first, shard));
    }
    prepareOutput(file.output, paths);
    const std::string output = file.output.empty() ? "." : file.output;
    writeWhole((boost::filesystem::path(output) /
                (sanitise(file.name) + ".shards-of-" + std::to_string(shard.count) + ".tsv"))
                   .string(),
               shardPlanText(all), std::to_string(shard.index));

    BenchmarkResult result;
    std::size_t toRun = 0;
    std::vector<bool> keep;
    auto path = paths.begin();
    for (const auto& [key, units] : work)
    {
        keep.push_back(!options.force && logComplete(*path++, units));
        toRun += keep.back() ? 0 : units.size();
    }
    ProgressBar bar(options.progress, toRun);
    unsigned builtWorld = std::numeric_limits<unsigned>::max();
    std::optional<World> world;
    std::size_t e = 0;
    for (const auto& [key, units] : work)
    {
        const std::string& log = paths[e];
        if (keep[e++])
        {
            result.kept.push_back(log);
            result.logs.push_back(log);
            continue;
        }
        if (builtWorld != key.first)
        {
            world = makeConfigWorld(file, key.first);
            builtWorld = key.first;
        }
        Experiment(file, *world, key.first, file.checkers[key.second], units, bar).run(log);
        result.logs.push_back(log);
    }
    bar.finish();
    return result;
}

std::vector<std::string> runBenchmark(const BenchmarkConfig& file, bool progress)
{
    BenchmarkOptions options;
    options.shard = file.shard.empty() ? Shard{} : parseShard(file.shard);
    options.force = true;
    options.progress = progress;
    return runBenchmark(file, options).logs;
}

} // namespace ompl_mav
