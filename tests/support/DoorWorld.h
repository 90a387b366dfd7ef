#pragma once
// A wall across a 10 x 6 x 2 m space at x = 4.9..5.1 m with one door of width `door` (m) centred on y = 0,
// voxelised at 0.05 m (the wall and the door's jambs lie on the voxel grid), and the brute-force clearance
// of a path in it: the clearance objective's and the centring's tests.

#include "States.h"

#include <ompl_mav/environment/WorldGenerators.h>

#include <ompl/geometric/PathGeometric.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ompl_mav::test
{

inline World doorWorld(double door, const Eigen::Vector3d& start, const Eigen::Vector3d& goal)
{
    World w;
    w.name = "door";
    w.lower = Eigen::Vector3d(0.0, -3.0, 0.0);
    w.upper = Eigen::Vector3d(10.0, 3.0, 2.0);
    w.start = start;
    w.goal = goal;
    w.boxes.push_back({Eigen::Vector3d(4.9, -3.0, 0.0), Eigen::Vector3d(5.1, -0.5 * door, 2.0)});
    w.boxes.push_back({Eigen::Vector3d(4.9, 0.5 * door, 0.0), Eigen::Vector3d(5.1, 3.0, 2.0)});
    w.tree = voxelise(w, 0.05);
    return w;
}

/** Minimum clearance (m) of a sphere of `radius` along `path`, from 1 cm samples against the world's true
 *  shapes. */
inline double bruteClearance(const World& w, const ompl::geometric::PathGeometric& path, double radius)
{
    double c = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i)
    {
        const Eigen::Vector3d a = positionOf(path.getState(i)), b = positionOf(path.getState(i + 1));
        const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
        for (int k = 0; k <= n; ++k)
            c = std::min(c, w.distanceToObstacles(a + (b - a) * k / n) - radius);
    }
    return c;
}

} // namespace ompl_mav::test
