#include <ompl_mav/smoothing/SmoothingCost.h>

#include <ompl_mav/util/Arguments.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ompl_mav
{
namespace
{
QuadrotorModel::State blockWeights(double p, double v, double r, double w)
{
    QuadrotorModel::State q;
    q << p, p, p, v, v, v, r, r, r, w, w, w;
    return q;
}
} // namespace

void SmoothingCost::setProblem(const ILQRSolver::States& reference, const Control& regulated,
                               const Weights& weights)
{
    if (reference.size() < 2)
        throw std::invalid_argument("SmoothingCost::setProblem: the reference needs at least 2 states");
    if (weights.obstacleCount > maxObstacles)
        throw std::invalid_argument("SmoothingCost::setProblem: obstacleCount exceeds maxObstacles");
    reference_ = reference;
    regulated_ = regulated;
    weights_ = weights;
    q_ = blockWeights(weights.position, weights.velocity, weights.attitude, weights.angularVelocity);
    qf_ = blockWeights(weights.terminalPosition, weights.terminalVelocity, weights.terminalAttitude,
                       weights.terminalAngularVelocity);
    near_.assign(reference.size(), NearObstacles{});
}

void SmoothingCost::setObstacles(const ObstacleDistance* distance, double robotRadius, double safetyClearance)
{
    args::requireNonNegative("SmoothingCost::setObstacles", "safetyClearance", safetyClearance);
    distance_ = distance;
    radius_ = robotRadius;
    safety_ = safetyClearance;
}

void SmoothingCost::setNominal(const ILQRSolver::States& states)
{
    const bool band = safety_ > 0.0 && weights_.safetyBand > 0.0;
    const bool active = distance_ && (weights_.obstacle > 0.0 || band) && weights_.obstacleCount > 0;
    const double cutoff = std::max(weights_.obstacleCutoff, band ? safety_ : 0.0);
    std::array<ObstacleProximity, maxObstacles> found;
    for (std::size_t k = 0; k < near_.size(); ++k)
    {
        NearObstacles& near = near_[k];
        if (!active || k >= states.size())
        {
            near.count = 0;
            continue;
        }
        const Eigen::Vector3d p = states[k].head<3>();
        const double moved = (p - near.queried).norm();
        // The nearest obstacle was beyond the cutoff by more than the state has moved since: it still is.
        if (moved < near.nearestDistance - radius_ - cutoff)
        {
            near.count = 0;
            continue;
        }
        // Moved less than the refresh distance since the last query: keep its obstacle points.
        if (near.nearestDistance >= 0.0 && moved < weights_.obstacleRefresh)
            continue;
        near.count = 0;
        const std::size_t n = distance_->nearest(p, weights_.obstacleCount, found.data());
        near.queried = p;
        near.nearestDistance = n > 0 ? found[0].distance : std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < n; ++i)
            if (found[i].distance - radius_ <= cutoff)
                near.points[near.count++] = found[i].closestPoint;
    }
}

double SmoothingCost::obstacleCost(std::size_t k, const Eigen::Vector3d& p) const
{
    if (k >= near_.size())
        return 0.0;
    double c = 0.0, band = 0.0;
    const NearObstacles& near = near_[k];
    for (std::size_t i = 0; i < near.count; ++i)
    {
        const double d = (p - near.points[i]).norm() - radius_;
        c += std::exp(-weights_.obstacleSharpness * d);
        if (safety_ > 0.0 && d < safety_)
            band += (safety_ - d) * (safety_ - d);
    }
    return weights_.obstacle * c + 0.5 * weights_.safetyBand * band;
}

double SmoothingCost::running(std::size_t k, const State& x, const Control& u) const
{
    const State e = x - reference_[k];
    double c = 0.5 * e.dot(q_.cwiseProduct(e)) + 0.5 * weights_.control * (u - regulated_).squaredNorm();
    if (weights_.speed > 0.0)
    {
        const double de = x.segment<3>(3).norm() - reference_[k].segment<3>(3).norm();
        c += 0.5 * weights_.speed * de * de;
    }
    if (near_[k].count > 0)
        c += obstacleCost(k, x.head<3>());
    return c;
}

void SmoothingCost::runningDerivatives(std::size_t k, const State& x, const Control& u, State& lx,
                                       Control& lu, StateHessian& lxx, ControlHessian& luu) const
{
    lx = q_.cwiseProduct(x - reference_[k]);
    lu = weights_.control * (u - regulated_);
    lxx = q_.asDiagonal();
    luu = ControlHessian::Identity() * weights_.control;
    const double speed = x.segment<3>(3).norm();
    if (weights_.speed > 0.0 && speed > 1e-9)
    {
        const Eigen::Vector3d direction = x.segment<3>(3) / speed;
        const double de = speed - reference_[k].segment<3>(3).norm();
        lx.segment<3>(3) += weights_.speed * de * direction;
        lxx.block<3, 3>(3, 3) += weights_.speed * direction * direction.transpose();
    }
    const NearObstacles& near = near_[k];
    const double a = weights_.obstacleSharpness;
    for (std::size_t i = 0; i < near.count; ++i)
    {
        const Eigen::Vector3d delta = x.head<3>() - near.points[i];
        const double dist = delta.norm();
        if (!(dist > 1e-9))
            continue; // inside the obstacle: no direction to push along
        const Eigen::Vector3d normal = delta / dist;
        const double e = weights_.obstacle * std::exp(-a * (dist - radius_));
        double slope = a * e, curvature = a * a * e;
        // The safety band, 1/2 B (safety - d)^2 inside it: gradient -B (safety - d) n, Hessian B n n'.
        const double depth = safety_ - (dist - radius_);
        if (safety_ > 0.0 && depth > 0.0)
        {
            slope += weights_.safetyBand * depth;
            curvature += weights_.safetyBand;
        }
        lx.head<3>() -= slope * normal;
        lxx.topLeftCorner<3, 3>() += curvature * normal * normal.transpose();
    }
}

double SmoothingCost::terminal(const State& x) const
{
    const State e = x - reference_.back();
    return 0.5 * e.dot(qf_.cwiseProduct(e));
}

void SmoothingCost::terminalDerivatives(const State& x, State& lx, StateHessian& lxx) const
{
    lx = qf_.cwiseProduct(x - reference_.back());
    lxx = qf_.asDiagonal();
}

} // namespace ompl_mav
