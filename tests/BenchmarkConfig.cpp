// Parsing of every key of the mav_benchmark problem file, and every error case with its line and key.
#include <ompl_mav/benchmark/BenchmarkConfig.h>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace
{

using ompl_mav::BenchmarkConfig;
using ompl_mav::ConfigError;

BenchmarkConfig parse(const std::string& text, const std::string& file = "/cfg/test.cfg")
{
    std::istringstream in(text);
    return ompl_mav::parseBenchmarkConfig(in, file);
}

/** Expects a ConfigError at `line` naming `key`, whose message contains `fragment`. */
void expectError(const std::string& text, int line, const std::string& key, const std::string& fragment)
{
    try
    {
        parse(text);
        ADD_FAILURE() << "no error for:\n" << text;
    }
    catch (const ConfigError& e)
    {
        EXPECT_EQ(e.file(), "/cfg/test.cfg") << e.what();
        EXPECT_EQ(e.line(), line) << e.what();
        EXPECT_EQ(e.key(), key) << e.what();
        EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).rfind("/cfg/test.cfg:" + std::to_string(line) + ":", 0), 0u)
            << e.what();
    }
}

const std::string kMinimal =
    "[problem]\nworld = paper-boxes\n[benchmark]\ntime_limit = 2\nrun_count = 3\n[planner]\nrrtstar =\n";

TEST(BenchmarkConfig, MinimalFileGetsDefaults)
{
    const BenchmarkConfig c = parse(kMinimal);
    EXPECT_EQ(c.world, "paper-boxes");
    EXPECT_EQ(c.name, "paper-boxes");
    EXPECT_FALSE(c.isMapFile());
    EXPECT_EQ(c.seed, 0u);
    EXPECT_EQ(c.worlds, 1u);
    EXPECT_DOUBLE_EQ(c.robotRadius, 0.3);
    EXPECT_DOUBLE_EQ(c.resolution, 0.1);
    EXPECT_DOUBLE_EQ(c.motionStep, 0.05);
    EXPECT_EQ(c.checker, "fcl");
    EXPECT_FALSE(c.start || c.goal || c.volumeMin || c.volumeMax);
    EXPECT_DOUBLE_EQ(c.timeLimit, 2.0);
    EXPECT_DOUBLE_EQ(c.memLimit, 4096.0);
    EXPECT_EQ(c.runCount, 3u);
    EXPECT_EQ(c.output, "/cfg");
    EXPECT_FALSE(c.firstSolution);
    ASSERT_EQ(c.planners.size(), 1u);
    EXPECT_EQ(c.planners[0].type, "rrtstar");
    EXPECT_EQ(c.planners[0].line, 7);
    EXPECT_TRUE(c.planners[0].parameters.empty());
}

