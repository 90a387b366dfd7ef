// ns per OctoMapValidityChecker::isValid and ::clearance call on paper-boxes at 0.1 m, one and two
// threads (Google Benchmark). States are uniform in the cube, the distribution a planner samples.
#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <benchmark/benchmark.h>

#include <random>

namespace ob = ompl::base;

namespace
{
struct Fixture
{
    ompl_mav::World world = ompl_mav::makePaperBoxes(0, 0.1);
    ob::SpaceInformationPtr si = ompl_mav::makeSpaceInformation(world, 0.3);
    std::shared_ptr<ompl_mav::OctoMapValidityChecker> checker =
        std::static_pointer_cast<ompl_mav::OctoMapValidityChecker>(si->getStateValidityChecker());
    std::vector<ob::State*> states;

    Fixture()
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
};

Fixture& fixture()
{
    static Fixture f;
    return f;
}

void IsValid(benchmark::State& state)
{
    Fixture& f = fixture();
    std::size_t i = static_cast<std::size_t>(state.thread_index()) * 977;
    for (auto _ : state)
        benchmark::DoNotOptimize(f.checker->isValid(f.states[i++ & 4095]));
}

void Clearance(benchmark::State& state)
{
    Fixture& f = fixture();
    std::size_t i = static_cast<std::size_t>(state.thread_index()) * 977;
    for (auto _ : state)
        benchmark::DoNotOptimize(f.checker->clearance(f.states[i++ & 4095]));
}

void CheckMotionPerMetre(benchmark::State& state)
{
    Fixture& f = fixture();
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
}  // namespace

BENCHMARK(IsValid)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(Clearance)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(CheckMotionPerMetre)->UseRealTime();
BENCHMARK_MAIN();
