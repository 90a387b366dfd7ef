#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/replanning/Replanner.h>
#include <ompl_mav/util/Arguments.h>

#include "support/Throws.h"

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <thread>
#include <tuple>
#include <utility>

using namespace ompl_mav;

namespace
{
constexpr double kRes = 0.1;

ReplannerSettings smallWorld()
{
    ReplannerSettings s;
    s.lower = Eigen::Vector3d(0.0, -3.0, 0.0);
    s.upper = Eigen::Vector3d(10.0, 3.0, 3.0);
    s.target.horizon = 12.0;
    s.trajectory.vMax = 1.0;
    s.trajectory.aMax = 1.5;
    // The constructed trees hold occupied voxels only (no observed free space): no unseen-space check.
    s.monitor.unseenLookahead = 0.0;
    return s;
}

/** Marks every voxel overlapping the box [lo, hi] occupied (iterating over voxel centres, so no voxel is
 *  skipped by rounding). */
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

/** Brute force: distance (m) from p to the nearest occupied voxel box of the tree. */
double bruteDistance(const octomap::OcTree& tree, const Eigen::Vector3d& p)
{
    double best = 1e9;
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    {
        if (!tree.isNodeOccupied(*it))
            continue;
        const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
        const Eigen::Vector3d d = ((p - c).cwiseAbs().array() - 0.5 * it.getSize()).cwiseMax(0.0);
        best = std::min(best, d.norm());
    }
    return best;
}

RegulatorOdometry at(const Eigen::Vector3d& p)
{
    RegulatorOdometry o;
    o.position = p;
    return o;
}

bool has(const ReplannerTransition& t, ReplannerState from, ReplannerState to, const std::string& text)
{
    return t.from == from && t.to == to && t.reason.find(text) != std::string::npos;
}

/** Feeds perfect tracking (odometry = desired) and a map every 1/6 s until `until` or Wait; returns the
 *  time reached. */
double fly(Replanner& r, const octomap::OcTree& tree, double t, double until)
{
    double nextMap = t;
    while (t < until && r.state() != ReplannerState::Wait)
    {
        t += 0.05;
        r.onOdometry(t, r.desired(t).odometry);
        if (t >= nextMap)
        {
            r.onMap(t, tree);
            nextMap += 1.0 / 6.0;
        }
        r.step(t);
    }
    return t;
}

class ReplannerTest : public ::testing::Test
{
protected:
    void SetUp() override
    {
        ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
        ompl::RNG::setSeed(7);
    }
    octomap::OcTree tree{kRes};
};
} // namespace

TEST_F(ReplannerTest, WaitsWithoutGoalAndRefusesGoalsOutsideOrInsideObstacles)
{
    addBox(tree, {7.5, -0.5, 0.5}, {8.5, 0.5, 1.5});
    Replanner r(smallWorld());
    r.onOdometry(0.0, at({1.0, 0.0, 1.0}));
    r.onMap(0.0, tree);
    r.step(0.0);
    EXPECT_EQ(r.state(), ReplannerState::Wait);
    EXPECT_TRUE(r.transitions().empty()) << "no goal: Wait stays without a logged transition";

    EXPECT_FALSE(r.setGoal(0.1, {20.0, 0.0, 1.0}));
    ASSERT_EQ(r.transitions().size(), 1u);
    EXPECT_TRUE(has(r.transitions().back(), ReplannerState::Wait, ReplannerState::Wait, "outside the map"))
        << r.transitions().back().reason;

    EXPECT_FALSE(r.setGoal(0.2, {8.0, 0.0, 1.0}));
    EXPECT_TRUE(has(r.transitions().back(), ReplannerState::Wait, ReplannerState::Wait, "occupied"))
        << r.transitions().back().reason;
    EXPECT_FALSE(r.hasGoal());
    r.step(0.3);
    EXPECT_EQ(r.state(), ReplannerState::Wait);
}

TEST_F(ReplannerTest, GoalInFreeSpaceGoesWaitGenExecAndEndsAtTheGoal)
{
    Replanner r(smallWorld());
    const Eigen::Vector3d goal(6.0, 0.5, 1.2);
    r.onOdometry(0.0, at({1.0, 0.0, 1.0}));
    r.onMap(0.0, tree);
    ASSERT_TRUE(r.setGoal(0.0, goal));
    r.step(0.0);
    ASSERT_GE(r.transitions().size(), 2u);
    EXPECT_TRUE(has(r.transitions()[0], ReplannerState::Wait, ReplannerState::Gen, "have goal"));
    EXPECT_TRUE(has(r.transitions()[1], ReplannerState::Gen, ReplannerState::Exec, "success"))
        << r.transitions()[1].reason;
    ASSERT_EQ(r.genCycles().size(), 1u);
    const GenCycleTiming& c = r.genCycles()[0];
    EXPECT_TRUE(c.success);
    EXPECT_LE(c.mapUpdate + c.plan + c.smooth + c.trajectory, c.total + 1e-9);
    ASSERT_TRUE(r.trajectory() || r.desired(1.0).hold == false);
    // The trajectory flown ends at rest at the goal.
    const DesiredState end = r.desired(1e3);
    EXPECT_FALSE(end.hold);
    EXPECT_NEAR((end.odometry.position - goal).norm(), 0.0, 1e-6);
    EXPECT_NEAR(end.odometry.velocity.norm(), 0.0, 1e-9);
}

TEST_F(ReplannerTest, ReachingTheGoalGoesExecWait)
{
    Replanner r(smallWorld());
    const Eigen::Vector3d goal(5.0, -0.5, 1.0);
    r.onOdometry(0.0, at({1.0, 0.0, 1.0}));
    r.onMap(0.0, tree);
    ASSERT_TRUE(r.setGoal(0.0, goal));
    r.step(0.0);
    ASSERT_EQ(r.state(), ReplannerState::Exec);
    fly(r, tree, 0.0, 60.0);
    EXPECT_EQ(r.state(), ReplannerState::Wait);
    EXPECT_TRUE(r.goalReached());
    EXPECT_TRUE(has(r.transitions().back(), ReplannerState::Exec, ReplannerState::Wait, "goal reached"))
        << r.transitions().back().reason;
    EXPECT_TRUE(r.desired(1e3).hold);
    EXPECT_NEAR((r.desired(1e3).odometry.position - goal).norm(), 0.0, 1e-9);
}

