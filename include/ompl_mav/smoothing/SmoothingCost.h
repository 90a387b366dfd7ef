#pragma once

#include <ompl_mav/environment/ObstacleDistance.h>
#include <ompl_mav/smoothing/ILQRSolver.h>

#include <array>
#include <cstddef>
#include <vector>

namespace ompl_mav
{

/**
 * The cost of one smoothing window (the paper's Section III.D), dimensionless:
 *
 *   running(k)  = 1/2 (x_k - x^ref_k)' Q (x_k - x^ref_k) + 1/2 R |u_k - u_hover|^2
 *                 + 1/2 S (|v_k| - |v^ref_k|)^2 + q sum_i exp(-sharpness * d_i(p_k))
 *                 + 1/2 B sum_i max(0, safety - d_i(p_k))^2
 *   terminal    = 1/2 (x_N - x_goal)' Q_f (x_N - x_goal)
 *
 * with S the speed weight (a smooth path needs a steady speed: a vehicle that slows down in a turn turns
 * tighter for the same effort), Q, Q_f diagonal (weights per block: position 1/m^2, velocity s^2/m^2,
 * attitude 1/rad^2, angular velocity s^2/rad^2), R in 1/N^2, d_i the distance (m) from the vehicle's surface
 * (a sphere of `robotRadius`) to the i-th nearest obstacle and `sharpness` in 1/m (1 gives the paper's
 * exp(-d)). The last sum is the safety band: with a safety clearance `safety` > 0 (m, setObstacles) it
 * pushes the vehicle out of the band within `safety` of every obstacle's surface, B (1/m^2) its weight;
 * it is zero outside the band and has a continuous gradient at its edge. The nearest obstacles of each state
 * are looked up through an ObstacleDistance on a nominal trajectory (setNominal) where the state has moved
 * more than `obstacleRefresh` since its last look-up, and held fixed while the line search evaluates
 * trajectories near it; the obstacle term's Hessian is its Gauss-Newton part, so the cost's Hessians are
 * positive semi-definite.
 */
class SmoothingCost : public ILQRCost
{
public:
    static constexpr std::size_t maxObstacles = 8;

    struct Weights
    {
        double position{0.01};
        double velocity{0.0};
        double speed{
            1.0}; ///< on (|v| - |v_ref|)^2, s^2/m^2: keeps the speed, so the path's shape follows the time
        double attitude{1.0};
        double angularVelocity{0.1};
        double control{0.1};
        double terminalPosition{1e4};
        double terminalVelocity{100.0};
        double terminalAttitude{100.0};
        double terminalAngularVelocity{10.0};
        double obstacle{0.002};         ///< q
        double obstacleSharpness{10.0}; ///< 1/m
        std::size_t obstacleCount{4};   ///< nearest obstacles per state, at most maxObstacles
        double obstacleCutoff{0.5}; ///< obstacles farther than this (m, from the surface) are ignored (at the
                                    ///< default sharpness their term is below 0.7 % of contact there;
                                    ///< never less than the safety clearance)
        /** B, 1/m^2: weight of the safety band term 1/2 B (safety - d)^2 (only with a safety clearance). */
        double safetyBand{1000.0};
        /** A state's nearest obstacles are looked up again only once it has moved this far (m) from where
         *  they were last looked up (0: on every new nominal trajectory). */
        double obstacleRefresh{0.05};
    };

    SmoothingCost() = default;

    /** Sets the window: the reference states (N + 1 of them; the last is the terminal target), the
     *  regulated control (hover thrust) and the weights. */
    void setProblem(const ILQRSolver::States& reference, const Control& regulated, const Weights& weights);
    /** Distances for the obstacle terms (may be null: no obstacle terms), vehicle radius (m) and the safety
     *  clearance (m, >= 0; 0: no safety band term) beyond it. */
    void setObstacles(const ObstacleDistance* distance, double robotRadius, double safetyClearance = 0.0);

    const Weights& weights() const { return weights_; }
    const ILQRSolver::States& reference() const { return reference_; }

    void setNominal(const ILQRSolver::States& states) override;
    double running(std::size_t k, const State& x, const Control& u) const override;
    void runningDerivatives(std::size_t k, const State& x, const Control& u, State& lx, Control& lu,
                            StateHessian& lxx, ControlHessian& luu) const override;
    double terminal(const State& x) const override;
    void terminalDerivatives(const State& x, State& lx, StateHessian& lxx) const override;

    /** The obstacle terms (exponential and safety band) alone at position p (m) against the obstacles
     *  cached for step k. */
    double obstacleCost(std::size_t k, const Eigen::Vector3d& p) const;

private:
    struct NearObstacles
    {
        std::size_t count{0};
        std::array<Eigen::Vector3d, maxObstacles> points;
        Eigen::Vector3d queried{Eigen::Vector3d::Zero()}; ///< where nearest() was last asked
        double nearestDistance{-1.0};                     ///< its answer (m); < 0 before the first
    };

    ILQRSolver::States reference_;
    Control regulated_{Control::Zero()};
    Weights weights_;
    State q_{State::Zero()};
    State qf_{State::Zero()};
    const ObstacleDistance* distance_{nullptr};
    double radius_{0.0};
    double safety_{0.0};
    std::vector<NearObstacles> near_;
};

} // namespace ompl_mav
