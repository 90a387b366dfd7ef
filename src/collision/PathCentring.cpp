#include <ompl_mav/collision/PathCentring.h>

#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ompl_mav
{
namespace
{

void setPosition(const ob::SpaceInformation& si, ob::State* state, const Eigen::Vector3d& p)
{
    if (si.getStateSpace()->getType() == ob::STATE_SPACE_SE3)
        state->as<ob::SE3StateSpace::StateType>()->setXYZ(p.x(), p.y(), p.z());
    else
    {
        double* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
        values[0] = p.x();
        values[1] = p.y();
        values[2] = p.z();
    }
}

// Arc-length intervals of `path` to work on: the stretches below the margin widened by `reach`, merged.
std::vector<std::pair<double, double>> workIntervals(const PathClearance& profile, double reach)
{
    std::vector<std::pair<double, double>> intervals;
    for (const auto& [from, to] : profile.below)
    {
        const double a = from - reach, b = to + reach;
        if (!intervals.empty() && a <= intervals.back().second)
            intervals.back().second = std::max(intervals.back().second, b);
        else
            intervals.emplace_back(a, b);
    }
    return intervals;
}

// The waypoints of one centring run: positions, and whether each may move (inside a work interval).
class Centring
{
public:
    Centring(const og::PathGeometric& path, const OctoMapValidityChecker& checker, double margin,
             const CentringSettings& settings)
        : si_(*path.getSpaceInformation()), checker_(checker), radius_(checker.robotRadius()),
          margin_(margin), settings_(settings), scratch_(si_.allocState()), other_(si_.allocState())
    {
    }
    ~Centring()
    {
        si_.freeState(scratch_);
        si_.freeState(other_);
    }
    Centring(const Centring&) = delete;
    Centring& operator=(const Centring&) = delete;

    // Copies the path's waypoints, subdividing the segments that overlap a work interval.
    void load(const og::PathGeometric& path, const std::vector<std::pair<double, double>>& intervals)
    {
        double arc = 0.0;
        const std::size_t count = path.getStateCount();
        for (std::size_t k = 0; k < count; ++k)
        {
            const Eigen::Vector3d p = checker_.position(path.getState(k));
            if (k == 0)
            {
                push(p, false);
                continue;
            }
            const Eigen::Vector3d q = points_.back();
            const double length = (p - q).norm();
            const bool work = overlaps(intervals, arc, arc + length);
            const int pieces = work ? static_cast<int>(std::ceil(length / settings_.spacing)) : 1;
            for (int i = 1; i < pieces; ++i)
                push(q + (p - q) * (static_cast<double>(i) / pieces), true);
            push(p, work && k + 1 < count);
            arc += length;
        }
    }

    // One sweep over the movable waypoints whose segments come below the target (the margin plus 2 mm, so
    // that the midpoint samples' error does not leave the path just under it); returns the smallest of
    // those segments' clearances (m) before the sweep. A waypoint whose climb fails is skipped until a
    // neighbour moves.
    double sweep()
    {
        double worst = std::numeric_limits<double>::infinity();
        for (std::size_t k = 1; k + 1 < points_.size(); ++k)
        {
            if (!movable_[k] || stuck_[k])
                continue;
            const double local = localMinimum(k, points_[k], clearances_[k]);
            worst = std::min(worst, local);
            if (local >= target() || !climb(k, local))
            {
                stuck_[k] = local < target();
                continue;
            }
            stuck_[k - 1] = stuck_[k + 1] = false;
        }
        return worst;
    }

    // The waypoints as a path of the same space (the original's states keep their other components).
    void store(og::PathGeometric& path) const
    {
        og::PathGeometric result(path.getSpaceInformation());
        for (const Eigen::Vector3d& p : points_)
        {
            si_.copyState(scratch_, path.getState(0));
            setPosition(si_, scratch_, p);
            result.append(scratch_);
        }
        path = std::move(result);
    }

private:
    static bool overlaps(const std::vector<std::pair<double, double>>& intervals, double a, double b)
    {
        return std::any_of(intervals.begin(), intervals.end(),
                           [&](const auto& i) { return a <= i.second && b >= i.first; });
    }

    void push(const Eigen::Vector3d& p, bool movable)
    {
        points_.push_back(p);
        clearances_.push_back(clearance(p));
        movable_.push_back(movable);
        stuck_.push_back(false);
    }

    double clearance(const Eigen::Vector3d& p) const { return checker_.exactCentreDistance(p) - radius_; }

    Eigen::Vector3d gradient(const Eigen::Vector3d& p) const
    {
        constexpr double h = 0.005;
        Eigen::Vector3d g;
        for (int axis = 0; axis < 3; ++axis)
        {
            const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis) * h;
            g[axis] = (clearance(p + e) - clearance(p - e)) / (2.0 * h);
        }
        return g;
    }

    // The smaller clearance along the two segments of waypoint k were it at q (with clearance cq): their
    // ends and midpoints. Along a segment of length L the clearance to one box is convex and 1-Lipschitz,
    // so the samples miss its minimum by at most L^2 / (8 d) at a distance d from the box (under 3 mm for
    // 0.1 m segments 0.4 m from an edge); centrePath judges the result with pathClearance.
    double localMinimum(std::size_t k, const Eigen::Vector3d& q, double cq) const
    {
        const double before = std::min(clearances_[k - 1], clearance(0.5 * (points_[k - 1] + q)));
        const double after = std::min(clearances_[k + 1], clearance(0.5 * (q + points_[k + 1])));
        return std::min({before, cq, after});
    }

    bool motionValid(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const
    {
        setPosition(si_, scratch_, a);
        setPosition(si_, other_, b);
        return si_.checkMotion(scratch_, other_);
    }

    double target() const { return margin_ + 0.002; }

    // Moves waypoint k (whose segments' smallest clearance is `local`) up its clearance; true when a move
    // was kept: one that raises `local`, or keeps it and raises the waypoint's own clearance.
    bool climb(std::size_t k, double local)
    {
        const Eigen::Vector3d p = points_[k];
        Eigen::Vector3d g = gradient(p);
        if (!(g.norm() > 1e-6))
            return false;
        g.normalize();
        const double c = clearances_[k];
        double step = std::min(settings_.maxStep, target() - local + 1e-3);
        for (int attempt = 0; attempt < 4; ++attempt, step *= 0.5)
        {
            const Eigen::Vector3d q = p + step * g;
            const double cq = clearance(q);
            const double localQ = localMinimum(k, q, cq);
            if (!(localQ > local || (localQ >= local && cq > c)))
                continue;
            setPosition(si_, scratch_, q);
            if (!si_.isValid(scratch_) || !motionValid(points_[k - 1], q) || !motionValid(q, points_[k + 1]))
                continue;
            points_[k] = q;
            clearances_[k] = cq;
            return true;
        }
        return false;
    }

    const ob::SpaceInformation& si_;
    const OctoMapValidityChecker& checker_;
    double radius_;
    double margin_;
    const CentringSettings& settings_;
    ob::State* scratch_;
    ob::State* other_;
    std::vector<Eigen::Vector3d> points_;
    std::vector<double> clearances_; // clearance (m) of each waypoint
    std::vector<bool> movable_;
    std::vector<bool> stuck_;
};

} // namespace

PathClearance centrePath(og::PathGeometric& path, double margin, const CentringSettings& settings)
{
    args::requirePositive("centrePath", "clearanceStep", settings.clearanceStep);
    return centrePath(path, pathClearance(path, margin, settings.clearanceStep), margin, settings);
}

PathClearance centrePath(og::PathGeometric& path, PathClearance profile, double margin,
                         const CentringSettings& settings)
{
    args::requireFinite("centrePath", "margin", margin);
    args::requirePositive("centrePath", "spacing", settings.spacing);
    args::requireNonNegative("centrePath", "reach", settings.reach);
    args::requirePositive("centrePath", "maxStep", settings.maxStep);
    const auto* checker = OctoMapValidityChecker::of(*path.getSpaceInformation());
    if (profile.safe() || checker == nullptr || !checker->isSphere() || path.getStateCount() < 2)
        return profile;

    Centring centring(path, *checker, margin, settings);
    centring.load(path, workIntervals(profile, settings.reach));
    // Sweeps while they raise the worst segment clearance by 0.1 mm or more: against a door exactly as wide
    // as the margin the path creeps towards the centre line by ever smaller steps.
    double worst = -std::numeric_limits<double>::infinity();
    for (unsigned s = 0; s < settings.sweeps; ++s)
    {
        const double now = centring.sweep();
        if (!(now > worst + 1e-4))
            break;
        worst = now;
    }
    og::PathGeometric centred(path);
    centring.store(centred);
    PathClearance after = pathClearance(centred, margin, settings.clearanceStep);
    if (!(after.minimum > profile.minimum))
        return profile;
    path = std::move(centred);
    return after;
}

} // namespace ompl_mav
