#include <ompl_mav/planners/ClearanceObjective.h>

#include <ompl_mav/collision/DistanceField.h>
#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ob = ompl::base;

namespace ompl_mav
{
namespace
{
constexpr const char* kOwner = "ClearanceObjective";
} // namespace

ClearanceObjective::ClearanceObjective(const ob::SpaceInformationPtr& si,
                                       std::shared_ptr<const DistanceField> field, const Settings& settings)
    : ob::PathLengthOptimizationObjective(si), field_(std::move(field)), settings_(settings)
{
    if (!field_)
        throw std::invalid_argument("ClearanceObjective: no distance field");
    init();
}

ClearanceObjective::ClearanceObjective(const ob::SpaceInformationPtr& si,
                                       std::shared_ptr<const ObstacleDistance> distance,
                                       const Settings& settings)
    : ob::PathLengthOptimizationObjective(si), distance_(std::move(distance)), settings_(settings)
{
    if (!distance_)
        throw std::invalid_argument("ClearanceObjective: no obstacle distance");
    init();
}

void ClearanceObjective::init()
{
    description_ = "Path length plus clearance penalty";
    args::requireNonNegative(kOwner, "the robot radius", settings_.robotRadius);
    args::requirePositive(kOwner, "the safety clearance", settings_.safetyClearance);
    args::requireNonNegative(kOwner, "the weight", settings_.weight);
    args::requireNonNegative(kOwner, "the step", settings_.step);
    if (!(settings_.bandFactor >= 1.0) || !std::isfinite(settings_.bandFactor))
        args::fail(kOwner, "the band factor", "finite and >= 1", settings_.bandFactor);
    band_ = settings_.bandFactor * settings_.safetyClearance;
    step_ = settings_.step > 0.0 ? settings_.step : band_ / 3.0;
    const int type = si_->getStateSpace()->getType();
    se3_ = type == ob::STATE_SPACE_SE3;
    if (!se3_ && !(type == ob::STATE_SPACE_REAL_VECTOR && si_->getStateDimension() >= 3))
        throw std::invalid_argument("ClearanceObjective: the space must be RealVectorStateSpace (>= 3) or "
                                    "SE3StateSpace");
}

Eigen::Vector3d ClearanceObjective::position(const ob::State* state) const
{
    if (se3_)
    {
        const auto* s = state->as<ob::SE3StateSpace::StateType>();
        return {s->getX(), s->getY(), s->getZ()};
    }
    const double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    return {v[0], v[1], v[2]};
}

double ClearanceObjective::clearanceUpTo(const Eigen::Vector3d& p, double limit) const
{
    const double r = settings_.robotRadius;
    if (!field_)
        return distance_->distance(p) - r;
    const double bound = field_->lowerBound(p) - r;
    if (bound >= limit)
        return bound;
    double d = 0.0;
    if (field_->exactDistance(p, r + limit, d))
        return std::isfinite(d) ? d - r : std::max(limit, bound);
    return bound; // the search cube leaves the grid (outside the bounds): the lower bound, conservative
}

double ClearanceObjective::penalty(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const
{
    // The walk starts at the lexicographically smaller end, so that a motion and its reverse take the same
    // samples and cost exactly the same (the objective is symmetric, as planners assume).
    const bool forward = std::lexicographical_compare(from.data(), from.data() + 3, to.data(), to.data() + 3);
    const Eigen::Vector3d& a = forward ? from : to;
    const Eigen::Vector3d& b = forward ? to : from;
    const double s = band_;
    const double length = (b - a).norm();
    if (!(length > 0.0) || settings_.weight == 0.0)
        return 0.0;
    const Eigen::Vector3d direction = (b - a) / length;
    const double h = step_;
    // Midpoint rule over intervals [t, t + h]: a midpoint of clearance c >= b + h/2 (b the band, s here)
    // proves the interval and the next c - b - h/2 metres free of penalty (1-Lipschitz), so the walk jumps
    // past them.
    double sum = 0.0;
    double t = 0.0;
    while (t < length)
    {
        const double end = std::min(t + h, length);
        const double mid = 0.5 * (t + end);
        const double c = clearanceUpTo(a + mid * direction, s + h);
        if (c >= s + 0.5 * h)
        {
            t = std::max(end, mid + (c - s));
            continue;
        }
        sum += std::clamp((s - c) / s, 0.0, 1.0) * (end - t);
        t = end;
    }
    return settings_.weight * sum;
}

ob::Cost ClearanceObjective::motionCost(const ob::State* s1, const ob::State* s2) const
{
    return ob::Cost(si_->distance(s1, s2) + penalty(position(s1), position(s2)));
}

const std::vector<std::string>& objectiveNames()
{
    static const std::vector<std::string> names{"length", "clearance"};
    return names;
}

ob::OptimizationObjectivePtr makeObjective(const std::string& name, const ob::SpaceInformationPtr& si,
                                           const OctoMapValidityChecker& checker, double safetyClearance,
                                           double weight)
{
    if (name == "length")
        return std::make_shared<ob::PathLengthOptimizationObjective>(si);
    if (name != "clearance")
        throw std::invalid_argument("unknown objective '" + name + "' (known: length, clearance)");
    ClearanceObjective::Settings settings;
    settings.robotRadius = checker.robotRadius();
    settings.safetyClearance = safetyClearance;
    settings.weight = weight;
    std::shared_ptr<const DistanceField> field = checker.distanceField();
    if (!field)
    {
        const auto& space = si->getStateSpace();
        const ob::RealVectorBounds& b = space->getType() == ob::STATE_SPACE_SE3
                                            ? space->as<ob::SE3StateSpace>()->getBounds()
                                            : space->as<ob::RealVectorStateSpace>()->getBounds();
        field = std::make_shared<const DistanceField>(
            checker.tree(), Eigen::Vector3d(b.low[0], b.low[1], b.low[2]),
            Eigen::Vector3d(b.high[0], b.high[1], b.high[2]), checker.robotRadius() + 1.0);
    }
    return std::make_shared<ClearanceObjective>(si, std::move(field), settings);
}

ob::OptimizationObjectivePtr makeObjective(const std::string& name, const ob::SpaceInformationPtr& si,
                                           double safetyClearance, double weight)
{
    if (name == "length")
        return std::make_shared<ob::PathLengthOptimizationObjective>(si);
    const auto* checker = OctoMapValidityChecker::of(*si);
    if (!checker)
        throw std::invalid_argument("objective '" + name +
                                    "' needs the space's validity checker to be an OctoMapValidityChecker");
    return makeObjective(name, si, *checker, safetyClearance, weight);
}

} // namespace ompl_mav
