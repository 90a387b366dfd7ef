#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace octomap
{
class OcTree;
}

namespace ompl_mav
{

/**
 * A dense Euclidean distance transform of an OcTree's occupied voxels over a box (the state-space
 * bounds grown by a margin), at the tree's resolution: every cell stores the distance (m) from its
 * centre to the nearest occupied voxel centre (Felzenszwalb and Huttenlocher's separable exact EDT).
 *
 * It answers one question in O(1) without allocation: a lower bound (m) on the exact distance from a
 * point to the nearest occupied voxel box, never above it. Callers decide with the bound where it is
 * conclusive and ask an exact query only near surfaces: `exactDistance` answers it from an occupancy bit
 * grid of the same cells (rows along x, 64 cells a word), scanning only the rows of a small cube around
 * the point with word-wide bit operations, about 20x faster than the OcTree's branch-and-bound search. Built
 * once per map (for a local map that changes at 6 Hz the InstanceMap R-tree is the better structure: its
 * rebuild is local and cheap).
 *
 * Why our own transform and not dynamicEDT3D: dynamicEDT3D answers the same centre-to-centre distance,
 * but its build on these worlds is slower (it propagates a wavefront through a priority queue per
 * cell, bench_collision measures both) and its queries go through a hash-keyed OcTree lookup; the
 * separable transform is three linear passes over a flat array and a query is one array read.
 */
class DistanceField
{
public:
    /** Transform of `tree`'s occupied voxels over [lower - margin, upper + margin] (m). */
    DistanceField(const octomap::OcTree& tree, const Eigen::Vector3d& lower, const Eigen::Vector3d& upper,
                  double margin = 1.0);

    /** A lower bound (m) on the distance from p to the nearest occupied voxel box; 0 inside one. From the
     *  stored centre-to-centre distance D of p's cell: the nearest box is at least D - |p - cell centre|
     *  - (half a cell diagonal) away. */
    double lowerBound(const Eigen::Vector3d& p) const
    {
        double toBoundary, offset;
        const float centre = cellAt(p, toBoundary, offset);
        if (!(toBoundary > 0.0))
            return 0.0;
        return std::max(0.0, std::min(static_cast<double>(centre) - offset - halfDiagonal_, toBoundary));
    }

    /** An upper bound (m) on that distance: the nearest site's box is no farther than its centre, which is
     *  within |p - cell centre| + D of p. +inf outside the grid. */
    double upperBound(const Eigen::Vector3d& p) const
    {
        double toBoundary, offset;
        const float centre = cellAt(p, toBoundary, offset);
        if (!(toBoundary > 0.0))
            return std::numeric_limits<double>::infinity();
        return static_cast<double>(centre) + offset + kRounding;
    }

    /**
     * The exact Euclidean distance (m) from p to the nearest occupied voxel box (0 inside one), searched
     * within `maxDistance` (m) of p: returns true and sets `distance` to it when it is <= maxDistance, and
     * to +inf when no occupied voxel lies that close. Returns false, leaving `distance` alone, when the
     * search cube is not wholly inside the grid (then nothing is known and the caller asks the OcTree).
     * The cost grows with (maxDistance / resolution)^2 rows; allocates nothing.
     */
    bool exactDistance(const Eigen::Vector3d& p, double maxDistance, double& distance) const;

    double resolution() const { return resolution_; }
    /** Cells along x, y, z. */
    const Eigen::Matrix<long, 3, 1>& dimensions() const { return dims_; }
    /** The grid's lower corner (m). */
    const Eigen::Vector3d& origin() const { return origin_; }

private:
    // The stored distance of p's cell (+inf when there is no site), p's distance (m) to the grid's
    // boundary (<= 0 outside the grid, where nothing is known) and to its cell's centre (m).
    float cellAt(const Eigen::Vector3d& p, double& toBoundary, double& offset) const
    {
        const Eigen::Vector3d g = (p - origin_) / resolution_;
        toBoundary = resolution_ * std::min(g.minCoeff(), (dims_.cast<double>() - g).minCoeff());
        offset = 0.0;
        if (!(toBoundary > 0.0)) // outside, or a non-finite p
            return 0.0f;
        const Eigen::Vector3d cell = g.array().floor();
        offset = resolution_ * (g - cell - Eigen::Vector3d::Constant(0.5)).norm();
        const auto i = static_cast<std::size_t>(cell.x()), j = static_cast<std::size_t>(cell.y()),
                   k = static_cast<std::size_t>(cell.z());
        return cells_[(k * static_cast<std::size_t>(dims_.y()) + j) * static_cast<std::size_t>(dims_.x()) +
                      i];
    }

    static constexpr double kRounding = 1e-5; // m: float storage of the distances, with room to spare

    Eigen::Vector3d origin_;
    Eigen::Matrix<long, 3, 1> dims_;
    double resolution_;
    double halfDiagonal_; // sqrt(3)/2 resolution + rounding: a voxel box's farthest point from its centre
    std::vector<float> cells_;
    long rowWords_{0};                    // 64-bit words per row of the occupancy bit grid
    std::vector<std::uint64_t> occupied_; // bit i of row (j, k): cell (i, j, k) is in an occupied voxel
};

} // namespace ompl_mav
