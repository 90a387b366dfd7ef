// ObservationHistory against hand-made cases: the camera's wedge (fields of view and depth range), a ball
// hiding what lies behind it, the number of scans that count, and the gap beside a mapped obstacle.
#include <ompl_mav/replanning/ObservationHistory.h>
#include <ompl_mav/util/Arguments.h>

#include "support/Balls.h"

#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <limits>
#include <memory>
#include <stdexcept>

using namespace ompl_mav;
using ompl_mav::test::Balls;

namespace
{
std::shared_ptr<const ObstacleDistance> empty()
{
    return std::make_shared<Balls>();
}
} // namespace

TEST(ObservationHistory, SeesTheCamerasWedgeWithinItsDepthRange)
{
    // The default camera: 85.2 x 58 deg, 0.2 - 4.5 m, looking along +x from the origin.
    ObservationHistory h(DepthCameraSettings{}, ObservationSettings{}, empty());
    EXPECT_FALSE(h.observed({2.0, 0.0, 0.0})) << "no scan yet";
    h.add({0.0, 0.0, 0.0}, 0.0);
    EXPECT_EQ(h.size(), 1u);
    EXPECT_TRUE(h.observed({2.0, 0.0, 0.0}));
    EXPECT_TRUE(h.observed({2.0, 1.8, 0.0}));  // 42.0 deg to the left, within the 42.6 deg half view
    EXPECT_FALSE(h.observed({2.0, 1.9, 0.0})); // 43.5 deg
    EXPECT_TRUE(h.observed({2.0, 0.0, 1.1}));  // 28.8 deg up, within the 29 deg half view
    EXPECT_FALSE(h.observed({2.0, 0.0, 1.2})); // 31.0 deg
    EXPECT_FALSE(h.observed({4.6, 0.0, 0.0})); // beyond the depth range
    EXPECT_FALSE(h.observed({0.1, 0.0, 0.0})); // nearer than its minimum
    EXPECT_FALSE(h.observed({-2.0, 0.0, 0.0}));
    // A second scan looking along +y adds its own wedge.
    h.add({0.0, 0.0, 0.0}, 0.5 * kPi);
    EXPECT_TRUE(h.observed({0.0, 2.0, 0.0}));
    EXPECT_TRUE(h.observed({2.0, 0.0, 0.0}));
    // Non-finite poses are ignored.
    h.add({0.0, 0.0, 0.0}, std::numeric_limits<double>::quiet_NaN());
    EXPECT_EQ(h.size(), 2u);
}

TEST(ObservationHistory, WithoutTheVerticalFieldOfViewAPointAboveCountsAsSeen)
{
    ObservationSettings settings;
    settings.vertical = false;
    ObservationHistory h(DepthCameraSettings{}, settings, empty());
    h.add({0.0, 0.0, 0.0}, 0.0);
    EXPECT_TRUE(h.observed({2.0, 0.0, 1.2}));
    EXPECT_FALSE(h.observed({2.0, 1.9, 0.0})); // the horizontal view still applies
}

TEST(ObservationHistory, AnObstacleHidesWhatLiesBehindIt)
{
    auto map = std::make_shared<Balls>(std::vector<Balls::Ball>{{Eigen::Vector3d(2.0, 0.0, 0.0), 0.3}});
    ObservationHistory h(DepthCameraSettings{}, ObservationSettings{}, map);
    h.add({0.0, 0.0, 0.0}, 0.0);
    EXPECT_TRUE(h.observed({1.5, 0.0, 0.0}));
    EXPECT_FALSE(h.observed({3.0, 0.0, 0.0}));
    EXPECT_TRUE(h.observed({3.0, 1.0, 0.0})); // the line of sight passes 0.63 m from the ball's centre
}

TEST(ObservationHistory, OnlyTheLatestScansCount)
{
    ObservationSettings settings;
    settings.scans = 2;
    ObservationHistory h(DepthCameraSettings{}, settings, empty());
    h.add({0.0, 0.0, 0.0}, 0.0);
    h.add({0.0, 0.0, 0.0}, 0.5 * kPi);
    h.add({0.0, 0.0, 0.0}, kPi);
    EXPECT_EQ(h.size(), 2u);
    EXPECT_FALSE(h.observed({2.0, 0.0, 0.0})); // only the first scan saw it
    EXPECT_TRUE(h.observed({0.0, 2.0, 0.0}));
    EXPECT_TRUE(h.observed({-2.0, 0.0, 0.0}));
}

TEST(ObservationHistory, TheGapBesideAMappedObstacleMustHaveBeenSeen)
{
    // A ball whose surface is 0.45 m from p: within radius 0.3 + gap 0.3, so the sphere's points towards
    // it, (2, 0.3, 0) and 45 deg either side, must each have been seen.
    auto map = std::make_shared<Balls>(std::vector<Balls::Ball>{{Eigen::Vector3d(2.0, 0.75, 0.0), 0.3}});
    const Eigen::Vector3d p(2.0, 0.0, 0.0);
    Eigen::Vector3d where = Eigen::Vector3d::Zero();
    {
        ObservationHistory h(DepthCameraSettings{}, ObservationSettings{}, map);
        h.add({0.0, 0.0, 0.0}, 0.0);
        EXPECT_TRUE(h.gapObserved(p, 0.3, where));
    }
    {
        // Looking along +y from the origin, the camera never faced the gap.
        ObservationHistory h(DepthCameraSettings{}, ObservationSettings{}, map);
        h.add({0.0, 0.0, 0.0}, 0.5 * kPi);
        EXPECT_FALSE(h.gapObserved(p, 0.3, where));
        EXPECT_NEAR((where - Eigen::Vector3d(2.0, 0.3, 0.0)).norm(), 0.0, 1e-9);
        // Farther from the ball than radius + gap, or with the gap check off, there is nothing to see.
        EXPECT_TRUE(h.gapObserved({2.0, -0.5, 0.0}, 0.3, where));
        ObservationSettings off;
        off.gap = 0.0;
        ObservationHistory o(DepthCameraSettings{}, off, map);
        EXPECT_TRUE(o.gapObserved(p, 0.3, where));
    }
}

