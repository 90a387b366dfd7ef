#pragma once
// Brute-force references shared by the tests: every occupied OcTree leaf as an exact box (corners from
// keys in double precision), and distances from points and segments to them.

#include <octomap/OcTree.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace ompl_mav::test
{

struct VoxelBox
{
    Eigen::Vector3d min, max;
};

inline std::vector<VoxelBox> occupiedBoxes(const octomap::OcTree& tree)
{
    std::vector<VoxelBox> boxes;
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    {
        if (!tree.isNodeOccupied(*it))
            continue;
        const unsigned depth = it.getDepth();
        const octomap::OcTreeKey key = it.getIndexKey();
        const double half = 0.5 * tree.getNodeSize(depth);
        Eigen::Vector3d c;
        for (int a = 0; a < 3; ++a)
            c[a] = tree.keyToCoord(key[a], depth);
        boxes.push_back({c.array() - half, c.array() + half});
    }
    return boxes;
}

inline double pointBoxDistance(const Eigen::Vector3d& p, const VoxelBox& b)
{
    return (b.min - p).cwiseMax(p - b.max).cwiseMax(0.0).norm();
}

inline double bruteDistance(const std::vector<VoxelBox>& boxes, const Eigen::Vector3d& p)
{
    double best = std::numeric_limits<double>::infinity();
    for (const auto& b : boxes)
        best = std::min(best, pointBoxDistance(p, b));
    return best;
}

// Minimum distance from segment [a, b] to the boxes: the distance to a convex box is convex along the
// segment, so a golden-section search per nearby box finds it to ~1e-12 of the segment length.
inline double bruteSegmentDistance(const std::vector<VoxelBox>& boxes, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b, double cutoff)
{
    const Eigen::Vector3d lo = a.cwiseMin(b).array() - cutoff, hi = a.cwiseMax(b).array() + cutoff;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& box : boxes)
    {
        if ((box.max.array() < lo.array()).any() || (box.min.array() > hi.array()).any())
            continue;
        const auto f = [&](double t) { return pointBoxDistance(a + t * (b - a), box); };
        double l = 0.0, r = 1.0;
        const double g = 0.5 * (std::sqrt(5.0) - 1.0);
        double x1 = r - g * (r - l), x2 = l + g * (r - l), f1 = f(x1), f2 = f(x2);
        for (int i = 0; i < 80; ++i)
        {
            if (f1 < f2)
            {
                r = x2;
                x2 = x1;
                f2 = f1;
                x1 = r - g * (r - l);
                f1 = f(x1);
            }
            else
            {
                l = x1;
                x1 = x2;
                f1 = f2;
                x2 = l + g * (r - l);
                f2 = f(x2);
            }
        }
        best = std::min({best, f1, f2, f(0.0), f(1.0)});
    }
    return best;
}

} // namespace ompl_mav::test