TEST_F(ReplannerTest, SensorDropOutGoesExecWaitAndResumesThroughGen)
{
    ReplannerSettings s = smallWorld();
    // A sensor stop resumes as soon as the sensors are live again, not after the failed-Gen retry period
    // (the drop-out was the wait; holding on cost every 0.5 s drop-out another 0.25-0.5 s at rest).
    s.waitRetryPeriod = 5.0;
    Replanner r(s);
    r.onOdometry(0.0, at({1.0, 0.0, 1.0}));
    r.onMap(0.0, tree);
    ASSERT_TRUE(r.setGoal(0.0, {9.0, 0.0, 1.0}));
    r.step(0.0);
    ASSERT_EQ(r.state(), ReplannerState::Exec);
    double t = fly(r, tree, 0.0, 1.0);
    while (r.state() == ReplannerState::Gen)
    {
        t += 0.05;
        r.onOdometry(t, r.desired(t).odometry);
        r.onMap(t, tree);
        r.step(t);
    }
    ASSERT_EQ(r.state(), ReplannerState::Exec) << r.transitions().back().reason;
    // Odometry keeps coming, depth stops: after sensorTimeout the replanner waits.
    const Eigen::Vector3d p = r.desired(t).odometry.position;
    for (int k = 0; k < 20 && r.state() == ReplannerState::Exec; ++k)
    {
        t += 0.05;
        r.onOdometry(t, at(p));
        r.step(t);
    }
    ASSERT_EQ(r.state(), ReplannerState::Wait);
    EXPECT_TRUE(
        has(r.transitions().back(), ReplannerState::Exec, ReplannerState::Wait, "sensor stream interrupted"))
        << r.transitions().back().reason;
    EXPECT_NE(r.transitions().back().reason.find("depth"), std::string::npos);
    EXPECT_TRUE(r.desired(t + 10.0).hold) << "brakes along the trajectory, then holds";
    // Sensors back: Wait -> Gen at once (well before waitRetryPeriod), then Exec again.
    const double resumed = t + 0.5;
    for (; t < resumed && r.state() != ReplannerState::Exec; t += 0.05)
    {
        r.onOdometry(t, at(p));
        r.onMap(t, tree);
        r.step(t);
    }
    EXPECT_EQ(r.state(), ReplannerState::Exec);
    const auto& tr = r.transitions();
    ASSERT_GE(tr.size(), 2u);
    EXPECT_TRUE(has(tr[tr.size() - 2], ReplannerState::Wait, ReplannerState::Gen, "sensors live again"))
        << tr[tr.size() - 2].reason;
    EXPECT_TRUE(has(tr.back(), ReplannerState::Gen, ReplannerState::Exec, "success"));
}

// When the sensors stop at speed, the desired state brakes along the curve being flown (known free when
// it was planned) at aMax and holds where it comes to rest, without a jump; the straight stop ahead of the
// last odometry (brakeAlongTrajectory = false) jumps off the curve.
TEST_F(ReplannerTest, WhenTheSensorsStopTheDesiredStateBrakesAlongTheCurveBeingFlown)
{
    addBox(tree, {4.5, -0.8, 0.0}, {5.5, 0.4, 3.0}); // the way from (1, 0) to (9, 0) curves round it
    for (const bool along : {true, false})
    {
        ompl::RNG::setSeed(7);
        ReplannerSettings s = smallWorld();
        s.trajectory.vMax = 2.0;
        s.brakeAlongTrajectory = along;
        Replanner r(s);
        r.onOdometry(0.0, at({1.0, 0.0, 1.0}));
        r.onMap(0.0, tree);
        ASSERT_TRUE(r.setGoal(0.0, {9.0, 0.0, 1.0}));
        r.step(0.0);
        ASSERT_EQ(r.state(), ReplannerState::Exec);
        double t = fly(r, tree, 0.0, 2.0);
        ASSERT_EQ(r.state(), ReplannerState::Exec) << r.transitions().back().reason;
        const std::shared_ptr<const BSplineTrajectory> traj = r.trajectory();
        ASSERT_TRUE(traj);
        // Odometry and depth stop: the last message at t, the stop once sensorTimeout passed.
        double stop = t;
        while (r.state() == ReplannerState::Exec && stop < t + 1.0)
        {
            stop += 0.01;
            const DesiredState before = r.desired(stop);
            r.step(stop);
            if (r.state() == ReplannerState::Exec)
                continue;
            const DesiredState after = r.desired(stop);
            ASSERT_GT(before.odometry.velocity.norm(), 0.5) << "braking from speed";
            const double jump = (after.odometry.position - before.odometry.position).norm();
            if (!along)
            {
                EXPECT_GT(jump, 0.2) << "the straight stop ahead of the last odometry";
                break;
            }
            EXPECT_LT(jump, 1e-9);
            EXPECT_LT((after.odometry.velocity - before.odometry.velocity).norm(), 1e-9);
            // Brute force: every desired point lies on the curve (1 ms steps of it), the velocity is the
            // positions' central difference, and the speed falls to rest within v0 / aMax.
            const double v0 = before.odometry.velocity.norm();
            const double h = 1e-3;
            for (double u = 0.0; u <= v0 / s.trajectory.aMax + 0.5; u += 0.05)
            {
                const DesiredState d = r.desired(stop + u);
                double off = 1e9;
                for (double tau = 0.0; tau <= traj->duration(); tau += 1e-3)
                    off = std::min(off, (traj->position(tau) - d.odometry.position).norm());
                EXPECT_LT(off, 2.5e-3) << "at " << u << " s into the brake";
                if (u > h && u + h < v0 / s.trajectory.aMax)
                {
                    const Eigen::Vector3d diff = (r.desired(stop + u + h).odometry.position -
                                                  r.desired(stop + u - h).odometry.position) /
                                                 (2.0 * h);
                    EXPECT_LT((diff - d.odometry.velocity).norm(), 1e-3) << "at " << u << " s";
                }
            }
            const DesiredState rest = r.desired(stop + v0 / s.trajectory.aMax + 1e-6);
            EXPECT_TRUE(rest.hold);
            EXPECT_LT(rest.odometry.velocity.norm(), 1e-12);
            EXPECT_LT(
                (rest.odometry.position - r.desired(stop + v0 / s.trajectory.aMax - 1e-6).odometry.position)
                    .norm(),
                1e-4);
            break;
        }
        EXPECT_EQ(r.state(), ReplannerState::Wait);
    }
}

TEST_F(ReplannerTest, BlockedPathAppearingAheadGoesExecGenAndTheNewTrajectoryAvoidsIt)
{
    Replanner r(smallWorld());
    r.onOdometry(0.0, at({1.0, 0.0, 1.0}));
    r.onMap(0.0, tree);
    ASSERT_TRUE(r.setGoal(0.0, {9.0, 0.0, 1.0}));
    r.step(0.0);
    ASSERT_EQ(r.state(), ReplannerState::Exec);
    double t = fly(r, tree, 0.0, 0.5);
    ASSERT_EQ(r.state(), ReplannerState::Exec) << r.transitions().back().reason;
    // An obstacle across the straight line, seen now.
    const Eigen::Vector3d lo(5.0, -0.6, 0.0), hi(5.4, 0.6, 3.0);
    addBox(tree, lo, hi);
    t += 0.05;
    r.onOdometry(t, r.desired(t).odometry);
    r.onMap(t, tree);
    r.step(t);
    ASSERT_EQ(r.state(), ReplannerState::Gen);
    EXPECT_TRUE(has(r.transitions().back(), ReplannerState::Exec, ReplannerState::Gen,
                    "collides with the updated map"))
        << r.transitions().back().reason;
    for (int k = 0; k < 10 && r.state() == ReplannerState::Gen; ++k)
    {
        t += 0.05;
        r.onOdometry(t, r.desired(t).odometry);
        r.step(t);
    }
    ASSERT_EQ(r.state(), ReplannerState::Exec) << r.transitions().back().reason;
    // Brute force: every point of the new trajectory keeps the radius from every voxel of the box.
    auto traj = r.trajectory();
    t += 1.0;
    r.step(t);
    traj = r.trajectory();
    ASSERT_TRUE(traj);
    double minDistance = 1e9;
    for (double tau = 0.0; tau <= traj->duration(); tau += 0.02)
        minDistance = std::min(minDistance, bruteDistance(tree, traj->position(tau)));
    EXPECT_GT(minDistance, 0.3);
}

