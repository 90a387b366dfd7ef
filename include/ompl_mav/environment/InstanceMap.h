#pragma once

#include <ompl_mav/environment/ObstacleDistance.h>

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

namespace octomap
{
class OcTree;
}

namespace ompl_mav
{

/**
 * The paper's "instance map": the occupied voxels of an OcTree around the vehicle, bulk-loaded into a
 * Boost.Geometry R-tree of axis-aligned boxes, answering exact Euclidean distance queries (metres) fast
 * enough for a planner's clearance checks and the smoother's obstacle cost.
 *
 * Contents: every occupied voxel, at the tree's resolution, whose centre lies within `range` (Euclidean,
 * m) of the update's `centre`, stored as boxes whose union is exactly that set of voxels. With
 * BoxMode::Voxels (the default) every box is one voxel, so `nearest(p, k)` returns the k nearest voxels,
 * as the paper's point R-tree would (the smoother's obstacle term sums over them). With BoxMode::Merged
 * the voxels are merged into disjoint boxes (runs along x, grown into rectangles along y and blocks along
 * z): 10-50x fewer boxes, so a several times faster rebuild and query, the same exact distance(), but
 * `nearest(p, k)` then returns the k nearest merged boxes.
 * update() walks only the OcTree branches that overlap the range ball and whose inner-node occupancy
 * (the maximum of their children's, as OctoMap maintains it) is occupied, so it never visits the free space
 * the sensor carves. A tree filled with lazy updates must have had updateInnerOccupancy() called first.
 *
 * distance(p) is the exact distance from p to the nearest occupied voxel (0 on or inside one), not to a
 * box corner or centre; +inf when the map holds no voxel (never updated, or nothing occupied in range).
 *
 * Double buffering: update() builds a new R-tree (the back buffer) while readers keep querying the
 * published one (the front); the new map is published with one atomic shared_ptr store, so a reader sees
 * either the whole previous map or the whole new one, never a half-built one. A reader that loaded the
 * front keeps it alive until it is done. Queries are safe from any number of threads, also while update()
 * runs; concurrent update() calls are serialised.
 */
class InstanceMap : public ObstacleDistance
{
public:
    /** One published map: its R-tree and the region it covers. Immutable once published. */
    class Snapshot;

    /** How the voxels in range become R-tree boxes (both cover exactly the same voxels). */
    enum class BoxMode
    {
        Merged, ///< disjoint boxes, each a block of voxels (fewer boxes: faster build and query)
        Voxels  ///< one box per voxel
    };

    explicit InstanceMap(BoxMode mode = BoxMode::Voxels);
    ~InstanceMap() override;
    InstanceMap(const InstanceMap&) = delete;
    InstanceMap& operator=(const InstanceMap&) = delete;

    /**
     * Rebuilds the map from the occupied voxels of `tree` within `range` (m, > 0) of `centre` (m, world
     * frame) and publishes it. Returns the number of boxes in the new map. Throws
     * std::invalid_argument on a non-positive or non-finite range or a non-finite centre.
     */
    std::size_t update(const octomap::OcTree& tree, const Eigen::Vector3d& centre, double range = 4.0);

    /** Exact Euclidean distance (m) from p to the nearest occupied voxel; 0 inside one; +inf when empty. */
    double distance(const Eigen::Vector3d& p) const override;

    /** The min(k, size()) nearest boxes (voxels with BoxMode::Voxels), nearest first, with their
     *  distances (m) and the closest point on each box; returns how many were written to out. */
    std::size_t nearest(const Eigen::Vector3d& p, std::size_t k, ObstacleProximity* out) const override;

    /** Convenience form of nearest() returning a vector (allocates). */
    std::vector<ObstacleProximity> nearest(const Eigen::Vector3d& p, std::size_t k) const;

    /** Number of boxes in the published map. */
    std::size_t size() const;
    /** Number of voxels the published map's boxes cover (= size() with BoxMode::Voxels). */
    std::size_t voxelCount() const;
    BoxMode boxMode() const { return mode_; }
    /** Centre (m) and range (m) of the published map's last update; range is 0 before the first. */
    Eigen::Vector3d centre() const;
    double range() const;
    /** Edge length (m) of the published map's voxels; 0 before the first update. */
    double resolution() const;
    /** The boxes of the published map as (min corner, max corner) pairs, in no particular order. */
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes() const;

    /** The published map, for callers that want many queries against one consistent map. */
    std::shared_ptr<const Snapshot> snapshot() const;

    /** Distance query on a snapshot taken with snapshot(); +inf for a null or empty snapshot. */
    static double distance(const Snapshot* map, const Eigen::Vector3d& p);

private:
    /** The back buffer's staging storage, reused from one update to the next. */
    struct Builder;

    BoxMode mode_;
    std::shared_ptr<const Snapshot> front_;
    std::mutex updateMutex_;
    std::unique_ptr<Builder> builder_;
};

} // namespace ompl_mav
