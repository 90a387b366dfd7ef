// TrajectoryMonitor: the first collision along a trajectory against a dense brute-force walk, and the
// unseen-space checks near the vehicle.
#include <ompl_mav/replanning/ObservationHistory.h>
#include <ompl_mav/replanning/TrajectoryMonitor.h>
#include <ompl_mav/util/Arguments.h>

#include "support/Balls.h"

#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

using namespace ompl_mav;
using ompl_mav::test::Balls;

namespace
{
constexpr double kRadius = 0.3, kMargin = 0.15, kVMax = 1.0;

BSplineTrajectory straight(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
    BSplineTrajectoryOptions options;
    options.vMax = kVMax;
    return BSplineTrajectory({a, 0.5 * (a + b), b}, nullptr, options);
}
} // namespace

TEST(TrajectoryMonitor, FindsTheFirstCollisionWhereADenseWalkDoes)
{
    auto map = std::make_shared<Balls>(std::vector<Balls::Ball>{{Eigen::Vector3d(5.0, 0.1, 1.0), 0.5}});
    const ObservationHistory seen(DepthCameraSettings{}, ObservationSettings{}, map);
    const TrajectoryMonitor monitor(TrajectoryMonitorSettings{}, kRadius, kMargin, kVMax, map, seen);
    const BSplineTrajectory traj = straight({1.0, 0.0, 1.0}, {9.0, 0.0, 1.0});
    for (double from : {0.0, 1.0, 2.5})
    {
        const Obstruction o = monitor.firstObstruction(traj, from, kRadius + kMargin, {1.0, 0.0, 1.0}, true);
        ASSERT_EQ(o.kind, Obstruction::Collision);
        // Brute force: 1 ms steps from `from`, the first sample within radius + margin / 2 of the ball.
        const double threshold = kRadius + 0.5 * kMargin;
        double along = 0.0;
        Eigen::Vector3d last = traj.position(from), hit = last;
        for (double t = from; t <= traj.duration(); t += 1e-3)
        {
            const Eigen::Vector3d p = traj.position(t);
            along += (p - last).norm();
            last = p;
            if (map->distance(p) <= threshold)
            {
                hit = p;
                break;
            }
        }
        // The monitor steps 5 cm at vMax: it stops at most one step after the dense walk.
        EXPECT_GE(o.distance, along - 1e-6);
        EXPECT_LE(o.distance, along + 0.06);
        EXPECT_LE(map->distance(o.point), threshold);
        EXPECT_LT((o.point - hit).norm(), 0.06);
    }
    // Planned with a smaller radius, the threshold is that radius less 1 cm.
    const Obstruction near = monitor.firstObstruction(traj, 0.0, 0.3, {1.0, 0.0, 1.0}, true);
    const Obstruction nominal = monitor.firstObstruction(traj, 0.0, kRadius + kMargin, {1.0, 0.0, 1.0}, true);
    EXPECT_GT(near.distance, nominal.distance);
    EXPECT_LE(map->distance(near.point), 0.29);
}

TEST(TrajectoryMonitor, FlyingWhereTheCameraDidNotLookIsAnObstructionNearTheVehicleOnly)
{
    auto map = std::make_shared<Balls>();
    ObservationHistory seen(DepthCameraSettings{}, ObservationSettings{}, map);
    const TrajectoryMonitor monitor(TrajectoryMonitorSettings{}, kRadius, kMargin, kVMax, map, seen);
    const BSplineTrajectory traj = straight({1.0, 0.0, 1.0}, {6.0, 0.0, 1.0});
    const Eigen::Vector3d vehicle(1.0, 0.0, 1.0);
    // No scan yet: nothing is checked for being seen.
    EXPECT_EQ(monitor.firstObstruction(traj, 0.0, 0.45, vehicle, true).kind, Obstruction::None);
    // Looking back along -x: the first sample beyond the vehicle's own column (0.3 m) is unseen.
    seen.add(vehicle, kPi);
    const Obstruction o = monitor.firstObstruction(traj, 0.0, 0.45, vehicle, true);
    ASSERT_EQ(o.kind, Obstruction::Unseen);
    EXPECT_GT(o.distance, kRadius);
    EXPECT_LE(o.distance, kRadius + 0.06);
    EXPECT_EQ(monitor.firstObstruction(traj, 0.0, 0.45, vehicle, false).kind, Obstruction::None);
    // Looking ahead: seen, and beyond the 1 m look-ahead nothing is asked.
    seen.add(vehicle, 0.0);
    EXPECT_EQ(monitor.firstObstruction(traj, 0.0, 0.45, vehicle, true).kind, Obstruction::None);
    ObservationHistory back(DepthCameraSettings{}, ObservationSettings{}, map);
    back.add(vehicle, kPi);
    TrajectoryMonitorSettings off;
    off.unseenLookahead = 0.0;
    const TrajectoryMonitor blind(off, kRadius, kMargin, kVMax, map, back);
    EXPECT_EQ(blind.firstObstruction(traj, 0.0, 0.45, vehicle, true).kind, Obstruction::None);
}

