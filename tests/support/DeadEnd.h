#pragma once
// A 16 x 10 x 3 m floor: a corridor (y in [4, 6]) from the start (1, 5, 1.2) at its west end, closed at its
// east end (x = 12); the goal (14, 5, 1.2) lies behind that wall. The way round: through a door (x in
// [3, 4]) in the corridor's north wall into a hall (y > 6.2) that leads east past the wall's end. The shapes
// only (no OcTree), for the route and flight tests.

#include <ompl_mav/environment/World.h>

#include <Eigen/Core>

namespace ompl_mav::test
{

inline World deadEndShapes()
{
    const auto wall = [](double x0, double y0, double x1, double y1) {
        return Box{Eigen::Vector3d(x0, y0, 0.0), Eigen::Vector3d(x1, y1, 3.0)};
    };
    World w;
    w.name = "dead-end";
    w.lower = Eigen::Vector3d(0, 0, 0);
    w.upper = Eigen::Vector3d(16, 10, 3);
    w.start = Eigen::Vector3d(1, 5, 1.2);
    w.goal = Eigen::Vector3d(14, 5, 1.2);
    w.boxes.push_back(wall(0, 3.8, 12, 4));      // the corridor's south wall
    w.boxes.push_back(wall(0, 6, 3, 6.2));       // north wall, west of the door
    w.boxes.push_back(wall(4, 6, 12.2, 6.2));    // north wall, east of the door
    w.boxes.push_back(wall(12, 3.8, 12.2, 6.2)); // the dead end
    w.boxes.push_back(wall(12, 0, 12.2, 3.8));   // the south side is closed too
    return w;
}

} // namespace ompl_mav::test
