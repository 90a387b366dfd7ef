#pragma once
// An analytic ObstacleDistance for the tests: solid balls, whose exact distance and nearest point are known
// in closed form.

#include <ompl_mav/environment/ObstacleDistance.h>

#include <Eigen/Core>

#include <algorithm>
#include <limits>
#include <vector>

namespace ompl_mav::test
{

class Balls : public ObstacleDistance
{
public:
    struct Ball
    {
        Eigen::Vector3d centre;
        double radius;
    };
    explicit Balls(std::vector<Ball> balls = {}) : balls_(std::move(balls)) {}

    /** |p - c| - r of the nearest ball, 0 inside; +inf without balls. */
    double distance(const Eigen::Vector3d& p) const override
    {
        double d = std::numeric_limits<double>::infinity();
        for (const Ball& b : balls_)
            d = std::min(d, std::max(0.0, (p - b.centre).norm() - b.radius));
        return d;
    }

    /** The nearest ball's surface point (at most one result). */
    std::size_t nearest(const Eigen::Vector3d& p, std::size_t k, ObstacleProximity* out) const override
    {
        if (balls_.empty() || k == 0)
            return 0;
        const Ball* best = nullptr;
        double d = std::numeric_limits<double>::infinity();
        for (const Ball& b : balls_)
        {
            const double db = std::max(0.0, (p - b.centre).norm() - b.radius);
            if (db < d)
            {
                d = db;
                best = &b;
            }
        }
        const Eigen::Vector3d towards = p - best->centre;
        const double n = towards.norm();
        out[0].distance = d;
        out[0].closestPoint =
            n > best->radius ? Eigen::Vector3d(best->centre + best->radius * towards / n) : p;
        return 1;
    }

private:
    std::vector<Ball> balls_;
};

} // namespace ompl_mav::test
