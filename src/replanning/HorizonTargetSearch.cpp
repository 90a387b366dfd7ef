#include <ompl_mav/replanning/HorizonTargetSearch.h>
#include <ompl_mav/util/Arguments.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ompl_mav
{

namespace
{
constexpr std::array<double, 4> kShrinks{1.0, 0.8, 0.6, 0.4};
constexpr std::array<double, 8> kRings{0.0, 0.4, 0.8, 1.2, 1.6, 2.0, 2.5, 3.0};
constexpr int kRingPoints = 16;

int pointsOn(double ring)
{
    return ring == 0.0 ? 1 : kRingPoints;
}
} // namespace

HorizonTargetSearch::HorizonTargetSearch(const HorizonTargetSettings& settings, const Eigen::Vector3d& lower,
                                         const Eigen::Vector3d& upper, double freeRadius,
                                         double requiredClearance, double maxSlope,
                                         std::shared_ptr<const ObstacleDistance> map)
    : settings_(settings), lo_(lower.array() + freeRadius), hi_(upper.array() - freeRadius),
      freeRadius_(freeRadius), requiredClearance_(requiredClearance), maxSlope_(maxSlope),
      map_(std::move(map))
{
    if (!map_)
        throw std::invalid_argument("HorizonTargetSearch: null map");
    args::requirePositive("Replanner", "setting target.horizon", settings.horizon);
    args::requireNonNegative("Replanner", "setting target.levelWeight", settings.levelWeight);
}

void HorizonTargetSearch::ringAxes(const Eigen::Vector3d& d, Eigen::Vector3d& u, Eigen::Vector3d& w)
{
    u = d.cross(Eigen::Vector3d::UnitZ());
    if (u.norm() < 1e-6)
        u = Eigen::Vector3d::UnitX();
    u.normalize();
    w = d.cross(u).normalized();
}

HorizonTargetSearch::Target HorizonTargetSearch::find(const Eigen::Vector3d& start,
                                                      const Eigen::Vector3d& goal) const
{
    const Eigen::Vector3d toGoal = goal - start;
    if (toGoal.norm() <= settings_.horizon)
        return {goal, true, true};
    return search(start, toGoal.normalized());
}

double HorizonTargetSearch::score(const Eigen::Vector3d& start, const Candidate& c) const
{
    const Eigen::Vector3d& p = c.point;
    constexpr double excluded = -std::numeric_limits<double>::infinity();
    if ((p.array() < lo_.array()).any() || (p.array() > hi_.array()).any())
        return excluded;
    // (a target steeper than the planned motions may climb is out of direct reach)
    if (maxSlope_ > 0.0 && std::abs(p.z() - start.z()) > maxSlope_ * (p - start).head<2>().norm())
        return excluded;
    const double clearance = map_->distance(p) - freeRadius_;
    if (!(clearance > requiredClearance_))
        return excluded;
    // Freest, capped at 1 m so that open space ties, and level with the horizon point.
    return std::min(clearance, 1.0) - settings_.levelWeight * std::abs(p.z() - c.centre.z());
}

HorizonTargetSearch::Target HorizonTargetSearch::search(const Eigen::Vector3d& start,
                                                        const Eigen::Vector3d& d) const
{
    return search(start, d, settings_.horizon);
}

HorizonTargetSearch::Target HorizonTargetSearch::search(const Eigen::Vector3d& start,
                                                        const Eigen::Vector3d& d, double distance) const
{
    Eigen::Vector3d u, w;
    ringAxes(d, u, w);
    for (std::size_t s = 0; s < kShrinks.size(); ++s)
    {
        Candidate c;
        c.centre = start + kShrinks[s] * distance * d;
        for (std::size_t r = 0; r < kRings.size(); ++r)
        {
            c.tier = static_cast<int>(s * kRings.size() + r);
            double best = -std::numeric_limits<double>::infinity();
            Eigen::Vector3d bestPoint = c.centre;
            const int count = pointsOn(kRings[r]);
            for (int k = 0; k < count; ++k)
            {
                const double a = 2.0 * kPi * k / count;
                c.point = c.centre + kRings[r] * (std::cos(a) * u + std::sin(a) * w);
                const double value = score(start, c);
                if (value > best)
                {
                    best = value;
                    bestPoint = c.point;
                }
            }
            if (std::isfinite(best))
                return {bestPoint, false, true};
        }
    }
    return {start + distance * d, false, false};
}

std::vector<HorizonTargetSearch::Candidate> HorizonTargetSearch::candidates(const Eigen::Vector3d& start,
                                                                            const Eigen::Vector3d& d) const
{
    Eigen::Vector3d u, w;
    ringAxes(d, u, w);
    std::vector<Candidate> all;
    for (std::size_t s = 0; s < kShrinks.size(); ++s)
        for (std::size_t r = 0; r < kRings.size(); ++r)
        {
            const Eigen::Vector3d centre = start + kShrinks[s] * settings_.horizon * d;
            const int count = pointsOn(kRings[r]);
            for (int k = 0; k < count; ++k)
            {
                const double a = 2.0 * kPi * k / count;
                all.push_back({static_cast<int>(s * kRings.size() + r), centre,
                               centre + kRings[r] * (std::cos(a) * u + std::sin(a) * w)});
            }
        }
    return all;
}

} // namespace ompl_mav