TEST(BenchmarkConfig, EveryKey)
{
    const BenchmarkConfig c = parse("# a comment\n"
                                    "[problem]\n"
                                    "name = geb  # trailing comment\n"
                                    "world = maps/geb079.bt\n"
                                    "seed = 17\n"
                                    "worlds = 1\n"
                                    "robot_radius = 0.25\n"
                                    "resolution = 0.2\n"
                                    "motion_step = 0.02\n"
                                    "checker = fcl\n"
                                    "start.x = 1\nstart.y = 2\nstart.z = 3\n"
                                    "goal.x = -1\ngoal.y = -2.5\ngoal.z = 0.5\n"
                                    "volume.min.x = -10\nvolume.min.y = -10\nvolume.min.z = 0\n"
                                    "volume.max.x = 10\nvolume.max.y = 10\nvolume.max.z = 4\n"
                                    "\n[benchmark]\n"
                                    "time_limit = 1.5\nmem_limit = 2048\nrun_count = 10\n"
                                    "output = /tmp/logs\nfirst_solution = true\n"
                                    "[planner]\n"
                                    "rrtstar =\n"
                                    "rrtstar.range = 2.0\n"
                                    "rrtstar.name = RRTstar_r2\n"
                                    "astar =\n"
                                    "rrtstar =\n"
                                    "rrtstar.goal_bias = 0.1\n"
                                    "astar.resolution = 0.2\n");
    EXPECT_EQ(c.name, "geb");
    EXPECT_EQ(c.world, "/cfg/maps/geb079.bt");
    EXPECT_TRUE(c.isMapFile());
    EXPECT_EQ(c.seed, 17u);
    EXPECT_EQ(c.worlds, 1u);
    EXPECT_DOUBLE_EQ(c.robotRadius, 0.25);
    EXPECT_DOUBLE_EQ(c.resolution, 0.2);
    EXPECT_DOUBLE_EQ(c.motionStep, 0.02);
    EXPECT_EQ(*c.start, Eigen::Vector3d(1, 2, 3));
    EXPECT_EQ(*c.goal, Eigen::Vector3d(-1, -2.5, 0.5));
    EXPECT_EQ(*c.volumeMin, Eigen::Vector3d(-10, -10, 0));
    EXPECT_EQ(*c.volumeMax, Eigen::Vector3d(10, 10, 4));
    EXPECT_DOUBLE_EQ(c.timeLimit, 1.5);
    EXPECT_DOUBLE_EQ(c.memLimit, 2048.0);
    EXPECT_EQ(c.runCount, 10u);
    EXPECT_EQ(c.output, "/tmp/logs");
    EXPECT_TRUE(c.firstSolution);
    ASSERT_EQ(c.planners.size(), 3u);
    EXPECT_EQ(c.planners[0].type, "rrtstar");
    ASSERT_EQ(c.planners[0].parameters.size(), 2u);
    EXPECT_EQ(c.planners[0].parameters[0].key, "range");
    EXPECT_EQ(c.planners[0].parameters[0].value, "2.0");
    EXPECT_EQ(c.planners[0].parameters[0].line, 32);
    EXPECT_EQ(c.planners[0].parameters[1].key, "name");
    EXPECT_EQ(c.planners[1].type, "astar");
    ASSERT_EQ(c.planners[1].parameters.size(), 1u);
    EXPECT_EQ(c.planners[1].parameters[0].key, "resolution");
    EXPECT_EQ(c.planners[2].type, "rrtstar");
    ASSERT_EQ(c.planners[2].parameters.size(), 1u);
    EXPECT_EQ(c.planners[2].parameters[0].key, "goal_bias");
    EXPECT_EQ(c.planners[2].line, 35);
}

TEST(BenchmarkConfig, BooleansAndStartGoalOverride)
{
    for (const char* no : {"false", "0", "no", "off"})
        EXPECT_FALSE(
            parse("[problem]\nworld = forest\n[benchmark]\ntime_limit = 1\nrun_count = 1\nfirst_solution = " +
                  std::string(no) + "\n[planner]\nrrtstar =\n")
                .firstSolution)
            << no;
    const BenchmarkConfig c =
        parse("[problem]\nworld = forest\nworlds = 100\nstart.x = 0\nstart.y = 1\nstart.z = 2\n"
              "[benchmark]\ntime_limit = 1\nrun_count = 1\nfirst_solution = yes\n[planner]\nbitstar =\n");
    EXPECT_TRUE(c.firstSolution);
    EXPECT_EQ(c.worlds, 100u);
    EXPECT_EQ(*c.start, Eigen::Vector3d(0, 1, 2));
    EXPECT_FALSE(c.goal);
}

TEST(BenchmarkConfig, SyntaxErrors)
{
    expectError("[problem]\nworld paper-boxes\n", 2, "", "expected key = value");
    expectError("[problem\nworld = forest\n", 1, "", "malformed section header");
    expectError("[robot]\nradius = 1\n", 1, "", "unknown section [robot]");
    expectError("world = forest\n[problem]\n", 1, "world", "key outside a section");
    expectError("[problem]\n = 3\n", 2, "", "empty key");
    expectError(kMinimal + "[problem]\n", 8, "", "section [problem] repeated (first at line 1)");
}

