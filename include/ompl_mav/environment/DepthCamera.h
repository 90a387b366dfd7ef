#pragma once

#include <ompl_mav/environment/World.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/util/RandomNumbers.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace octomap
{
class OcTree;
}

namespace ompl_mav
{

/** Parameters of the simulated depth camera; defaults are those of the paper's Intel RealSense D435. */
struct DepthCameraSettings
{
    /** Full horizontal and vertical field of view (rad). */
    double horizontalFov{85.2 * kPi / 180.0};
    double verticalFov{58.0 * kPi / 180.0};
    /** Image size in pixels (rays): columns and rows. */
    unsigned width{212};
    unsigned height{120};
    /** Valid depth interval (m), measured along the optical axis as a depth image does; readings outside
     *  it are dropped. */
    double minRange{0.2};
    double maxRange{4.5};
    /** Standard deviation (m) of zero-mean Gaussian noise added to each depth reading; 0 disables it. */
    double noiseStdDev{0.0};
};

/** One depth image back-projected into the world frame: the sensor origin and the measured points (m). */
struct DepthScan
{
    Eigen::Vector3d origin{Eigen::Vector3d::Zero()};
    std::vector<Eigen::Vector3d> points;
};

/**
 * A simulated depth camera: a pinhole camera casting one ray per pixel against the true obstacle shapes
 * of a World (exact ray-box and ray-cylinder intersection) or against an OcTree (octomap castRay, then the
 * exact entry point into the hit voxel), returning the hits as a world-frame point cloud. It stands in for
 * the paper's D435 feeding the OctoMap server.
 *
 * Camera frame: x forward along the optical axis, y left, z up; `pose` maps camera coordinates to the
 * world (its translation is the sensor origin). Pixel (column i, row j) looks along
 * (1, tan(hfov/2)(1 - 2(i + 0.5)/width), tan(vfov/2)(1 - 2(j + 0.5)/height)), row 0 at the top.
 * A reading is the depth along x of the first surface the ray meets, plus optional Gaussian noise (drawn
 * from the camera's own seedable ompl::RNG); readings outside [minRange, maxRange] are dropped, as are
 * rays that hit nothing. Not thread-safe (the RNG): use one camera per thread.
 */
class DepthCamera
{
public:
    /** Throws std::invalid_argument naming the bad setting (non-positive size, FoV outside (0, pi),
     *  ranges not 0 <= minRange < maxRange, negative noise). */
    explicit DepthCamera(const DepthCameraSettings& settings = DepthCameraSettings());
    DepthCamera(const DepthCameraSettings& settings, std::uint_fast32_t seed);

    /** Casts every ray against the world's boxes and cylinders; overwrites `out` (reusing its storage). */
    void scan(const World& world, const Eigen::Isometry3d& pose, DepthScan& out);
    DepthScan scan(const World& world, const Eigen::Isometry3d& pose);

    /** Casts every ray through the OcTree's occupied voxels (unknown space is transparent). */
    void scan(const octomap::OcTree& tree, const Eigen::Isometry3d& pose, DepthScan& out);
    DepthScan scan(const octomap::OcTree& tree, const Eigen::Isometry3d& pose);

    /** Unit ray directions in the camera frame, row-major (index j * width + i). */
    const std::vector<Eigen::Vector3d>& rayDirections() const { return rays_; }
    const DepthCameraSettings& settings() const { return settings_; }

    /** Camera pose at `position` (m) looking along yaw (rad, about world z from +x) and pitch (rad,
     *  positive looks down), with no roll. */
    static Eigen::Isometry3d pose(const Eigen::Vector3d& position, double yaw, double pitch = 0.0);

private:
    void init();
    /** Adds the reading of ray `k` hitting at ray parameter t (m along the unit world-frame ray). */
    void emit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dirWorld, std::size_t k, double t,
              DepthScan& out);
    /** Longest ray length (m) that can still give a valid reading for ray k. */
    double maxLength(std::size_t k) const;

    DepthCameraSettings settings_;
    std::vector<Eigen::Vector3d> rays_;
    ompl::RNG rng_;
    std::vector<std::size_t> nearBoxes_;
    std::vector<std::size_t> nearCylinders_;
};

} // namespace ompl_mav
