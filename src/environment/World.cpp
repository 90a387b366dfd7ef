#include <ompl_mav/environment/World.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ompl_mav
{

double Box::distance(const Eigen::Vector3d& p) const
{
    const Eigen::Vector3d outside = (min - p).cwiseMax(p - max).cwiseMax(0.0);
    return outside.norm();
}

double Cylinder::distance(const Eigen::Vector3d& p) const
{
    const double radial = std::max(0.0, (p.head<2>() - centre).norm() - radius);
    const double vertical = std::max({0.0, zMin - p.z(), p.z() - zMax});
    return std::hypot(radial, vertical);
}

double World::distanceToObstacles(const Eigen::Vector3d& p) const
{
    double best = std::numeric_limits<double>::infinity();
    for (const Box& b : boxes)
        best = std::min(best, b.distance(p));
    for (const Cylinder& c : cylinders)
        best = std::min(best, c.distance(p));
    return best;
}

bool World::sphereCollides(const Eigen::Vector3d& p, double radius) const
{
    return distanceToObstacles(p) <= radius;
}

} // namespace ompl_mav
