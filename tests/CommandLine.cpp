// The command line shared by the executables in demos/ (demos/common/CommandLine.h): values, ranges,
// negative numbers, flags, lists, and the error text of every kind of bad command line.
#include "common/CommandLine.h"
#include "common/Percentile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

using namespace ompl_mav::cli;

namespace
{
struct Program
{
    WorldOptions world;
    double planTime{0.1}, smoothTime{1.0};
    unsigned instances{2};
    bool quiet{false}, joins{true};
    std::vector<std::string> kinds{"paper-boxes", "forest"};
    std::string out{"default.csv"};
    CommandLine commandLine{"prog", "usage: prog [options]\n"};

    Program()
    {
        world.world = "paper-boxes";
        addWorldOptions(commandLine, world, worldKinds(), true);
        OptionGroup& g = commandLine.group("Planning");
        addPlanTime(g, planTime, kMaxBudget, "planning budget (s)");
        addSmoothTime(g, smoothTime, 10.0, "smoothing budget (s)");
        addInstances(g, instances, "instances");
        addKinds(g, kinds, "world kinds");
        addOut(g, out, "output");
        g.flag("quiet", quiet, "no status line");
        g.negatedFlag("joins", joins, "no joins");
    }

    bool parse(std::vector<std::string> words)
    {
        words.insert(words.begin(), "prog");
        std::vector<const char*> argv;
        for (const auto& w : words)
            argv.push_back(w.c_str());
        return commandLine.parse(static_cast<int>(argv.size()), argv.data());
    }
};

/** The message of the UsageError that parsing `words` throws ("" if none). */
std::string errorOf(const std::vector<std::string>& words)
{
    Program p;
    try
    {
        p.parse(words);
    }
    catch (const UsageError& e)
    {
        return e.what();
    }
    return "";
}
} // namespace

TEST(CommandLine, DefaultsStayWithoutOptions)
{
    Program p;
    ASSERT_TRUE(p.parse({}));
    EXPECT_EQ(p.world.world, "paper-boxes");
    EXPECT_EQ(p.world.seed, 0u);
    EXPECT_FALSE(p.world.start);
    EXPECT_DOUBLE_EQ(p.world.radius, 0.3);
    EXPECT_EQ(p.world.checker, "distance-field");
    EXPECT_DOUBLE_EQ(p.planTime, 0.1);
    EXPECT_EQ(p.instances, 2u);
    EXPECT_FALSE(p.quiet);
    EXPECT_TRUE(p.joins);
    EXPECT_EQ(p.kinds, (std::vector<std::string>{"paper-boxes", "forest"}));
    EXPECT_FALSE(p.commandLine.given("seed"));
}

TEST(CommandLine, ReadsEveryKindOfValue)
{
    Program p;
    ASSERT_TRUE(p.parse({"--world",      "forest",        "--seed",     "18446744073709551615",
                         "--radius=0.5", "--checker",     "fcl",        "--plan-time",
                         "1e-3",         "--smooth-time", "0",          "--instances",
                         "64",           "--quiet",       "--no-joins", "--kinds",
                         "office",       "storeys",       "--out",      ""}));
    EXPECT_EQ(p.world.world, "forest");
    EXPECT_EQ(p.world.seed, 18446744073709551615ull);
    EXPECT_DOUBLE_EQ(p.world.radius, 0.5);
    EXPECT_EQ(p.world.checker, "fcl");
    EXPECT_DOUBLE_EQ(p.planTime, 1e-3);
    EXPECT_DOUBLE_EQ(p.smoothTime, 0.0);
    EXPECT_EQ(p.instances, 64u);
    EXPECT_TRUE(p.quiet);
    EXPECT_FALSE(p.joins);
    EXPECT_EQ(p.kinds, (std::vector<std::string>{"office", "storeys"}));
    EXPECT_EQ(p.out, "");
    EXPECT_TRUE(p.commandLine.given("seed"));
}

TEST(CommandLine, NegativeCoordinatesAreValues)
{
    Program p;
    ASSERT_TRUE(p.parse({"--start", "0", "-2", "1", "--goal", "-1.5", "-2e1", "-0", "--seed", "3"}));
    ASSERT_TRUE(p.world.start && p.world.goal);
    EXPECT_EQ(*p.world.start, Eigen::Vector3d(0, -2, 1));
    EXPECT_EQ(*p.world.goal, Eigen::Vector3d(-1.5, -20, 0));
    EXPECT_EQ(p.world.seed, 3u);
}