TEST(TrajectoryMonitor, AnUnseenGapBesideTheMapIsAnObstruction)
{
    // A ball beside the way, 0.45 m from the trajectory's centre line at x = 2; the camera, 1.5 m behind
    // the vehicle, looks 0.7 rad to the right of the way: the trajectory ahead is just inside its view (the
    // left edge is 0.04 rad to the left of it), the gap on its left is not.
    auto map = std::make_shared<Balls>(std::vector<Balls::Ball>{{Eigen::Vector3d(2.0, 0.75, 1.0), 0.3}});
    ObservationHistory seen(DepthCameraSettings{}, ObservationSettings{}, map);
    const Eigen::Vector3d vehicle(1.0, 0.0, 1.0);
    seen.add(vehicle + Eigen::Vector3d(-1.5, 0.0, 0.0), -0.7);
    const TrajectoryMonitor monitor(TrajectoryMonitorSettings{}, kRadius, kMargin, kVMax, map, seen);
    const BSplineTrajectory traj = straight(vehicle, {4.0, 0.0, 1.0});
    const Obstruction o = monitor.firstObstruction(traj, 0.0, 0.45, vehicle, true);
    ASSERT_EQ(o.kind, Obstruction::UnseenGap);
    EXPECT_GT(o.distance, 2.0 * kRadius);
    EXPECT_LE(o.distance, 1.0 + 1e-6);
    EXPECT_GT(o.point.y(), 0.0); // on the ball's side
}

TEST(TrajectoryMonitor, AClimbInTheOwnColumnNeedsTheSpaceAboveTheSphereKnown)
{
    // Nothing mapped; one scan looking along +x. Straight up from z = 1: the camera never saw the space
    // above the vehicle, so the climb is an obstruction once a sample is higher than the wedge covers at a
    // radius (0.3 tan(29 deg) = 0.17 m); with the column known free to z = 2 in the tree, it is one where
    // the sphere's top would pass 2 m (the centre at 1.7 m).
    auto map = std::make_shared<Balls>();
    ObservationHistory seen(DepthCameraSettings{}, ObservationSettings{}, map);
    const Eigen::Vector3d vehicle(1.0, 0.0, 1.0);
    seen.add(vehicle, 0.0);
    const TrajectoryMonitor monitor(TrajectoryMonitorSettings{}, kRadius, kMargin, kVMax, map, seen);
    const BSplineTrajectory up = straight(vehicle, {1.0, 0.0, 2.5});
    const double wedge = kRadius * std::tan(0.5 * DepthCameraSettings{}.verticalFov);
    Obstruction o = monitor.firstObstruction(up, 0.0, 0.45, vehicle, true);
    ASSERT_EQ(o.kind, Obstruction::Unseen);
    EXPECT_GT(o.distance, wedge);
    EXPECT_LE(o.distance, wedge + 0.06);
    EXPECT_NEAR(o.point.z(), vehicle.z() + o.distance + kRadius, 1e-6) << "the sphere's top";
    EXPECT_EQ(monitor.firstObstruction(up, 0.0, 0.45, vehicle, false).kind, Obstruction::None);

    octomap::OcTree tree(0.1);
    for (double x = 0.55; x < 1.5; x += 0.1)
        for (double y = -0.45; y < 0.5; y += 0.1)
            for (double z = 0.55; z < 2.0; z += 0.1)
                tree.updateNode(octomap::point3d(x, y, z), false);
    seen.setTree(&tree);
    o = monitor.firstObstruction(up, 0.0, 0.45, vehicle, true);
    ASSERT_EQ(o.kind, Obstruction::Unseen);
    EXPECT_GT(o.point.z(), 2.0);
    EXPECT_LT(o.point.z(), 2.06);
    for (double z = 2.05; z < 3.0; z += 0.1)
        tree.updateNode(octomap::point3d(1.05, 0.05, z), false);
    // The column above is now free to 3 m (the voxel at x, y in [1.0, 1.1] x [0.0, 0.1] is the sphere's top).
    const BSplineTrajectory upTo = straight({1.05, 0.05, 1.0}, {1.05, 0.05, 2.5});
    EXPECT_EQ(monitor.firstObstruction(upTo, 0.0, 0.45, {1.05, 0.05, 1.0}, true).kind, Obstruction::None);

    // A climb the camera looks into (0.4 m per m, within its 0.55) is not judged by the column.
    seen.setTree(nullptr);
    const BSplineTrajectory ramp = straight(vehicle, {3.0, 0.0, 1.8});
    EXPECT_EQ(monitor.firstObstruction(ramp, 0.0, 0.45, vehicle, true).kind, Obstruction::None);
}

TEST(TrajectoryMonitor, BadSettingsAreRefusedByName)
{
    auto map = std::make_shared<Balls>();
    const ObservationHistory seen(DepthCameraSettings{}, ObservationSettings{}, map);
    TrajectoryMonitorSettings s;
    s.unseenLookahead = -1.0;
    try
    {
        TrajectoryMonitor m(s, kRadius, kMargin, kVMax, map, seen);
        FAIL();
    }
    catch (const std::invalid_argument& e)
    {
        EXPECT_NE(std::string(e.what()).find("unseenLookahead"), std::string::npos) << e.what();
    }
    EXPECT_THROW(TrajectoryMonitor({}, kRadius, kMargin, kVMax, nullptr, seen), std::invalid_argument);
}
