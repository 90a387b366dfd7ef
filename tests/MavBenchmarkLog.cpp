// A 1-world, 2-run benchmark through runBenchmark: the log carries the real OMPL version, loads into a
// Planner Arena database with ompl_benchmark_statistics, and its extra columns are consistent.
#include <ompl_mav/benchmark/BenchmarkConfig.h>
#include <ompl_mav/benchmark/BenchmarkRunner.h>

#include <ompl/util/Console.h>

#include <boost/filesystem.hpp>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace
{

std::string findStatisticsScript()
{
    for (const char* candidate :
         {"/usr/bin/ompl_benchmark_statistics", "/usr/local/bin/ompl_benchmark_statistics",
          "/usr/share/ompl/demos/ompl_benchmark_statistics.py"})
        if (boost::filesystem::exists(candidate))
            return candidate;
    return {};
}

/** Runs a shell command and returns its standard output; fails the test on a non-zero exit. */
std::string run(const std::string& command)
{
    std::string out;
    FILE* pipe = popen(command.c_str(), "r");
    if (pipe == nullptr)
        return out;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr)
        out += buffer;
    EXPECT_EQ(pclose(pipe), 0) << command << "\n" << out;
    return out;
}

TEST(MavBenchmarkLog, LoadsIntoPlannerArenaDatabase)
{
    const std::string script = findStatisticsScript();
    if (script.empty())
        GTEST_SKIP() << "ompl_benchmark_statistics is not installed (Debian package ompl-demos)";
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

    const boost::filesystem::path dir =
        boost::filesystem::temp_directory_path() / boost::filesystem::unique_path("mav-benchmark-%%%%%%%%");
    boost::filesystem::create_directories(dir);
    std::istringstream problem(
        "[problem]\nname = smoke\nworld = paper-boxes\nseed = 4\nresolution = 0.2\n"
        "[benchmark]\ntime_limit = 5\nrun_count = 2\nfirst_solution = true\noutput = " +
        dir.string() + "\n[planner]\nrrtstar =\nrrtstar =\nrrtstar.range = 2\nastar =\nastar.heuristic = octile\n");
    const ompl_mav::BenchmarkConfig config =
        ompl_mav::parseBenchmarkConfig(problem, (dir / "smoke.cfg").string());
    const auto logs = ompl_mav::runBenchmark(config, false);
    ASSERT_EQ(logs.size(), 1u);
    EXPECT_EQ(logs[0], (dir / "smoke-seed4.log").string());

    std::ifstream log(logs[0]);
    std::string first;
    std::getline(log, first);
    EXPECT_EQ(first, "OMPL version " + std::to_string(OMPL_MAJOR_VERSION) + "." +
                         std::to_string(OMPL_MINOR_VERSION) + "." + std::to_string(OMPL_PATCH_VERSION));

    const std::string db = (dir / "smoke.db").string();
    run(script + " " + logs[0] + " -d " + db + " 2>&1");
    // One row per planner: name, runs, solved runs, runs whose first solution came no later than the run
    // ended, runs with collision checks, runs whose length is at least the straight line (m).
    const std::string query =
        "import sqlite3, sys\n"
        "c = sqlite3.connect(sys.argv[1])\n"
        "print(c.execute('select version, world_seed from experiments').fetchone())\n"
        "for row in c.execute('select p.name, count(*), sum(r.solved), "
        "sum(r.time_to_first_solution <= r.time + 1e-9), sum(r.collision_checks > 0), "
        "sum(r.solution_length >= 31.1769) from runs r join plannerConfigs p on r.plannerid = p.id "
        "group by p.name order by p.name'):\n"
        "    print(row)\n";
    std::ofstream((dir / "query.py").string()) << query;
    const std::string rows = run("python3 " + (dir / "query.py").string() + " " + db);
    EXPECT_NE(rows.find("('OMPL 1.5.2', 4)"), std::string::npos) << rows;
    EXPECT_NE(rows.find("('geometric_GridAStar', 2, 2, 2, 2, 2)"), std::string::npos) << rows;
    EXPECT_NE(rows.find("('geometric_RRTstar', 2, 2, 2, 2, 2)"), std::string::npos) << rows;
    EXPECT_NE(rows.find("('geometric_RRTstar_2', 2, 2, 2, 2, 2)"), std::string::npos) << rows;
    boost::filesystem::remove_all(dir);
}

// `checker = fcl distance-field`: each world runs once per checker in one process, on the same world;
// the logs are named by checker, the experiments carry it, and both checkers solve every run.
TEST(MavBenchmarkLog, SeveralCheckersRunInOneBenchmark)
{
    const std::string script = findStatisticsScript();
    if (script.empty())
        GTEST_SKIP() << "ompl_benchmark_statistics is not installed (Debian package ompl-demos)";
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

    const boost::filesystem::path dir =
        boost::filesystem::temp_directory_path() / boost::filesystem::unique_path("mav-benchmark-%%%%%%%%");
    boost::filesystem::create_directories(dir);
    std::istringstream problem(
        "[problem]\nname = both\nworld = paper-boxes\nseed = 4\nworlds = 2\nresolution = 0.2\n"
        "checker = fcl, distance-field\n"
        "[benchmark]\ntime_limit = 5\nrun_count = 2\nfirst_solution = true\noutput = " +
        dir.string() + "\n[planner]\nrrtstar =\n");
    const ompl_mav::BenchmarkConfig config = ompl_mav::parseBenchmarkConfig(problem, (dir / "both.cfg").string());
    const auto logs = ompl_mav::runBenchmark(config, false);
    ASSERT_EQ(logs.size(), 4u);
    EXPECT_EQ(logs[0], (dir / "both-fcl-seed4.log").string());
    EXPECT_EQ(logs[1], (dir / "both-distance-field-seed4.log").string());
    EXPECT_EQ(logs[3], (dir / "both-distance-field-seed5.log").string());

    const std::string db = (dir / "both.db").string();
    std::string all;
    for (const auto& log : logs)
        all += " " + log;
    run(script + all + " -d " + db + " 2>&1");
    const std::string query =
        "import sqlite3, sys\n"
        "c = sqlite3.connect(sys.argv[1])\n"
        "for row in c.execute('select e.checker, count(distinct e.world_seed), count(*), sum(r.solved) "
        "from runs r join experiments e on r.experimentid = e.id group by e.checker order by e.checker'):\n"
        "    print(row)\n";
    std::ofstream((dir / "query.py").string()) << query;
    const std::string rows = run("python3 " + (dir / "query.py").string() + " " + db);
    EXPECT_NE(rows.find("('distance-field', 2, 4, 4)"), std::string::npos) << rows;
    EXPECT_NE(rows.find("('fcl', 2, 4, 4)"), std::string::npos) << rows;
    boost::filesystem::remove_all(dir);
}

} // namespace