TEST(BenchmarkConfig, UnknownAndDuplicateKeys)
{
    expectError("[problem]\nworld = forest\nrobot = quad.dae\n", 3, "problem.robot", "unknown key");
    expectError("[benchmark]\ntime_limt = 3\n", 2, "benchmark.time_limt", "unknown key");
    expectError("[problem]\nworld = forest\nseed = 1\nseed = 2\n", 4, "problem.seed",
                "duplicate key (first at line 3)");
}

TEST(BenchmarkConfig, MalformedValues)
{
    const std::string head = "[problem]\nworld = forest\n";
    expectError(head + "robot_radius = 0.3m\n", 3, "problem.robot_radius", "expected a real number");
    expectError(head + "start.x = \n", 3, "problem.start.x", "expected a real number");
    expectError(head + "seed = -4\n", 3, "problem.seed", "non-negative");
    expectError(head + "seed = x\n", 3, "problem.seed", "malformed value 'x'");
    expectError(head + "worlds = 0\n", 3, "problem.worlds", "[1, 100000]");
    expectError(head + "worlds = 2.5\n", 3, "problem.worlds", "expected a positive integer");
    expectError(head + "robot_radius = -0.3\n", 3, "problem.robot_radius", "must be in (0, 2]");
    expectError(head + "resolution = 0\n", 3, "problem.resolution", "must be in [0.02, 1]");
    expectError(head + "motion_step = nan\n", 3, "problem.motion_step", "finite");
    expectError(head + "checker = magic\n", 3, "problem.checker", "unknown checker 'magic'");
    expectError(head + "checker = fcl, magic\n", 3, "problem.checker", "unknown checker 'magic'");
    expectError(head + "checker = fcl fcl\n", 3, "problem.checker", "checker 'fcl' listed twice");
    expectError(head + "checker = ,\n", 3, "problem.checker", "empty value");
    expectError(head + "name =\n", 3, "problem.name", "empty value");
    expectError("[benchmark]\ntime_limit = 0\n", 2, "benchmark.time_limit", "must be in (0, 3600]");
    expectError("[benchmark]\nmem_limit = -1\n", 2, "benchmark.mem_limit", "must be in (0, 1048576]");
    expectError("[benchmark]\nrun_count = ten\n", 2, "benchmark.run_count", "expected a positive integer");
    expectError("[benchmark]\nfirst_solution = maybe\n", 2, "benchmark.first_solution",
                "expected true or false");
}

TEST(BenchmarkConfig, MissingKeys)
{
    expectError("[problem]\nseed = 1\n[benchmark]\ntime_limit = 1\nrun_count = 1\n[planner]\nrrtstar =\n", 1,
                "problem.world", "missing required key");
    expectError("[problem]\nworld = forest\n[benchmark]\nrun_count = 1\n[planner]\nrrtstar =\n", 3,
                "benchmark.time_limit", "missing required key");
    expectError("[problem]\nworld = forest\n[benchmark]\ntime_limit = 1\n[planner]\nrrtstar =\n", 3,
                "benchmark.run_count", "missing required key");
    expectError("[problem]\nworld = forest\n[benchmark]\ntime_limit = 1\nrun_count = 1\n", 0, "planner",
                "no planner");
    expectError(
        "[problem]\nworld = forest\nstart.x = 1\nstart.z = 1\n[benchmark]\ntime_limit = 1\nrun_count = 1\n"
        "[planner]\nrrtstar =\n",
        3, "problem.start.y", "start needs x, y and z");
}

