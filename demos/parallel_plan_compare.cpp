// parallel_plan_compare: MultiRRTstar with n = 2 and n = 4 against a single
// AdaptiveRRTstar and OMPL's CForest on `paper-boxes` and `forest` worlds, through ompl::tools::Benchmark
// (one OMPL .log per world and experiment in --out), with the ratios to the single instance measured
// in the same run:
//   - time to first solution: objective threshold +inf (every planner stops at its first solution),
//     median over all runs;
//   - cost (path length) of the returned path after 0.1 s: per world the median over runs, then the
//     median over worlds of the ratio to AdaptiveRRTstar;
//   - coefficient of variation of the returned path's cost over the runs of one world (--long-time s
//     runs), median over worlds;
//   - time of a solve whose termination condition is already true (mean over 2000 calls).
// usage: parallel_plan_compare [--worlds W] [--runs R] [--resolution M] [--long-time S] [--out DIR]
//                              [--kinds paper-boxes forest] [--checker fcl|distance-field]   (--help)
#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/planners/MultiRRTstar.h>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/cforest/CForest.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/Time.h>

#include <boost/filesystem.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "common/CommandLine.h"
#include "common/Percentile.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace ot = ompl::tools;
using namespace ompl_mav;
using ompl_mav::cli::median;
namespace cli = ompl_mav::cli;