TEST(CommandLine, ListsTakeCommasToo)
{
    Program p;
    ASSERT_TRUE(p.parse({"--kinds", "paper-boxes,forest", "office"}));
    EXPECT_EQ(p.kinds, (std::vector<std::string>{"paper-boxes", "forest", "office"}));
}

TEST(CommandLine, HelpStopsWithoutError)
{
    Program p;
    EXPECT_FALSE(p.parse({"--seed", "1", "--help"}));
    EXPECT_NE(p.commandLine.help().find("--plan-time"), std::string::npos);
    EXPECT_NE(p.commandLine.help().find("usage: prog"), std::string::npos);
    Program q;
    EXPECT_FALSE(q.parse({"-h"}));
}

TEST(CommandLine, BadNumbersNameTheOptionAndTheValue)
{
    EXPECT_EQ(errorOf({"--seed", "abc"}), "option '--seed' expects a non-negative integer, got 'abc'");
    EXPECT_EQ(errorOf({"--seed", "-1"}), "option '--seed' expects a non-negative integer, got '-1'");
    EXPECT_EQ(errorOf({"--seed", "18446744073709551616"}),
              "option '--seed' expects a non-negative integer, got '18446744073709551616'");
    EXPECT_EQ(errorOf({"--instances", "-1"}),
              "option '--instances' expects a non-negative integer, got '-1'");
    EXPECT_EQ(errorOf({"--instances", "0"}), "option '--instances' must be an integer in [1, 64], got '0'");
    EXPECT_EQ(errorOf({"--instances", "1.5"}),
              "option '--instances' expects a non-negative integer, got '1.5'");
    EXPECT_EQ(errorOf({"--radius", "1e9"}), "option '--radius' must be in (0, 2], got '1e9'");
    EXPECT_EQ(errorOf({"--radius", "0"}), "option '--radius' must be in (0, 2], got '0'");
    EXPECT_EQ(errorOf({"--plan-time", "-1"}), "option '--plan-time' must be in (0, 3600], got '-1'");
    EXPECT_EQ(errorOf({"--plan-time", "1e308"}), "option '--plan-time' must be in (0, 3600], got '1e308'");
    EXPECT_EQ(errorOf({"--plan-time", "1e999"}), "option '--plan-time' expects a finite number, got '1e999'");
    EXPECT_EQ(errorOf({"--plan-time", "nan"}), "option '--plan-time' expects a finite number, got 'nan'");
    EXPECT_EQ(errorOf({"--plan-time", "0.1s"}), "option '--plan-time' expects a finite number, got '0.1s'");
    EXPECT_EQ(errorOf({"--plan-time", ""}), "option '--plan-time' expects a finite number, got ''");
    EXPECT_EQ(errorOf({"--smooth-time", "-0.5"}), "option '--smooth-time' must be in [0, 10], got '-0.5'");
}

TEST(CommandLine, BadWordsNameTheOption)
{
    EXPECT_EQ(errorOf({"--frobnicate"}), "unrecognised option '--frobnicate'");
    EXPECT_EQ(errorOf({"--seed"}), "the required argument for option '--seed' is missing");
    EXPECT_EQ(errorOf({"--seed", "--radius", "1"}), "the required argument for option '--seed' is missing");
    EXPECT_EQ(errorOf({"--seed", "1", "--seed", "2"}), "option '--seed' cannot be specified more than once");
    EXPECT_EQ(errorOf({"--quiet", "1"}), "unexpected value '1' (no option takes it; flags take no value)");
    EXPECT_EQ(errorOf({"--quiet=1"}), "option '--quiet' does not take any arguments");
    EXPECT_EQ(errorOf({"stray"}), "unexpected value 'stray' (no option takes it; flags take no value)");
    EXPECT_EQ(errorOf({"--world", "moon"}),
              "option '--world' must be one of paper-boxes, forest, office, storeys, got 'moon'");
    EXPECT_EQ(errorOf({"--checker", "octree"}),
              "option '--checker' must be one of fcl, distance-field, got 'octree'");
    EXPECT_EQ(errorOf({"--kinds", "forest,moon"}),
              "option '--kinds' takes names among paper-boxes, forest, office, storeys, got 'moon'");
}

