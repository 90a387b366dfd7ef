// parallel_plan_compare: the issue-4 benchmark. MultiRRTstar with n = 2 and n = 4 against a single
// AdaptiveRRTstar and OMPL's CForest on `paper-boxes` and `forest` worlds, through ompl::tools::Benchmark
// (one OMPL .log per world and experiment in --output), with the ratios to the single instance measured
// in the same run:
//   - time to first solution: objective threshold +inf (every planner stops at its first solution),
//     median over all runs;
//   - cost (path length) of the returned path after 0.1 s: per world the median over runs, then the
//     median over worlds of the ratio to AdaptiveRRTstar;
//   - coefficient of variation of the returned path's cost over the runs of one world (--long-time s
//     runs), median over worlds;
//   - time of a solve whose termination condition is already true (mean over 2000 calls).
// usage: parallel_plan_compare [--worlds W] [--runs R] [--resolution M] [--long-time S] [--output DIR]
//                              [--kinds paper-boxes,forest] [--checker fcl|distance-field]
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
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace ot = ompl::tools;
using namespace ompl_mav;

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
    CollisionBackend checker{CollisionBackend::Fcl};
};

const std::vector<std::string> kNames{"AdaptiveRRTstar", "MultiRRTstar-n2", "MultiRRTstar-n4", "CForest",
                                      "MultiRRTstar-n2-independent"};

double median(std::vector<double> v)
{
    if (v.empty())
        return std::numeric_limits<double>::quiet_NaN();
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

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
    // n = 2 without the shared cost bound (session 2's independent instances), for the cooperation's effect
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

std::vector<std::string> split(const std::string& s)
{
    std::vector<std::string> out;
    std::stringstream in(s);
    std::string item;
    while (std::getline(in, item, ','))
        out.push_back(item);
    return out;
}

} // namespace

