#include <ompl_mav/replanning/PDRegulator.h>
#include <ompl_mav/util/Arguments.h>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace ompl_mav;

namespace
{

/** Closed loop of the regulator (no feed-forward: a set-point step) and a vehicle whose velocity follows the
 *  command with a first-order lag tau (tau = 0: the velocity is the command), integrated with a small step.
 */
double simulateStep(const PDRegulatorGains& gains, int axis, double step, double tau, double tEnd)
{
    PDRegulator regulator(gains);
    RegulatorOdometry desired, actual;
    desired.position[axis] = step;
    const double dt = 1e-4;
    for (double t = 0.0; t < tEnd - 0.5 * dt; t += dt)
    {
        if (tau == 0.0)
        {
            // v = u = kp e - kd v  =>  v = kp e / (1 + kd): solve the algebraic loop exactly.
            const double kp = axis == 2 ? gains.verticalKp : gains.horizontalKp;
            const double kd = axis == 2 ? gains.verticalKd : gains.horizontalKd;
            actual.velocity[axis] = kp * (desired.position[axis] - actual.position[axis]) / (1.0 + kd);
            // The regulator must agree with that velocity being its own fixed point.
            const VelocityCommand cmd = regulator.compute(desired, actual);
            EXPECT_NEAR(cmd.velocity[axis], actual.velocity[axis], 1e-12);
        }
        else
        {
            const VelocityCommand cmd = regulator.compute(desired, actual);
            actual.velocity[axis] += dt / tau * (cmd.velocity[axis] - actual.velocity[axis]);
        }
        actual.position[axis] += dt * actual.velocity[axis];
    }
    return actual.position[axis];
}
} // namespace

TEST(PDRegulator, DefaultsAreTheAuthorsGains)
{
    const PDRegulatorGains g;
    EXPECT_DOUBLE_EQ(g.horizontalKp, 1.0);
    EXPECT_DOUBLE_EQ(g.horizontalKd, 0.3);
    EXPECT_DOUBLE_EQ(g.horizontalMaxSpeed, 2.0);
    EXPECT_DOUBLE_EQ(g.verticalKp, 0.9);
    EXPECT_DOUBLE_EQ(g.verticalKd, 0.25);
    EXPECT_DOUBLE_EQ(g.verticalMaxSpeed, 1.4);
    EXPECT_DOUBLE_EQ(g.yawKp, 2.5);
    EXPECT_DOUBLE_EQ(g.yawKd, 0.5);
}

TEST(PDRegulator, StepResponseOfAVelocityControlledVehicleIsTheAnalyticExponential)
{
    // p' = kp (p_d - p) - kd p'  =>  p(t) = p_d (1 - exp(-kp t / (1 + kd))).
    PDRegulatorGains g;
    g.feedForward = false;
    for (int axis : {0, 2})
    {
        const double kp = axis == 2 ? g.verticalKp : g.horizontalKp;
        const double kd = axis == 2 ? g.verticalKd : g.horizontalKd;
        for (double t : {0.5, 1.0, 3.0})
        {
            const double expected = 0.8 * (1.0 - std::exp(-kp * t / (1.0 + kd)));
            EXPECT_NEAR(simulateStep(g, axis, 0.8, 0.0, t), expected, 1e-4) << "axis " << axis << " t " << t;
        }
    }
}

TEST(PDRegulator, StepResponseWithFirstOrderLagIsTheAnalyticSecondOrderSolution)
{
    // tau p'' + (1 + kd) p' + kp p = kp p_d, p(0) = 0, p'(0) = 0: two real roots for the authors' gains.
    PDRegulatorGains g;
    g.feedForward = false;
    const double tau = 0.2, pd = 0.5;
    for (int axis : {1, 2})
    {
        const double kp = axis == 2 ? g.verticalKp : g.horizontalKp;
        const double kd = axis == 2 ? g.verticalKd : g.horizontalKd;
        const double b = 1.0 + kd;
        const double disc = b * b - 4.0 * tau * kp;
        ASSERT_GT(disc, 0.0);
        const double s1 = (-b + std::sqrt(disc)) / (2.0 * tau), s2 = (-b - std::sqrt(disc)) / (2.0 * tau);
        const double A = -pd * s2 / (s2 - s1), B = pd * s1 / (s2 - s1);
        for (double t : {0.3, 1.0, 2.5, 6.0})
        {
            const double expected = pd + A * std::exp(s1 * t) + B * std::exp(s2 * t);
            EXPECT_NEAR(simulateStep(g, axis, pd, tau, t), expected, 2e-4) << "axis " << axis << " t " << t;
        }
    }
}

