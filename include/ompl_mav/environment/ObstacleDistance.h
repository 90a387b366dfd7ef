#pragma once

#include <Eigen/Core>

#include <cstddef>

namespace ompl_mav
{

/** One obstacle near a query point: its distance (m) and the closest point on it (world frame, m). */
struct ObstacleProximity
{
    double distance;
    Eigen::Vector3d closestPoint;
};

/**
 * Anything that answers distance queries to obstacles, in metres: the InstanceMap R-tree, a distance
 * field, a brute-force reference in tests. The validity checker's clearance, ParallelPlan's safety check
 * and the iLQR obstacle cost consume this interface, so they never depend on how distances are stored.
 * Implementations must be safe to query from many threads at once.
 */
class ObstacleDistance
{
public:
    virtual ~ObstacleDistance() = default;

    /** Euclidean distance (m) from p to the nearest obstacle; 0 inside one; +inf when none is known. */
    virtual double distance(const Eigen::Vector3d& p) const = 0;

    /** Up to k nearest obstacles, nearest first, written to out[0..k); returns how many were written. */
    virtual std::size_t nearest(const Eigen::Vector3d& p, std::size_t k, ObstacleProximity* out) const = 0;
};

} // namespace ompl_mav
