#pragma once

#include <ompl_mav/environment/ObstacleDistance.h>

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace ompl_mav
{

/** Settings of a HorizonTargetSearch (m). */
struct HorizonTargetSettings
{
    /** The planning horizon: a goal farther away is replaced by a free point around the horizon point
     *  towards it. */
    double horizon{6.0};
    /** A candidate's score is its clearance (capped at 1 m) minus levelWeight times its height above or
     *  below its horizon point (the camera sees only +-29 deg vertically, so climbing flies into unseen
     *  space). */
    double levelWeight{1.0};
};

/**
 * The planning target of one Gen cycle (the authors' rule for the paper's eq. (3)): the goal when it is
 * within the horizon; otherwise the best free point on rings around the horizon point towards it. The
 * candidates come in tiers searched in order: the horizon point at 1, 0.8, 0.6 and 0.4 of the horizon
 * along the direction (the horizon shrinks when a whole disc is blocked) and, around each, rings of radius
 * 0, 0.4, 0.8, 1.2, 1.6, 2.0, 2.5 and 3.0 m (16 points each) in the plane normal to it, nearest ring
 * first. The first tier with an admissible candidate gives its best-scoring one. A candidate is admissible
 * when it is inside the bounds shrunk by the free radius, its clearance (map distance minus the free
 * radius) exceeds the required clearance, and it is no steeper from the start than maxSlope (0: no limit).
 *
 * find() searches along the straight line to the goal; search() takes the direction, the seam where a
 * global route gives its own (its direction at the horizon) and ranks tiers by its own length.
 */
class HorizonTargetSearch
{
public:
    struct Target
    {
        Eigen::Vector3d point{Eigen::Vector3d::Zero()};
        bool isGoal{false}; ///< the goal was within the horizon
        bool found{true};   ///< false: no admissible candidate, `point` is the horizon point itself
    };
    struct Candidate
    {
        int tier{0}; ///< search order: shrink index * rings + ring index
        Eigen::Vector3d centre{Eigen::Vector3d::Zero()};
        Eigen::Vector3d point{Eigen::Vector3d::Zero()};
    };

    /** `lower`/`upper`: the map's bounds (m); `freeRadius`: robot radius plus planning margin (m);
     *  `requiredClearance` (m, beyond freeRadius); `maxSlope`: |dz| / |dxy| (0: none). Throws
     *  std::invalid_argument naming a bad setting or a null map. */
    HorizonTargetSearch(const HorizonTargetSettings& settings, const Eigen::Vector3d& lower,
                        const Eigen::Vector3d& upper, double freeRadius, double requiredClearance,
                        double maxSlope, std::shared_ptr<const ObstacleDistance> map);

    /** The goal if within the horizon of `start`, else search(start, direction to the goal). */
    Target find(const Eigen::Vector3d& start, const Eigen::Vector3d& goal) const;
    /** The best admissible candidate around the horizon points along the unit `direction` from start. */
    Target search(const Eigen::Vector3d& start, const Eigen::Vector3d& direction) const;
    /** The same with the horizon point `distance` (m) from start instead of the horizon (a route's). */
    Target search(const Eigen::Vector3d& start, const Eigen::Vector3d& direction, double distance) const;

    /** Every candidate of search(start, direction), in search order (for tests and pictures). */
    std::vector<Candidate> candidates(const Eigen::Vector3d& start, const Eigen::Vector3d& direction) const;
    /** The candidate's score, -inf when it is not admissible. */
    double score(const Eigen::Vector3d& start, const Candidate& candidate) const;

    const HorizonTargetSettings& settings() const { return settings_; }

private:
    /** The two unit vectors spanning the plane normal to `direction`. */
    static void ringAxes(const Eigen::Vector3d& direction, Eigen::Vector3d& u, Eigen::Vector3d& w);

    HorizonTargetSettings settings_;
    Eigen::Vector3d lo_;
    Eigen::Vector3d hi_;
    double freeRadius_;
    double requiredClearance_;
    double maxSlope_;
    std::shared_ptr<const ObstacleDistance> map_;
};

} // namespace ompl_mav
