#include <ompl_mav/environment/DepthCamera.h>

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace
{
using ompl_mav::Box;
using ompl_mav::Cylinder;
using ompl_mav::DepthCamera;
using ompl_mav::DepthCameraSettings;
using ompl_mav::DepthScan;
using ompl_mav::kPi;
using ompl_mav::World;

World wallAt(double x, double thickness = 0.5)
{
    World w;
    w.name = "wall";
    w.boxes.push_back(Box{Eigen::Vector3d(x, -20, -20), Eigen::Vector3d(x + thickness, 20, 20)});
    return w;
}

/** True when p lies on the ray from o with unit direction d (up to 1e-9 m off the line, in front of o). */
bool onRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& p)
{
    const Eigen::Vector3d v = p - o;
    return v.dot(d) > 0.0 && (v - v.dot(d) * d).norm() < 1e-9;
}

TEST(DepthCamera, RayPatternCoversTheFieldOfView)
{
    DepthCamera cam;
    const auto& rays = cam.rayDirections();
    ASSERT_EQ(rays.size(), 212u * 120u);
    const double tu = std::tan(0.5 * 85.2 * kPi / 180.0), tv = std::tan(0.5 * 58.0 * kPi / 180.0);
    // Top-left pixel centre looks left and up, bottom-right looks right and down, all unit and forward.
    EXPECT_NEAR(rays.front().y() / rays.front().x(), tu * (1.0 - 1.0 / 212), 1e-12);
    EXPECT_NEAR(rays.front().z() / rays.front().x(), tv * (1.0 - 1.0 / 120), 1e-12);
    EXPECT_NEAR(rays.back().y() / rays.back().x(), -tu * (1.0 - 1.0 / 212), 1e-12);
    EXPECT_NEAR(rays.back().z() / rays.back().x(), -tv * (1.0 - 1.0 / 120), 1e-12);
    for (const auto& r : rays)
    {
        EXPECT_NEAR(r.norm(), 1.0, 1e-12);
        EXPECT_GT(r.x(), 0.0);
    }
}

TEST(DepthCamera, WallAtKnownDepth)
{
    DepthCamera cam;
    const Eigen::Vector3d o(0.3, -0.2, 1.0);
    const DepthScan s = cam.scan(wallAt(o.x() + 2.5), DepthCamera::pose(o, 0.0));
    EXPECT_TRUE(s.origin.isApprox(o));
    ASSERT_EQ(s.points.size(), cam.rayDirections().size());
    for (std::size_t k = 0; k < s.points.size(); ++k)
    {
        EXPECT_NEAR(s.points[k].x(), o.x() + 2.5, 1e-9);
        EXPECT_TRUE(onRay(o, cam.rayDirections()[k], s.points[k]));
    }
}

TEST(DepthCamera, RotatedPoseLooksAlongYaw)
{
    DepthCamera cam;
    World w;
    w.boxes.push_back(Box{Eigen::Vector3d(-20, 3.0, -20), Eigen::Vector3d(20, 3.5, 20)}); // wall at y = 3
    const DepthScan s = cam.scan(w, DepthCamera::pose(Eigen::Vector3d::Zero(), kPi / 2));
    ASSERT_EQ(s.points.size(), cam.rayDirections().size());
    for (const auto& p : s.points)
        EXPECT_NEAR(p.y(), 3.0, 1e-9);
    // Pitching down by 90 degrees looks at a floor below.
    World floor;
    floor.boxes.push_back(Box{Eigen::Vector3d(-20, -20, -1), Eigen::Vector3d(20, 20, 0)});
    const DepthScan f = cam.scan(floor, DepthCamera::pose(Eigen::Vector3d(0, 0, 2), 0.3, kPi / 2));
    ASSERT_EQ(f.points.size(), cam.rayDirections().size());
    for (const auto& p : f.points)
        EXPECT_NEAR(p.z(), 0.0, 1e-9);
}