TEST(BenchmarkConfig, WorldRules)
{
    const std::string tail = "[benchmark]\ntime_limit = 1\nrun_count = 1\n[planner]\nrrtstar =\n";
    expectError("[problem]\nworld = moon\n" + tail, 2, "problem.world", "unknown world 'moon'");
    expectError("[problem]\nworld = a.bt\nstart.x = 0\nstart.y = 0\nstart.z = 0\ngoal.x = 1\ngoal.y = "
                "1\ngoal.z = 1\n" +
                    tail,
                2, "problem.volume.min.x", "a map file needs volume.min");
    const std::string volume = "volume.min.x = 0\nvolume.min.y = 0\nvolume.min.z = 0\nvolume.max.x = 5\n"
                               "volume.max.y = 5\nvolume.max.z = 5\n";
    expectError("[problem]\nworld = a.bt\n" + volume + tail, 2, "problem.start.x", "a map file needs start");
    expectError("[problem]\nworld = forest\n" + volume + tail, 3, "problem.volume.min",
                "only maps take a volume");
    expectError(
        "[problem]\nworld = a.ot\nworlds = 3\nstart.x = 0\nstart.y = 0\nstart.z = 0\ngoal.x = 1\ngoal.y = 1\n"
        "goal.z = 1\n" +
            volume + tail,
        3, "problem.worlds", "worlds must be 1");
    expectError("[problem]\nworld = a.bt\nstart.x = 0\nstart.y = 0\nstart.z = 0\ngoal.x = 1\ngoal.y = "
                "9\ngoal.z = 1\n" +
                    volume + tail,
                6, "problem.goal", "goal lies outside the volume");
    expectError(
        "[problem]\nworld = a.bt\nstart.x = 0\nstart.y = 0\nstart.z = 0\ngoal.x = 1\ngoal.y = 1\ngoal.z = 1\n"
        "volume.min.x = 0\nvolume.min.y = 0\nvolume.min.z = 0\nvolume.max.x = 5\nvolume.max.y = 5\n"
        "volume.max.z = -1\n" +
            tail,
        12, "problem.volume.max", "must exceed volume.min");
}

TEST(BenchmarkConfig, PlannerErrors)
{
    const std::string head =
        "[problem]\nworld = forest\n[benchmark]\ntime_limit = 1\nrun_count = 1\n[planner]\n";
    expectError(head + "rrtstr =\n", 7, "planner.rrtstr", "unknown planner 'rrtstr' (known: rrtstar");
    expectError(head + "rrtstar.range = 3\n", 7, "planner.rrtstar.range", "before any 'rrtstar =' line");
    expectError(head + "rrtstar = fast\n", 7, "planner.rrtstar", "takes no value");
    expectError(head + "rrtstar =\nrrtstar.range =\n", 8, "planner.rrtstar.range", "empty value");
}

// Every real-valued key refuses values outside its range, non-finite values, huge values and text, with
// the file, the line and the key; the bounds themselves are accepted.
TEST(BenchmarkConfig, EveryRealKeyIsRangeChecked)
{
    struct Case
    {
        const char* section;
        const char* key;
        std::vector<const char*> bad;
        std::vector<const char*> good;
    };
    const std::vector<Case> cases{
        {"problem", "robot_radius", {"0", "-1", "2.0001", "25", "1e308", "nan", "inf", "abc"}, {"2", "0.05"}},
        {"problem", "resolution", {"0", "0.019", "1.01", "1e308", "-inf"}, {"0.02", "1"}},
        {"problem", "motion_step", {"0", "1e-9", "0.0009", "-1", "1e308", "nan"}, {"0.001", "0.3"}},
        {"problem", "safety_clearance", {"0", "-0.1", "5.01", "inf"}, {"5", "0.01"}},
        {"problem", "clearance_weight", {"-1", "1e7", "nan"}, {"0", "1e6"}},
        {"problem", "scan_noise", {"-0.1", "1", "nan"}, {"0", "0.5"}},
        {"benchmark", "time_limit", {"0", "-1", "3601", "1e10", "1e308", "nan"}, {"3600", "0.001"}},
        {"benchmark", "mem_limit", {"0", "-1", "1e7", "inf"}, {"1", "1048576"}},
    };
    for (const Case& c : cases)
    {
        const bool radius = std::string(c.key) == "robot_radius";
        const std::string prefix = std::string(c.section) == "problem" && !radius
                                       ? "[problem]\nworld = paper-boxes\nrobot_radius = 2\n"
                                       : "[problem]\nworld = paper-boxes\n";
        const auto text = [&](const std::string& value)
        {
            const std::string line = std::string(c.key) + " = " + value + "\n";
            const std::string benchmark =
                std::string(c.key) == "time_limit" ? "run_count = 1\n" : "time_limit = 1\nrun_count = 1\n";
            return std::string(c.section) == "problem"
                       ? prefix + line + "[benchmark]\n" + benchmark + "[planner]\nrrtstar =\n"
                       : prefix + "[benchmark]\n" + benchmark + line + "[planner]\nrrtstar =\n";
        };
        const int line = std::string(c.section) == "problem"  ? (radius ? 3 : 4)
                         : std::string(c.key) == "time_limit" ? 5
                                                              : 6;
        for (const char* value : c.bad)
            expectError(text(value), line, std::string(c.section) + "." + c.key, "");
        for (const char* value : c.good)
            EXPECT_NO_THROW(parse(text(value))) << c.key << " = " << value;
    }
}

