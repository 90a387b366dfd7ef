#include <ompl_mav/smoothing/QuadrotorModel.h>

#include <ompl_mav/util/Arguments.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <stdexcept>
#include <string>

namespace ompl_mav
{
namespace
{

/** Below this s = |r|^2 the functions of |r| are evaluated by their Taylor series in s: the truncation
 *  error there is below 1e-18 and the closed forms lose at most ~1e-13 relative above it. */
constexpr double seriesThreshold = 1e-2;

/** A function of s = |r|^2 and its derivative d/ds. */
struct ScalarAndSlope
{
    double value;
    double slope;
};

/** sin(t)/t with t = sqrt(s). */
ScalarAndSlope sinc(double s)
{
    if (s < seriesThreshold)
        return {
            1.0 + s * (-1.0 / 6 + s * (1.0 / 120 + s * (-1.0 / 5040 + s * (1.0 / 362880 - s / 39916800.0)))),
            -1.0 / 6 + s * (2.0 / 120 + s * (-3.0 / 5040 + s * (4.0 / 362880 - s * 5.0 / 39916800.0)))};
    const double t = std::sqrt(s);
    const double st = std::sin(t);
    const double ct = std::cos(t);
    return {st / t, (t * ct - st) / (2.0 * s * t)};
}

/** (1 - cos t)/t^2 with t = sqrt(s). */
ScalarAndSlope cosc(double s)
{
    if (s < seriesThreshold)
        return {0.5 + s * (-1.0 / 24 +
                           s * (1.0 / 720 + s * (-1.0 / 40320 + s * (1.0 / 3628800 - s / 479001600.0)))),
                -1.0 / 24 +
                    s * (2.0 / 720 + s * (-3.0 / 40320 + s * (4.0 / 3628800 - s * 5.0 / 479001600.0)))};
    const double t = std::sqrt(s);
    const double sh = std::sin(0.5 * t);
    const double oneMinusCos = 2.0 * sh * sh;
    return {oneMinusCos / s, (t * std::sin(t) - 2.0 * oneMinusCos) / (2.0 * s * s)};
}

/** (1 - t / (2 tan(t/2))) / t^2 with t = sqrt(s): the [r]^2 w coefficient of r'. Tends to 1/12. The
 *  series is that of (t/2) cot(t/2) = sum_n (-1)^n B_2n t^2n / (2n)!. */
ScalarAndSlope attitudeRateFactor(double s)
{
    constexpr double c1 = 1.0 / 12, c2 = 1.0 / 720, c3 = 1.0 / 30240, c4 = 1.0 / 1209600, c5 = 1.0 / 47900160,
                     c6 = 691.0 / 1307674368000.0;
    if (s < seriesThreshold)
        return {c1 + s * (c2 + s * (c3 + s * (c4 + s * (c5 + s * c6)))),
                c2 + s * (2 * c3 + s * (3 * c4 + s * (4 * c5 + s * 5 * c6)))};
    const double t = std::sqrt(s);
    const double half = 0.5 * t;
    const double phi = half / std::tan(half);
    const double sh = std::sin(half);
    const double dphi = 0.5 / std::tan(half) - 0.25 * t / (sh * sh);
    const double phiSlope = dphi / (2.0 * t);
    return {(1.0 - phi) / s, -phiSlope / s - (1.0 - phi) / (s * s)};
}

Eigen::Matrix3d skew(const Eigen::Vector3d& a)
{
    Eigen::Matrix3d m;
    m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
    return m;
}

} // namespace

QuadrotorModel::QuadrotorModel() : QuadrotorModel(Parameters{}) {}

QuadrotorModel::QuadrotorModel(const Parameters& parameters) : params_(parameters)
{
    args::requireFinite("QuadrotorModel", "mass", params_.mass);
    args::requireFinite("QuadrotorModel", "armLength", params_.armLength);
    args::requireFinite("QuadrotorModel", "momentConstant", params_.momentConstant);
    args::requireFinite("QuadrotorModel", "dragCoefficient", params_.dragCoefficient);
    args::requireFinite("QuadrotorModel", "gravity", params_.gravity);
    args::requireFinite("QuadrotorModel", "minRotorForce", params_.minRotorForce);
    args::requireFinite("QuadrotorModel", "maxRotorForce", params_.maxRotorForce);
    if (!params_.inertia.allFinite())
        throw std::invalid_argument("QuadrotorModel: parameter inertia is not finite");
    args::requirePositive("QuadrotorModel", "mass", params_.mass);
    args::requirePositive("QuadrotorModel", "armLength", params_.armLength);
    args::requirePositive("QuadrotorModel", "gravity", params_.gravity);
    args::requireNonNegative("QuadrotorModel", "dragCoefficient", params_.dragCoefficient);
    if (!(params_.minRotorForce < params_.maxRotorForce))
        throw std::invalid_argument("QuadrotorModel: minRotorForce (" + args::text(params_.minRotorForce) +
                                    ") must be below maxRotorForce (" + args::text(params_.maxRotorForce) +
                                    ")");
    if (!params_.inertia.isApprox(params_.inertia.transpose(), 1e-12))
        throw std::invalid_argument("QuadrotorModel: inertia must be symmetric");
    Eigen::LLT<Eigen::Matrix3d> llt(params_.inertia);
    if (llt.info() != Eigen::Success)
        throw std::invalid_argument("QuadrotorModel: inertia must be positive definite");
    inertiaInverse_ = llt.solve(Eigen::Matrix3d::Identity());

    const double rho = params_.armLength;
    const double km = params_.momentConstant;
    Eigen::Matrix<double, 3, 4> torque;
    torque << 0.0, rho, 0.0, -rho, // roll: rho (u2 - u4)
        -rho, 0.0, rho, 0.0,       // pitch: rho (u3 - u1)
        km, -km, km, -km;          // yaw: k_M (u1 - u2 + u3 - u4)
    torqueMap_ = inertiaInverse_ * torque;
}

QuadrotorModel::State QuadrotorModel::derivative(const State& x, const Control& u) const
{
    const Eigen::Vector3d v = x.segment<3>(3);
    const Eigen::Vector3d r = x.segment<3>(6);
    const Eigen::Vector3d w = x.segment<3>(9);
    const double s = r.squaredNorm();
    const double a = sinc(s).value;
    const double b = cosc(s).value;
    const double c = attitudeRateFactor(s).value;
    // exp([r]) e3 = e3 + a (r x e3) + b r x (r x e3)
    const Eigen::Vector3d thrustAxis(a * r.y() + b * r.x() * r.z(), -a * r.x() + b * r.y() * r.z(),
                                     1.0 + b * (r.z() * r.z() - s));
    const Eigen::Vector3d rw = r.cross(w);
    const Eigen::Vector3d jw = params_.inertia * w;

    State f;
    f.segment<3>(0) = v;
    f.segment<3>(3) = (u.sum() * thrustAxis - params_.dragCoefficient * v) / params_.mass;
    f(5) -= params_.gravity;
    f.segment<3>(6) = w + 0.5 * rw + c * r.cross(rw);
    f.segment<3>(9) = torqueMap_ * u - inertiaInverse_ * w.cross(jw);
    return f;
}

QuadrotorModel::State QuadrotorModel::derivative(const State& x, const Control& u, StageJacobian& jac) const
{
    const Eigen::Vector3d v = x.segment<3>(3);
    const Eigen::Vector3d r = x.segment<3>(6);
    const Eigen::Vector3d w = x.segment<3>(9);
    const double s = r.squaredNorm();
    const ScalarAndSlope a = sinc(s);
    const ScalarAndSlope b = cosc(s);
    const ScalarAndSlope c = attitudeRateFactor(s);
    const Eigen::Vector3d rxe3(r.y(), -r.x(), 0.0);
    const Eigen::Vector3d rxrxe3(r.x() * r.z(), r.y() * r.z(), r.z() * r.z() - s);
    const Eigen::Vector3d thrustAxis = Eigen::Vector3d::UnitZ() + a.value * rxe3 + b.value * rxrxe3;
    const Eigen::Vector3d rw = r.cross(w);
    const Eigen::Vector3d rrw = r.cross(rw);
    const Eigen::Vector3d jw = params_.inertia * w;
    const double thrust = u.sum();
    const double invMass = 1.0 / params_.mass;

    State f;
    f.segment<3>(0) = v;
    f.segment<3>(3) = (thrust * thrustAxis - params_.dragCoefficient * v) * invMass;
    f(5) -= params_.gravity;
    f.segment<3>(6) = w + 0.5 * rw + c.value * rrw;
    f.segment<3>(9) = torqueMap_ * u - inertiaInverse_ * w.cross(jw);

    // d(r x e3)/dr = -[e3]; d(r r_z - s e3)/dr = r_z I + r e3^T - 2 e3 r^T.
    Eigen::Matrix3d dRxe3 = Eigen::Matrix3d::Zero();
    dRxe3(0, 1) = 1.0;
    dRxe3(1, 0) = -1.0;
    Eigen::Matrix3d dRxRxe3 = r.z() * Eigen::Matrix3d::Identity();
    dRxRxe3.col(2) += r;
    dRxRxe3.row(2) -= 2.0 * r.transpose();
    const Eigen::Matrix3d dAxis = 2.0 * a.slope * rxe3 * r.transpose() + a.value * dRxe3 +
                                  2.0 * b.slope * rxrxe3 * r.transpose() + b.value * dRxRxe3;
    jac.dvdr = (thrust * invMass) * dAxis;
    jac.dvdu = thrustAxis * invMass;

    // r x (r x w) = r (r.w) - s w; its r-derivative is (r.w) I + r w^T - 2 w r^T.
    const double rDotW = r.dot(w);
    Eigen::Matrix3d dRrw = rDotW * Eigen::Matrix3d::Identity() + r * w.transpose() - 2.0 * w * r.transpose();
    jac.drdr = -0.5 * skew(w) + c.value * dRrw + 2.0 * c.slope * rrw * r.transpose();
    const Eigen::Matrix3d sr = skew(r);
    jac.drdw = Eigen::Matrix3d::Identity() + 0.5 * sr + c.value * (sr * sr);
    // d(w x Jw)/dw = [w] J - [Jw]
    jac.dwdw = -inertiaInverse_ * (skew(w) * params_.inertia - skew(jw));
    return f;
}

void QuadrotorModel::derivativeJacobians(const State& x, const Control& u, StateJacobian& fx,
                                         ControlJacobian& fu) const
{
    StageJacobian j;
    derivative(x, u, j);
    fx.setZero();
    fx.block<3, 3>(0, 3).setIdentity();
    fx.block<3, 3>(3, 3) = -(params_.dragCoefficient / params_.mass) * Eigen::Matrix3d::Identity();
    fx.block<3, 3>(3, 6) = j.dvdr;
    fx.block<3, 3>(6, 6) = j.drdr;
    fx.block<3, 3>(6, 9) = j.drdw;
    fx.block<3, 3>(9, 9) = j.dwdw;
    fu.setZero();
    fu.block<3, 4>(3, 0) = j.dvdu.replicate<1, 4>();
    fu.block<3, 4>(9, 0) = torqueMap_;
}

QuadrotorModel::State QuadrotorModel::step(const State& x, const Control& u, double dt) const
{
    const State k1 = derivative(x, u);
    const State k2 = derivative(x + 0.5 * dt * k1, u);
    const State k3 = derivative(x + 0.5 * dt * k2, u);
    const State k4 = derivative(x + dt * k3, u);
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

namespace
{
using StageDerivative = Eigen::Matrix<double, 12, 16>;

/** dk/dz for one RK4 stage: F + scale * Fx * previous, with F = [Fx Fu] of this stage and z = (x, u);
 *  Fx's block structure (most of it zero or identity) is applied directly. */
void stageDerivative(const QuadrotorModel::StageJacobian& j, double drag,
                     const Eigen::Matrix<double, 3, 4>& torque, double scale, const StageDerivative* previous,
                     StageDerivative& out)
{
    if (previous)
    {
        const StageDerivative& m = *previous;
        out.middleRows<3>(0) = scale * m.middleRows<3>(3);
        out.middleRows<3>(3) = scale * (-drag * m.middleRows<3>(3) + j.dvdr.lazyProduct(m.middleRows<3>(6)));
        out.middleRows<3>(6) =
            scale * (j.drdr.lazyProduct(m.middleRows<3>(6)) + j.drdw.lazyProduct(m.middleRows<3>(9)));
        out.middleRows<3>(9) = scale * (j.dwdw.lazyProduct(m.middleRows<3>(9)));
    }
    else
        out.setZero();
    out.block<3, 3>(0, 3).diagonal().array() += 1.0;
    out.block<3, 3>(3, 3).diagonal().array() -= drag;
    out.block<3, 3>(3, 6) += j.dvdr;
    out.block<3, 3>(6, 6) += j.drdr;
    out.block<3, 3>(6, 9) += j.drdw;
    out.block<3, 3>(9, 9) += j.dwdw;
    out.block<3, 4>(3, 12).colwise() += j.dvdu;
    out.block<3, 4>(9, 12) += torque;
}
} // namespace

QuadrotorModel::State QuadrotorModel::step(const State& x, const Control& u, double dt, StateJacobian& a,
                                           ControlJacobian& b) const
{
    const double drag = params_.dragCoefficient / params_.mass;
    StageJacobian j;
    StageDerivative d1, d2, d3, d4;

    const State k1 = derivative(x, u, j);
    stageDerivative(j, drag, torqueMap_, 0.0, nullptr, d1);
    const State k2 = derivative(x + 0.5 * dt * k1, u, j);
    stageDerivative(j, drag, torqueMap_, 0.5 * dt, &d1, d2);
    const State k3 = derivative(x + 0.5 * dt * k2, u, j);
    stageDerivative(j, drag, torqueMap_, 0.5 * dt, &d2, d3);
    const State k4 = derivative(x + dt * k3, u, j);
    stageDerivative(j, drag, torqueMap_, dt, &d3, d4);

    d1 += 2.0 * (d2 + d3) + d4;
    a = (dt / 6.0) * d1.leftCols<12>();
    a.diagonal().array() += 1.0;
    b = (dt / 6.0) * d1.rightCols<4>();
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

QuadrotorModel::State QuadrotorModel::trimState(const Eigen::Vector3d& velocity, double& rotorForce) const
{
    return flatState(velocity, Eigen::Vector3d::Zero(), rotorForce);
}

QuadrotorModel::State QuadrotorModel::flatState(const Eigen::Vector3d& velocity,
                                                const Eigen::Vector3d& acceleration, double& rotorForce) const
{
    // thrust * axis = m (a + g e3) + k_v v.
    Eigen::Vector3d force = params_.dragCoefficient * velocity + params_.mass * acceleration;
    force.z() += params_.mass * params_.gravity;
    const double thrust = force.norm();
    rotorForce = 0.25 * thrust;
    const Eigen::Vector3d axis = force / thrust;
    const Eigen::Vector3d normal = Eigen::Vector3d::UnitZ().cross(axis);
    const double sine = normal.norm();
    const double angle = std::atan2(sine, axis.z());
    State x = State::Zero();
    x.segment<3>(3) = velocity;
    if (sine > 0.0)
        x.segment<3>(6) = normal * (angle / sine);
    return x;
}

bool QuadrotorModel::withinBounds(const Control& u) const
{
    return (u.array() >= params_.minRotorForce).all() && (u.array() <= params_.maxRotorForce).all();
}

Eigen::Matrix3d QuadrotorModel::rotation(const Eigen::Vector3d& r)
{
    const double s = r.squaredNorm();
    const Eigen::Matrix3d k = skew(r);
    return Eigen::Matrix3d::Identity() + sinc(s).value * k + cosc(s).value * (k * k);
}

Eigen::Quaterniond QuadrotorModel::quaternion(const Eigen::Vector3d& r)
{
    const double s = r.squaredNorm();
    // sin(t/2)/t = sinc(s/4)/2
    const double half = 0.5 * sinc(0.25 * s).value;
    const double w = std::cos(0.5 * std::sqrt(s));
    return Eigen::Quaterniond(w, half * r.x(), half * r.y(), half * r.z());
}

} // namespace ompl_mav
