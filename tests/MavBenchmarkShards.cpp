// The split of a problem file into shards and the per-run seeds (BenchmarkRunner.h); the runs themselves
// against the whole run are in shards_check.sh.
#include <ompl_mav/benchmark/BenchmarkConfig.h>
#include <ompl_mav/benchmark/BenchmarkRunner.h>

#include <ompl/base/ScopedState.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace
{

ompl_mav::BenchmarkConfig tinyConfig(unsigned worlds, unsigned runs, const std::string& extra = "")
{
    std::istringstream in("[problem]\nname = tiny\nworld = paper-boxes\nresolution = 0.2\nworlds = " +
                          std::to_string(worlds) + "\nchecker = fcl distance-field\n[benchmark]\n" +
                          "time_limit = 1\nrun_count = " + std::to_string(runs) + "\n" + extra +
                          "[planner]\nastar =\nrrtstar =\nrrtstar =\nrrtstar.name = Mine\n");
    return ompl_mav::parseBenchmarkConfig(in, "/tmp/tiny.cfg");
}

TEST(MavBenchmarkShards, RunSeedIsTheDocumentedHash)
{
    // Values of the documented formula computed independently (Python, FNV-1a then splitmix64's finaliser).
    EXPECT_EQ(ompl_mav::runSeed(0, "GridAStar", 0), 1742490916u);
    EXPECT_EQ(ompl_mav::runSeed(0, "GridAStar", 1), 1926922746u);
    EXPECT_EQ(ompl_mav::runSeed(0, "AdaptiveRRTstar", 0), 879131834u);
    EXPECT_EQ(ompl_mav::runSeed(12345678901ull, "RRTstar", 7), 1223726413u);
}

TEST(MavBenchmarkShards, ParsesShards)
{
    EXPECT_EQ(ompl_mav::parseShard("0/1").count, 1u);
    EXPECT_EQ(ompl_mav::parseShard("6/7").index, 6u);
    for (const char* bad : {"", "1", "3/3", "-1/3", "1/0", "1/3x", "a/b", "1/ 3/4"})
        EXPECT_THROW(ompl_mav::parseShard(bad), std::invalid_argument) << bad;
    EXPECT_EQ(tinyConfig(1, 1, "shard = 2/5\n").shard, "2/5");
    EXPECT_THROW(tinyConfig(1, 1, "shard = 5/5\n"), ompl_mav::ConfigError);
}

TEST(MavBenchmarkShards, SplitIsConsecutiveBalancedAndCoversEveryRun)
{
    const ompl_mav::BenchmarkConfig config = tinyConfig(3, 4);
    const std::vector<ompl_mav::BenchmarkUnit> whole = ompl_mav::benchmarkUnits(config, 1);
    ASSERT_EQ(whole.size(), 3u * 2u * 3u * 4u);
    // planner names as in the log, duplicates of the same type kept apart by `name =`
    EXPECT_EQ(whole[4].plannerName, "RRTstar");
    EXPECT_EQ(whole[8].plannerName, "Mine");
    EXPECT_NE(whole[4].seed, whole[8].seed);
    // one planner's runs on one world share their seeds across checkers (experiment 0 fcl, 1 distance-field)
    EXPECT_EQ(whole[4].checker, "fcl");
    EXPECT_EQ(whole[16].checker, "distance-field");
    EXPECT_EQ(whole[4].seed, whole[16].seed);
    for (unsigned n : {1u, 2u, 3u, 7u, 100u})
    {
        const std::vector<ompl_mav::BenchmarkUnit> units = ompl_mav::benchmarkUnits(config, n);
        ASSERT_EQ(units.size(), whole.size());
        std::vector<unsigned> sizes(n, 0);
        for (std::size_t u = 0; u < units.size(); ++u)
        {
            EXPECT_EQ(units[u].experiment, whole[u].experiment);
            EXPECT_EQ(units[u].run, whole[u].run);
            EXPECT_EQ(units[u].seed, whole[u].seed);
            ASSERT_LT(units[u].shard, n);
            if (u > 0)
                EXPECT_GE(units[u].shard, units[u - 1].shard);
            ++sizes[units[u].shard];
        }
        for (unsigned s : sizes)
            EXPECT_LE(s, (whole.size() + n - 1) / n);
        for (unsigned s : sizes)
            EXPECT_GE(s, whole.size() / n);
    }
}

/** The first `count` states the space's sampler draws right after planner `index` is made under `seed`. */
std::vector<double> samplesAfterSeed(const ompl_mav::BenchmarkConfig& file, const std::string& checker,
                                     std::uint32_t seed, unsigned count)
{
    ompl_mav::BenchmarkConfig config = file;
    config.checker = checker;
    const ompl_mav::World world = ompl_mav::makeConfigWorld(config, 0);
    const auto si = ompl_mav::makeConfigSpace(config, world);
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(seed);
    const auto planner = ompl_mav::makeConfigPlanner(config, 1, si, world, "RRTstar");
    planner->setup();
    const auto sampler = si->allocStateSampler();
    std::vector<double> out;
    ompl::base::ScopedState<> state(si);
    for (unsigned i = 0; i < count; ++i)
    {
        sampler->sampleUniform(state.get());
        for (unsigned a = 0; a < 3; ++a)
            out.push_back(state[a]);
    }
    return out;
}

TEST(MavBenchmarkShards, SameSeedDrawsTheSameSamplesWithEitherChecker)
{
    const ompl_mav::BenchmarkConfig config = tinyConfig(1, 1);
    const auto fcl = samplesAfterSeed(config, "fcl", 12345, 50);
    EXPECT_EQ(fcl, samplesAfterSeed(config, "distance-field", 12345, 50));
    EXPECT_EQ(fcl, samplesAfterSeed(config, "fcl", 12345, 50)); // whatever was drawn before
    EXPECT_NE(fcl, samplesAfterSeed(config, "fcl", 12346, 50));
}

} // namespace