TEST(BenchmarkConfig, CountsAndCoordinatesAreCapped)
{
    const std::string tail = "[benchmark]\ntime_limit = 1\nrun_count = 1\n[planner]\nrrtstar =\n";
    const std::string head = "[problem]\nworld = forest\n";
    for (const char* bad : {"0", "-1", "100001", "4294967296", "1e3", "1.5", "abc", ""})
        expectError(head + "worlds = " + bad + "\n" + tail, 3, "problem.worlds", "");
    EXPECT_EQ(parse(head + "worlds = 100000\n" + tail).worlds, 100000u);
    for (const char* bad : {"0", "-1", "1000001", "99999999999999999999"})
        expectError(head + "[benchmark]\ntime_limit = 1\nrun_count = " + std::string(bad) +
                        "\n[planner]\nrrtstar =\n",
                    5, "benchmark.run_count", "");
    expectError(head + "[benchmark]\ntime_limit = 1\nrun_count = 600000\n[planner]\nrrtstar =\nrrtstar =\n",
                5, "benchmark.run_count", "runs per world");
    for (const char* bad : {"-1", "abc", "1.5", "18446744073709551616"})
        expectError(head + "seed = " + bad + "\n" + tail, 3, "problem.seed", "");
    for (const char* bad : {"nan", "inf", "1e308", "-1e7", "x"})
        expectError(head + "start.x = " + bad + "\nstart.y = 0\nstart.z = 1\n" + tail, 3, "problem.start.x",
                    "");
}

TEST(BenchmarkConfig, EmptyFlagIsAnError)
{
    expectError("[benchmark]\nfirst_solution =\n", 2, "benchmark.first_solution", "empty value");
    expectError("[benchmark]\nstage_timing =\n", 2, "benchmark.stage_timing", "empty value");
}

TEST(BenchmarkConfig, MotionStepMustNotExceedTheRadius)
{
    const std::string tail = "[benchmark]\ntime_limit = 1\nrun_count = 1\n[planner]\nrrtstar =\n";
    expectError("[problem]\nworld = forest\nrobot_radius = 0.1\nmotion_step = 0.2\n" + tail, 4,
                "problem.motion_step", "must not exceed robot_radius");
    expectError("[problem]\nworld = forest\nrobot_radius = 0.01\n" + tail, 3, "problem.motion_step",
                "must not exceed robot_radius");
    EXPECT_NO_THROW(parse("[problem]\nworld = forest\nrobot_radius = 0.1\nmotion_step = 0.1\n" + tail));
}

TEST(BenchmarkConfig, StartEqualToGoalIsAnError)
{
    const std::string tail = "[benchmark]\ntime_limit = 1\nrun_count = 1\n[planner]\nrrtstar =\n";
    expectError("[problem]\nworld = forest\nstart.x = 1\nstart.y = 2\nstart.z = 3\n"
                "goal.x = 1\ngoal.y = 2\ngoal.z = 3\n" +
                    tail,
                6, "problem.goal", "coincides with start");
}

TEST(BenchmarkConfig, ByteOrderMarkAndSpacedHeadersAreAccepted)
{
    const BenchmarkConfig c = parse("\xEF\xBB\xBF[ problem ]\nworld = forest\n[  benchmark]\ntime_limit = 1\n"
                                    "run_count = 1\n[planner ]\nrrtstar =\n");
    EXPECT_EQ(c.world, "forest");
    // A mark anywhere else is an unknown character, reported with the line.
    expectError("[problem]\n\xEF\xBB\xBFworld = forest\n", 2, "problem.\xEF\xBB\xBFworld", "unknown key");
}