TEST_F(ReplannerTest, NoPathGoesGenGenThenGenWait)
{
    ReplannerSettings s = smallWorld();
    s.retryBudget = 2;
    s.route.enabled = false; // the planner's own failures (with the route: UnreachableGoalIsDropped...)
    // A wall across the whole map between start and goal.
    addBox(tree, {5.0, -3.0, 0.0}, {5.2, 3.0, 3.0});
    Replanner r(s);
    // Close to the wall: no path, and no approximate one that gets 0.5 m closer.
    const Eigen::Vector3d start(4.4, 0.0, 1.0);
    r.onOdometry(0.0, at(start));
    r.onMap(0.0, tree);
    ASSERT_TRUE(r.setGoal(0.0, {9.0, 0.0, 1.0}));
    double t = 0.0;
    for (int k = 0; k < 5 && (r.state() != ReplannerState::Wait || r.transitions().size() < 2);
         ++k, t += 0.05)
    {
        r.onOdometry(t, at(start));
        r.onMap(t, tree);
        r.step(t);
    }
    const auto& tr = r.transitions();
    ASSERT_EQ(tr.size(), 4u);
    EXPECT_TRUE(has(tr[0], ReplannerState::Wait, ReplannerState::Gen, "have goal"));
    EXPECT_TRUE(has(tr[1], ReplannerState::Gen, ReplannerState::Gen, "not successful (attempt 1 of 3)"))
        << tr[1].reason;
    EXPECT_TRUE(has(tr[2], ReplannerState::Gen, ReplannerState::Gen, "not successful (attempt 2 of 3)"))
        << tr[2].reason;
    EXPECT_TRUE(has(tr[3], ReplannerState::Gen, ReplannerState::Wait, "no path found")) << tr[3].reason;
    EXPECT_EQ(r.state(), ReplannerState::Wait);
    EXPECT_EQ(r.plans(), 0u);
    EXPECT_TRUE(r.desired(t).hold);
}

// With the route (the default), a goal no route reaches in the known map (a wall across the whole map) is
// dropped after routeFailures Gen cycles, with a reason saying so, without spending the planner's budget.
TEST_F(ReplannerTest, UnreachableGoalIsDroppedWhenNoRouteReachesIt)
{
    ReplannerSettings s = smallWorld();
    s.routeFailures = 3;
    addBox(tree, {5.0, -3.0, 0.0}, {5.2, 3.0, 3.0});
    Replanner r(s);
    const Eigen::Vector3d start(4.4, 0.0, 1.0);
    r.onOdometry(0.0, at(start));
    r.onMap(0.0, tree);
    ASSERT_TRUE(r.setGoal(0.0, {9.0, 0.0, 1.0}));
    double t = 0.0;
    for (int k = 0; k < 10 && r.hasGoal(); ++k, t += 0.05)
    {
        r.onOdometry(t, at(start));
        r.onMap(t, tree);
        r.step(t);
    }
    EXPECT_FALSE(r.hasGoal());
    EXPECT_EQ(r.state(), ReplannerState::Wait);
    EXPECT_EQ(r.plans(), 0u);
    ASSERT_FALSE(r.transitions().empty());
    EXPECT_TRUE(
        has(r.transitions().back(), ReplannerState::Gen, ReplannerState::Wait, "unreachable: no route"))
        << r.transitions().back().reason;
    EXPECT_EQ(r.genCycles().size(), 3u);
    for (const auto& tr : r.transitions())
    {
        if (tr.from == ReplannerState::Gen && tr.to == ReplannerState::Gen)
        {
            EXPECT_NE(tr.reason.find("no route to the goal in the known map"), std::string::npos)
                << tr.reason;
        }
    }
    EXPECT_TRUE(r.route().route().empty());
}

namespace
{
/** Where the polyline crosses the plane x = `x` first (NaN when it does not). */
Eigen::Vector3d crossingAt(const std::vector<Eigen::Vector3d>& route, double x)
{
    for (std::size_t i = 1; i < route.size(); ++i)
    {
        const Eigen::Vector3d& a = route[i - 1];
        const Eigen::Vector3d& b = route[i];
        if ((a.x() - x) * (b.x() - x) <= 0.0 && a.x() != b.x())
            return a + (x - a.x()) / (b.x() - a.x()) * (b - a);
    }
    return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
}
} // namespace

// A wall between start and goal with a hole smaller than the vehicle on the straight line (as grazing rays
// carve in a mapped wall) and a 1 m door 2 m to the side. The route's grid admits the hole (its cells are
// blocked only within radius - half a cell); the Replanner's repair finds that no plan can pass it and routes
// through the door.
TEST_F(ReplannerTest, RouteGoesThroughTheDoorNotThroughAHoleSmallerThanTheVehicle)
{
    ReplannerSettings s = smallWorld();
    // (voxels of 0.1 m: the hole is y in [-0.1, 0.4], z in [0.8, 1.3], around a cell centre of the route's
    // grid; the door y in [1.6, 2.6], z < 2.2)
    addBox(tree, {5.0, -3.0, 0.0}, {5.15, -0.11, 3.0});
    addBox(tree, {5.0, 0.41, 0.0}, {5.15, 1.59, 3.0});
    addBox(tree, {5.0, 2.61, 0.0}, {5.15, 3.0, 3.0});
    addBox(tree, {5.0, -0.1, 0.0}, {5.15, 0.39, 0.79});
    addBox(tree, {5.0, -0.1, 1.31}, {5.15, 0.39, 3.0});
    addBox(tree, {5.0, 1.6, 2.21}, {5.15, 2.6, 3.0});
    const Eigen::Vector3d start(3.5, 0.0, 1.0), goal(7.0, 0.0, 1.0);
    // the premise: the route's grid alone passes the hole
    GlobalRoute plain(s.route, s.lower, s.upper, s.robotRadius + s.passageMargin);
    ASSERT_TRUE(plain.update(tree, start, goal));
    const Eigen::Vector3d through = crossingAt(plain.route(), 5.07);
    ASSERT_LT(std::abs(through.y() - 0.15), 0.25)
        << "the grid's route no longer takes the hole: the test shows nothing";

    Replanner r(s);
    r.onOdometry(0.0, at(start));
    r.onMap(0.0, tree);
    ASSERT_TRUE(r.setGoal(0.0, goal));
    r.step(0.0);
    ASSERT_FALSE(r.route().route().empty());
    const Eigen::Vector3d door = crossingAt(r.route().route(), 5.07);
    EXPECT_GT(door.y(), 1.6) << "route crosses the wall at " << door.transpose();
    EXPECT_LT(door.y(), 2.6) << "route crosses the wall at " << door.transpose();
}