namespace
{
struct Options
{
    unsigned worlds{5};
    unsigned runs{10};
    double resolution{0.1};
    double longTime{1.0};
    std::string output{"parallel_plan_compare"};
    std::vector<std::string> kinds{"paper-boxes", "forest"};
    std::string checkerName{"fcl"};
    CollisionBackend checker{CollisionBackend::Fcl};
};

const std::vector<std::string> kNames{"AdaptiveRRTstar", "MultiRRTstar-n2", "MultiRRTstar-n4", "CForest",
                                      "MultiRRTstar-n2-independent"};

double coefficientOfVariation(const std::vector<double>& v)
{
    if (v.size() < 2)
        return std::numeric_limits<double>::quiet_NaN();
    double mean = 0.0;
    for (double x : v)
        mean += x;
    mean /= static_cast<double>(v.size());
    double var = 0.0;
    for (double x : v)
        var += (x - mean) * (x - mean);
    var /= static_cast<double>(v.size() - 1);
    return std::sqrt(var) / mean;
}

std::vector<ob::PlannerPtr> makePlanners(const ob::SpaceInformationPtr& si)
{
    auto single = std::make_shared<AdaptiveRRTstar>(si);
    auto two = std::make_shared<MultiRRTstar>(si, 2);
    two->setName(kNames[1]);
    auto four = std::make_shared<MultiRRTstar>(si, 4);
    four->setName(kNames[2]);
    auto cforest = std::make_shared<og::CForest>(si);
    // n = 2 without the shared cost bound (independent instances), for the cooperation's effect
    auto independent = std::make_shared<MultiRRTstar>(si, 2);
    independent->setShareCostBound(false);
    independent->setName(kNames[4]);
    return {single, two, four, cforest, independent};
}

void setPosition(ob::ScopedState<>& s, const Eigen::Vector3d& p)
{
    for (int a = 0; a < 3; ++a)
        s[a] = p[a];
}

bool exact(const ot::Benchmark::RunProperties& run)
{
    auto solved = run.find("solved BOOLEAN");
    auto approx = run.find("approximate solution BOOLEAN");
    return solved != run.end() && solved->second == "1" && (approx == run.end() || approx->second == "0");
}

double number(const ot::Benchmark::RunProperties& run, const std::string& key)
{
    auto it = run.find(key);
    if (it == run.end())
        return std::numeric_limits<double>::quiet_NaN();
    try
    {
        return std::stod(it->second);
    }
    catch (const std::exception&)
    {
        return std::numeric_limits<double>::quiet_NaN();
    }
}

// Runs one experiment; returns per planner the runs' properties.
std::vector<std::vector<ot::Benchmark::RunProperties>> runExperiment(og::SimpleSetup& ss,
                                                                     const std::string& name,
                                                                     double timeLimit, unsigned runs,
                                                                     const std::string& logFile)
{
    ot::Benchmark bench(ss, name);
    for (const auto& p : makePlanners(ss.getSpaceInformation()))
        bench.addPlanner(p);
    ot::Benchmark::Request req(timeLimit, 4096.0, runs, 0.01, false, false, false);
    bench.benchmark(req);
    bench.saveResultsToFile(logFile.c_str());
    std::vector<std::vector<ot::Benchmark::RunProperties>> out;
    for (const auto& p : bench.getRecordedExperimentData().planners)
        out.push_back(p.runs);
    return out;
}

/** Reads the command line into `opt`; an exit status when the program must stop (--help, a bad value). */
std::optional<int> parse(int argc, char** argv, Options& opt)
{
    cli::CommandLine commandLine("parallel_plan_compare",
                                 "usage: parallel_plan_compare [options]\n"
                                 "MultiRRTstar (n = 2, 4) against AdaptiveRRTstar and CForest through "
                                 "ompl::tools::Benchmark; prints the tables.\n");
    cli::OptionGroup& g = commandLine.group("Worlds");
    cli::addKinds(g, opt.kinds, "generated world kinds (default paper-boxes forest)");
    cli::addWorlds(g, opt.worlds, "world seeds 0..N-1 of each kind (default 5)");
    cli::addResolution(g, opt.resolution, "OctoMap resolution (m, default 0.1)");
    cli::addChecker(g, opt.checkerName, "collision checking: fcl (default) or distance-field");
    cli::OptionGroup& r = commandLine.group("Runs");
    r.integer("runs", opt.runs, 1, 100000, "runs of each planner per world and experiment (default 10)");
    r.number("long-time", opt.longTime, cli::Range::positive(cli::kMaxBudget),
             "budget of the runs whose cost variation is measured (s, default 1)");
    cli::addOut(r, opt.output, "directory of the OMPL .log files (default parallel_plan_compare)", "DIR");
    const auto exit = commandLine.parseOrExit(argc, argv);
    opt.checker = parseCollisionBackend(opt.checkerName);
    return exit;
}

/** The measurements of one world kind, per planner (index into kNames). */
struct KindStats
{
    explicit KindStats(std::size_t planners)
        : firstTimes(planners), costRatios(planners), cvs(planners), overheadUs(planners),
          firstSolved(planners, 0), shortSolved(planners, 0), total(planners, 0)
    {
    }
    std::vector<std::vector<double>> firstTimes, costRatios, cvs, overheadUs;
    std::vector<unsigned> firstSolved, shortSolved, total;
    std::vector<double> evalOurs, evalInflated, evalExact, evalDiff;
    unsigned evalAgree = 0, evalCount = 0;
};

/** 1. time to first solution, 2. cost after 0.1 s, 3. consistency over longer runs. */
void measureExperiments(og::SimpleSetup& ss,
                        const std::shared_ptr<ob::PathLengthOptimizationObjective>& objective,
                        const Options& opt, const std::string& kind, const std::string& base, KindStats& k)
{
    const std::size_t P = kNames.size();
    objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
    const auto first = runExperiment(ss, kind + "-first", 10.0, opt.runs, base + "-first.log");
    objective->setCostThreshold(ob::Cost(0.0));
    const auto brief = runExperiment(ss, kind + "-0.1s", 0.1, opt.runs, base + "-0.1s.log");
    const auto longer = runExperiment(ss, kind + "-long", opt.longTime, opt.runs, base + "-long.log");

    std::vector<double> shortMedian(P);
    for (std::size_t p = 0; p < P; ++p)
    {
        for (const auto& run : first[p])
            if (exact(run))
            {
                ++k.firstSolved[p];
                k.firstTimes[p].push_back(number(run, "time REAL"));
            }
        std::vector<double> costs, longCosts;
        for (const auto& run : brief[p])
            if (exact(run))
            {
                ++k.shortSolved[p];
                costs.push_back(number(run, "solution length REAL"));
            }
        for (const auto& run : longer[p])
            if (exact(run))
                longCosts.push_back(number(run, "solution length REAL"));
        k.total[p] += opt.runs;
        shortMedian[p] = median(costs);
        k.cvs[p].push_back(coefficientOfVariation(longCosts));
    }
    for (std::size_t p = 0; p < P; ++p)
        if (std::isfinite(shortMedian[p]) && std::isfinite(shortMedian[0]))
            k.costRatios[p].push_back(shortMedian[p] / shortMedian[0]);
}

/** 4. overhead of a solve that ends at once. */
void measureOverhead(og::SimpleSetup& ss, const ob::SpaceInformationPtr& si, KindStats& k)
{
    for (std::size_t p = 0; p < kNames.size(); ++p)
    {
        auto planner = makePlanners(si)[p];
        planner->setProblemDefinition(ss.getProblemDefinition());
        planner->setup();
        const auto never = ob::plannerAlwaysTerminatingCondition();
        const int calls = 2000;
        const ompl::time::point t0 = ompl::time::now();
        for (int c = 0; c < calls; ++c)
            planner->solve(never);
        k.overheadUs[p].push_back(ompl::time::seconds(ompl::time::now() - t0) / calls * 1e6);
    }
}

/** 5. cost of the candidate evaluation against dense checks at 5 cm. */
void measureEvaluation(og::SimpleSetup& ss, const ob::SpaceInformationPtr& si, KindStats& k)
{
    auto multi = std::make_shared<MultiRRTstar>(si, 4);
    multi->setProblemDefinition(ss.getProblemDefinition());
    multi->setSafetyClearance(0.1);
    multi->setup();
    multi->solve(ob::timedPlannerTerminationCondition(0.5));
    ss.getProblemDefinition()->clearSolutionPaths();
    const auto checker = std::dynamic_pointer_cast<OctoMapValidityChecker>(si->getStateValidityChecker());
    ob::State* s = si->allocState();
    for (const auto& c : multi->candidates())
    {
        og::PathGeometric dense(*c.path);
        dense.interpolate(static_cast<unsigned>(std::ceil(c.length / 0.05)) + 1);
        ompl::time::point t0 = ompl::time::now();
        bool all = true;
        for (std::size_t i = 0; i < dense.getStateCount(); ++i)
            all = checker->isValidInflated(dense.getState(i), 0.1) && all;
        const double inflated = ompl::time::seconds(ompl::time::now() - t0);
        t0 = ompl::time::now();
        double minimum = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < dense.getStateCount(); ++i)
            minimum = std::min(minimum, checker->clearance(dense.getState(i)));
        const double exactDense = ompl::time::seconds(ompl::time::now() - t0);
        k.evalOurs.push_back(c.evaluationTime / c.length * 1e6);
        k.evalInflated.push_back(inflated / c.length * 1e6);
        k.evalExact.push_back(exactDense / c.length * 1e6);
        k.evalDiff.push_back(std::abs(minimum - c.clearance));
        k.evalAgree += (all == c.safe) ? 1 : 0;
        ++k.evalCount;
    }
    si->freeState(s);
}

