#pragma once

#include <ompl_mav/smoothing/QuadrotorModel.h>

#include <ompl/base/PlannerTerminationCondition.h>

#include <Eigen/Core>
#include <Eigen/StdVector>

#include <cstddef>
#include <vector>

namespace ompl_mav
{

/**
 * What the iLQR solver minimises: sum over k < N of running(k, x_k, u_k) plus terminal(x_N), with the
 * first and second derivatives the backward pass needs. The solver knows nothing else about the cost
 * (Crocoddyl's split of model, cost and solver). Units are the cost's own (dimensionless here).
 */
class ILQRCost
{
public:
    using State = QuadrotorModel::State;
    using Control = QuadrotorModel::Control;
    using StateHessian = Eigen::Matrix<double, 12, 12>;
    using ControlHessian = Eigen::Matrix<double, 4, 4>;

    virtual ~ILQRCost() = default;

    /** Called on each new nominal trajectory before running/terminal are evaluated on it and on
     *  trajectories near it (the line search): a cost may refresh data that depends on the trajectory
     *  there, e.g. the nearest obstacles of each state. */
    virtual void setNominal(const std::vector<State, Eigen::aligned_allocator<State>>& /*states*/) {}

    virtual double running(std::size_t k, const State& x, const Control& u) const = 0;
    /** Gradient and (Gauss-Newton, positive semi-definite) Hessian of running(k, ., .); l_ux is zero. */
    virtual void runningDerivatives(std::size_t k, const State& x, const Control& u, State& lx, Control& lu,
                                    StateHessian& lxx, ControlHessian& luu) const = 0;
    virtual double terminal(const State& x) const = 0;
    virtual void terminalDerivatives(const State& x, State& lx, StateHessian& lxx) const = 0;
};

/**
 * Finite-horizon iterative LQR for the QuadrotorModel (Li and Todorov; control limits as in Tassa,
 * Mansard and Todorov's control-limited DDP): forward RK4 rollout, backward Riccati pass on the exact
 * RK4 Jacobians with Levenberg-Marquardt regularisation of Q_uu, the control bounds of the model
 * enforced in the backward pass by a box-constrained QP (projected Newton) and in the forward pass by
 * clamping, so every control it returns lies within the bounds exactly; a backtracking line search on
 * the feed-forward term; stops when the relative cost decrease falls below the tolerance, after the
 * iteration limit, when the regularisation exceeds its limit, or when the termination condition fires.
 *
 * Workspace is kept between solves, so repeated solves of similar horizons allocate nothing.
 * Not thread-safe: use one solver per thread.
 */
class ILQRSolver
{
public:
    using State = QuadrotorModel::State;
    using Control = QuadrotorModel::Control;
    using States = std::vector<State, Eigen::aligned_allocator<State>>;
    using Controls = std::vector<Control, Eigen::aligned_allocator<Control>>;

    struct Options
    {
        unsigned maxIterations{30};
        double relativeTolerance{1e-4}; ///< stop when (J_old - J_new) < tol * J_new
        double initialRegularization{1e-6};
        double minRegularization{1e-8};
        double maxRegularization{1e8};
        double regularizationFactor{10.0};
        unsigned maxLineSearchSteps{10}; ///< step lengths 1, 1/2, 1/4, ...
        double armijo{1e-4};             ///< accepted when the decrease is at least this share of the model's
    };

    struct Result
    {
        unsigned iterations{0}; ///< backward + forward passes that were run
        double initialCost{0.0};
        double finalCost{0.0};
        bool converged{false};  ///< the relative cost change fell below the tolerance
        bool terminated{false}; ///< the termination condition stopped it
    };

    explicit ILQRSolver(const QuadrotorModel& model);
    ILQRSolver(const QuadrotorModel& model, const Options& options);

    const Options& options() const { return options_; }
    void setOptions(const Options& options) { options_ = options; }
    const QuadrotorModel& model() const { return model_; }

    /**
     * Minimises `cost` over controls.size() steps of dt (s) from x0. `controls` is the initial guess
     * (clamped to the bounds first) and receives the optimum; `states` receives the N + 1 states of its
     * rollout. Throws std::invalid_argument for an empty horizon, a non-positive dt or a non-finite x0.
     */
    Result solve(const State& x0, double dt, ILQRCost& cost, Controls& controls, States& states,
                 const ompl::base::PlannerTerminationCondition& ptc);

private:
    double rollout(const State& x0, double dt, const ILQRCost& cost, const Controls& controls,
                   States& states) const;
    bool backwardPass(const ILQRCost& cost, double regularization, double& dv1, double& dv2);
    /** Resizes the workspace, clamps the controls into the nominal and rolls it out; returns its cost. */
    double initialise(const State& x0, double dt, ILQRCost& cost, const Controls& controls);
    /** Backtracking line search along the last backward pass; the accepted trial (true) is in
     *  trialStates_/trialControls_, its cost in jNew. */
    bool lineSearch(const State& x0, double dt, const ILQRCost& cost, double j, double dv1, double dv2,
                    double& jNew);
    /** The cost of the nominal, the cost's nominal set to it first. */
    double nominalCost(ILQRCost& cost);

    QuadrotorModel model_;
    Options options_;

    // Workspace, resized per horizon and kept between calls.
    std::vector<Eigen::Matrix<double, 12, 12>, Eigen::aligned_allocator<Eigen::Matrix<double, 12, 12>>> a_;
    std::vector<Eigen::Matrix<double, 12, 4>, Eigen::aligned_allocator<Eigen::Matrix<double, 12, 4>>> b_;
    std::vector<Eigen::Matrix<double, 4, 12>, Eigen::aligned_allocator<Eigen::Matrix<double, 4, 12>>> gains_;
    Controls feedforward_;
    Controls nominalControls_;
    Controls trialControls_;
    States nominalStates_;
    States trialStates_;
};

} // namespace ompl_mav
