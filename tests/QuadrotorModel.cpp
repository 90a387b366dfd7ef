#include <ompl_mav/smoothing/QuadrotorModel.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

using ompl_mav::QuadrotorModel;
using State = QuadrotorModel::State;
using Control = QuadrotorModel::Control;

namespace
{

constexpr double dt = 0.05;

State randomState(std::mt19937_64& rng, double rotationNorm)
{
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    State x;
    for (int i = 0; i < 12; ++i)
        x(i) = 2.0 * uni(rng);
    Eigen::Vector3d axis(uni(rng), uni(rng), uni(rng));
    axis.normalize();
    x.segment<3>(6) = rotationNorm * axis;
    return x;
}

Control randomControl(std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> uni(0.0, 2.5);
    return Control(uni(rng), uni(rng), uni(rng), uni(rng));
}

/** Relative error of an analytic Jacobian against central differences of the RK4 step. */
double jacobianError(const QuadrotorModel& model, const State& x, const Control& u)
{
    QuadrotorModel::StateJacobian a;
    QuadrotorModel::ControlJacobian b;
    model.step(x, u, dt, a, b);
    Eigen::Matrix<double, 12, 16> analytic, numeric;
    analytic << a, b;
    const double h = 1e-6;
    for (int i = 0; i < 16; ++i)
    {
        State xp = x, xm = x;
        Control up = u, um = u;
        if (i < 12)
        {
            xp(i) += h;
            xm(i) -= h;
        }
        else
        {
            up(i - 12) += h;
            um(i - 12) -= h;
        }
        numeric.col(i) = (model.step(xp, up, dt) - model.step(xm, um, dt)) / (2.0 * h);
    }
    return (analytic - numeric).norm() / std::max(1.0, numeric.norm());
}

double continuousJacobianError(const QuadrotorModel& model, const State& x, const Control& u)
{
    QuadrotorModel::StateJacobian fx;
    QuadrotorModel::ControlJacobian fu;
    model.derivativeJacobians(x, u, fx, fu);
    Eigen::Matrix<double, 12, 16> analytic, numeric;
    analytic << fx, fu;
    const double h = 1e-6;
    for (int i = 0; i < 16; ++i)
    {
        State xp = x, xm = x;
        Control up = u, um = u;
        if (i < 12)
        {
            xp(i) += h;
            xm(i) -= h;
        }
        else
        {
            up(i - 12) += h;
            um(i - 12) -= h;
        }
        numeric.col(i) = (model.derivative(xp, up) - model.derivative(xm, um)) / (2.0 * h);
    }
    return (analytic - numeric).norm() / std::max(1.0, numeric.norm());
}

/** The exact solution of the attitude kinematics for constant body rates: R(t) = R0 exp(t [w]). */
Eigen::Matrix3d skew(const Eigen::Vector3d& a)
{
    Eigen::Matrix3d m;
    m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
    return m;
}

} // namespace

TEST(QuadrotorModel, RK4JacobiansMatchCentralDifferencesAtRandomStates)
{
    QuadrotorModel model;
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> norm(0.0, 1.5);
    for (int trial = 0; trial < 200; ++trial)
    {
        const State x = randomState(rng, norm(rng));
        const Control u = randomControl(rng);
        EXPECT_LE(jacobianError(model, x, u), 1e-5) << "trial " << trial;
        EXPECT_LE(continuousJacobianError(model, x, u), 1e-5) << "trial " << trial;
    }
}

TEST(QuadrotorModel, RK4JacobiansMatchNearZeroRotation)
{
    QuadrotorModel model;
    std::mt19937_64 rng(2);
    // Exactly zero, deep inside the series region, and on both sides of the series threshold (|r| = 0.1).
    for (double rn : {0.0, 1e-9, 1e-6, 1e-4, 1e-2, 0.0999, 0.1, 0.1001})
        for (int trial = 0; trial < 20; ++trial)
        {
            const State x = randomState(rng, rn);
            const Control u = randomControl(rng);
            EXPECT_LE(jacobianError(model, x, u), 1e-5) << "|r| = " << rn;
            EXPECT_LE(continuousJacobianError(model, x, u), 1e-5) << "|r| = " << rn;
        }
}

TEST(QuadrotorModel, RK4JacobiansMatchAtLargeRotations)
{
    QuadrotorModel model;
    std::mt19937_64 rng(3);
    for (double rn : {2.0, 2.5, 3.0, 3.1})
        for (int trial = 0; trial < 20; ++trial)
        {
            const State x = randomState(rng, rn);
            const Control u = randomControl(rng);
            EXPECT_LE(jacobianError(model, x, u), 1e-5) << "|r| = " << rn;
        }
}