/** Every measurement on world `w` of `kind`. */
void measureWorld(const Options& opt, const std::string& kind, unsigned w, KindStats& k)
{
    const World world = makeWorld(kind, w, opt.resolution);
    auto si = makeSpaceInformation(world, 0.3, 0.05, opt.checker);
    og::SimpleSetup ss(si);
    ob::ScopedState<> start(si), goal(si);
    setPosition(start, world.start);
    setPosition(goal, world.goal);
    ss.setStartAndGoalStates(start, goal);
    auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
    ss.setOptimizationObjective(objective);
    const std::string base = opt.output + "/" + kind + "-" + std::to_string(w);
    measureExperiments(ss, objective, opt, kind, base, k);
    measureOverhead(ss, si, k);
    measureEvaluation(ss, si, k);
}

void printKind(const Options& opt, const std::string& kind, const KindStats& k)
{
    const std::size_t P = kNames.size();
    std::vector<double> cleanCv(P);
    for (std::size_t p = 0; p < P; ++p)
    {
        std::vector<double> finite;
        for (double c : k.cvs[p])
            if (std::isfinite(c))
                finite.push_back(c);
        cleanCv[p] = median(finite);
    }
    const double t0 = median(k.firstTimes[0]);
    std::printf("\n## %s: %u worlds x %u runs, OctoMap %.2f m, long runs %.2f s, checker %s\n\n",
                kind.c_str(), opt.worlds, opt.runs, opt.resolution, opt.longTime, toString(opt.checker));
    std::printf("| planner | first solution: success | median time (s) | ratio | 0.1 s: success | cost ratio "
                "(median of per-world medians) | CV of cost (median over worlds) | CV ratio | ptc-true solve "
                "(us) |\n");
    std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for (std::size_t p = 0; p < P; ++p)
    {
        const double tf = median(k.firstTimes[p]);
        std::printf("| %s | %u/%u | %.4f | %.3f | %u/%u | %.3f | %.4f | %.3f | %.2f |\n", kNames[p].c_str(),
                    k.firstSolved[p], k.total[p], tf, tf / t0, k.shortSolved[p], k.total[p],
                    median(k.costRatios[p]), cleanCv[p], cleanCv[p] / cleanCv[0], median(k.overheadUs[p]));
    }
    std::printf(
        "\nCandidate evaluation (MultiRRTstar n = 4, 0.5 s, safety_clearance 0.1 m, %u paths), median "
        "us per metre of path: ours (exact clearance, Lipschitz skipping, isValidInflated below the "
        "margin) %.1f; isValidInflated every 5 cm %.1f; exact clearance every 5 cm %.1f. Largest "
        "|our minimum - dense minimum| %.4f m; safe flags agreeing with dense isValidInflated %u/%u.\n",
        k.evalCount, median(k.evalOurs), median(k.evalInflated), median(k.evalExact),
        k.evalDiff.empty() ? 0.0 : *std::max_element(k.evalDiff.begin(), k.evalDiff.end()), k.evalAgree,
        k.evalCount);
    std::fflush(stdout);
}
} // namespace

int main(int argc, char** argv)
{
    Options opt;
    if (const auto exit = parse(argc, argv, opt))
        return *exit;
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    ompl::RNG::setSeed(1);
    try
    {
        boost::filesystem::create_directories(opt.output);
        const ompl::time::point wallStart = ompl::time::now();
        for (const std::string& kind : opt.kinds)
        {
            KindStats k(kNames.size());
            for (unsigned w = 0; w < opt.worlds; ++w)
            {
                measureWorld(opt, kind, w, k);
                std::fprintf(stderr, "%s world %u done (%.0f s elapsed)\n", kind.c_str(), w,
                             ompl::time::seconds(ompl::time::now() - wallStart));
            }
            printKind(opt, kind, k);
        }
        std::fprintf(stderr, "wall time %.0f s\n", ompl::time::seconds(ompl::time::now() - wallStart));
        return 0;
    }
    catch (const std::exception& e)
    {
        std::fprintf(stderr, "parallel_plan_compare: %s\n", e.what());
        return 1;
    }
}
