#pragma once

#include <Eigen/Core>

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

/** A vertical cylinder obstacle (a pillar): axis at `centre` (x, y in m), radius (m), from zMin to zMax (m). */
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
    /** Occupied voxels: every voxel whose box overlaps an obstacle's interior (a conservative cover). */
    std::shared_ptr<octomap::OcTree> tree;

    /** Exact distance (m) from p to the nearest true obstacle shape; +inf when there is none. */
    double distanceToObstacles(const Eigen::Vector3d& p) const;
    /** Whether a sphere of `radius` (m) at p touches a true obstacle shape. */
    bool sphereCollides(const Eigen::Vector3d& p, double radius) const;
};

}  // namespace ompl_mav
