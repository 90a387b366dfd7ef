// Parsing of every key of the mav_benchmark problem file, and every error case with its line and key.
#include <ompl_mav/benchmark/BenchmarkConfig.h>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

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
    expectError(head + "worlds = 0\n", 3, "problem.worlds", "[1, 1000000]");
    expectError(head + "worlds = 2.5\n", 3, "problem.worlds", "expected a positive integer");
    expectError(head + "robot_radius = -0.3\n", 3, "problem.robot_radius", "must be positive");
    expectError(head + "resolution = 0\n", 3, "problem.resolution", "must be positive");
    expectError(head + "motion_step = nan\n", 3, "problem.motion_step", "finite");
    expectError(head + "checker = magic\n", 3, "problem.checker", "unknown checker 'magic'");
    expectError(head + "checker = fcl, magic\n", 3, "problem.checker", "unknown checker 'magic'");
    expectError(head + "checker = fcl fcl\n", 3, "problem.checker", "checker 'fcl' listed twice");
    expectError(head + "checker = ,\n", 3, "problem.checker", "empty value");
    expectError(head + "name =\n", 3, "problem.name", "empty value");
    expectError("[benchmark]\ntime_limit = 0\n", 2, "benchmark.time_limit", "must be positive");
    expectError("[benchmark]\nmem_limit = -1\n", 2, "benchmark.mem_limit", "must be positive");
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
