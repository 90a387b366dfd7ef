#pragma once

#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/environment/ObstacleDistance.h>

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

namespace octomap
{
class OcTree;
}

namespace ompl_mav
{

/**
 * Obstacle distances (metres) from an OcTree, answered by a lazily filled grid of small InstanceMaps
 * (BoxMode::Merged): the first query in a cubic cell of `cellSize` m builds that cell's map, a ball around
 * the cell's centre that holds every occupied voxel within `reach` (m) of any point of the cell; later
 * queries in the cell use it. So only the cells that are queried are built, instead of one map over a whole
 * region (half a million voxels and 0.5 s on a paper-boxes path) or a corridor of balls along a whole path.
 * ILQRSmoother uses it as its default obstacle distance, reset in every smooth() call.
 *
 * Voxels are taken by their centres, so answers are exact where the true distance is at most reach minus
 * a voxel's half diagonal (callers add the tree's resolution to the reach they need). Farther obstacles
 * may be missing from a cell's map, so distance() returns min(distance to the cell's voxels, reach): never
 * more than reach, never less than min(true distance, reach), and a lower bound of the true distance
 * wherever that is at least reach (which keeps sphere tracing on it conservative). nearest() lists only
 * the obstacles within reach, or, when there are none, a single
 * entry at distance `reach` (a lower bound on the nearest obstacle's distance; its closest point is a
 * point at that distance). Merged boxes give the same exact distance() as one box per voxel, but nearest()
 * counts merged boxes rather than voxels.
 *
 * Thread-safe: a mutex guards the cell table. reset() must not run while another thread is querying.
 */
class TiledInstanceMap : public ObstacleDistance
{
public:
    /** Edge (m) of the grid's cubic cells. */
    static constexpr double cellSize = 1.0;

    TiledInstanceMap() = default;
    /** The same as reset(tree, reach) on an empty map. */
    TiledInstanceMap(std::shared_ptr<const octomap::OcTree> tree, double reach);
    ~TiledInstanceMap() override;
    TiledInstanceMap(const TiledInstanceMap&) = delete;
    TiledInstanceMap& operator=(const TiledInstanceMap&) = delete;

    /** Forgets every cell (the tree may have changed) and sets the tree and the reach (m, >= 0) for new
     *  ones. The cells' maps are kept for reuse. */
    void reset(std::shared_ptr<const octomap::OcTree> tree, double reach);

    /** min(distance (m) to the nearest occupied voxel, reach); 0 inside one (and for a non-finite p). */
    double distance(const Eigen::Vector3d& p) const override;
    /** The nearest obstacles (merged boxes) within reach, nearest first, or one entry at distance reach
     *  when there are none (k > 0). */
    std::size_t nearest(const Eigen::Vector3d& p, std::size_t k, ObstacleProximity* out) const override;

    double reach() const { return reach_; }
    /** Boxes in the cells built since the last reset(). */
    std::size_t boxes() const;
    /** Cells built since the last reset(). */
    std::size_t cells() const;

private:
    using Key = std::array<long, 3>;
    struct KeyHash
    {
        std::size_t operator()(const Key& k) const;
    };
    /** The map of the cell that holds p, built on the first query in it. */
    const InstanceMap& map(const Eigen::Vector3d& p) const;

    std::shared_ptr<const octomap::OcTree> tree_;
    double reach_{0.0};
    mutable std::mutex mutex_;
    mutable std::unordered_map<Key, std::unique_ptr<InstanceMap>, KeyHash> cells_;
    mutable std::vector<std::unique_ptr<InstanceMap>> pool_;
    mutable const InstanceMap* last_{nullptr};
    mutable Key lastKey_{};
    mutable std::size_t boxes_{0};
};

} // namespace ompl_mav
