// A 1-world, 2-run benchmark through runBenchmark: the log carries the real OMPL version, loads into a
// Planner Arena database with ompl_benchmark_statistics, and its extra columns (run index and seed among
// them) are consistent.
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
#include <vector>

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

/** A benchmark in a fresh temporary directory: runs a problem text, loads its logs into a Planner Arena
 *  database with ompl_benchmark_statistics, and queries that database with a Python snippet. */
class MavBenchmarkLog : public ::testing::Test
{
protected:
    void SetUp() override
    {
        script_ = findStatisticsScript();
        if (script_.empty())
            GTEST_SKIP() << "ompl_benchmark_statistics is not installed (Debian package ompl-demos)";
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        dir_ = boost::filesystem::temp_directory_path() /
               boost::filesystem::unique_path("mav-benchmark-%%%%%%%%");
        boost::filesystem::create_directories(dir_);
    }
    void TearDown() override
    {
        if (!dir_.empty())
            boost::filesystem::remove_all(dir_);
    }

    /** Runs `problem` (its [benchmark] section last but for `output`, which this adds) and returns the logs.
     */
    std::vector<std::string> runProblem(const std::string& problem, const std::string& planners)
    {
        std::istringstream in(problem + "output = " + dir_.string() + "\n[planner]\n" + planners);
        const ompl_mav::BenchmarkConfig config =
            ompl_mav::parseBenchmarkConfig(in, (dir_ / "problem.cfg").string());
        return ompl_mav::runBenchmark(config, false);
    }

    /** Loads `logs` into a database and prints what `python` (with `c` the open connection) prints. */
    std::string query(const std::vector<std::string>& logs, const std::string& python)
    {
        const std::string db = (dir_ / "results.db").string();
        std::string all;
        for (const auto& log : logs)
            all += " " + log;
        run(script_ + all + " -d " + db + " 2>&1");
        std::ofstream((dir_ / "query.py").string())
            << "import sqlite3, sys\nc = sqlite3.connect(sys.argv[1])\n"
            << python;
        return run("python3 " + (dir_ / "query.py").string() + " " + db);
    }

    std::string script_;
    boost::filesystem::path dir_;
};

TEST_F(MavBenchmarkLog, LoadsIntoPlannerArenaDatabase)
{
    // 30 s: a cap, not a budget (A* with FCL under ASan beside other tests once needed more than 5 s)
    const auto logs =
        runProblem("[problem]\nname = smoke\nworld = paper-boxes\nseed = 4\nresolution = 0.2\n"
                   "[benchmark]\ntime_limit = 30\nrun_count = 2\nfirst_solution = true\n",
                   "rrtstar =\nrrtstar =\nrrtstar.range = 2\nastar =\nastar.heuristic = octile\n");
    ASSERT_EQ(logs.size(), 1u);
    EXPECT_EQ(logs[0], (dir_ / "smoke-seed4.log").string());

    std::ifstream log(logs[0]);
    std::string first;
    std::getline(log, first);
    EXPECT_EQ(first, "OMPL version " + std::to_string(OMPL_MAJOR_VERSION) + "." +
                         std::to_string(OMPL_MINOR_VERSION) + "." + std::to_string(OMPL_PATCH_VERSION));

    // One row per planner: name, runs, solved runs, runs whose first solution came no later than the run
    // ended, runs with collision checks, runs whose length is at least the straight line (m).
    const std::string rows = query(
        logs, "print(c.execute('select version, world_seed from experiments').fetchone())\n"
              "for row in c.execute('select p.name, count(*), sum(r.solved), "
              "sum(r.time_to_first_solution <= r.time + 1e-9), sum(r.collision_checks > 0), "
              "sum(r.solution_length >= 31.1769) from runs r join plannerConfigs p on r.plannerid = p.id "
              "group by p.name order by p.name'):\n"
              "    print(row)\n");
    EXPECT_NE(rows.find("('OMPL 1.5.2', 4)"), std::string::npos) << rows;
    EXPECT_NE(rows.find("('geometric_GridAStar', 2, 2, 2, 2, 2)"), std::string::npos) << rows;
    EXPECT_NE(rows.find("('geometric_RRTstar', 2, 2, 2, 2, 2)"), std::string::npos) << rows;
    EXPECT_NE(rows.find("('geometric_RRTstar_2', 2, 2, 2, 2, 2)"), std::string::npos) << rows;

    // The project's version per experiment; per run its index and the documented seed (runSeed).
    const std::string seeds = query(
        logs,
        "print(c.execute('select ompl_mav_version from experiments').fetchone()[0])\n"
        "for row in c.execute('select p.name, r.run_index, r.run_seed from runs r join plannerConfigs p "
        "on r.plannerid = p.id order by p.name, r.run_index'):\n"
        "    print(row)\n");
    EXPECT_EQ(seeds.substr(0, seeds.find('\n')), OMPL_MAV_VERSION);
    for (const char* planner : {"GridAStar", "RRTstar", "RRTstar_2"})
        for (unsigned run : {0u, 1u})
            EXPECT_NE(seeds.find("('geometric_" + std::string(planner) + "', " + std::to_string(run) + ", " +
                                 std::to_string(ompl_mav::runSeed(4, planner, run)) + ")"),
                      std::string::npos)
                << planner << " run " << run << "\n"
                << seeds;
}

