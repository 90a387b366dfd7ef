#include "support/Throws.h"

#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/planners/DeclaredRange.h>
#include <ompl_mav/planners/GridAStar.h>
#include <ompl_mav/planners/MultiRRTstar.h>
#include <ompl_mav/planners/ParallelPlan.h>
#include <ompl_mav/planners/PlannerRegistry.h>

#include <ompl/geometric/planners/cforest/CForest.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;
using ompl_mav::PlannerParameter;
using ompl_mav::PlannerRegistry;

namespace
{

template <typename T> bool is(const ob::PlannerPtr& p)
{
    return dynamic_cast<const T*>(p.get()) != nullptr;
}

// Each registered name, the class its planner has and the name OMPL reports for it.
struct Expected
{
    std::function<bool(const ob::PlannerPtr&)> isRightClass;
    std::string plannerName;
};

const std::map<std::string, Expected>& expectedPlanners()
{
    static const std::map<std::string, Expected> expected{
        {"rrtstar", {is<og::RRTstar>, "RRTstar"}},
        {"informedrrtstar", {is<og::InformedRRTstar>, "InformedRRTstar"}},
        {"bitstar", {is<og::BITstar>, "kBITstar"}},
        {"cforest", {is<og::CForest>, "CForest"}},
        {"astar", {is<ompl_mav::GridAStar>, "GridAStar"}},
        {"adaptiverrtstar", {is<ompl_mav::AdaptiveRRTstar>, "AdaptiveRRTstar"}},
        {"multirrtstar", {is<ompl_mav::MultiRRTstar>, "MultiRRTstar"}},
        {"parallelplan",
         {[](const ob::PlannerPtr& p)
          { return is<ompl_mav::ParallelPlan>(p) && !is<ompl_mav::MultiRRTstar>(p); },
          "ParallelPlan"}},
    };
    return expected;
}

ob::SpaceInformationPtr space()
{
    static const ompl_mav::World w = ompl_mav::makePaperBoxes(0, 0.2);
    return ompl_mav::makeSpaceInformation(w);
}

} // namespace

TEST(PlannerRegistry, EveryRegisteredNameAllocatesItsPlanner)
{
    const PlannerRegistry& registry = PlannerRegistry::defaults();
    std::vector<std::string> expectedNames;
    for (const auto& [name, e] : expectedPlanners())
        expectedNames.push_back(name);
    std::vector<std::string> names = registry.names();
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, expectedNames);

    auto si = space();
    for (const std::string& name : registry.names())
    {
        ASSERT_TRUE(registry.has(name));
        EXPECT_FALSE(registry.get(name).description.empty()) << name;
        const ob::PlannerPtr planner = registry.allocate(name, si);
        ASSERT_TRUE(planner) << name;
        EXPECT_TRUE(expectedPlanners().at(name).isRightClass(planner)) << name;
        EXPECT_EQ(planner->getName(), expectedPlanners().at(name).plannerName) << name;
        EXPECT_EQ(planner->getSpaceInformation(), si) << name;
    }
}

TEST(PlannerRegistry, UnknownNamesAreAnErrorListingTheKnownOnes)
{
    const PlannerRegistry& registry = PlannerRegistry::defaults();
    EXPECT_FALSE(registry.has("rrtstar2"));
    std::string known;
    for (const std::string& name : registry.names())
        known += (known.empty() ? "" : ", ") + name;
    EXPECT_THROW_MESSAGE(registry.get("rrtstar2"), std::invalid_argument, "'rrtstar2'");
    EXPECT_THROW_MESSAGE(registry.get("rrtstar2"), std::invalid_argument, "(known: " + known + ")");
    EXPECT_THROW_MESSAGE(registry.allocate("rrtstar2", space()), std::invalid_argument, "'rrtstar2'");
}

