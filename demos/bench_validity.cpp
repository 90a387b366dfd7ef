// ns per isValid and clearance call on paper-boxes at 0.1 m, one and two threads, and checkMotion time
// per metre, for both collision backends (Google Benchmark). States are uniform in the cube, the
// distribution a planner samples; segments join random pairs of them.
#include <ompl_mav/collision/FastSphereValidityChecker.h>
#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <random>

#include "common/CommandLine.h"

namespace ob = ompl::base;

namespace
{
struct Fixture
{
    explicit Fixture(ompl_mav::CollisionBackend backend)
        : si(ompl_mav::makeSpaceInformation(world, 0.3, 0.05, backend)),
          checker(std::static_pointer_cast<ompl_mav::OctoMapValidityChecker>(si->getStateValidityChecker()))
    {
        std::mt19937_64 rng(1);
        std::uniform_real_distribution<double> u(0.0, 20.0);
        for (int i = 0; i < 4096; ++i)
        {
            ob::State* s = si->allocState();
            double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
            v[0] = u(rng);
            v[1] = u(rng);
            v[2] = u(rng);
            states.push_back(s);
        }
    }

    ompl_mav::World world = ompl_mav::makePaperBoxes(0, 0.1);
    ob::SpaceInformationPtr si;
    std::shared_ptr<ompl_mav::OctoMapValidityChecker> checker;
    std::vector<ob::State*> states;
};

// range(0): 0 = FCL backend, 1 = distance-field backend
Fixture& fixture(const benchmark::State& state)
{
    static Fixture fcl(ompl_mav::CollisionBackend::Fcl), fast(ompl_mav::CollisionBackend::DistanceField);
    return state.range(0) == 0 ? fcl : fast;
}

void IsValid(benchmark::State& state)
{
    Fixture& f = fixture(state);
    std::size_t i = static_cast<std::size_t>(state.thread_index()) * 977;
    for (auto _ : state)
        benchmark::DoNotOptimize(f.checker->isValid(f.states[i++ & 4095]));
}

void Clearance(benchmark::State& state)
{
    Fixture& f = fixture(state);
    std::size_t i = static_cast<std::size_t>(state.thread_index()) * 977;
    for (auto _ : state)
        benchmark::DoNotOptimize(f.checker->clearance(f.states[i++ & 4095]));
}

void CheckMotionPerMetre(benchmark::State& state)
{
    Fixture& f = fixture(state);
    std::size_t i = 0;
    double metres = 0.0;
    for (auto _ : state)
    {
        const ob::State* a = f.states[i++ & 4095];
        const ob::State* b = f.states[i++ & 4095];
        metres += f.si->distance(a, b);
        benchmark::DoNotOptimize(f.si->checkMotion(a, b));
    }
    // seconds of checking per metre of segment
    state.counters["time_per_metre"] =
        benchmark::Counter(metres, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
} // namespace

BENCHMARK(IsValid)->ArgName("distance_field")->Arg(0)->Arg(1)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(Clearance)->ArgName("distance_field")->Arg(0)->Arg(1)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(CheckMotionPerMetre)->ArgName("distance_field")->Arg(0)->Arg(1)->UseRealTime();

// Google Benchmark's own options (--benchmark_filter=REGEX, --benchmark_min_time=S, --benchmark_format=...,
// --help) are the only ones; any other word is a bad command line (exit 2).
int main(int argc, char** argv)
{
    benchmark::Initialize(&argc, argv);
    if (argc > 1)
    {
        std::fprintf(stderr, "bench_validity: unrecognised option '%s' (see --help)\n", argv[1]);
        return ompl_mav::cli::kUsageError;
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
