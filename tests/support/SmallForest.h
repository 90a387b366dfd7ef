#pragma once
// A 12 x 6 x 3 m world with three pillars (radius 0.3 m) between start (1, 0, 1) and goal (11, 0, 1): the
// shapes only (no OcTree), for the flight and picture tests.

#include <ompl_mav/environment/World.h>

#include <Eigen/Core>

namespace ompl_mav::test
{

inline World smallForestShapes()
{
    World w;
    w.name = "small";
    w.lower = Eigen::Vector3d(0.0, -3.0, 0.0);
    w.upper = Eigen::Vector3d(12.0, 3.0, 3.0);
    w.start = Eigen::Vector3d(1.0, 0.0, 1.0);
    w.goal = Eigen::Vector3d(11.0, 0.0, 1.0);
    w.cylinders.push_back({Eigen::Vector2d(4.0, 0.0), 0.3, 0.0, 3.0});
    w.cylinders.push_back({Eigen::Vector2d(6.5, 1.0), 0.3, 0.0, 3.0});
    w.cylinders.push_back({Eigen::Vector2d(8.5, -0.8), 0.3, 0.0, 3.0});
    return w;
}

} // namespace ompl_mav::test