// A planner parameter that its planner refuses is a ConfigError with the file, the line and the key, at
// parsing (before any world is made or log written).
TEST(BenchmarkConfig, PlannerParameterValuesAreCheckedWithTheirLine)
{
    const std::string head =
        "[problem]\nworld = forest\n[benchmark]\ntime_limit = 1\nrun_count = 1\n[planner]\n";
    const std::vector<std::pair<std::string, std::string>> cases{
        {"multirrtstar", "n = -1"},
        {"multirrtstar", "n = 0"},
        {"multirrtstar", "n = 65"},
        {"multirrtstar", "n = 1.5"},
        {"multirrtstar", "n = 4294967297"},
        {"multirrtstar", "goal_bias = 2"},
        {"multirrtstar", "range = -1"},
        {"multirrtstar", "use_lattice = maybe"},
        {"multirrtstar", "first = 65"},
        {"multirrtstar", "safety_clearance = nan"},
        {"adaptiverrtstar", "goal_bias = 2"},
        {"adaptiverrtstar", "range = -1"},
        {"adaptiverrtstar", "use_lattice = maybe"},
        {"adaptiverrtstar", "lattice_order = 0"},
        {"adaptiverrtstar", "min_radius = inf"},
        {"adaptiverrtstar", "horizon = 1e308"},
        {"adaptiverrtstar", "fallback_threshold = -1"},
        {"parallelplan", "n = -1"},
        {"rrtstar", "range = abc"},
        {"astar", "resolution = -1"},
        {"astar", "heuristic = manhattan"},
        {"adaptiverrtstar", "no_such = 1"},
    };
    for (const auto& [type, assignment] : cases)
    {
        const std::string key = assignment.substr(0, assignment.find(' '));
        expectError(head + type + " =\n" + type + "." + assignment + "\n", 8, "planner." + type + "." + key,
                    "");
    }
    const BenchmarkConfig c =
        parse(head + "multirrtstar =\nmultirrtstar.n = 64\nmultirrtstar.goal_bias = 1\n");
    EXPECT_EQ(c.planners[0].parameters.size(), 2u);
}

TEST(BenchmarkConfig, UnreadableFile)
{
    try
    {
        ompl_mav::parseBenchmarkConfig("/nonexistent/problem.cfg");
        ADD_FAILURE();
    }
    catch (const ConfigError& e)
    {
        EXPECT_EQ(e.file(), "/nonexistent/problem.cfg");
        EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos);
    }
}

} // namespace

#include <ompl_mav/benchmark/BenchmarkRunner.h>

#include <octomap/OcTree.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <boost/filesystem.hpp>

namespace
{

TEST(BenchmarkConfig, ShippedProblemFilesParseAndConfigurePlanners)
{
    // Every problem file under demos/problems names known planners with parameters they declare.
    const boost::filesystem::path dir =
        boost::filesystem::path(OMPL_MAV_TEST_DATA_DIR).parent_path().parent_path() / "demos" / "problems";
    auto space = std::make_shared<ompl::base::RealVectorStateSpace>(3);
    space->setBounds(0.0, 1.0);
    auto si = std::make_shared<ompl::base::SpaceInformation>(space);
    si->setStateValidityChecker([](const ompl::base::State*) { return true; });
    si->setup();
    int files = 0;
    for (const auto& entry : boost::filesystem::directory_iterator(dir))
    {
        if (entry.path().extension() != ".cfg")
            continue;
        ++files;
        SCOPED_TRACE(entry.path().string());
        const ompl_mav::BenchmarkConfig config = ompl_mav::parseBenchmarkConfig(entry.path().string());
        const auto planners = ompl_mav::makeConfigPlanners(config, si, ompl_mav::World{});
        EXPECT_EQ(planners.size(), config.planners.size());
        for (std::size_t i = 0; i < planners.size(); ++i)
            for (std::size_t j = 0; j < i; ++j)
                EXPECT_NE(planners[i]->getName(), planners[j]->getName());
    }
    EXPECT_GE(files, 5);
}

} // namespace

