#pragma once

#include <Eigen/Core>

namespace ompl_mav
{

/** Gains and limits of the PDRegulator; the defaults are the paper's authors' (their px4 controller). */
struct PDRegulatorGains
{
    double horizontalKp{1.0};       ///< 1/s, on the x-y position error (m)
    double horizontalKd{0.3};       ///< dimensionless, on the x-y velocity error (m/s)
    double horizontalMaxSpeed{2.0}; ///< m/s, bound on the norm of the x-y command
    double verticalKp{0.9};         ///< 1/s, on the z position error (m)
    double verticalKd{0.25};        ///< dimensionless, on the z velocity error (m/s)
    double verticalMaxSpeed{1.4};   ///< m/s, bound on |z command|
    double yawKp{2.5};              ///< 1/s, on the wrapped yaw error (rad)
    double yawKd{0.5};              ///< dimensionless, on the yaw-rate error (rad/s)
    double maxYawRate{2.0};         ///< rad/s, bound on |yaw-rate command| (ours; the authors give none)
    /** Add the desired velocity (and yaw rate) to the command. The authors' description is a plain PD on
     *  odometry; without the feed-forward a velocity-commanded vehicle lags a moving set point by v/kp
     *  (2 m at 2 m/s), so we add it by default. */
    bool feedForward{true};
    /** Acceleration lead (s): with feed-forward on, `accelerationLead * a_d` is added to the velocity
     *  command. A vehicle whose velocity follows the command with a first-order lag tau tracks the desired
     *  velocity exactly when the lead equals tau (v' = (u - v) / tau with u = v_d + tau a_d gives
     *  (v_d - v)' = -(v_d - v) / tau). 0 (the default) is the authors' plain PD; FlightSimulation sets it to
     *  its vehicle's time constant. */
    double accelerationLead{0.0};
};

/** The odometry the regulator compares: position (m), velocity (m/s), yaw (rad), yaw rate (rad/s). */
struct RegulatorOdometry
{
    Eigen::Vector3d position{Eigen::Vector3d::Zero()};
    Eigen::Vector3d velocity{Eigen::Vector3d::Zero()};
    double yaw{0.0};
    double yawRate{0.0};
    /** m/s^2; read only from the desired odometry (the acceleration lead), ignored in the actual one. */
    Eigen::Vector3d acceleration{Eigen::Vector3d::Zero()};
};

/** What the regulator sends to the vehicle: a world-frame velocity (m/s) and a yaw rate (rad/s). */
struct VelocityCommand
{
    Eigen::Vector3d velocity{Eigen::Vector3d::Zero()};
    double yawRate{0.0};
};

/**
 * The paper's PD regulator (Fig. 2): it takes the desired odometry (a sample of the trajectory being
 * flown) and the actual odometry and computes the velocity and yaw-rate commands of a velocity-controlled
 * multirotor. Horizontal (x, y), vertical (z) and yaw channels are separate PD laws,
 *   u = [v_d + lead a_d] + kp (p_d - p) + kd (v_d - v),
 * the horizontal command saturated in norm (direction kept), the vertical and yaw-rate commands clipped.
 * The yaw error is wrapped to (-pi, pi]. Stateless, so it is safe to share between threads.
 */
class PDRegulator
{
public:
    /** Throws std::invalid_argument naming a negative gain or a non-positive limit. */
    explicit PDRegulator(const PDRegulatorGains& gains = PDRegulatorGains());

    VelocityCommand compute(const RegulatorOdometry& desired, const RegulatorOdometry& actual) const;

    const PDRegulatorGains& gains() const { return gains_; }

    /** a - b wrapped to (-pi, pi]. */
    static double angleDifference(double a, double b);

private:
    PDRegulatorGains gains_;
};

} // namespace ompl_mav