TEST(QuadrotorModel, SeriesAndClosedFormsAgreeAcrossTheThreshold)
{
    // The r' factor is evaluated by series below |r| = 0.1 and in closed form above: r' must be
    // continuous there to double precision, and equal to w at r = 0 (the factor tends to 1/12).
    QuadrotorModel model;
    const Control u = Control::Constant(model.hoverForce());
    State below = State::Zero(), above = State::Zero();
    below.segment<3>(9) = Eigen::Vector3d(0.3, -0.7, 0.2);
    above.segment<3>(9) = below.segment<3>(9);
    const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
    below.segment<3>(6) = axis * std::nextafter(0.1, 0.0);
    above.segment<3>(6) = axis * 0.1;
    const State fb = model.derivative(below, u), fa = model.derivative(above, u);
    EXPECT_LE((fb - fa).norm(), 1e-13);

    State zero = State::Zero();
    zero.segment<3>(9) = below.segment<3>(9);
    EXPECT_LE((model.derivative(zero, u).segment<3>(6) - zero.segment<3>(9)).norm(), 1e-15);
}

TEST(QuadrotorModel, RotationMatchesEigenAngleAxis)
{
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    for (double rn : {0.0, 1e-8, 1e-3, 0.05, 0.1, 0.5, 1.0, 2.0, 3.1})
        for (int trial = 0; trial < 10; ++trial)
        {
            const Eigen::Vector3d axis = Eigen::Vector3d(uni(rng), uni(rng), uni(rng)).normalized();
            const Eigen::Vector3d r = rn * axis;
            const Eigen::Matrix3d reference = Eigen::AngleAxisd(rn, axis).toRotationMatrix();
            EXPECT_LE((QuadrotorModel::rotation(r) - reference).norm(), 1e-14) << "|r| = " << rn;
            EXPECT_LE((QuadrotorModel::quaternion(r).toRotationMatrix() - reference).norm(), 1e-14);
            EXPECT_NEAR(QuadrotorModel::quaternion(r).norm(), 1.0, 1e-15);
        }
}

TEST(QuadrotorModel, AttitudeKinematicsFollowBodyRates)
{
    // Integrating r' for constant w must reproduce the exact rotation R0 exp(t [w]).
    QuadrotorModel::Parameters p;
    p.inertia = Eigen::Matrix3d::Identity() * 0.05;
    QuadrotorModel model(p);
    std::mt19937_64 rng(5);
    for (int trial = 0; trial < 10; ++trial)
    {
        State x = randomState(rng, 0.3 + 0.2 * trial);
        // With J = c I and equal rotor forces, w stays constant (w x Jw = 0, no torque).
        const Control u = Control::Constant(model.hoverForce());
        const Eigen::Matrix3d r0 = QuadrotorModel::rotation(x.segment<3>(6));
        const Eigen::Vector3d w = x.segment<3>(9);
        const double duration = 0.5;
        const int steps = 500;
        for (int k = 0; k < steps; ++k)
            x = model.step(x, u, duration / steps);
        const Eigen::Matrix3d exact =
            r0 * Eigen::AngleAxisd(duration * w.norm(), w.normalized()).toRotationMatrix();
        EXPECT_LE((QuadrotorModel::rotation(x.segment<3>(6)) - exact).norm(), 1e-9) << "trial " << trial;
        EXPECT_LE((x.segment<3>(9) - w).norm(), 1e-12);
        (void)skew;
    }
}

TEST(QuadrotorModel, HoverIsAnEquilibrium)
{
    QuadrotorModel model;
    EXPECT_NEAR(model.hoverForce(), 0.5 * 9.80665 / 4.0, 1e-15);
    const Control u = Control::Constant(model.hoverForce());
    for (double yaw : {0.0, 0.7, -2.0})
    {
        State x = State::Zero();
        x.segment<3>(0) = Eigen::Vector3d(1.0, -2.0, 3.0);
        x(8) = yaw; // a pure yaw keeps the thrust vertical
        EXPECT_LE(model.derivative(x, u).norm(), 1e-14) << "yaw " << yaw;
        State y = x;
        for (int k = 0; k < 200; ++k)
            y = model.step(y, u, dt);
        EXPECT_LE((y - x).norm(), 1e-12) << "yaw " << yaw;
    }
}

TEST(QuadrotorModel, TrimIsSteadyFlight)
{
    QuadrotorModel model;
    for (const Eigen::Vector3d& v : {Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d(-0.5, 2.0, 0.3),
                                     Eigen::Vector3d(0.0, 0.0, -1.0), Eigen::Vector3d::Zero().eval()})
    {
        double force = 0.0;
        const State x = model.trimState(v, force);
        const State f = model.derivative(x, Control::Constant(force));
        EXPECT_LE((f.segment<3>(0) - v).norm(), 1e-15);
        EXPECT_LE(f.tail<9>().norm(), 1e-14) << v.transpose();
    }
}