TEST(PlannerRegistry, AddRejectsEmptyDuplicateAndAllocatorlessEntries)
{
    PlannerRegistry registry;
    const ob::PlannerAllocator alloc = [](const ob::SpaceInformationPtr& si) -> ob::PlannerPtr
    { return std::make_shared<og::RRTstar>(si); };
    registry.add({"mine", "an RRTstar", alloc});
    EXPECT_TRUE(registry.has("mine"));
    EXPECT_THROW_MESSAGE(registry.add({"", "x", alloc}), std::invalid_argument, "empty planner name");
    EXPECT_THROW_MESSAGE(registry.add({"mine", "x", alloc}), std::invalid_argument, "'mine'");
    EXPECT_THROW_MESSAGE(registry.add({"other", "x", nullptr}), std::invalid_argument, "'other'");
    EXPECT_EQ(registry.names(), std::vector<std::string>{"mine"});
}

TEST(PlannerRegistry, SetParametersSetsRenamesAndNamesTheLineOfAnError)
{
    const ob::PlannerPtr planner = PlannerRegistry::defaults().allocate("adaptiverrtstar", space());
    PlannerRegistry::setParameters(*planner,
                                   {{"goal_bias", "0.2", "p.cfg", 3}, {"name", "Mine", "p.cfg", 4}});
    EXPECT_DOUBLE_EQ(planner->as<ompl_mav::AdaptiveRRTstar>()->getGoalBias(), 0.2);
    EXPECT_EQ(planner->getName(), "Mine");
    EXPECT_THROW_MESSAGE(PlannerRegistry::setParameters(*planner, {{"no_such", "1", "p.cfg", 5}}),
                         std::invalid_argument, "p.cfg:5: key 'no_such'");
    EXPECT_THROW_MESSAGE(PlannerRegistry::setParameters(*planner, {{"lattice_order", "0", "p.cfg", 6}}),
                         std::invalid_argument, "p.cfg:6: key 'lattice_order': value '0' rejected");
    EXPECT_THROW_MESSAGE(PlannerRegistry::setParameters(*planner, {{"name", "", "p.cfg", 7}}),
                         std::invalid_argument, "p.cfg:7: key 'name': empty planner name");
}

namespace
{

std::string number(double x)
{
    std::ostringstream out;
    out.precision(17);
    out << x;
    return out.str();
}

} // namespace

// Every numeric parameter the project's planners declare: both ends of the declared range are accepted,
// values just outside it (and one unit outside, which an unsigned parameter parses), NaN, infinities, 1e308
// and text are refused, through setParameters (a problem file's path: std::invalid_argument) and through
// setParam (false or an exception, the value unchanged); "0,1" flags refuse "2", "-1" and "maybe".
TEST(PlannerRegistry, EveryDeclaredParameterHonoursItsDeclaredRange)
{
    auto si = space();
    unsigned numeric = 0;
    for (const char* name : {"adaptiverrtstar", "multirrtstar", "parallelplan", "astar"})
    {
        const ob::PlannerPtr planner = PlannerRegistry::defaults().allocate(name, si);
        // setParameters refuses `value`; setParam too (false or an exception, the value unchanged) unless
        // `lax`: OMPL's parsing of an unsigned reads "64.5" and "1e308" as 64 and 1.
        const auto refused = [&](const std::string& key, const std::string& value, bool lax)
        {
            const std::string before = planner->params().getParams().at(key)->getValue();
            EXPECT_THROW(PlannerRegistry::setParameters(*planner, {{key, value, "f.cfg", 7}}),
                         std::invalid_argument)
                << name << "." << key << " = " << value;
            EXPECT_EQ(planner->params().getParams().at(key)->getValue(), before) << name << "." << key;
            if (lax)
                return;
            bool accepted = false;
            try
            {
                accepted = planner->params().setParam(key, value);
            }
            catch (const std::exception&)
            {
            }
            EXPECT_FALSE(accepted) << name << "." << key << " = " << value;
            EXPECT_EQ(planner->params().getParams().at(key)->getValue(), before) << name << "." << key;
        };
        for (const auto& [key, param] : planner->params().getParams())
        {
            const std::string where = std::string(name) + "." + key;
            const std::string suggestion = param->getRangeSuggestion();
            if (suggestion == "0,1")
            {
                // OMPL's parsing of a flag reads any text but "0" and "false" as true.
                for (const char* bad : {"2", "-1", "maybe"})
                    refused(key, bad, true);
                continue;
            }
            const auto range = ompl_mav::parseDeclaredRange(suggestion);
            if (!range)
                continue;
            ++numeric;
            const bool integral = suggestion.find('.') == std::string::npos;
            const double d = std::max(1e-6 * (range->hi - range->lo), 1e-9);
            for (const double bad : {range->lo - d, range->hi + d})
                refused(key, number(bad), integral);
            for (const double bad : {range->lo - 1.0, range->hi + 1.0})
                refused(key, number(bad), false);
            for (const char* bad : {"nan", "inf", "-inf", "abc"})
                refused(key, bad, false);
            refused(key, "1e308", integral);
            EXPECT_NO_THROW(PlannerRegistry::setParameters(*planner, {{key, number(range->hi), "", 0}}))
                << where << " = hi";
            EXPECT_NO_THROW(PlannerRegistry::setParameters(*planner, {{key, number(range->lo), "", 0}}))
                << where << " = lo";
        }
    }
    EXPECT_GE(numeric, 20u);
}

