#pragma once

#include <ompl_mav/environment/DepthCamera.h>

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <vector>

namespace octomap
{
class OcTree;
class Pointcloud;
} // namespace octomap

namespace ompl_mav
{

/** Sensor-model and map settings of OctoMapMapper; defaults are those of octomap_server. */
struct OctoMapMapperSettings
{
    /** Voxel edge length (m). */
    double resolution{0.1};
    /** Occupancy probability applied to an end point's voxel (> 0.5) and to the voxels a ray crosses (< 0.5).
     */
    double probHit{0.7};
    double probMiss{0.4};
    /** Occupancy probabilities are clamped to [clampingMin, clampingMax]; a voxel is occupied above
     *  occupancyThreshold. */
    double clampingMin{0.12};
    double clampingMax{0.97};
    double occupancyThreshold{0.5};
    /** Rays are truncated at this length (m): end points beyond it only carve free space. <= 0: no limit. */
    double maxRange{-1.0};
    /** Passed to OcTree::insertPointCloud: quantise end points to voxel centres before ray casting. */
    bool discretize{false};
    /** End points are moved this far (m, >= 0, finite) further along their rays before insertion. A simulated
     *  camera's exact hit on a surface that lies on a voxel face (architecture drawn on the voxel grid) then
     *  marks the voxel of the solid behind the face, not the free one in front of it: in single precision
     *  such hits fall on either side, and a 0.8 m door mapped at 0.1 m looked 0.6-0.8 m wide. 0 for a real
     *  sensor's data, whose noise dwarfs it. */
    double surfaceDepth{0.0};
};

/**
 * Incremental mapping as the paper's OctoMap server does it: each depth scan is inserted into an
 * octomap::OcTree with insertPointCloud from its sensor origin, so the end points' voxels become more
 * occupied and every voxel a ray crosses becomes more free. The tree is what the validity checker and
 * the InstanceMap read. Not thread-safe: insert() modifies the tree; readers on other threads should
 * query an InstanceMap built from it instead.
 */
class OctoMapMapper
{
public:
    /** Throws std::invalid_argument naming a bad setting (resolution <= 0, probHit <= 0.5 or >= 1,
     *  probMiss >= 0.5 or <= 0, clamping not 0 < min <= threshold <= max < 1, surfaceDepth < 0). */
    explicit OctoMapMapper(const OctoMapMapperSettings& settings = OctoMapMapperSettings());
    ~OctoMapMapper();

    /** Inserts one scan (world-frame points, m, and their sensor origin). */
    void insert(const DepthScan& scan);
    void insert(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin);

    const octomap::OcTree& tree() const { return *tree_; }
    octomap::OcTree& tree() { return *tree_; }
    std::shared_ptr<octomap::OcTree> treePtr() const { return tree_; }
    const OctoMapMapperSettings& settings() const { return settings_; }
    /** Number of scans inserted so far. */
    std::size_t scans() const { return scans_; }

private:
    OctoMapMapperSettings settings_;
    std::shared_ptr<octomap::OcTree> tree_;
    std::unique_ptr<octomap::Pointcloud> cloud_;
    std::size_t scans_{0};
};

} // namespace ompl_mav