// `checker = fcl, distance-field`: each world runs once per checker in one process, on the same world;
// the logs are named by checker, the experiments carry it, and both checkers solve every run.
TEST_F(MavBenchmarkLog, SeveralCheckersRunInOneBenchmark)
{
    const auto logs = runProblem("[problem]\nname = both\nworld = paper-boxes\nseed = 4\nworlds = 2\n"
                                 "resolution = 0.2\nchecker = fcl, distance-field\n"
                                 "[benchmark]\ntime_limit = 30\nrun_count = 2\nfirst_solution = true\n",
                                 "rrtstar =\n");
    ASSERT_EQ(logs.size(), 4u);
    EXPECT_EQ(logs[0], (dir_ / "both-fcl-seed4.log").string());
    EXPECT_EQ(logs[1], (dir_ / "both-distance-field-seed4.log").string());
    EXPECT_EQ(logs[3], (dir_ / "both-distance-field-seed5.log").string());

    const std::string rows = query(
        logs,
        "for row in c.execute('select e.checker, count(distinct e.world_seed), count(*), sum(r.solved) "
        "from runs r join experiments e on r.experimentid = e.id group by e.checker order by e.checker'):\n"
        "    print(row)\n");
    EXPECT_NE(rows.find("('distance-field', 2, 4, 4)"), std::string::npos) << rows;
    EXPECT_NE(rows.find("('fcl', 2, 4, 4)"), std::string::npos) << rows;
}

// `objective = clearance`: the experiment names its objective and safety clearance, and every run records the
// selected path's dense minimum clearance and whether it keeps the safety clearance. OMPL's own `solution
// clearance` is the minimum over the waypoints only, so the dense minimum is never above it.
TEST_F(MavBenchmarkLog, RecordsTheSelectedPathsClearance)
{
    const auto logs = runProblem("[problem]\nname = safe\nworld = paper-boxes\nseed = 4\nresolution = 0.2\n"
                                 "checker = distance-field\nobjective = clearance\nsafety_clearance = 0.1\n"
                                 "[benchmark]\ntime_limit = 0.3\nrun_count = 2\n",
                                 "adaptiverrtstar =\nmultirrtstar =\nmultirrtstar.n = 2\n");
    ASSERT_EQ(logs.size(), 1u);
    const std::string rows = query(
        logs,
        "print(c.execute('select objective, safety_clearance, start_clearance > 0, goal_clearance > 0 "
        "from experiments').fetchone())\n"
        "for row in c.execute('select count(*), sum(r.solution_min_clearance <= r.solution_clearance + "
        "1e-9), "
        "sum((r.solution_min_clearance >= 0.1) = r.solution_keeps_safety), sum(r.solved) from runs r'):\n"
        "    print(row)\n");
    EXPECT_NE(rows.find("('clearance', 0.1, 1, 1)"), std::string::npos) << rows;
    EXPECT_NE(rows.find("(4, 4, 4, 4)"), std::string::npos) << rows;
}

} // namespace