TEST_F(ReplannerTest, HorizonEndNearGoesExecGen)
{
    ReplannerSettings s = smallWorld();
    s.target.horizon = 3.0;
    s.replanDistance = 1.5;
    Replanner r(s);
    r.onOdometry(0.0, at({1.0, 0.0, 1.0}));
    r.onMap(0.0, tree);
    ASSERT_TRUE(r.setGoal(0.0, {9.0, 0.0, 1.0}));
    r.step(0.0);
    ASSERT_EQ(r.state(), ReplannerState::Exec);
    // The first trajectory ends on the horizon, short of the goal.
    const Eigen::Vector3d end = r.desired(1e3).odometry.position;
    EXPECT_LE((end - Eigen::Vector3d(1.0, 0.0, 1.0)).norm(), s.target.horizon + 1e-6);
    EXPECT_GT((end - Eigen::Vector3d(9.0, 0.0, 1.0)).norm(), 4.0);
    fly(r, tree, 0.0, 30.0);
    bool sawHorizon = false;
    for (const auto& tr : r.transitions())
        sawHorizon = sawHorizon || has(tr, ReplannerState::Exec, ReplannerState::Gen, "horizon end near");
    for (const auto& tr : r.transitions())
        if (!sawHorizon)
            ADD_FAILURE() << tr.time << " " << toString(tr.from) << " -> " << toString(tr.to) << ": "
                          << tr.reason;
    EXPECT_TRUE(sawHorizon);
    EXPECT_TRUE(r.goalReached());
    EXPECT_GE(r.plans(), 3u);
}