TEST(DepthCamera, ReadingsOutsideTheDepthRangeAreDropped)
{
    DepthCamera cam; // 0.2 - 4.5 m
    EXPECT_TRUE(cam.scan(wallAt(4.6), Eigen::Isometry3d::Identity()).points.empty());
    EXPECT_TRUE(cam.scan(wallAt(0.15, 0.01), Eigen::Isometry3d::Identity()).points.empty());
    // Depth, not ray length, is compared with the range: a wall at 4.4 m is seen in every pixel.
    EXPECT_EQ(cam.scan(wallAt(4.4), Eigen::Isometry3d::Identity()).points.size(), cam.rayDirections().size());
    // Inside an obstacle nothing valid is seen.
    EXPECT_TRUE(cam.scan(wallAt(-1.0, 2.0), Eigen::Isometry3d::Identity()).points.empty());

    // A tilted wall: only the pixels whose depth is within range report, exactly those.
    World w;
    w.boxes.push_back(Box{Eigen::Vector3d(3.0, -20, -20), Eigen::Vector3d(3.5, 20, 20)});
    const Eigen::Isometry3d pose = DepthCamera::pose(Eigen::Vector3d::Zero(), 0.6);
    const DepthScan s = cam.scan(w, pose);
    std::size_t expected = 0;
    for (const auto& r : cam.rayDirections())
    {
        const Eigen::Vector3d d = pose.linear() * r;
        const double depth = 3.0 / d.x() * r.x();
        expected += (d.x() > 0 && depth >= 0.2 && depth <= 4.5) ? 1 : 0;
    }
    ASSERT_GT(expected, 0u);
    ASSERT_LT(expected, cam.rayDirections().size());
    EXPECT_EQ(s.points.size(), expected);
    for (const auto& p : s.points)
        EXPECT_NEAR(p.x(), 3.0, 1e-9);
}

TEST(DepthCamera, PillarEdgeOn)
{
    DepthCameraSettings settings;
    settings.width = 64;
    settings.height = 24;
    DepthCamera cam(settings);
    World w;
    const Cylinder pillar{Eigen::Vector2d(3.0, 0.0), 0.3, 0.0, 2.0};
    w.cylinders.push_back(pillar);
    // Yaw so the pillar's axis sits on the left edge of the field of view: only part of it is seen, and
    // its top cap is visible from a camera above it.
    const Eigen::Vector3d o(0.0, 0.0, 2.5);
    const Eigen::Isometry3d pose = DepthCamera::pose(o, -0.5 * settings.horizontalFov, 0.2);
    const DepthScan s = cam.scan(w, pose);

    std::size_t expected = 0, side = 0, cap = 0;
    for (const auto& r : cam.rayDirections())
    {
        // Analytic first hit: the top cap z = 2 (inside the disc), else the side (line-circle), z in [0, 2].
        const Eigen::Vector3d d = pose.linear() * r;
        double t = std::numeric_limits<double>::infinity();
        if (d.z() < 0)
        {
            const double tc = (2.0 - o.z()) / d.z();
            const Eigen::Vector3d q = o + tc * d;
            if (std::hypot(q.x() - 3.0, q.y()) <= 0.3)
                t = tc;
        }
        const Eigen::Vector2d oc = o.head<2>() - pillar.centre, dxy = d.head<2>();
        const double a = dxy.squaredNorm(), b = oc.dot(dxy), c = oc.squaredNorm() - 0.09;
        if (b * b - a * c >= 0)
        {
            const double ts = (-b - std::sqrt(b * b - a * c)) / a;
            const double z = o.z() + ts * d.z();
            if (ts > 0 && z >= 0.0 && z <= 2.0)
                t = std::min(t, ts);
        }
        if (std::isfinite(t) && t * r.x() >= 0.2 && t * r.x() <= 4.5)
            ++expected;
    }
    for (const auto& p : s.points)
    {
        const double radial = std::hypot(p.x() - 3.0, p.y());
        if (std::abs(p.z() - 2.0) < 1e-9)
        {
            EXPECT_LE(radial, 0.3 + 1e-9);
            ++cap;
        }
        else
        {
            EXPECT_NEAR(radial, 0.3, 1e-9);
            EXPECT_GE(p.z(), -1e-9);
            ++side;
        }
        // Nothing in front of the reported point: just before it the ray is still outside the pillar.
        const Eigen::Vector3d before = p - 1e-6 * (p - o).normalized();
        EXPECT_GT(pillar.distance(before), 0.0);
        // Points are in the camera's field of view (the left half beyond the edge is cut away).
        const Eigen::Vector3d pc = pose.inverse() * p;
        EXPECT_LE(std::abs(pc.y() / pc.x()), std::tan(0.5 * settings.horizontalFov) + 1e-9);
    }
    EXPECT_EQ(s.points.size(), expected);
    EXPECT_GT(side, 0u);
    EXPECT_GT(cap, 0u);
}

