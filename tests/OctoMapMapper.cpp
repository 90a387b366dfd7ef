#include <ompl_mav/environment/DepthCamera.h>
#include <ompl_mav/environment/OctoMapMapper.h>
#include <ompl_mav/util/Arguments.h>

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace
{
using ompl_mav::Box;
using ompl_mav::DepthCamera;
using ompl_mav::DepthCameraSettings;
using ompl_mav::DepthScan;
using ompl_mav::OctoMapMapper;
using ompl_mav::OctoMapMapperSettings;
using ompl_mav::World;

World wallAt(double x)
{
    World w;
    w.boxes.push_back(Box{Eigen::Vector3d(x, -20, -20), Eigen::Vector3d(x + 0.5, 20, 20)});
    w.boxes.push_back(Box{Eigen::Vector3d(-x - 0.5, -20, -20), Eigen::Vector3d(-x, 20, 20)});
    return w;
}

DepthCamera smallCamera()
{
    DepthCameraSettings s;
    s.width = 40;
    s.height = 24;
    return DepthCamera(s);
}

enum class Cell
{
    Unknown,
    Free,
    Occupied
};

Cell cellAt(const octomap::OcTree& tree, const Eigen::Vector3d& p)
{
    const octomap::OcTreeNode* n = tree.search(p.x(), p.y(), p.z());
    if (n == nullptr)
        return Cell::Unknown;
    return tree.isNodeOccupied(n) ? Cell::Occupied : Cell::Free;
}

TEST(OctoMapMapper, AppliesSettings)
{
    OctoMapMapperSettings s;
    s.resolution = 0.2;
    s.probHit = 0.8;
    s.probMiss = 0.3;
    s.clampingMin = 0.2;
    s.clampingMax = 0.9;
    OctoMapMapper mapper(s);
    EXPECT_DOUBLE_EQ(mapper.tree().getResolution(), 0.2);
    EXPECT_NEAR(mapper.tree().getProbHit(), 0.8, 1e-6);
    EXPECT_NEAR(mapper.tree().getProbMiss(), 0.3, 1e-6);
    EXPECT_NEAR(mapper.tree().getClampingThresMin(), 0.2, 1e-6);
    EXPECT_NEAR(mapper.tree().getClampingThresMax(), 0.9, 1e-6);
}

TEST(OctoMapMapper, ScanMarksEndPointsOccupiedAndCarvesFreeSpace)
{
    DepthCamera cam = smallCamera();
    OctoMapMapper mapper; // 0.1 m
    const World w = wallAt(2.05);
    const DepthScan scan = cam.scan(w, DepthCamera::pose(Eigen::Vector3d(0, 0, 0.05), 0.0));
    ASSERT_EQ(scan.points.size(), cam.rayDirections().size());
    mapper.insert(scan);
    EXPECT_EQ(mapper.scans(), 1u);
    const auto& tree = mapper.tree();
    for (const auto& p : scan.points)
    {
        EXPECT_EQ(cellAt(tree, p + Eigen::Vector3d(0.01, 0, 0)), Cell::Occupied) << p.transpose();
        // Along the ray, short of the end point's voxel, everything is observed free.
        const Eigen::Vector3d d = (p - scan.origin).normalized();
        const double len = (p - scan.origin).norm();
        for (double t = 0.05; t < len - 0.2; t += 0.05)
            EXPECT_EQ(cellAt(tree, scan.origin + t * d), Cell::Free) << t;
        // Behind the wall's surface nothing was seen.
        EXPECT_EQ(cellAt(tree, p + 0.3 * d), Cell::Unknown);
    }
}

TEST(OctoMapMapper, RepeatedScansClampOccupancy)
{
    DepthCamera cam = smallCamera();
    OctoMapMapper mapper;
    const DepthScan scan = cam.scan(wallAt(1.55), Eigen::Isometry3d::Identity());
    for (int i = 0; i < 20; ++i)
        mapper.insert(scan);
    const octomap::OcTreeNode* n = mapper.tree().search(1.56, 0.01, 0.01);
    ASSERT_NE(n, nullptr);
    EXPECT_NEAR(n->getOccupancy(), 0.97, 1e-3);
    const octomap::OcTreeNode* f = mapper.tree().search(0.75, 0.01, 0.01);
    ASSERT_NE(f, nullptr);
    EXPECT_NEAR(f->getOccupancy(), 0.12, 1e-3);
}

TEST(OctoMapMapper, MaxRangeTruncatesRays)
{
    DepthCamera cam = smallCamera();
    OctoMapMapperSettings s;
    s.maxRange = 2.0;
    OctoMapMapper mapper(s);
    mapper.insert(cam.scan(wallAt(3.05), Eigen::Isometry3d::Identity()));
    const auto& tree = mapper.tree();
    std::size_t occupied = 0;
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
        occupied += tree.isNodeOccupied(*it) ? 1 : 0;
    EXPECT_EQ(occupied, 0u);
    EXPECT_EQ(cellAt(tree, Eigen::Vector3d(1.5, 0.01, 0.01)), Cell::Free);
    EXPECT_EQ(cellAt(tree, Eigen::Vector3d(2.5, 0.01, 0.01)), Cell::Unknown);
    EXPECT_EQ(cellAt(tree, Eigen::Vector3d(3.06, 0.01, 0.01)), Cell::Unknown);
}

TEST(OctoMapMapper, IncrementalScansAccumulate)
{
    DepthCamera cam = smallCamera();
    OctoMapMapper mapper;
    const World w = wallAt(2.05); // walls at +x and -x
    mapper.insert(cam.scan(w, DepthCamera::pose(Eigen::Vector3d::Zero(), 0.0)));
    EXPECT_EQ(cellAt(mapper.tree(), Eigen::Vector3d(2.06, 0.01, 0.01)), Cell::Occupied);
    EXPECT_EQ(cellAt(mapper.tree(), Eigen::Vector3d(-2.06, 0.01, 0.01)), Cell::Unknown);
    mapper.insert(cam.scan(w, DepthCamera::pose(Eigen::Vector3d::Zero(), ompl_mav::kPi)));
    EXPECT_EQ(cellAt(mapper.tree(), Eigen::Vector3d(2.06, 0.01, 0.01)), Cell::Occupied);
    EXPECT_EQ(cellAt(mapper.tree(), Eigen::Vector3d(-2.06, 0.01, 0.01)), Cell::Occupied);
    EXPECT_EQ(mapper.scans(), 2u);
}

// A surface on a voxel face, solid on the side of smaller x, seen from larger x (a door's jamb): the hit's
// x = 1.6 rounds up in single precision into the free voxel [1.6, 1.7]; surfaceDepth puts it in [1.5, 1.6].
TEST(OctoMapMapper, SurfaceDepthMarksTheVoxelBehindAFaceOnTheGrid)
{
    const Eigen::Vector3d origin(3.05, 0.05, 0.05), hit(1.6, 0.05, 0.05);
    OctoMapMapper exact;
    exact.insert({hit}, origin);
    ASSERT_GT(static_cast<double>(static_cast<float>(1.6)), 1.6);
    EXPECT_EQ(cellAt(exact.tree(), Eigen::Vector3d(1.65, 0.05, 0.05)), Cell::Occupied);
    EXPECT_EQ(cellAt(exact.tree(), Eigen::Vector3d(1.55, 0.05, 0.05)), Cell::Unknown);

    OctoMapMapperSettings s;
    s.surfaceDepth = 0.001;
    OctoMapMapper behind(s);
    behind.insert({hit}, origin);
    EXPECT_EQ(cellAt(behind.tree(), Eigen::Vector3d(1.55, 0.05, 0.05)), Cell::Occupied);
    EXPECT_EQ(cellAt(behind.tree(), Eigen::Vector3d(1.65, 0.05, 0.05)), Cell::Free);
}

TEST(OctoMapMapper, RejectsBadSettings)
{
    OctoMapMapperSettings s;
    s.resolution = 0.0;
    EXPECT_THROW(OctoMapMapper{s}, std::invalid_argument);
    s = OctoMapMapperSettings();
    s.probHit = 0.4;
    EXPECT_THROW(OctoMapMapper{s}, std::invalid_argument);
    s = OctoMapMapperSettings();
    s.probMiss = 0.6;
    EXPECT_THROW(OctoMapMapper{s}, std::invalid_argument);
    s = OctoMapMapperSettings();
    s.clampingMax = 0.4;
    EXPECT_THROW(OctoMapMapper{s}, std::invalid_argument);
    for (const double depth : {-0.001, std::nan(""), std::numeric_limits<double>::infinity()})
    {
        s = OctoMapMapperSettings();
        s.surfaceDepth = depth;
        EXPECT_THROW(OctoMapMapper{s}, std::invalid_argument) << depth;
    }
    OctoMapMapper mapper;
    EXPECT_THROW(mapper.insert({}, Eigen::Vector3d(std::nan(""), 0, 0)), std::invalid_argument);
}

} // namespace
