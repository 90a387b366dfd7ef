#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ompl_mav
{

/**
 * The quadrotor of the paper's eq. (4), from van den Berg's iterated-LQR papers: the dynamics model the
 * iLQR smoother optimises over.
 *
 * State x = [p, v, r, w] (12 values): position p (m, world frame), velocity v (m/s, world frame),
 * orientation r as an axis-angle vector (rad; body-to-world rotation exp([r])), body angular velocity w
 * (rad/s). Controls u = the four rotor forces (N), rotors 1..4 stored as u[0..3]. Continuous dynamics:
 *
 *   p' = v
 *   v' = -g e3 + ((u1 + u2 + u3 + u4) exp([r]) e3 - k_v v) / m      (the thrust is the SUM of the forces;
 *                                                                     the paper's "u1 - u2 + u3 + u4" is a
 * typo) r' = w + 1/2 [r] w + (1 - |r| / (2 tan(|r|/2))) [r]^2 w / |r|^2 w' = J^-1 (rho (u2 - u4) e1 + rho (u3
 * - u1) e2 + k_M (u1 - u2 + u3 - u4) e3 - [w] J w)
 *
 * Discretised by one classical Runge-Kutta (RK4) step of length dt (s) with zero-order-hold controls.
 * stepJacobians() returns the exact Jacobians of that RK4 step (not of the continuous dynamics, not by
 * finite differences): the chain rule through the four stages with analytic stage Jacobians, in
 * fixed-size Eigen types, no heap allocation. Every function of |r| that is 0/0 at r = 0 (the r' factor
 * above, which tends to 1/12, and the Rodrigues coefficients of exp([r])) is evaluated as a function of
 * s = |r|^2 by its Taylor series for s < 0.01 and in closed form above, so values and derivatives keep
 * full double precision at and near r = 0. The axis-angle chart is singular at |r| = 2 pi; states are
 * expected to stay well below that (|r| < pi covers every orientation).
 *
 * Thread-safe: all member functions are const and use no shared mutable data.
 */
class QuadrotorModel
{
public:
    static constexpr int stateDimension = 12;
    static constexpr int controlDimension = 4;

    using State = Eigen::Matrix<double, 12, 1>;
    using Control = Eigen::Matrix<double, 4, 1>;
    using StateJacobian = Eigen::Matrix<double, 12, 12>;
    using ControlJacobian = Eigen::Matrix<double, 12, 4>;

    /** Physical parameters; defaults are van den Berg's quadrotor. */
    struct Parameters
    {
        double mass{0.5};                                            ///< m (kg)
        Eigen::Matrix3d inertia{Eigen::Matrix3d::Identity() * 0.05}; ///< J (kg m^2), body frame
        double armLength{0.17145};                                   ///< rho (m), centre to rotor
        double momentConstant{0.0245};                               ///< k_M (m), yaw moment per N
        double dragCoefficient{0.15};                                ///< k_v (kg/s)
        double gravity{9.80665};                                     ///< g (m/s^2)
        double minRotorForce{0.0};                                   ///< lower bound per rotor (N)
        double maxRotorForce{2.5};                                   ///< upper bound per rotor (N)
    };

    /** The four 3x3 blocks of the continuous state Jacobian that are not constant, and the thrust
     *  direction; the rest of df/dx and df/du is fixed by the parameters (see derivative()). */
    struct StageJacobian
    {
        Eigen::Matrix3d dvdr; ///< dv'/dr
        Eigen::Matrix3d drdr; ///< dr'/dr
        Eigen::Matrix3d drdw; ///< dr'/dw
        Eigen::Matrix3d dwdw; ///< dw'/dw
        Eigen::Vector3d dvdu; ///< dv'/du_j (the same for every rotor): exp([r]) e3 / m
    };

    QuadrotorModel();
    /** Throws std::invalid_argument naming the parameter when one is non-finite or out of range (mass,
     *  arm length and gravity must be positive, inertia symmetric positive definite, bounds ordered). */
    explicit QuadrotorModel(const Parameters& parameters);

    const Parameters& parameters() const { return params_; }

    /** Continuous dynamics x' = f(x, u). */
    State derivative(const State& x, const Control& u) const;
    /** f(x, u) and its non-constant Jacobian blocks. */
    State derivative(const State& x, const Control& u, StageJacobian& jacobian) const;
    /** The full continuous Jacobians df/dx (12x12) and df/du (12x4). */
    void derivativeJacobians(const State& x, const Control& u, StateJacobian& fx, ControlJacobian& fu) const;

    /** One RK4 step of length dt (s). */
    State step(const State& x, const Control& u, double dt) const;
    /** One RK4 step and its exact Jacobians A = dx+/dx, B = dx+/du. */
    State step(const State& x, const Control& u, double dt, StateJacobian& a, ControlJacobian& b) const;

    /** Force per rotor (N) that holds the vehicle in hover: m g / 4. */
    double hoverForce() const { return 0.25 * params_.mass * params_.gravity; }

    /** The steady flight at constant world velocity `velocity` (m/s) without yaw: the attitude r whose
     *  thrust axis balances gravity and drag (returned in the state's r slot, with p = 0, w = 0, v =
     *  velocity) and the equal rotor force (N) that holds it. */
    State trimState(const Eigen::Vector3d& velocity, double& rotorForce) const;

    /** The state that flies through velocity `velocity` (m/s) with world acceleration `acceleration`
     *  (m/s^2) without yaw and without body rates (the differential-flatness map of position derivatives
     *  up to the second): the attitude whose thrust axis, with the equal rotor force (N) returned in
     *  rotorForce, gives m a = thrust - m g e3 - k_v v. trimState(v) is flatState(v, 0). */
    State flatState(const Eigen::Vector3d& velocity, const Eigen::Vector3d& acceleration,
                    double& rotorForce) const;

    /** Whether every rotor force lies within [minRotorForce, maxRotorForce] (exactly, no tolerance). */
    bool withinBounds(const Control& u) const;

    /** exp([r]): the rotation matrix of axis-angle r (rad), Rodrigues' formula with series near 0. */
    static Eigen::Matrix3d rotation(const Eigen::Vector3d& r);
    /** The unit quaternion of axis-angle r (rad). */
    static Eigen::Quaterniond quaternion(const Eigen::Vector3d& r);

private:
    Parameters params_;
    Eigen::Matrix3d inertiaInverse_;
    Eigen::Matrix<double, 3, 4> torqueMap_; ///< J^-1 times the map from rotor forces to body torque
};

} // namespace ompl_mav