TEST(PDRegulator, CommandsAreSaturatedKeepingTheHorizontalDirection)
{
    const PDRegulator regulator;
    RegulatorOdometry desired, actual;
    desired.position = Eigen::Vector3d(30.0, 40.0, -10.0);
    const VelocityCommand cmd = regulator.compute(desired, actual);
    EXPECT_NEAR(cmd.velocity.head<2>().norm(), 2.0, 1e-12);
    EXPECT_NEAR(cmd.velocity.x() / cmd.velocity.y(), 0.75, 1e-12);
    EXPECT_DOUBLE_EQ(cmd.velocity.z(), -1.4);
    desired.yaw = 3.0;
    EXPECT_DOUBLE_EQ(regulator.compute(desired, actual).yawRate, 2.0);
}

TEST(PDRegulator, YawErrorIsWrappedAndFeedForwardTracksExactly)
{
    const PDRegulator regulator;
    RegulatorOdometry desired, actual;
    desired.yaw = kPi - 0.1;
    actual.yaw = -kPi + 0.1;
    // The short way round is -0.2 rad.
    EXPECT_NEAR(regulator.compute(desired, actual).yawRate, 2.5 * -0.2, 1e-12);
    EXPECT_NEAR(PDRegulator::angleDifference(0.1, 2.0 * kPi - 0.1), 0.2, 1e-12);

    // On the set point and at its velocity, the command is the desired velocity and yaw rate.
    desired.position = actual.position = Eigen::Vector3d(1.0, 2.0, 3.0);
    desired.velocity = actual.velocity = Eigen::Vector3d(0.7, -0.4, 0.2);
    desired.yaw = actual.yaw = 0.3;
    desired.yawRate = actual.yawRate = 0.25;
    const VelocityCommand cmd = regulator.compute(desired, actual);
    EXPECT_NEAR((cmd.velocity - desired.velocity).norm(), 0.0, 1e-12);
    EXPECT_NEAR(cmd.yawRate, 0.25, 1e-12);
}

TEST(PDRegulator, BadGainsAreRefusedByName)
{
    PDRegulatorGains g;
    g.horizontalKd = -1.0;
    try
    {
        PDRegulator r(g);
        FAIL() << "accepted a negative gain";
    }
    catch (const std::invalid_argument& e)
    {
        EXPECT_NE(std::string(e.what()).find("horizontalKd"), std::string::npos) << e.what();
    }
    g = PDRegulatorGains();
    g.verticalMaxSpeed = 0.0;
    EXPECT_THROW(PDRegulator{g}, std::invalid_argument);
}

TEST(PDRegulator, AccelerationLeadEqualToTheLagTracksAnAcceleratingSetPointExactly)
{
    // A vehicle with a first-order velocity lag tau, starting on the set point p_d(t) = a t^2 / 2 at rest:
    // with u = v_d + tau a_d + PD terms, v_d - v obeys e' = -e / tau from e(0) = 0, so it stays on it;
    // without the lead the velocity lags by up to a tau (2 m/s^2 * 0.2 s = 0.4 m/s) and the position falls
    // behind. (short enough that v_d + tau a_d stays below the 2 m/s speed limit)
    const double tau = 0.2, a = 2.0, dt = 1e-4, tEnd = 0.75;
    for (double lead : {0.0, tau})
    {
        PDRegulatorGains g;
        g.accelerationLead = lead;
        const PDRegulator regulator(g);
        RegulatorOdometry desired, actual;
        double worst = 0.0;
        for (double t = 0.0; t < tEnd; t += dt)
        {
            desired.position = Eigen::Vector3d(0.5 * a * t * t, 0.0, 0.25 * a * t * t);
            desired.velocity = Eigen::Vector3d(a * t, 0.0, 0.5 * a * t);
            desired.acceleration = Eigen::Vector3d(a, 0.0, 0.5 * a);
            const VelocityCommand cmd = regulator.compute(desired, actual);
            actual.velocity += dt / tau * (cmd.velocity - actual.velocity);
            actual.position += dt * actual.velocity;
            worst = std::max(worst, (desired.position - actual.position).norm());
        }
        if (lead > 0.0)
            EXPECT_LT(worst, 2e-3);
        else
            EXPECT_GT(worst, 0.05);
    }
    PDRegulatorGains bad;
    bad.accelerationLead = -0.1;
    EXPECT_THROW(PDRegulator{bad}, std::invalid_argument);
}