TEST(DepthCamera, OcTreeCastRayMatchesVoxelFaces)
{
    octomap::OcTree tree(0.1);
    for (double y = -6.0; y < 6.0; y += 0.1)
        for (double z = -4.0; z < 4.0; z += 0.1)
            tree.updateNode(octomap::point3d(3.05f, float(y + 0.05), float(z + 0.05)),
                            true); // x in [3.0, 3.1]
    DepthCameraSettings settings;
    settings.width = 40;
    settings.height = 30;
    DepthCamera cam(settings);
    const Eigen::Vector3d o(0.02, 0.03, 0.01);
    const DepthScan s = cam.scan(tree, DepthCamera::pose(o, 0.0));
    ASSERT_EQ(s.points.size(), cam.rayDirections().size());
    for (std::size_t k = 0; k < s.points.size(); ++k)
    {
        EXPECT_NEAR(s.points[k].x(), 3.0, 1e-6);
        EXPECT_TRUE(onRay(o, cam.rayDirections()[k], s.points[k]) ||
                    ((s.points[k] - o).normalized() - cam.rayDirections()[k]).norm() < 1e-9);
    }
    // The same wall as a true shape gives the same cloud.
    const DepthScan exact = cam.scan(wallAt(3.0, 0.1), DepthCamera::pose(o, 0.0));
    ASSERT_EQ(exact.points.size(), s.points.size());
    for (std::size_t k = 0; k < s.points.size(); ++k)
        EXPECT_LT((exact.points[k] - s.points[k]).norm(), 1e-6);
}

TEST(DepthCamera, GaussianNoiseIsSeededAndHasTheRightSpread)
{
    DepthCameraSettings settings;
    settings.noiseStdDev = 0.02;
    DepthCamera a(settings, 42), b(settings, 42), c(settings, 43);
    const World w = wallAt(2.0);
    const DepthScan sa = a.scan(w, Eigen::Isometry3d::Identity());
    const DepthScan sb = b.scan(w, Eigen::Isometry3d::Identity());
    const DepthScan sc = c.scan(w, Eigen::Isometry3d::Identity());
    ASSERT_EQ(sa.points.size(), a.rayDirections().size());
    ASSERT_EQ(sa.points.size(), sb.points.size());
    double sum = 0, sum2 = 0;
    bool differs = false;
    for (std::size_t k = 0; k < sa.points.size(); ++k)
    {
        EXPECT_EQ(sa.points[k], sb.points[k]);
        differs = differs || sa.points[k] != sc.points[k];
        const double e = sa.points[k].x() - 2.0; // depth error
        sum += e;
        sum2 += e * e;
    }
    EXPECT_TRUE(differs);
    const double n = double(sa.points.size());
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_NEAR(mean, 0.0, 5 * 0.02 / std::sqrt(n));
    EXPECT_NEAR(sd, 0.02, 0.02 * 0.05);
}

TEST(DepthCamera, RejectsBadSettings)
{
    DepthCameraSettings s;
    s.width = 0;
    EXPECT_THROW(DepthCamera{s}, std::invalid_argument);
    s = DepthCameraSettings();
    s.horizontalFov = kPi;
    EXPECT_THROW(DepthCamera{s}, std::invalid_argument);
    s = DepthCameraSettings();
    s.minRange = 5.0;
    EXPECT_THROW(DepthCamera{s}, std::invalid_argument);
    s = DepthCameraSettings();
    s.noiseStdDev = -0.1;
    EXPECT_THROW(DepthCamera{s}, std::invalid_argument);
}

} // namespace