TEST(QuadrotorModel, FlatStateHasTheRequestedAcceleration)
{
    // The differential-flatness state flies with the requested velocity and acceleration and no body rates.
    QuadrotorModel model;
    for (const auto& va : {std::make_pair(Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d(0.0, 2.0, 0.0)),
                           std::make_pair(Eigen::Vector3d(-0.5, 2.0, 0.3), Eigen::Vector3d(1.0, -1.0, 0.5)),
                           std::make_pair(Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.0, 0.0, -3.0))})
    {
        double force = 0.0;
        const State x = model.flatState(va.first, va.second, force);
        const State f = model.derivative(x, Control::Constant(force));
        EXPECT_LE((f.segment<3>(0) - va.first).norm(), 1e-15);
        EXPECT_LE((f.segment<3>(3) - va.second).norm(), 1e-13) << va.second.transpose();
        EXPECT_LE(x.tail<3>().norm(), 0.0);
        // No yaw: the rotation axis is horizontal (the minimal rotation of e3 onto the thrust axis).
        EXPECT_LE(std::abs(x(8)), 1e-15);
    }
}

TEST(QuadrotorModel, RK4JacobianIsBlockUpperTriangular)
{
    // The backward pass skips these blocks: position drives nothing, velocity only position, attitude only
    // position and velocity; the position block is the identity. They must be exactly zero / identity.
    QuadrotorModel model;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> norm(0.0, 2.5);
    for (int trial = 0; trial < 50; ++trial)
    {
        QuadrotorModel::StateJacobian a;
        QuadrotorModel::ControlJacobian b;
        model.step(randomState(rng, norm(rng)), randomControl(rng), 0.05, a, b);
        const Eigen::Matrix3d pp = a.block<3, 3>(0, 0);
        EXPECT_EQ((pp - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 0.0);
        const Eigen::Matrix<double, 9, 3> belowP = a.block<9, 3>(3, 0);
        const Eigen::Matrix<double, 6, 3> belowV = a.block<6, 3>(6, 3);
        const Eigen::Matrix3d belowR = a.block<3, 3>(9, 6);
        EXPECT_EQ(belowP.cwiseAbs().maxCoeff(), 0.0);
        EXPECT_EQ(belowV.cwiseAbs().maxCoeff(), 0.0);
        EXPECT_EQ(belowR.cwiseAbs().maxCoeff(), 0.0);
    }
}

TEST(QuadrotorModel, RK4StepMatchesFineIntegration)
{
    QuadrotorModel model;
    std::mt19937_64 rng(6);
    for (int trial = 0; trial < 20; ++trial)
    {
        const State x = randomState(rng, 0.8);
        const Control u = randomControl(rng);
        // Reference: 2000 RK4 sub-steps (error ~ (dt/2000)^4, far below the one-step error).
        auto fine = [&](double h)
        {
            State y = x;
            for (int k = 0; k < 2000; ++k)
                y = model.step(y, u, h / 2000);
            return y;
        };
        const double err = (model.step(x, u, dt) - fine(dt)).norm();
        const double errHalf = (model.step(x, u, 0.5 * dt) - fine(0.5 * dt)).norm();
        EXPECT_LE(err, 1e-5) << "trial " << trial;
        // Local error of a fourth-order method is O(dt^5): halving dt divides it by ~32.
        EXPECT_GT(err / errHalf, 20.0) << "trial " << trial;
        EXPECT_LT(err / errHalf, 45.0) << "trial " << trial;
    }
}

TEST(QuadrotorModel, ThrustIsTheSumOfRotorForces)
{
    QuadrotorModel model;
    const State x = State::Zero();
    const Control u(1.0, 2.0, 0.5, 1.5);
    EXPECT_NEAR(model.derivative(x, u)(5), (u.sum() - 0.0) / 0.5 - 9.80665, 1e-14);
    // Roll from rotors 2 and 4, pitch from 3 and 1, yaw from the alternating sum.
    const State f = model.derivative(x, u);
    EXPECT_NEAR(f(9), 0.17145 * (2.0 - 1.5) / 0.05, 1e-13);
    EXPECT_NEAR(f(10), 0.17145 * (0.5 - 1.0) / 0.05, 1e-13);
    EXPECT_NEAR(f(11), 0.0245 * (1.0 - 2.0 + 0.5 - 1.5) / 0.05, 1e-13);
}

TEST(QuadrotorModel, BoundsAndParameterValidation)
{
    QuadrotorModel model;
    EXPECT_TRUE(model.withinBounds(Control(0.0, 2.5, 1.0, 1.2)));
    EXPECT_FALSE(model.withinBounds(Control(-1e-12, 1.0, 1.0, 1.0)));
    EXPECT_FALSE(model.withinBounds(Control(1.0, 1.0, 2.5 + 1e-12, 1.0)));
    QuadrotorModel::Parameters p;
    p.mass = -1.0;
    EXPECT_THROW(QuadrotorModel{p}, std::invalid_argument);
    p = QuadrotorModel::Parameters{};
    p.inertia(0, 0) = -1.0;
    EXPECT_THROW(QuadrotorModel{p}, std::invalid_argument);
    p = QuadrotorModel::Parameters{};
    p.maxRotorForce = -1.0;
    EXPECT_THROW(QuadrotorModel{p}, std::invalid_argument);
    p = QuadrotorModel::Parameters{};
    p.dragCoefficient = std::nan("");
    EXPECT_THROW(QuadrotorModel{p}, std::invalid_argument);
}