#include <ompl_mav/collision/ClearanceMotionValidator.h>
#include <ompl_mav/collision/FastSphereValidityChecker.h>

TEST(BenchmarkConfig, SeveralCheckersAreListedInFileOrder)
{
    std::string text = kMinimal;
    text.replace(text.find("[benchmark]"), 0, "checker = distance-field,fcl\n");
    const BenchmarkConfig c = parse(text);
    EXPECT_EQ(c.checkers, (std::vector<std::string>{"distance-field", "fcl"}));
    EXPECT_EQ(c.checker, "distance-field");
}

// The `checker` key switches the whole space: checker and motion validator of the chosen backend.
TEST(BenchmarkConfig, CheckerKeyChoosesTheCollisionBackend)
{
    for (const std::string checker : {"fcl", "distance-field"})
    {
        std::string text = kMinimal;
        text.replace(text.find("[benchmark]"), 0, "resolution = 0.4\nchecker = " + checker + "\n");
        const BenchmarkConfig c = parse(text);
        EXPECT_EQ(c.checker, checker);
        EXPECT_EQ(c.checkers, std::vector<std::string>{checker});
        const ompl_mav::World world = makeConfigWorld(c, 0);
        const auto si = makeConfigSpace(c, world);
        const bool fast = std::dynamic_pointer_cast<const ompl_mav::FastSphereValidityChecker>(
                              si->getStateValidityChecker()) != nullptr;
        const bool tracing = std::dynamic_pointer_cast<const ompl_mav::ClearanceMotionValidator>(
                                 si->getMotionValidator()) != nullptr;
        EXPECT_EQ(fast, checker == "distance-field");
        EXPECT_EQ(tracing, checker == "distance-field");
    }
}

// The objective keys: names and ranges, with file, line and key in every error; the problem's safety
// clearance reaches the planners that select by one, unless they set their own.
TEST(BenchmarkConfig, ObjectiveKeys)
{
    EXPECT_EQ(parse(kMinimal).objective, "length");
    EXPECT_FALSE(parse(kMinimal).safetyClearance);
    std::string text = kMinimal;
    text.replace(text.find("[benchmark]"), 0,
                 "objective = clearance\nsafety_clearance = 0.2\nclearance_weight = 3\n");
    const BenchmarkConfig c = parse(text);
    EXPECT_EQ(c.objective, "clearance");
    ASSERT_TRUE(c.safetyClearance);
    EXPECT_DOUBLE_EQ(*c.safetyClearance, 0.2);
    EXPECT_DOUBLE_EQ(c.clearanceWeight, 3.0);

    const std::string head = "[problem]\nworld = paper-boxes\n";
    const std::string tail = "[benchmark]\ntime_limit = 2\nrun_count = 3\n[planner]\nrrtstar =\n";
    expectError(head + "objective = safest\n" + tail, 3, "problem.objective", "unknown objective 'safest'");
    expectError(head + "safety_clearance = 0\n" + tail, 3, "problem.safety_clearance", "must be in (0, 5]");
    expectError(head + "safety_clearance = nan\n" + tail, 3, "problem.safety_clearance", "");
    expectError(head + "clearance_weight = -1\n" + tail, 3, "problem.clearance_weight",
                "must be in [0, 1000000]");
}

TEST(BenchmarkConfig, ProblemSafetyClearanceReachesPlannersThatSelectByOne)
{
    std::string text = "[problem]\nworld = paper-boxes\nresolution = 0.4\nsafety_clearance = 0.2\n"
                       "[benchmark]\ntime_limit = 2\nrun_count = 3\n[planner]\nmultirrtstar =\n"
                       "multirrtstar =\nmultirrtstar.safety_clearance = 0.05\nrrtstar =\n";
    const BenchmarkConfig c = parse(text);
    const ompl_mav::World world = makeConfigWorld(c, 0);
    const auto si = makeConfigSpace(c, world);
    const auto planners = makeConfigPlanners(c, si, world);
    ASSERT_EQ(planners.size(), 3u);
    std::string value;
    ASSERT_TRUE(planners[0]->params().getParam("safety_clearance", value));
    EXPECT_DOUBLE_EQ(std::stod(value), 0.2);
    ASSERT_TRUE(planners[1]->params().getParam("safety_clearance", value));
    EXPECT_DOUBLE_EQ(std::stod(value), 0.05);
    EXPECT_FALSE(planners[2]->params().hasParam("safety_clearance"));
}

