#include "support/Problems.h"

#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/planners/MultiRRTstar.h>
#include <ompl_mav/planners/ParallelPlan.h>

#include <ompl/geometric/planners/rrt/RRTstar.h>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <string>

namespace ob = ompl::base;
using ompl_mav::AdaptiveRRTstar;
using ompl_mav::MultiRRTstar;
using ompl_mav::ParallelPlan;
using ompl_mav::World;

namespace
{

World smallWorld()
{
    return ompl_mav::makePaperBoxes(3, 0.2);
}

std::set<std::string> names(const ob::ParamSet& params)
{
    std::set<std::string> out;
    for (const auto& [name, param] : params.getParams())
        out.insert(name);
    return out;
}

} // namespace

// MultiRRTstar declares exactly ParallelPlan's parameters and AdaptiveRRTstar's, the latter with the same
// range suggestions and defaults.
TEST(MultiRRTstar, ParametersAreParallelPlansAndAdaptiveRRTstars)
{
    const World w = smallWorld();
    auto si = ompl_mav::makeSpaceInformation(w);
    AdaptiveRRTstar single(si);
    ParallelPlan plain(si,
                       [](const ob::SpaceInformationPtr& s) -> ob::PlannerPtr
                       { return std::make_shared<ompl::geometric::RRTstar>(s); });
    MultiRRTstar multi(si, 2);

    std::set<std::string> expected = names(plain.params());
    for (const std::string& name : names(single.params()))
        EXPECT_TRUE(expected.insert(name).second) << name << " is declared by both";
    EXPECT_EQ(names(multi.params()), expected);
    for (const auto& [name, param] : single.params().getParams())
    {
        ASSERT_TRUE(multi.params().hasParam(name)) << name;
        EXPECT_EQ(multi.params()[name].getValue(), param->getValue()) << name;
        EXPECT_EQ(multi.params()[name].getRangeSuggestion(), param->getRangeSuggestion()) << name;
    }
}

// A value set before the instances exist reaches the instances made later, one set after reaches those
// that exist; every type (double, unsigned, bool). Values AdaptiveRRTstar rejects are rejected here too.
TEST(MultiRRTstar, ASetReachesEveryInstance)
{
    const World w = smallWorld();
    auto si = ompl_mav::makeSpaceInformation(w);
    MultiRRTstar multi(si, 3);
    EXPECT_TRUE(multi.params().setParam("range", "1.25"));
    EXPECT_TRUE(multi.params().setParam("lattice_order", "3"));
    multi.setProblemDefinition(ompl_mav::test::pointProblem(si, w.start, w.goal));
    multi.setup();
    ASSERT_EQ(multi.instances().size(), 3u);
    EXPECT_TRUE(multi.params().setParam("use_lattice", "0"));
    EXPECT_TRUE(multi.params().setParam("guide_radius", "2.5"));
    EXPECT_FALSE(multi.params().setParam("guide_radius", "-1"));
    EXPECT_FALSE(multi.params().setParam("lattice_order", "0"));
    for (const auto& inst : multi.instances())
    {
        const auto* a = inst->as<AdaptiveRRTstar>();
        EXPECT_DOUBLE_EQ(a->getRange(), 1.25);
        EXPECT_EQ(a->getLatticeOrder(), 3u);
        EXPECT_FALSE(a->getUseLattice());
        EXPECT_DOUBLE_EQ(a->getGuideRadius(), 2.5);
    }
    std::string v;
    ASSERT_TRUE(multi.params().getParam("guide_radius", v));
    EXPECT_EQ(std::stod(v), 2.5);
    ASSERT_TRUE(multi.params().getParam("lattice_order", v));
    EXPECT_EQ(v, "3");
}

// Until set, a parameter reports what the instances use once they exist (the default range is chosen by
// AdaptiveRRTstar::setup()).
TEST(MultiRRTstar, UnsetParametersReportTheInstancesValues)
{
    const World w = smallWorld();
    auto si = ompl_mav::makeSpaceInformation(w);
    MultiRRTstar multi(si, 2);
    std::string v;
    ASSERT_TRUE(multi.params().getParam("range", v));
    EXPECT_EQ(std::stod(v), 0.0);
    multi.setProblemDefinition(ompl_mav::test::pointProblem(si, w.start, w.goal));
    multi.setup();
    ASSERT_TRUE(multi.params().getParam("range", v));
    EXPECT_GT(std::stod(v), 0.0);
    EXPECT_NEAR(std::stod(v), multi.instances().front()->as<AdaptiveRRTstar>()->getRange(), 1e-5);
}

// n instances are made and every one of them plans.
TEST(MultiRRTstar, NInstancesRun)
{
    const World w = smallWorld();
    auto si = ompl_mav::makeSpaceInformation(w, 0.3, 0.05, ompl_mav::CollisionBackend::DistanceField);
    MultiRRTstar multi(si, 3);
    auto pdef = ompl_mav::test::pointProblem(si, w.start, w.goal);
    multi.setProblemDefinition(pdef);
    multi.setup();
    ASSERT_EQ(multi.instances().size(), 3u);
    EXPECT_EQ(multi.solve(ob::timedPlannerTerminationCondition(1.0)), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(multi.candidates().size(), 3u);
    for (const auto& inst : multi.instances())
    {
        EXPECT_GT(inst->as<AdaptiveRRTstar>()->iterations(), 0u);
        EXPECT_TRUE(std::isfinite(inst->as<AdaptiveRRTstar>()->bestCostValue()));
    }
}
