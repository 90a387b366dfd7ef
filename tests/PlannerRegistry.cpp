#include "support/Throws.h"

#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>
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