TEST(BenchmarkConfig, IndoorWorldsAndScanNoise)
{
    EXPECT_DOUBLE_EQ(parse(kMinimal).scanNoise, 0.0);
    for (const char* world : {"office", "storeys"})
    {
        std::string text = kMinimal;
        text.replace(text.find("paper-boxes"), 11, world);
        const BenchmarkConfig c = parse(text);
        EXPECT_EQ(c.world, world);
        EXPECT_FALSE(c.isMapFile());
    }
    const auto withNoise = [](const std::string& value)
    {
        std::string text = kMinimal;
        text.replace(text.find("[benchmark]"), 0, "scan_noise = " + value + "\n");
        return text;
    };
    EXPECT_DOUBLE_EQ(parse(withNoise("0.05")).scanNoise, 0.05);
    EXPECT_DOUBLE_EQ(parse(withNoise("0")).scanNoise, 0.0);
    expectError(withNoise("1.5"), 3, "problem.scan_noise", "fraction in [0, 1)");
    expectError(withNoise("1"), 3, "problem.scan_noise", "fraction in [0, 1)");
    expectError(withNoise("-0.1"), 3, "problem.scan_noise", "fraction in [0, 1)");
    expectError(withNoise("lots"), 3, "problem.scan_noise", "malformed value 'lots'");
    expectError(withNoise("nan"), 3, "problem.scan_noise", "");
}

namespace
{

// A start or goal inside an obstacle (or outside the bounds) is a ConfigError naming its key and line.
TEST(BenchmarkConfig, StartOrGoalInAnObstacleIsAnErrorOfItsLine)
{
    const BenchmarkConfig config =
        parse("[problem]\nworld = paper-boxes\ngoal.x = 1\ngoal.y = 1\ngoal.z = 1\n[benchmark]\ntime_limit = "
              "1\nrun_count = 1\n[planner]\nrrtstar =\n");
    const ompl_mav::World world = ompl_mav::makeConfigWorld(config, 0);
    const auto si = ompl_mav::makeConfigSpace(config, world);
    EXPECT_NO_THROW(ompl_mav::checkProblemStates(config, *si, world.start, world.goal));
    Eigen::Vector3d occupied = world.start;
    for (auto it = world.tree->begin_leafs(); it != world.tree->end_leafs(); ++it)
        if (world.tree->isNodeOccupied(*it))
        {
            const Eigen::Vector3d p(it.getX(), it.getY(), it.getZ());
            if ((p.array() > world.lower.array() + 1.0).all() &&
                (p.array() < world.upper.array() - 1.0).all())
            {
                occupied = p;
                break;
            }
        }
    ASSERT_NE(occupied, world.start);
    try
    {
        ompl_mav::checkProblemStates(config, *si, world.start, occupied);
        ADD_FAILURE() << "no error for a goal in an obstacle";
    }
    catch (const ConfigError& e)
    {
        EXPECT_EQ(e.line(), 3) << e.what();
        EXPECT_EQ(e.key(), "problem.goal") << e.what();
        EXPECT_NE(std::string(e.what()).find("in collision"), std::string::npos) << e.what();
    }
    try
    {
        ompl_mav::checkProblemStates(config, *si, occupied, world.goal);
        ADD_FAILURE() << "no error for a start in an obstacle";
    }
    catch (const ConfigError& e)
    {
        EXPECT_EQ(e.key(), "problem.world") << e.what(); // the world's own start
        EXPECT_EQ(e.line(), 2) << e.what();
    }
    EXPECT_THROW(
        ompl_mav::checkProblemStates(config, *si, world.start, world.upper + Eigen::Vector3d::Ones()),
        ConfigError);
}

} // namespace
