#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace octomap
{
class OcTree;
}

namespace ompl_mav
{

/** An axis-aligned box obstacle, corners in metres (world frame). */
struct Box
{
    Eigen::Vector3d min;
    Eigen::Vector3d max;

    /** Euclidean distance (m) from p to the box; 0 when p is inside or on it. */
    double distance(const Eigen::Vector3d& p) const;
};

/** A vertical cylinder obstacle (a pillar): axis at `centre` (x, y in m), radius (m), from zMin to zMax (m).
 */
struct Cylinder
{
    Eigen::Vector2d centre;
    double radius;
    double zMin;
    double zMax;

    /** Euclidean distance (m) from p to the solid cylinder; 0 when p is inside or on it. */
    double distance(const Eigen::Vector3d& p) const;
};

/**
 * The floor plan of an indoor world (office, storeys), for reference checks and pictures; empty for the
 * outdoor worlds. Boxes in metres, world frame. The walls, slabs and furniture themselves are in
 * World::boxes.
 */
struct IndoorLayout
{
    /** A door: the opening's box in its wall (spanning the wall's thickness, from the floor to the door's
     *  top) and whether it is open (no wall there) or closed (the wall continues through the box). */
    struct Door
    {
        Box opening;
        bool open;
        /** Index into `rooms` of the room it leads into (from a corridor). */
        std::size_t room;
    };

    /** Free interior of each room: between its walls, its floor and its ceiling. */
    std::vector<Box> rooms;
    /** Storey (0 = ground) of each room. */
    std::vector<int> roomStoreys;
    std::vector<Door> doors;
    /** Free interior of each corridor (one box per corridor and storey). */
    std::vector<Box> corridors;
    /** Vertical openings through the slabs (stair shaft or atrium), from the lowest free level to the top. */
    std::vector<Box> shafts;
    /** Rooms of the start and the goal. */
    std::size_t startRoom{0};
    std::size_t goalRoom{0};
};

/**
 * A planning world: the state-space bounds, the benchmark's start and goal, the true obstacle shapes
 * (for exact reference checks and for ray casting) and the OctoMap voxelisation of those shapes that
 * the planners see. All in metres, world frame, z up.
 */
struct World
{
    std::string name;
    Eigen::Vector3d lower{Eigen::Vector3d::Zero()};
    Eigen::Vector3d upper{Eigen::Vector3d::Zero()};
    Eigen::Vector3d start{Eigen::Vector3d::Zero()};
    Eigen::Vector3d goal{Eigen::Vector3d::Zero()};
    std::vector<Box> boxes;
    std::vector<Cylinder> cylinders;
    /** Floor plan of an indoor world; empty otherwise. */
    IndoorLayout layout;
    /** Occupied voxels: every voxel whose box overlaps an obstacle's interior (a conservative cover). */
    std::shared_ptr<octomap::OcTree> tree;

    /** Exact distance (m) from p to the nearest true obstacle shape; +inf when there is none. */
    double distanceToObstacles(const Eigen::Vector3d& p) const;
    /** Whether a sphere of `radius` (m) at p touches a true obstacle shape. */
    bool sphereCollides(const Eigen::Vector3d& p, double radius) const;
};

} // namespace ompl_mav