TEST(CommandLine, PointsNeedThreeNumbers)
{
    EXPECT_EQ(errorOf({"--start", "1", "2"}), "option '--start' expects three numbers x y z, got '1 2'");
    EXPECT_EQ(errorOf({"--start", "1", "2", "3", "4"}),
              "option '--start' expects three numbers x y z, got '1 2 3 4'");
    EXPECT_EQ(errorOf({"--goal", "1", "x", "3"}), "option '--goal' expects a finite number, got 'x'");
    EXPECT_EQ(errorOf({"--goal", "1", "2", "1e7"}),
              "option '--goal' must be in [-1000000, 1000000], got '1e7'");
}

// Inputs the hostile-input suite (tests/hostile_inputs.py) found: "--" as a value aborted the program
// (an uncaught Boost exception), hexadecimal read as a number, the same start and goal.
TEST(CommandLine, HostileWordsAreUsageErrors)
{
    EXPECT_EQ(errorOf({"--plan-time", "--"}), "option '--plan-time' expects a finite number, got '--'");
    EXPECT_EQ(errorOf({"--world", "--"}),
              "option '--world' must be one of paper-boxes, forest, office, storeys, got '--'");
    EXPECT_EQ(errorOf({"--"}), ""); // alone: the end of the options, as in POSIX
    EXPECT_EQ(errorOf({"--plan-time", "0x10"}), "option '--plan-time' expects a finite number, got '0x10'");
    EXPECT_EQ(errorOf({"--plan-time", "1e-3"}), "");
    EXPECT_EQ(errorOf({"--start", "1", "1", "1", "--goal", "1", "1", "1"}),
              "options '--start' and '--goal' give the same point: there is no path to plan");
}

TEST(CommandLine, MapNeedsStartAndGoal)
{
    EXPECT_EQ(errorOf({"--map", "x.bt", "--start", "0", "0", "1"}),
              "option '--map' needs '--start X Y Z' and '--goal X Y Z'");
    EXPECT_EQ(errorOf({"--map", "x.bt", "--start", "0", "0", "1", "--goal", "1", "1", "1"}), "");
}

TEST(CommandLine, ParseOrExitGivesTheExitStatus)
{
    Program p;
    const char* help[] = {"prog", "--help"};
    testing::internal::CaptureStdout();
    EXPECT_EQ(p.commandLine.parseOrExit(2, help), std::optional<int>(0));
    EXPECT_NE(testing::internal::GetCapturedStdout().find("usage: prog"), std::string::npos);
    Program q;
    const char* bad[] = {"prog", "--seed", "abc"};
    testing::internal::CaptureStderr();
    EXPECT_EQ(q.commandLine.parseOrExit(3, bad), std::optional<int>(kUsageError));
    EXPECT_EQ(testing::internal::GetCapturedStderr(),
              "prog: option '--seed' expects a non-negative integer, got 'abc' (see --help)\n");
    Program r;
    const char* good[] = {"prog", "--seed", "4"};
    EXPECT_EQ(r.commandLine.parseOrExit(3, good), std::nullopt);
}

TEST(CommandLine, PositionalArguments)
{
    std::vector<std::string> files;
    bool list = false;
    CommandLine c("bench", "usage\n");
    c.group("Options").flag("planners", list, "list");
    c.positional("problem", files, 1, "problem file");
    const char* one[] = {"bench", "a.cfg"};
    ASSERT_TRUE(c.parse(2, one));
    EXPECT_EQ(files, std::vector<std::string>{"a.cfg"});
    CommandLine d("bench", "usage\n");
    std::vector<std::string> more;
    d.positional("problem", more, 1, "problem file");
    const char* two[] = {"bench", "a.cfg", "b.cfg"};
    try
    {
        d.parse(3, two);
        ADD_FAILURE() << "two problem files accepted";
    }
    catch (const UsageError& e)
    {
        EXPECT_STREQ(e.what(), "unexpected argument 'b.cfg'");
    }
}

TEST(Percentile, InterpolatesBetweenOrderStatistics)
{
    EXPECT_TRUE(std::isnan(percentile({}, 0.5)));
    EXPECT_DOUBLE_EQ(percentile({3.0}, 0.95), 3.0);
    EXPECT_DOUBLE_EQ(median({4.0, 1.0, 3.0}), 3.0);
    EXPECT_DOUBLE_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
    EXPECT_DOUBLE_EQ(percentile({0.0, 10.0, 20.0, 30.0, 40.0}, 0.95), 38.0);
    EXPECT_DOUBLE_EQ(percentile({5.0, 1.0}, 0.0), 1.0);
    EXPECT_DOUBLE_EQ(percentile({5.0, 1.0}, 1.0), 5.0);
}