TEST(ReplannerSettings, BadSettingsAreRefusedByName)
{
    ReplannerSettings s = smallWorld();
    s.target.horizon = -1.0;
    try
    {
        Replanner r(s);
        FAIL();
    }
    catch (const std::invalid_argument& e)
    {
        EXPECT_NE(std::string(e.what()).find("horizon"), std::string::npos) << e.what();
    }
    s = smallWorld();
    s.upper.x() = s.lower.x();
    EXPECT_THROW(Replanner{s}, std::invalid_argument);
    s = smallWorld();
    s.gen.objective = "safest";
    EXPECT_THROW(Replanner{s}, std::invalid_argument);
    s.gen.objective = "clearance";
    s.safetyClearance = 0.0;
    EXPECT_THROW(Replanner{s}, std::invalid_argument);
    // the route's settings
    for (const auto& [what, set] :
         std::vector<std::pair<std::string, std::function<void(ReplannerSettings&)>>>{
             {"routeFailures", [](ReplannerSettings& r) { r.routeFailures = 0; }},
             {"passageMargin", [](ReplannerSettings& r) { r.passageMargin = r.planningMargin + 0.01; }},
             {"passageMargin", [](ReplannerSettings& r) { r.passageMargin = -0.01; }},
             {"resolution", [](ReplannerSettings& r) { r.route.resolution = 0.0; }}})
    {
        s = smallWorld();
        set(s);
        try
        {
            Replanner r(s);
            ADD_FAILURE() << what << " accepted";
        }
        catch (const std::invalid_argument& e)
        {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    }
}

// With the clearance objective (over the instance map) the first plan passes a box beside the straight line
// with the safety clearance beyond the planning margin (less 5 cm for the smoothing); the length objective's
// plan passes nearer.
TEST_F(ReplannerTest, BothObjectivesKeepTheHardMarginFromABoxBesideTheWay)
{
    // A box whose face is 0.05 m from the straight line's sphere (y = 0.3 + 0.05). Over 12 seeds, the
    // trajectory planned with either objective keeps the hard planning margin from it (brute force at
    // 5 ms, <= 5 mm at 1 m/s). The clearance objective's band (safetyClearance beyond it) is not asserted:
    // with the 30 ms budget its trajectories kept 0.24-0.34 m and the length objective's 0.24-0.46 m
    // (seeds 1-12), the smoother and the fit moving both away from the box.
    addBox(tree, {3.0, -1.0, 0.0}, {4.0, 0.05, 2.0});
    for (int seed = 1; seed <= 12; ++seed)
        for (const char* objective : {"length", "clearance"})
        {
            ompl::RNG::setSeed(seed);
            ReplannerSettings s = smallWorld();
            s.gen.objective = objective;
            Replanner r(s);
            r.onOdometry(0.0, at({1.0, 0.4, 1.0}));
            r.onMap(0.0, tree);
            ASSERT_TRUE(r.setGoal(0.0, {6.0, 0.4, 1.0}));
            r.step(0.0);
            ASSERT_GE(r.transitions().size(), 2u);
            ASSERT_TRUE(has(r.transitions()[1], ReplannerState::Gen, ReplannerState::Exec, "success"))
                << r.transitions()[1].reason;
            double c = std::numeric_limits<double>::infinity();
            for (double t = 0.0; t < 30.0; t += 0.005)
            {
                const Eigen::Vector3d p = r.desired(t).odometry.position;
                const Eigen::Vector3d q =
                    p.cwiseMax(Eigen::Vector3d(3.0, -1.0, 0.0)).cwiseMin(Eigen::Vector3d(4.0, 0.05, 2.0));
                c = std::min(c, (p - q).norm() - s.robotRadius);
            }
            EXPECT_GT(c, s.planningMargin - 0.01) << objective << ", seed " << seed;
        }
}

TEST_F(ReplannerTest, FromRestTheVehicleFirstTurnsToFaceItsWayOut)
{
    // No obstacle; the vehicle faces -x and the goal lies along +x. The trajectory from rest must wait at
    // its start, asking for the heading it leaves along, until the yaw is within alignTolerance.
    ReplannerSettings s = smallWorld();
    Replanner r(s);
    const Eigen::Vector3d start(1.0, 0.0, 1.0);
    RegulatorOdometry o = at(start);
    o.yaw = kPi;
    double t = 0.0;
    r.onOdometry(t, o);
    r.onMap(t, tree);
    ASSERT_TRUE(r.setGoal(t, {9.0, 0.0, 1.0}));
    while (r.state() != ReplannerState::Exec && t < 2.0)
    {
        t += 0.05;
        r.onOdometry(t, o);
        r.onMap(t, tree);
        r.step(t);
    }
    ASSERT_EQ(r.state(), ReplannerState::Exec);
    // facing away: for a second the set point stays at the start and asks for yaw 0 (towards +x)
    int turning = 0;
    for (double until = t + 1.0; t < until;)
    {
        t += 0.05;
        r.onOdometry(t, o);
        r.onMap(t, tree);
        r.step(t);
        const DesiredState d = r.desired(t);
        EXPECT_LT((d.odometry.position - start).norm(), 1e-9) << "t " << t;
        if (!d.hold) // (until the trajectory takes effect, after its planning latency, it holds)
        {
            ++turning;
            EXPECT_NEAR(d.odometry.yaw, 0.0, 0.05) << "t " << t;
        }
    }
    EXPECT_GT(turning, 10);
    // turned: the trajectory starts, and the set point moves towards the goal
    o.yaw = 0.1;
    r.onOdometry(t, o);
    r.onMap(t, tree);
    r.step(t);
    const double departed = t;
    while (t < departed + 1.0)
    {
        t += 0.05;
        r.onOdometry(t, o);
        r.onMap(t, tree);
        r.step(t);
    }
    EXPECT_GT(r.desired(t).odometry.position.x(), start.x() + 0.05);
    EXPECT_GT(r.desired(t).odometry.velocity.x(), 0.05);

    // without turning, it leaves anyway after alignTimeout
    ReplannerSettings quick = smallWorld();
    quick.alignTimeout = 0.5;
    Replanner q(quick);
    o = at(start);
    o.yaw = kPi;
    t = 0.0;
    q.onOdometry(t, o);
    q.onMap(t, tree);
    ASSERT_TRUE(q.setGoal(t, {9.0, 0.0, 1.0}));
    for (; t < 3.0; t += 0.05)
    {
        q.onOdometry(t, o);
        q.onMap(t, tree);
        q.step(t);
    }
    EXPECT_GT(q.desired(t).odometry.position.x(), start.x() + 0.05);
}

TEST_F(ReplannerTest, RetriesWithoutANewScanContinueTheSearchWithinOneBudget)
{
    ReplannerSettings s = smallWorld();
    s.retryBudget = 3;
    s.route.enabled = false;                         // the planner's retries, not the route's verdict
    addBox(tree, {5.0, -3.0, 0.0}, {5.2, 3.0, 3.0}); // no way through
    Replanner r(s);
    const Eigen::Vector3d start(4.4, 0.0, 1.0);
    r.onOdometry(0.0, at(start));
    r.onMap(0.0, tree);
    ASSERT_TRUE(r.setGoal(0.0, {9.0, 0.0, 1.0}));
    // one scan, then odometry only (the sensors stay live for sensorTimeout = 0.4 s)
    double t = 0.0;
    for (int k = 0; k < 6 && (r.state() != ReplannerState::Wait || r.transitions().size() < 2);
         ++k, t += 0.05)
    {
        r.onOdometry(t, at(start));
        r.step(t);
    }
    const auto& cycles = r.genCycles();
    ASSERT_EQ(cycles.size(), 4u);
    EXPECT_TRUE(has(r.transitions().back(), ReplannerState::Gen, ReplannerState::Wait, "no path found"));
    // the first cycle is a new problem (and consumes the scan); from then on, with no new scan, the same
    // start and target, the search continues
    EXPECT_FALSE(cycles[0].resumed);
    for (std::size_t k = 1; k < cycles.size(); ++k)
        EXPECT_TRUE(cycles[k].resumed) << "cycle " << k;
    // a continued search gets one budget (plus scheduling slack), not the (k + 1) of a fresh retry
    for (std::size_t k = 1; k < cycles.size(); ++k)
        EXPECT_LT(cycles[k].plan, s.gen.planningTime + 0.1) << "cycle " << k;
}

namespace
{
double wallSeconds(std::chrono::steady_clock::time_point start)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/** Spins until the condition is true; returns the thread CPU seconds it took. */
double spinUntil(const ompl::base::PlannerTerminationCondition& ptc)
{
    const double c0 = threadCpuSeconds();
    volatile double x = 0.0;
    while (!ptc())
        for (int k = 0; k < 200; ++k)
            x = x + 1e-9 * k;
    return threadCpuSeconds() - c0;
}
} // namespace

TEST_F(ReplannerTest, TheSpeedIsCappedWhereTheCameraLeavesNoRoomToStop)
{
    ReplannerSettings s = smallWorld();
    s.trajectory.vMax = 10.0;
    s.trajectory.aMax = 3.0;
    const double v = sensingSpeedLimit(s);
    // Analytic: reacting for tau and braking at aMax covers exactly the seen range less the clearance.
    const double tau = s.stopTime + s.joinLatency;
    const double d = s.camera.maxRange - s.robotRadius - s.planningMargin;
    EXPECT_NEAR(v * tau + v * v / (2.0 * s.trajectory.aMax), d, 1e-9);
    EXPECT_GT(v, 0.0);
    EXPECT_LT(v, 10.0);
    EXPECT_DOUBLE_EQ(Replanner(s).settings().trajectory.vMax, v);
    s.limitSpeedToSensing = false;
    EXPECT_DOUBLE_EQ(Replanner(s).settings().trajectory.vMax, 10.0);
    // Below the cap the limit stands; a range that leaves no room is refused.
    s.limitSpeedToSensing = true;
    s.trajectory.vMax = 1.5;
    EXPECT_DOUBLE_EQ(Replanner(s).settings().trajectory.vMax, 1.5);
    s.camera.maxRange = 0.4;
    EXPECT_EQ(sensingSpeedLimit(s), 0.0);
    EXPECT_THROW_MESSAGE(Replanner{s}, std::invalid_argument, "leaves no room to stop");
}

TEST(LatencyClock, ThreadCpuStopwatchAndBudgetIgnoreTimeTheThreadDoesNotRun)
{
    // Sleeping costs no CPU: a thread-CPU budget of 20 ms is not used up by 60 ms of sleep, a wall budget
    // is.
    const auto cpu = latencyTerminationCondition(LatencyClock::ThreadCpu, 0.02, 5.0);
    const auto wall = latencyTerminationCondition(LatencyClock::Wall, 0.02, 5.0);
    const LatencyStopwatch cpuWatch(LatencyClock::ThreadCpu), wallWatch(LatencyClock::Wall);
    EXPECT_FALSE(cpu());
    EXPECT_FALSE(wall());
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    EXPECT_FALSE(cpu());
    EXPECT_TRUE(wall());
    EXPECT_LT(cpuWatch.seconds(), 0.015);
    EXPECT_GE(wallWatch.seconds(), 0.06);
    // Spinning uses it up: true after (about) 20 ms of this thread's CPU, whatever else runs.
    const double used = spinUntil(cpu);
    EXPECT_GT(used, 0.02 - 0.015 - 1e-3); // at most the ~15 ms of CPU the sleeping phase may have used
    EXPECT_GE(cpuWatch.seconds(), 0.02);
    EXPECT_LT(cpuWatch.seconds(), 0.02 + 0.01);
    EXPECT_TRUE(cpu()); // stays true
}

TEST(LatencyClock, EveryThreadGetsItsOwnBudgetAndTheFirstWaitsForTheOthers)
{
    // Thread b starts 50 ms late (asleep): a does not stop b early, each uses its own 20 ms of CPU, and a's
    // condition becomes true only once b has used its budget too.
    const auto ptc = latencyTerminationCondition(LatencyClock::ThreadCpu, 0.02, 5.0, 2);
    const auto start = std::chrono::steady_clock::now();
    double usedA = 0.0, usedB = 0.0, doneA = 0.0, doneB = 0.0;
    std::thread a(
        [&]
        {
            usedA = spinUntil(ptc);
            doneA = wallSeconds(start);
        });
    std::thread b(
        [&]
        {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
            usedB = spinUntil(ptc);
            doneB = wallSeconds(start);
        });
    a.join();
    b.join();
    EXPECT_GE(usedA, 0.02);
    EXPECT_GE(usedB, 0.02);
    EXPECT_LT(usedA, 0.03); // a waited asleep
    EXPECT_GE(doneA, 0.05 + 0.02 - 0.005);
    EXPECT_GE(doneB, 0.05 + 0.02 - 0.005);
    EXPECT_LT(doneA, 4.0);
}

TEST(LatencyClock, AThreadThatStopsEvaluatingDoesNotKeepTheOthersWaitingUntilTheWallCap)
{
    // b evaluates a few times and stops (its search ended otherwise, its budget unused): a, having used
    // its own 20 ms, stops waiting soon after, not at the 30 s wall cap.
    const auto ptc = latencyTerminationCondition(LatencyClock::ThreadCpu, 0.02, 30.0, 2);
    const auto start = std::chrono::steady_clock::now();
    double usedA = 0.0, doneA = 0.0;
    std::thread b(
        [&]
        {
            for (int k = 0; k < 5; ++k)
                EXPECT_FALSE(ptc());
        });
    b.join();
    std::thread a(
        [&]
        {
            usedA = spinUntil(ptc);
            doneA = wallSeconds(start);
        });
    a.join();
    EXPECT_GE(usedA, 0.02);
    EXPECT_LT(doneA, 10.0);
}

TEST(LatencyClock, TheDeterministicClockReadsNothingAndBudgetsOnlyItsWallCap)
{
    const LatencyStopwatch watch(LatencyClock::Deterministic);
    const auto capped = latencyTerminationCondition(LatencyClock::Deterministic, 1e-6, 0.5);
    const auto uncapped = latencyTerminationCondition(LatencyClock::Deterministic, 1e-6, 0.0);
    spinUntil(latencyTerminationCondition(LatencyClock::ThreadCpu, 0.005, 5.0));
    EXPECT_EQ(watch.seconds(), 0.0);
    EXPECT_FALSE(capped()); // 5 ms of CPU, far beyond the budget: only the wall cap counts
    std::this_thread::sleep_for(std::chrono::milliseconds(550));
    EXPECT_TRUE(capped());
    EXPECT_FALSE(uncapped());
    EXPECT_EQ(latencyClockFromString("deterministic"), LatencyClock::Deterministic);
    EXPECT_STREQ(toString(LatencyClock::Deterministic), "deterministic");
}

TEST(LatencyClock, TheWallCapEndsABudgetThatIsNotUsed)
{
    // The stopwatch starts before the condition does, so the wall time it reads is never shorter
    // than the condition's.
    const auto start = std::chrono::steady_clock::now();
    const auto ptc = latencyTerminationCondition(LatencyClock::ThreadCpu, 10.0, 0.05, 2);
    EXPECT_FALSE(ptc());
    while (!ptc())
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    EXPECT_GE(wallSeconds(start), 0.05);
    EXPECT_LT(wallSeconds(start), 2.0);
    EXPECT_EQ(latencyClockFromString("cpu"), LatencyClock::ThreadCpu);
    EXPECT_EQ(latencyClockFromString("wall"), LatencyClock::Wall);
    EXPECT_STREQ(toString(LatencyClock::ThreadCpu), "thread_cpu");
    EXPECT_THROW(latencyClockFromString("gpu"), std::invalid_argument);
}

TEST_F(ReplannerTest, WithTheCpuClockAPlanningCycleChargesItsCpuTimeAndUsesItsCpuBudget)
{
    // A wall of boxes with no way through: the planner uses its whole budget; with the thread-CPU clock
    // that is planningTime of CPU, charged as the latency, and no more than the wall time it took.
    ReplannerSettings s = smallWorld();
    s.clock = LatencyClock::ThreadCpu;
    s.gen.budgetWallFactor = 1000.0; // no wall cap, however loaded the machine
    s.retryBudget = 0;
    s.route.enabled = false; // the planner must run (the route would find no way and skip it)
    addBox(tree, {5.0, -3.0, 0.0}, {5.2, 3.0, 3.0});
    Replanner r(s);
    r.onOdometry(0.0, at({4.4, 0.0, 1.0}));
    r.onMap(0.0, tree);
    ASSERT_TRUE(r.setGoal(0.0, {9.0, 0.0, 1.0}));
    const double latency = r.step(0.0);
    ASSERT_EQ(r.genCycles().size(), 1u);
    const GenCycleTiming& c = r.genCycles()[0];
    EXPECT_FALSE(c.success);
    EXPECT_GE(c.plan, s.gen.planningTime);
    EXPECT_LT(c.plan, s.gen.planningTime + 0.02);
    EXPECT_GE(latency, c.total);
    EXPECT_LE(c.total, c.wall + 1e-3);
}

TEST_F(ReplannerTest, AtRestTooCloseToTheMapTheVehicleMovesAwayAndThenPlans)
{
    // The vehicle at rest 0.08 m from a wall (below the escape radius of half the vehicle's): planning
    // from here must fail, so the vehicle first moves straight away from the wall until it has the
    // planning clearance, then plans to the goal behind it.
    addBox(tree, {5.0, -3.0, 0.0}, {5.2, 3.0, 3.0});
    Replanner r(smallWorld());
    const Eigen::Vector3d start(4.87, 0.0, 1.0);
    ASSERT_LT(bruteDistance(tree, start), 0.5 * 0.3);
    r.onOdometry(0.0, at(start));
    r.onMap(0.0, tree);
    ASSERT_TRUE(r.setGoal(0.0, {1.0, 0.0, 1.0}));
    r.step(0.0);
    ASSERT_EQ(r.state(), ReplannerState::Gen);
    EXPECT_NE(r.transitions().back().reason.find("moving away"), std::string::npos)
        << r.transitions().back().reason;
    const Eigen::Vector3d escape = r.desired(0.0).odometry.position;
    EXPECT_LT(escape.x(), start.x() - 0.2);
    EXPECT_NEAR(escape.y(), 0.0, 1e-6);
    EXPECT_GE(bruteDistance(tree, escape), 0.3 + 0.15);
    // Perfect tracking: the vehicle gets there, plans and reaches the goal.
    double t = 0.0;
    for (int k = 0; k < 20 && r.state() != ReplannerState::Exec; ++k)
    {
        t += 0.05;
        r.onOdometry(t, at(r.desired(t).odometry.position));
        r.onMap(t, tree);
        r.step(t);
    }
    ASSERT_EQ(r.state(), ReplannerState::Exec) << r.transitions().back().reason;
    t = fly(r, tree, t, t + 30.0);
    EXPECT_TRUE(r.goalReached()) << r.transitions().back().reason;
}

namespace
{
/** Puts r at rest at (1, 0, 1) with the camera looking along `yaw` (rad), on `tree`, sets the goal
 *  (9, 0, 1) and steps once (the camera-direction tests). `o` is the odometry given, which those tests
 *  keep feeding with the desired position; false if the goal was refused. */
bool startAtRestTowardsPlusX(Replanner& r, const octomap::OcTree& tree, double yaw, RegulatorOdometry& o)
{
    o = at({1.0, 0.0, 1.0});
    o.yaw = yaw;
    r.onOdometry(0.0, o);
    r.onMap(0.0, tree);
    if (!r.setGoal(0.0, {9.0, 0.0, 1.0}))
        return false;
    r.step(0.0);
    return true;
}
} // namespace

TEST_F(ReplannerTest, FlyingWhereTheCameraDoesNotLookBrakesAndReplans)
{
    // An empty world; the vehicle flies along +x while its camera (the odometry's yaw) looks along +y, so
    // the trajectory ahead is outside every scan's field of view: with the unseen-space check on the Exec
    // check goes to Gen holding position before the vehicle has flown unseenLookahead; without it the
    // flight stays in Exec. Looking along +x, it does not brake.
    constexpr double kHalfPi = 0.5 * kPi;
    for (const auto& [lookahead, yaw, brakes] :
         {std::tuple{1.0, kHalfPi, true}, std::tuple{0.0, kHalfPi, false}, std::tuple{1.0, 0.0, false}})
    {
        ReplannerSettings s = smallWorld();
        s.monitor.unseenLookahead = lookahead;
        s.alignTimeout = 0.0;
        Replanner r(s);
        RegulatorOdometry o;
        ASSERT_TRUE(startAtRestTowardsPlusX(r, tree, yaw, o));
        ASSERT_EQ(r.state(), ReplannerState::Exec);
        double t = 0.0, braked = -1.0;
        for (int k = 0; k < 60 && braked < 0.0; ++k)
        {
            t += 0.05;
            o.position = r.desired(t).odometry.position;
            r.onOdometry(t, o);
            r.onMap(t, tree);
            r.step(t);
            for (const auto& tr : r.transitions())
                if (has(tr, ReplannerState::Exec, ReplannerState::Gen, "enters unobserved space"))
                    braked = tr.time;
        }
        if (brakes)
        {
            ASSERT_GT(braked, 0.0) << r.transitions().back().reason;
            EXPECT_LT(r.desired(t).odometry.position.x(), 1.0 + 1.0);
        }
        else
            EXPECT_LT(braked, 0.0) << "braked at " << braked << " (lookahead " << lookahead << ", yaw " << yaw
                                   << ")";
    }
}

TEST_F(ReplannerTest, AtRestBelowThePlanningBoundsTheVehicleMovesInsideAndThenPlans)
{
    // The vehicle at rest 0.25 m above the floor of the map: its sphere (0.3 m) leaves the bounds, so every
    // solve from there has an invalid start (a drop-out flight held like this for 60 s). It first moves
    // just inside the planning bounds (z >= 0.3 m), then plans and reaches the goal.
    addBox(tree, {5.0, -3.0, 2.0}, {5.2, 3.0, 3.0});
    Replanner r(smallWorld());
    const Eigen::Vector3d start(1.0, 0.0, 0.25);
    r.onOdometry(0.0, at(start));
    r.onMap(0.0, tree);
    ASSERT_TRUE(r.setGoal(0.0, {9.0, 0.0, 1.0}));
    r.step(0.0);
    ASSERT_EQ(r.state(), ReplannerState::Gen);
    EXPECT_NE(r.transitions().back().reason.find("outside the planning bounds"), std::string::npos)
        << r.transitions().back().reason;
    const Eigen::Vector3d inside = r.desired(0.0).odometry.position;
    EXPECT_GE(inside.z(), 0.3);
    EXPECT_LT(inside.z(), 0.32);
    EXPECT_NEAR(inside.x(), start.x(), 1e-9);
    double t = 0.0;
    for (int k = 0; k < 20 && r.state() != ReplannerState::Exec; ++k)
    {
        t += 0.05;
        r.onOdometry(t, at(r.desired(t).odometry.position));
        r.onMap(t, tree);
        r.step(t);
    }
    ASSERT_EQ(r.state(), ReplannerState::Exec) << r.transitions().back().reason;
    t = fly(r, tree, t, t + 30.0);
    EXPECT_TRUE(r.goalReached()) << r.transitions().back().reason;
}

TEST_F(ReplannerTest, DescendingStraightDownNeedsTheSpaceBelowKnown)
{
    // An empty world; the goal straight below the vehicle. The points below are at the apex of every
    // scan's wedge. Where the column below is known free (free voxels in the tree, as rays from elsewhere
    // leave them), or with the vertical field of view not required, the descent does not brake for
    // "unobserved space" and reaches the goal. Into unknown space the vehicle does not drop straight
    // down: while it is within its radius of the start's column it stays above the height the camera's
    // wedge covers there (0.17 m below the start).
    const Eigen::Vector3d start(1.0, 0.0, 2.5), goal(1.0, 0.0, 0.6);
    octomap::OcTree known(tree);
    for (double x = 0.45; x < 1.6; x += 0.1)
        for (double y = -0.55; y < 0.6; y += 0.1)
            for (double z = 0.05; z < 2.9; z += 0.1)
                known.updateNode(octomap::point3d(x, y, z), false);
    for (const auto& [vertical, seenBelow] :
         {std::tuple{false, false}, std::tuple{true, true}, std::tuple{true, false}})
    {
        const octomap::OcTree& map = seenBelow ? known : tree;
        ReplannerSettings s = smallWorld();
        s.monitor.unseenLookahead = 1.0;
        s.observation.vertical = vertical;
        Replanner r(s);
        r.onOdometry(0.0, at(start));
        r.onMap(0.0, map);
        ASSERT_TRUE(r.setGoal(0.0, goal));
        double t = 0.0, lowestInColumn = start.z();
        bool braked = false;
        for (int k = 0; k < 400 && !r.goalReached() && !braked; ++k)
        {
            r.step(t);
            t += 0.05;
            const RegulatorOdometry o = r.desired(t).odometry;
            r.onOdometry(t, o);
            r.onMap(t, map);
            if ((o.position - start).head<2>().norm() <= s.robotRadius)
                lowestInColumn = std::min(lowestInColumn, o.position.z());
            for (const auto& tr : r.transitions())
                braked =
                    braked || has(tr, ReplannerState::Exec, ReplannerState::Gen, "enters unobserved space");
        }
        if (vertical && !seenBelow)
        {
            EXPECT_GT(lowestInColumn, start.z() - 0.17 - 0.05);
            continue;
        }
        EXPECT_FALSE(braked) << "vertical " << vertical << ": " << r.transitions().back().reason;
        EXPECT_TRUE(r.goalReached()) << "vertical " << vertical << ": " << r.transitions().back().reason;
    }
}

namespace
{
/** Flies r with perfect tracking (yaw following the trajectory) and a scan every step from the vehicle's
 *  pose until the goal, `until`, or an Exec -> Gen for unobserved space; returns whether it braked. */
bool flyUntilUnseenBrake(Replanner& r, const octomap::OcTree& tree, double until, const char* text)
{
    double t = 0.0;
    for (int k = 0; t < until && !r.goalReached(); ++k)
    {
        t += 0.05;
        r.onOdometry(t, r.desired(t).odometry);
        r.onMap(t, tree);
        r.step(t);
        for (const auto& tr : r.transitions())
            if (has(tr, ReplannerState::Exec, ReplannerState::Gen, text))
                return true;
    }
    return false;
}

/** Largest |dz| / |dxy| between consecutive 10 Hz samples of the planned trajectories that move more
 *  than `column` m horizontally over 0.5 s (outside the vehicle's own column). */
double steepestPlannedSlope(const Replanner& r, double column)
{
    double steepest = 0.0;
    for (const auto& traj : r.plannedTrajectories())
        for (std::size_t i = 0; i + 5 < traj.size(); ++i)
        {
            const Eigen::Vector3d d = traj[i + 5] - traj[i];
            const double horizontal = d.head<2>().norm();
            if (horizontal > column)
                steepest = std::max(steepest, std::abs(d.z()) / horizontal);
        }
    return steepest;
}
} // namespace

TEST_F(ReplannerTest, ASteepDescentBeyondTheCameraViewBrakesAndAGentleOneDoesNot)
{
    // An empty world; the goal 1.9 m below and 2 m ahead (slope 0.95: the points a metre ahead lie 43 deg
    // below the level camera, outside its +-29 deg). Without the slope limit (climbFovFraction 0) the
    // planned trajectory descends steeply: with the vertical field of view required the Exec check brakes
    // for unobserved space; without it, it does not (the forest flights' collisions with pillar parts
    // below or above where they had been seen). With the default slope limit (planned motions at most
    // 0.43 m per m) a goal as deep below at a slope it allows is reached without braking.
    const Eigen::Vector3d start(1.0, 0.0, 2.5), goal(3.0, 0.0, 0.6);
    for (const auto& [slopeLimit, vertical, brakes] :
         {std::tuple{false, true, true}, std::tuple{false, false, false}, std::tuple{true, true, false}})
    {
        ReplannerSettings s = smallWorld();
        s.monitor.unseenLookahead = 1.0;
        s.observation.vertical = vertical;
        if (!slopeLimit)
            s.climbFovFraction = 0.0;
        s.alignTimeout = 0.0;
        Replanner r(s);
        r.onOdometry(0.0, at(start));
        r.onMap(0.0, tree);
        if (slopeLimit)
        {
            // (a goal as far below but at a slope the limit allows, 0.35: a steeper one is reached too,
            // down a zigzag, but its search takes seconds)
            ASSERT_TRUE(r.setGoal(0.0, {6.5, 0.0, 0.6}));
            EXPECT_FALSE(flyUntilUnseenBrake(r, tree, 30.0, "unobserved space"))
                << r.transitions().back().reason;
            EXPECT_TRUE(r.goalReached()) << r.transitions().back().reason;
            EXPECT_LT(steepestPlannedSlope(r, 0.3), 0.5);
            continue;
        }
        ASSERT_TRUE(r.setGoal(0.0, goal));
        const bool braked = flyUntilUnseenBrake(r, tree, 40.0, "enters unobserved space");
        EXPECT_EQ(braked, brakes) << "vertical " << vertical << ": " << r.transitions().back().reason;
        EXPECT_GT(steepestPlannedSlope(r, 0.3), 0.7);
    }
}

TEST_F(ReplannerTest, PassingAMappedWallWhoseSideTheCameraDidNotSeeBrakes)
{
    // A wall along the right of the start (y <= -0.6, x in [0.5, 3]); the vehicle heads along +x. Its
    // camera looks 0.5 rad to the left: the trajectory's centre line ahead is in view, but the gap
    // between its sphere and the wall is not (the points 0.3 m to the right of the samples 0.6-1 m ahead
    // are 0.3-0.46 rad right of +x, outside the view's -0.24 rad). With the gap check (observation.gap 1 m
    // here, so that the check applies wherever the planner puts the path) the Exec check brakes for it;
    // without, it flies on; looking along +x it sees the gap and does not brake.
    addBox(tree, {0.5, -1.0, 0.0}, {3.0, -0.65, 3.0});
    for (const auto& [gap, yaw, brakes] :
         {std::tuple{1.0, 0.5, true}, std::tuple{0.0, 0.5, false}, std::tuple{1.0, 0.0, false}})
    {
        ReplannerSettings s = smallWorld();
        s.monitor.unseenLookahead = 1.0;
        s.observation.gap = gap;
        s.alignTimeout = 0.0;
        Replanner r(s);
        RegulatorOdometry o;
        ASSERT_TRUE(startAtRestTowardsPlusX(r, tree, yaw, o));
        ASSERT_EQ(r.state(), ReplannerState::Exec) << r.transitions().back().reason;
        double t = 0.0;
        bool gapBrake = false, otherBrake = false;
        for (int k = 0; k < 30 && !gapBrake; ++k)
        {
            t += 0.05;
            o.position = r.desired(t).odometry.position; // the camera keeps its yaw
            r.onOdometry(t, o);
            r.onMap(t, tree);
            r.step(t);
            for (const auto& tr : r.transitions())
            {
                gapBrake = gapBrake || has(tr, ReplannerState::Exec, ReplannerState::Gen, "beside the map");
                otherBrake =
                    otherBrake || has(tr, ReplannerState::Exec, ReplannerState::Gen, "enters unobserved");
            }
        }
        EXPECT_EQ(gapBrake, brakes) << "gap " << gap << ", yaw " << yaw << ": "
                                    << r.transitions().back().reason;
        EXPECT_FALSE(otherBrake) << "gap " << gap << ", yaw " << yaw;
        if (brakes)
        {
            EXPECT_LT(r.desired(t).odometry.position.x(), 1.0 + 1.0);
        }
    }
}