TEST(ObservationHistory, AColumnIsKnownWhereTheTreeHasFreeVoxelsOrAScanSawIt)
{
    // A 0.1 m tree, free in the box [0.5, 1.5] x [-0.5, 0.5] x [0.5, 2.0] and occupied at 2.0-2.1; no
    // scan. Climbing from z = 1 in the column at x = y = 1 with a 0.3 m radius: the points 0.3 m above the
    // centre must be free voxels, so the column is known up to a centre at 1.7 m.
    octomap::OcTree tree(0.1);
    for (double x = 0.55; x < 1.5; x += 0.1)
        for (double y = -0.45; y < 0.5; y += 0.1)
        {
            for (double z = 0.55; z < 2.0; z += 0.1)
                tree.updateNode(octomap::point3d(x, y, z), false);
            tree.updateNode(octomap::point3d(x, y, 2.05), true);
        }
    ObservationHistory h(DepthCameraSettings{}, ObservationSettings{}, empty());
    const Eigen::Vector3d from(1.0, 0.0, 1.0);
    EXPECT_FALSE(h.columnKnown(from, {1.0, 0.0, 1.5}, 0.3)) << "no tree, no scan";
    // Within the wedge the camera covers at the radius (0.3 tan(29 deg) = 0.166 m), known anyway: the
    // 5 cm steps of a fitted curve settling at its goal.
    EXPECT_TRUE(h.columnKnown(from, {1.0, 0.0, 1.16}, 0.3));
    EXPECT_TRUE(h.columnKnown(from, {1.0, 0.0, 0.84}, 0.3));
    EXPECT_FALSE(h.columnKnown(from, {1.0, 0.0, 1.17}, 0.3));
    EXPECT_TRUE(h.columnKnown(from, from, 0.3));
    h.setTree(&tree);
    EXPECT_TRUE(h.knownFree({1.0, 0.0, 1.95}));
    EXPECT_FALSE(h.knownFree({1.0, 0.0, 2.05})) << "occupied";
    EXPECT_FALSE(h.knownFree({1.0, 0.0, 2.15})) << "unknown";
    EXPECT_FALSE(h.knownFree({1.0, 0.0, std::numeric_limits<double>::quiet_NaN()}));
    EXPECT_TRUE(h.columnKnown(from, {1.0, 0.0, 1.69}, 0.3));
    EXPECT_TRUE(h.columnKnown(from, {1.2, 0.1, 1.69}, 0.3));
    EXPECT_FALSE(h.columnKnown(from, {1.0, 0.0, 1.75}, 0.3)) << "its top reaches the ceiling voxel";
    EXPECT_FALSE(h.columnKnown(from, {1.0, 0.0, 3.0}, 0.3));
    // Descending: the points 0.3 m below the centre, down to z = 0.5.
    const Eigen::Vector3d high(1.0, 0.0, 1.5);
    EXPECT_TRUE(h.columnKnown(high, {1.0, 0.0, 0.81}, 0.3));
    EXPECT_FALSE(h.columnKnown(high, {1.0, 0.0, 0.75}, 0.3));
    EXPECT_TRUE(h.columnKnown(high, high, 0.3)) << "no vertical travel";
    // Outside the free box, a scan that saw the points counts instead: a camera 3 m away at the
    // column's height looking at it sees up to 3 tan(29 deg) = 1.66 m above itself.
    const Eigen::Vector3d out(4.0, 0.0, 1.0);
    EXPECT_FALSE(h.columnKnown(out, {4.0, 0.0, 2.0}, 0.3));
    h.add({1.0, 0.0, 1.0}, 0.0);
    EXPECT_TRUE(h.columnKnown(out, {4.0, 0.0, 2.0}, 0.3));
    EXPECT_FALSE(h.columnKnown(out, {4.0, 0.0, 2.5}, 0.3)) << "2.8 m is above the camera's wedge";
    EXPECT_FALSE(h.columnKnown(out, {4.0, 0.0, 1e300}, 0.3)) << "bounded: too long a column is not known";
}

TEST(ObservationHistory, BadSettingsAreRefusedByName)
{
    ObservationSettings s;
    s.scans = 65;
    try
    {
        ObservationHistory h(DepthCameraSettings{}, s, empty());
        FAIL();
    }
    catch (const std::invalid_argument& e)
    {
        EXPECT_NE(std::string(e.what()).find("observation.scans"), std::string::npos) << e.what();
    }
    DepthCameraSettings camera;
    camera.verticalFov = 0.0;
    EXPECT_THROW(ObservationHistory(camera, ObservationSettings{}, empty()), std::invalid_argument);
    EXPECT_THROW(ObservationHistory(DepthCameraSettings{}, ObservationSettings{}, nullptr),
                 std::invalid_argument);
}