TEST(PlannerRegistry, DirectSettersThrowOutsideTheDeclaredRange)
{
    auto si = space();
    ompl_mav::AdaptiveRRTstar adaptive(si);
    EXPECT_THROW(adaptive.setGoalBias(2.0), std::invalid_argument);
    EXPECT_THROW(adaptive.setRange(-1.0), std::invalid_argument);
    EXPECT_THROW(adaptive.setLatticeOrder(65), std::invalid_argument);
    ompl_mav::MultiRRTstar multi(si, 2);
    EXPECT_THROW(multi.setInstanceCount(static_cast<unsigned>(-1)), std::invalid_argument);
    EXPECT_THROW(multi.setFirstSolutions(65), std::invalid_argument);
    EXPECT_EQ(multi.getInstanceCount(), 2u);
    EXPECT_FALSE(multi.params().setParam("n", "-1"));
    EXPECT_FALSE(multi.params().setParam("goal_bias", "2"));
    for (const char* bad : {"n = 1.5", "use_lattice = maybe", "n = -1", "goal_bias = 2", "range = -1"})
    {
        const std::string text = bad;
        const auto eq = text.find(" = ");
        EXPECT_THROW(
            PlannerRegistry::setParameters(multi, {{text.substr(0, eq), text.substr(eq + 3), "p.cfg", 3}}),
            std::invalid_argument)
            << bad;
    }
    EXPECT_EQ(multi.getInstanceCount(), 2u);
}

// OMPL 1.5's parameters let std::out_of_range escape setParam() for a number beyond the type's range (a
// fuzz finding: "n" = 99999999999999999999 ended the process). Every parameter of every planner the
// registry makes, and of ours constructed directly, refuses such values without throwing and keeps its
// value.
TEST(PlannerRegistry, OutOfRangeNumbersAreRefusedWithoutThrowing)
{
    auto si = space();
    std::vector<ob::PlannerPtr> planners;
    for (const std::string& name : PlannerRegistry::defaults().names())
        planners.push_back(PlannerRegistry::defaults().allocate(name, si));
    planners.push_back(std::make_shared<ompl_mav::AdaptiveRRTstar>(si));
    planners.push_back(std::make_shared<ompl_mav::MultiRRTstar>(si, 2));
    planners.push_back(std::make_shared<ompl_mav::GridAStar>(si));
    unsigned refused = 0;
    for (const auto& planner : planners)
        for (const auto& [key, param] : planner->params().getParams())
            for (const char* bad : {"99999999999999999999999", "-99999999999999999999999", "1e99999"})
            {
                const std::string before = param->getValue();
                bool accepted = true;
                EXPECT_NO_THROW(accepted = planner->params().setParam(key, bad))
                    << planner->getName() << "." << key << " = " << bad;
                if (!accepted)
                {
                    ++refused;
                    EXPECT_EQ(param->getValue(), before) << planner->getName() << "." << key;
                }
            }
    EXPECT_GE(refused, 50u);
}
