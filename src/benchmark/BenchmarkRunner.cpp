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

#include <octomap/OcTree.h>

#include <boost/filesystem.hpp>

#include <cctype>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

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

std::vector<ob::PlannerPtr> makeConfigPlanners(const BenchmarkConfig& config,
                                               const ob::SpaceInformationPtr& si, const World& world)
{
    std::vector<ob::PlannerPtr> planners;
    std::map<std::string, int> names;
    for (const PlannerConfig& pc : config.planners)
    {
        ob::PlannerPtr planner = PlannerRegistry::defaults().allocate(pc.type, si);
        // A*'s default grid is the map's; say it explicitly, since timing wrappers hide the checker type.
        if (planner->params().hasParam("resolution") && pc.type == "astar" && world.tree)
            planner->params().setParam("resolution", realString(world.tree->getResolution()));
        // The problem's safety clearance is every planner's that selects by one, unless it sets its own.
        if (config.safetyClearance && planner->params().hasParam("safety_clearance"))
            planner->params().setParam("safety_clearance", realString(*config.safetyClearance));
        for (const PlannerParameter& p : pc.parameters)
        {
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
        const int count = ++names[planner->getName()];
        if (count > 1)
            planner->setName(planner->getName() + "_" + std::to_string(count));
        if (config.stageTiming)
        {
            installTimedNearestNeighbors(*planner);
            enablePlannerStageTiming(*planner);
        }
        planners.push_back(planner);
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

namespace
{

/** One experiment of a problem file: one world and one checker, every planner of the file, run_count runs
 *  each, written to one OMPL benchmark log. */
class Experiment
{
public:
    Experiment(const BenchmarkConfig& file, const World& world, unsigned index,
               const std::string& checkerName, ProgressBar& bar)
        : config_(withChecker(file, checkerName)), world_(world), index_(index), bar_(bar),
          si_(makeConfigSpace(config_, world)), checker_(innermostChecker(si_)), setup_(si_), start_(si_),
          goal_(si_), safety_(config_.safetyClearance.value_or(0.1))
    {
    }

    /** Runs the experiment; the log's path. */
    std::string run();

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

    const std::vector<double> costTimes_{0.1, 1.0};
    const std::vector<std::string> costKeys_{"cost at 100 ms REAL", "cost at 1 s REAL"};
    const BenchmarkConfig config_;
    const World& world_;
    const unsigned index_;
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

std::string Experiment::run()
{
    setUpProblem();
    MavBenchmark benchmark(setup_, experimentName(config_, index_));
    describe(benchmark);
    for (const ob::PlannerPtr& planner : makeConfigPlanners(config_, si_, world_))
        benchmark.addPlanner(planner);
    benchmark.setPreRunEvent(
        [this](const ob::PlannerPtr& planner)
        {
            bar_.step(index_, config_.worlds, planner->getName());
            preRun();
        });
    benchmark.setPostRunEvent([this](const ob::PlannerPtr& planner, ot::Benchmark::RunProperties& run)
                              { postRun(planner, run); });
    warmUp();

    ot::Benchmark::Request request(config_.timeLimit, config_.memLimit, config_.runCount);
    request.displayProgress = false;
    request.saveConsoleOutput = false;
    request.simplify = false;
    benchmark.benchmark(request);
    benchmark.completeFromProgress(costTimes_, costKeys_, config_.firstSolution);

    const std::string path = benchmarkLogPath(config_, index_);
    if (!benchmark.saveResultsToFile(path.c_str()))
        throw std::runtime_error("mav_benchmark: cannot write the log '" + path + "'");
    return path;
}

} // namespace

std::vector<std::string> runBenchmark(const BenchmarkConfig& file, bool progress)
{
    boost::filesystem::create_directories(file.output);
    ProgressBar bar(progress, static_cast<std::size_t>(file.worlds) * file.checkers.size() *
                                  file.planners.size() * file.runCount);
    std::vector<std::string> logs;
    for (unsigned w = 0; w < file.worlds; ++w)
    {
        const World world = makeConfigWorld(file, w);
        // one experiment per checker on the same world, start and goal
        for (const std::string& checkerName : file.checkers)
            logs.push_back(Experiment(file, world, w, checkerName, bar).run());
    }
    bar.finish();
    return logs;
}

} // namespace ompl_mav