int main(int argc, char** argv)
{
    Options opt;
    for (int i = 1; i < argc; ++i)
    {
        const std::string a = argv[i];
        auto next = [&]() -> std::string
        {
            if (i + 1 >= argc)
            {
                std::fprintf(stderr, "parallel_plan_compare: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--worlds")
            opt.worlds = static_cast<unsigned>(std::stoul(next()));
        else if (a == "--runs")
            opt.runs = static_cast<unsigned>(std::stoul(next()));
        else if (a == "--resolution")
            opt.resolution = std::stod(next());
        else if (a == "--long-time")
            opt.longTime = std::stod(next());
        else if (a == "--output")
            opt.output = next();
        else if (a == "--checker")
            opt.checker = parseCollisionBackend(next());
        else if (a == "--kinds")
            opt.kinds = split(next());
        else
        {
            std::fprintf(
                stderr,
                "usage: parallel_plan_compare [--worlds W] [--runs R] [--resolution M] [--long-time S] "
                "[--output DIR] [--kinds paper-boxes,forest] [--checker fcl|distance-field]\n");
            return a == "--help" ? 0 : 2;
        }
    }
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    ompl::RNG::setSeed(1);
    boost::filesystem::create_directories(opt.output);
    const std::size_t P = kNames.size();
    const ompl::time::point wallStart = ompl::time::now();

    for (const std::string& kind : opt.kinds)
    {
        std::vector<std::vector<double>> firstTimes(P), costRatios(P), cvs(P), overheadUs(P);
        std::vector<unsigned> firstSolved(P, 0), shortSolved(P, 0), total(P, 0);
        std::vector<double> evalOurs, evalInflated, evalExact, evalDiff;
        unsigned evalAgree = 0, evalCount = 0;
        for (unsigned w = 0; w < opt.worlds; ++w)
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

            // 1. time to first solution
            objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
            const auto first = runExperiment(ss, kind + "-first", 10.0, opt.runs, base + "-first.log");
            // 2. cost after 0.1 s, 3. consistency over longer runs
            objective->setCostThreshold(ob::Cost(0.0));
            const auto brief = runExperiment(ss, kind + "-0.1s", 0.1, opt.runs, base + "-0.1s.log");
            const auto longer = runExperiment(ss, kind + "-long", opt.longTime, opt.runs, base + "-long.log");

            std::vector<double> shortMedian(P);
            for (std::size_t p = 0; p < P; ++p)
            {
                for (const auto& run : first[p])
                    if (exact(run))
                    {
                        ++firstSolved[p];
                        firstTimes[p].push_back(number(run, "time REAL"));
                    }
                std::vector<double> costs, longCosts;
                for (const auto& run : brief[p])
                    if (exact(run))
                    {
                        ++shortSolved[p];
                        costs.push_back(number(run, "solution length REAL"));
                    }
                for (const auto& run : longer[p])
                    if (exact(run))
                        longCosts.push_back(number(run, "solution length REAL"));
                total[p] += opt.runs;
                shortMedian[p] = median(costs);
                cvs[p].push_back(coefficientOfVariation(longCosts));
            }
            for (std::size_t p = 0; p < P; ++p)
                if (std::isfinite(shortMedian[p]) && std::isfinite(shortMedian[0]))
                    costRatios[p].push_back(shortMedian[p] / shortMedian[0]);

            // 4. overhead of a solve that ends at once
            for (std::size_t p = 0; p < P; ++p)
            {
                auto planner = makePlanners(si)[p];
                planner->setProblemDefinition(ss.getProblemDefinition());
                planner->setup();
                const auto never = ob::plannerAlwaysTerminatingCondition();
                const int calls = 2000;
                const ompl::time::point t0 = ompl::time::now();
                for (int k = 0; k < calls; ++k)
                    planner->solve(never);
                overheadUs[p].push_back(ompl::time::seconds(ompl::time::now() - t0) / calls * 1e6);
            }
            // 5. cost of the candidate evaluation against dense checks at 5 cm
            {
                auto multi = std::make_shared<MultiRRTstar>(si, 4);
                multi->setProblemDefinition(ss.getProblemDefinition());
                multi->setSafetyClearance(0.1);
                multi->setup();
                multi->solve(ob::timedPlannerTerminationCondition(0.5));
                ss.getProblemDefinition()->clearSolutionPaths();
                const auto checker =
                    std::dynamic_pointer_cast<OctoMapValidityChecker>(si->getStateValidityChecker());
                ob::State* s = si->allocState();
                for (const auto& c : multi->candidates())
                {
                    og::PathGeometric dense(*c.path);
                    dense.interpolate(static_cast<unsigned>(std::ceil(c.length / 0.05)) + 1);
                    ompl::time::point t0 = ompl::time::now();
                    bool all = true;
                    for (std::size_t k = 0; k < dense.getStateCount(); ++k)
                        all = checker->isValidInflated(dense.getState(k), 0.1) && all;
                    const double inflated = ompl::time::seconds(ompl::time::now() - t0);
                    t0 = ompl::time::now();
                    double minimum = std::numeric_limits<double>::infinity();
                    for (std::size_t k = 0; k < dense.getStateCount(); ++k)
                        minimum = std::min(minimum, checker->clearance(dense.getState(k)));
                    const double exactDense = ompl::time::seconds(ompl::time::now() - t0);
                    evalOurs.push_back(c.evaluationTime / c.length * 1e6);
                    evalInflated.push_back(inflated / c.length * 1e6);
                    evalExact.push_back(exactDense / c.length * 1e6);
                    evalDiff.push_back(std::abs(minimum - c.clearance));
                    evalAgree += (all == c.safe) ? 1 : 0;
                    ++evalCount;
                }
                si->freeState(s);
            }
            std::fprintf(stderr, "%s world %u done (%.0f s elapsed)\n", kind.c_str(), w,
                         ompl::time::seconds(ompl::time::now() - wallStart));
        }

        std::vector<double> cleanCv(P);
        for (std::size_t p = 0; p < P; ++p)
        {
            std::vector<double> finite;
            for (double c : cvs[p])
                if (std::isfinite(c))
                    finite.push_back(c);
            cleanCv[p] = median(finite);
        }
        const double t0 = median(firstTimes[0]);
        std::printf("\n## %s: %u worlds x %u runs, OctoMap %.2f m, long runs %.2f s, checker %s\n\n",
                    kind.c_str(), opt.worlds, opt.runs, opt.resolution, opt.longTime, toString(opt.checker));
        std::printf(
            "| planner | first solution: success | median time (s) | ratio | 0.1 s: success | cost ratio "
            "(median of per-world medians) | CV of cost (median over worlds) | CV ratio | ptc-true solve "
            "(us) |\n");
        std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
        for (std::size_t p = 0; p < P; ++p)
        {
            const double tf = median(firstTimes[p]);
            std::printf("| %s | %u/%u | %.4f | %.3f | %u/%u | %.3f | %.4f | %.3f | %.2f |\n",
                        kNames[p].c_str(), firstSolved[p], total[p], tf, tf / t0, shortSolved[p], total[p],
                        median(costRatios[p]), cleanCv[p], cleanCv[p] / cleanCv[0], median(overheadUs[p]));
        }
        std::printf(
            "\nCandidate evaluation (MultiRRTstar n = 4, 0.5 s, safety_clearance 0.1 m, %u paths), median "
            "us per metre of path: ours (exact clearance, Lipschitz skipping, isValidInflated below the "
            "margin) %.1f; isValidInflated every 5 cm %.1f; exact clearance every 5 cm %.1f. Largest "
            "|our minimum - dense minimum| %.4f m; safe flags agreeing with dense isValidInflated %u/%u.\n",
            evalCount, median(evalOurs), median(evalInflated), median(evalExact),
            evalDiff.empty() ? 0.0 : *std::max_element(evalDiff.begin(), evalDiff.end()), evalAgree,
            evalCount);
        std::fflush(stdout);
    }
    std::fprintf(stderr, "wall time %.0f s\n", ompl::time::seconds(ompl::time::now() - wallStart));
    return 0;
}
