#pragma once

#include <ompl_mav/environment/DepthCamera.h>
#include <ompl_mav/environment/ObstacleDistance.h>

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <memory>

namespace octomap
{
class OcTree;
}

namespace ompl_mav
{

/** Settings of an ObservationHistory (lengths in m). */
struct ObservationSettings
{
    /** How many of the latest depth scans count (1 to ObservationHistory::kCapacity). */
    unsigned scans{18};
    /** Whether "seen" also requires the camera's vertical field of view. Off, a point above or below the
     *  camera's view counts as seen, and flights collide with the unseen parts of pillars above or below
     *  where they were seen; the Replanner then also lets the vehicle climb and descend straight up or
     *  down into unknown space (no columnKnown check). */
    bool vertical{true};
    /** gapObserved() applies to a point whose sphere comes within `gap` of the map: the points of the
     *  sphere towards the nearest mapped voxel (and 45 deg either side, horizontally) must each have been
     *  observed. The centre alone being seen does not show that the obstacle ends where the map does:
     *  flights passed pillars on sides the camera never faced (the map held only the far face, 0.2-0.4 m
     *  away) and collided. 0 turns the gap check off. */
    double gap{0.3};
};

/**
 * What the depth camera has seen: the poses (m, rad) of the latest depth scans, and whether a point lay in
 * one of their fields of view with nothing occupied in between on the current map (sphere tracing with
 * the map's exact distance). The camera looks level along the yaw (x forward); its fields of view and
 * depth range are a DepthCameraSettings'. Planning treats unknown space as free; this model is what lets
 * the vehicle refuse to fly into space its camera has not observed.
 */
class ObservationHistory
{
public:
    static constexpr std::size_t kCapacity = 64;

    /** Throws std::invalid_argument naming a bad camera field or setting, or a null map. */
    ObservationHistory(const DepthCameraSettings& camera, const ObservationSettings& settings,
                       std::shared_ptr<const ObstacleDistance> map);

    /** A scan taken from `origin` with the camera along `yaw`; ignored when not finite. */
    void add(const Eigen::Vector3d& origin, double yaw);
    /** Scans that count (at most settings().scans). */
    std::size_t size() const { return count_; }

    /** Whether one of the counted scans saw p: in its field of view, nothing occupied in between. */
    bool observed(const Eigen::Vector3d& p) const;
    /** Whether the gap between the sphere of `radius` (m) at p and the map is observed (see
     *  ObservationSettings::gap); when not, `where` is set to the first unobserved point. */
    bool gapObserved(const Eigen::Vector3d& p, double radius, Eigen::Vector3d& where) const;

    /** The OcTree the scans are inserted into (null: none yet); it must outlive the next query. Its free
     *  voxels are where the camera's rays have passed, at any time of the flight. */
    void setTree(const octomap::OcTree* tree) { tree_ = tree; }
    /** Whether a free voxel of that tree covers p (false without a tree, for unknown or occupied space). */
    bool knownFree(const Eigen::Vector3d& p) const;
    /** A climb or descent within the vehicle's own column, where the level camera never looks: whether the
     *  space the sphere of `radius` (m) sweeps ahead of it from `from` to `to` (m) is known: the points
     *  `radius` beyond the centre in the vertical direction of travel, from `from`'s to `to`'s, every half
     *  voxel, each in a free voxel of the tree or observed by a counted scan. Without a tree, only the
     *  scans count. A rise or fall of at most radius * tan(verticalFov / 2) (0.17 m for 0.3 m and 58 deg)
     *  is known: the camera's wedge covers that much at a radius. */
    bool columnKnown(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double radius) const;

    const ObservationSettings& settings() const { return settings_; }
    const DepthCameraSettings& camera() const { return camera_; }

private:
    struct ScanPose
    {
        Eigen::Vector3d origin{Eigen::Vector3d::Zero()};
        double yaw{0.0};
    };
    /** Whether the scan at `pose` saw p. */
    bool seenFrom(const ScanPose& pose, const Eigen::Vector3d& p) const;

    DepthCameraSettings camera_;
    ObservationSettings settings_;
    std::shared_ptr<const ObstacleDistance> map_;
    const octomap::OcTree* tree_{nullptr};
    double tanHalfHorizontal_{0.0};
    double tanHalfVertical_{0.0};
    std::array<ScanPose, kCapacity> scans_{};
    std::size_t next_{0};
    std::size_t count_{0};
};

} // namespace ompl_mav
