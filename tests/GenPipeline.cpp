// GenPipeline: a plan -> smooth -> fit cycle past a box reaches the target with a trajectory that keeps
// the planning clearance; an unreachable target gives no trajectory and the planner's reason; the
// checker's radius is the request's only during the call; the planning bounds.
#include <ompl_mav/collision/MapValidityChecker.h>
#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/replanning/GenPipeline.h>

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <memory>
#include <string>

using namespace ompl_mav;

namespace
{
void addBox(octomap::OcTree& tree, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi)
{
    const octomap::OcTreeKey a = tree.coordToKey(lo.x(), lo.y(), lo.z());
    const octomap::OcTreeKey b = tree.coordToKey(hi.x(), hi.y(), hi.z());
    octomap::OcTreeKey k;
    for (k[0] = a[0]; k[0] <= b[0]; ++k[0])
        for (k[1] = a[1]; k[1] <= b[1]; ++k[1])
            for (k[2] = a[2]; k[2] <= b[2]; ++k[2])
                tree.updateNode(k, true);
}

GenVehicle vehicle()
{
    GenVehicle v;
    v.lower = Eigen::Vector3d(0.0, -3.0, 0.0);
    v.upper = Eigen::Vector3d(10.0, 3.0, 3.0);
    v.trajectory.vMax = 1.0;
    v.trajectory.aMax = 1.5;
    return v;
}

class GenPipelineTest : public ::testing::Test
{
protected:
    void SetUp() override
    {
        ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
        ompl::RNG::setSeed(5);
        addBox(tree, {4.5, -0.5, 0.0}, {5.5, 0.5, 3.0});
        map->update(tree, Eigen::Vector3d(5.0, 0.0, 1.5), 8.0);
    }
    octomap::OcTree tree{0.1};
    std::shared_ptr<InstanceMap> map = std::make_shared<InstanceMap>();
};
} // namespace

TEST_F(GenPipelineTest, PlansPastABoxToTheTarget)
{
    GenPipeline gen(GenPipelineSettings{}, vehicle(), map);
    GenRequest r;
    r.start = r.planStart = Eigen::Vector3d(1.0, 0.0, 1.0);
    r.target = r.goal = Eigen::Vector3d(9.0, 0.0, 1.0);
    r.towardsGoal = true;
    r.radius = gen.nominalRadius();
    r.newScan = true;
    GenResult out = gen.run(r);
    for (int retry = 1; retry < 5 && !out.trajectory; ++retry)
    {
        r.attempt = retry;
        out = gen.run(r);
    }
    ASSERT_TRUE(out.trajectory) << out.why;
    EXPECT_TRUE(out.why.empty());
    EXPECT_TRUE(out.endsAtGoal);
    EXPECT_NEAR((out.trajectory->position(out.trajectory->duration()) - r.goal).norm(), 0.0, 1e-6);
    EXPECT_NEAR((out.trajectory->position(0.0) - r.start).norm(), 0.0, 1e-6);
    // The trajectory keeps the robot's radius from the box (the fit's own check keeps it collision-free).
    for (double t = 0.0; t <= out.trajectory->duration(); t += 0.02)
        ASSERT_GT(map->distance(out.trajectory->position(t)), 0.3) << "t " << t;
    EXPECT_GT(out.plan, 0.0);
    EXPECT_DOUBLE_EQ(gen.checker().radius(), gen.nominalRadius());
}

TEST_F(GenPipelineTest, AnUnreachableTargetGivesTheReasonAndTheRadiusIsPutBack)
{
    GenPipeline gen(GenPipelineSettings{}, vehicle(), map);
    GenRequest r;
    r.start = r.planStart = Eigen::Vector3d(1.0, 0.0, 1.0);
    r.target = r.goal = Eigen::Vector3d(5.0, 0.0, 1.5); // inside the box
    r.towardsGoal = true;
    r.radius = 0.35;
    const GenResult out = gen.run(r);
    EXPECT_FALSE(out.trajectory);
    EXPECT_NE(out.why.find("MultiRRTstar"), std::string::npos) << out.why;
    EXPECT_NE(out.why.find("clearance"), std::string::npos) << out.why;
    EXPECT_DOUBLE_EQ(gen.checker().radius(), gen.nominalRadius());
}

TEST_F(GenPipelineTest, ARetryGetsMoreBudgetOnlyAfterCyclesWhosePlannerFoundNothing)
{
    const GenPipelineSettings settings;
    GenPipeline gen(settings, vehicle(), map);
    GenRequest r;
    r.start = r.planStart = Eigen::Vector3d(1.0, 0.0, 1.0);
    r.radius = gen.nominalRadius();
    r.newScan = true; // every retry a fresh problem
    // The planner finds nothing (the target inside the box): the k-th retry gets k + 1 budgets.
    r.target = r.goal = Eigen::Vector3d(5.0, 0.0, 1.5);
    for (unsigned attempt = 0; attempt < 3; ++attempt)
    {
        r.attempt = attempt;
        const GenResult out = gen.run(r);
        ASSERT_FALSE(out.trajectory);
        EXPECT_NE(out.why.find("MultiRRTstar"), std::string::npos) << out.why;
        EXPECT_DOUBLE_EQ(out.budget, settings.planningTime * (attempt + 1)) << "attempt " << attempt;
    }
    // The planner finds the 15 cm path, but at 1 m/s the vehicle cannot stop on it: the fit fails, and
    // the retries keep one budget.
    r.target = r.goal = Eigen::Vector3d(1.15, 0.0, 1.0);
    r.towardsGoal = true;
    r.v0 = Eigen::Vector3d(1.0, 0.0, 0.0);
    for (unsigned attempt = 0; attempt < 3; ++attempt)
    {
        r.attempt = attempt;
        const GenResult out = gen.run(r);
        ASSERT_FALSE(out.trajectory);
        EXPECT_NE(out.why.find("trajectory"), std::string::npos) << out.why;
        EXPECT_DOUBLE_EQ(out.budget, settings.planningTime) << "attempt " << attempt;
    }
}

TEST_F(GenPipelineTest, PlanningBoundsAreTheMapsShrunkByTheRadius)
{
    GenPipeline gen(GenPipelineSettings{}, vehicle(), map);
    EXPECT_EQ(gen.lower(), Eigen::Vector3d(0.3, -2.7, 0.3));
    EXPECT_EQ(gen.upper(), Eigen::Vector3d(9.7, 2.7, 2.7));
    EXPECT_TRUE(gen.inBounds({5.0, 0.0, 1.0}));
    EXPECT_FALSE(gen.inBounds({5.0, 0.0, 0.1}));
    const Eigen::Vector3d inside = gen.intoBounds({5.0, 0.0, 0.1});
    EXPECT_TRUE(gen.inBounds(inside));
    EXPECT_NEAR(inside.z(), 0.31, 1e-12);
}

TEST_F(GenPipelineTest, BadSettingsAreRefusedByName)
{
    GenPipelineSettings s;
    s.planningTime = 0.0;
    try
    {
        GenPipeline gen(s, vehicle(), map);
        FAIL();
    }
    catch (const std::invalid_argument& e)
    {
        EXPECT_NE(std::string(e.what()).find("planningTime"), std::string::npos) << e.what();
    }
    s = GenPipelineSettings{};
    s.objective = "safest";
    EXPECT_THROW(GenPipeline(s, vehicle(), map), std::invalid_argument);
}
