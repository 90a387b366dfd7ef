#include <ompl_mav/smoothing/ILQRSolver.h>

#include <ompl_mav/util/Arguments.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ompl_mav
{
namespace
{

using Matrix4 = Eigen::Matrix4d;
using Vector4 = Eigen::Vector4d;
using Mask = Eigen::Array<bool, 4, 1>;

/** The free-subspace Hessian with the clamped rows and columns replaced by the identity, so one
 *  fixed-size Cholesky serves every active set; false when the free block is not positive definite. */
bool factorFree(const Matrix4& h, const Mask& clamped, Eigen::LLT<Matrix4>& llt)
{
    Matrix4 m = h;
    for (int i = 0; i < 4; ++i)
        if (clamped(i))
        {
            m.row(i).setZero();
            m.col(i).setZero();
            m(i, i) = 1.0;
        }
    llt.compute(m);
    return llt.info() == Eigen::Success;
}

/**
 * min 0.5 x'Hx + g'x subject to lower <= x <= upper, by projected Newton (Bertsekas; the box-QP of
 * control-limited DDP). Returns false when H is not positive definite on the free subspace. On return,
 * `clamped` marks the bounds that are active with the gradient pushing outwards and `llt` holds the
 * factor of the free block (see factorFree).
 */
bool boxQP(const Matrix4& h, const Vector4& g, const Vector4& lower, const Vector4& upper, Vector4& x,
           Mask& clamped, Eigen::LLT<Matrix4>& llt)
{
    auto value = [&](const Vector4& y) { return 0.5 * y.dot(h * y) + g.dot(y); };
    x = x.cwiseMax(lower).cwiseMin(upper);
    Mask previous = Mask::Constant(false);
    for (int iteration = 0; iteration < 50; ++iteration)
    {
        const Vector4 grad = g + h * x;
        clamped = ((x.array() <= lower.array()) && (grad.array() > 0.0)) ||
                  ((x.array() >= upper.array()) && (grad.array() < 0.0));
        if (!factorFree(h, clamped, llt))
            return false;
        Vector4 freeGrad = grad;
        for (int i = 0; i < 4; ++i)
            if (clamped(i))
                freeGrad(i) = 0.0;
        if (freeGrad.squaredNorm() < 1e-20 || (iteration > 0 && (clamped == previous).all() &&
                                               freeGrad.squaredNorm() < 1e-16 * (1.0 + x.squaredNorm())))
            return true;
        previous = clamped;
        const Vector4 direction = -llt.solve(freeGrad);
        const double f0 = value(x);
        double step = 1.0;
        bool moved = false;
        for (int ls = 0; ls < 30; ++ls, step *= 0.5)
        {
            const Vector4 candidate = (x + step * direction).cwiseMax(lower).cwiseMin(upper);
            if (value(candidate) <= f0 + 0.1 * grad.dot(candidate - x))
            {
                moved = (candidate - x).squaredNorm() > 0.0;
                x = candidate;
                break;
            }
        }
        if (!moved)
            break;
    }
    const Vector4 grad = g + h * x;
    clamped = ((x.array() <= lower.array()) && (grad.array() > 0.0)) ||
              ((x.array() >= upper.array()) && (grad.array() < 0.0));
    return factorFree(h, clamped, llt);
}

} // namespace

ILQRSolver::ILQRSolver(const QuadrotorModel& model) : ILQRSolver(model, Options{}) {}

ILQRSolver::ILQRSolver(const QuadrotorModel& model, const Options& options) : model_(model), options_(options)
{
}

double ILQRSolver::rollout(const State& x0, double dt, const ILQRCost& cost, const Controls& controls,
                           States& states) const
{
    states[0] = x0;
    double total = 0.0;
    for (std::size_t k = 0; k < controls.size(); ++k)
    {
        total += cost.running(k, states[k], controls[k]);
        states[k + 1] = model_.step(states[k], controls[k], dt);
    }
    return total + cost.terminal(states.back());
}

bool ILQRSolver::backwardPass(const ILQRCost& cost, double regularization, double& dv1, double& dv2)
{
    const std::size_t n = nominalControls_.size();
    const auto& params = model_.parameters();
    const Vector4 uMin = Vector4::Constant(params.minRotorForce);
    const Vector4 uMax = Vector4::Constant(params.maxRotorForce);

    State vx;
    ILQRCost::StateHessian vxx;
    cost.terminalDerivatives(nominalStates_[n], vx, vxx);
    dv1 = 0.0;
    dv2 = 0.0;

    State lx;
    Control lu;
    ILQRCost::StateHessian lxx;
    ILQRCost::ControlHessian luu;
    Eigen::LLT<Matrix4> llt;
    for (std::size_t k = n; k-- > 0;)
    {
        const auto& a = a_[k];
        const auto& b = b_[k];
        cost.runningDerivatives(k, nominalStates_[k], nominalControls_[k], lx, lu, lxx, luu);
        // A is block upper triangular in the blocks (p, v, r, w), with the identity as its p-p block: p
        // drives nothing, v only p, r only p and v, w all (QuadrotorModel's dynamics; the model test
        // checks that these blocks of the RK4 Jacobian are exactly zero). The products skip the zeros.
        State qx = lx;
        qx.head<3>() += vx.head<3>();
        qx.segment<3>(3) += a.block<6, 3>(0, 3).transpose().lazyProduct(vx.head<6>());
        qx.segment<3>(6) += a.block<9, 3>(0, 6).transpose().lazyProduct(vx.head<9>());
        qx.segment<3>(9) += a.block<12, 3>(0, 9).transpose().lazyProduct(vx);
        const Vector4 qu = lu + b.transpose().lazyProduct(vx);
        Eigen::Matrix<double, 12, 12> va;
        va.leftCols<3>() = vxx.leftCols<3>();
        va.middleCols<3>(3) = vxx.leftCols<6>().lazyProduct(a.block<6, 3>(0, 3));
        va.middleCols<3>(6) = vxx.leftCols<9>().lazyProduct(a.block<9, 3>(0, 6));
        va.middleCols<3>(9) = vxx.lazyProduct(a.block<12, 3>(0, 9));
        const Eigen::Matrix<double, 12, 4> vb = vxx.lazyProduct(b);
        Eigen::Matrix<double, 12, 12> qxx = lxx;
        qxx.topRows<3>() += va.topRows<3>();
        qxx.middleRows<3>(3) += a.block<6, 3>(0, 3).transpose().lazyProduct(va.topRows<6>());
        qxx.middleRows<3>(6) += a.block<9, 3>(0, 6).transpose().lazyProduct(va.topRows<9>());
        qxx.middleRows<3>(9) += a.block<12, 3>(0, 9).transpose().lazyProduct(va);
        Matrix4 quu = luu + b.transpose().lazyProduct(vb);
        const Eigen::Matrix<double, 4, 12> qux = b.transpose().lazyProduct(va);
        Matrix4 quuReg = quu;
        quuReg.diagonal().array() += regularization;

        Vector4 du = feedforward_[k]; // warm start from the previous iteration's step
        Mask clamped;
        if (!boxQP(quuReg, qu, uMin - nominalControls_[k], uMax - nominalControls_[k], du, clamped, llt))
            return false;
        Eigen::Matrix<double, 4, 12> quxFree = qux;
        for (int i = 0; i < 4; ++i)
            if (clamped(i))
                quxFree.row(i).setZero();
        Eigen::Matrix<double, 4, 12>& gain = gains_[k];
        const Matrix4 inverse = llt.solve(Matrix4::Identity());
        gain = -inverse.lazyProduct(quxFree);
        feedforward_[k] = du;

        dv1 += du.dot(qu);
        dv2 += 0.5 * du.dot(quu * du);
        const Eigen::Matrix<double, 12, 4> kq = gain.transpose().lazyProduct(quu);
        vx = qx + kq * du + gain.transpose() * qu + qux.transpose() * du;
        const Eigen::Matrix<double, 12, 12> cross = gain.transpose().lazyProduct(qux);
        vxx = qxx + kq.lazyProduct(gain) + cross + cross.transpose();
        vxx = 0.5 * (vxx + vxx.transpose()).eval();
    }
    return true;
}

double ILQRSolver::initialise(const State& x0, double dt, ILQRCost& cost, const Controls& controls)
{
    const std::size_t n = controls.size();
    const auto& params = model_.parameters();
    a_.resize(n);
    b_.resize(n);
    gains_.resize(n);
    feedforward_.assign(n, Control::Zero());
    nominalControls_.resize(n);
    trialControls_.resize(n);
    nominalStates_.resize(n + 1);
    trialStates_.resize(n + 1);

    for (std::size_t k = 0; k < n; ++k)
        nominalControls_[k] = controls[k].cwiseMax(params.minRotorForce).cwiseMin(params.maxRotorForce);
    nominalStates_[0] = x0;
    for (std::size_t k = 0; k < n; ++k)
        nominalStates_[k + 1] = model_.step(nominalStates_[k], nominalControls_[k], dt);
    // A rollout that leaves the finite numbers (non-finite controls, a dt the model cannot integrate)
    // has no cost to minimise: solve() returns it as it is, and the caller's check of the states refuses it.
    for (const State& x : nominalStates_)
        if (!x.allFinite())
            return std::numeric_limits<double>::infinity();
    cost.setNominal(nominalStates_);
    return rollout(x0, dt, cost, nominalControls_, nominalStates_);
}

bool ILQRSolver::lineSearch(const State& x0, double dt, const ILQRCost& cost, double j, double dv1,
                            double dv2, double& jNew)
{
    const std::size_t n = nominalControls_.size();
    const auto& params = model_.parameters();
    jNew = j;
    double alpha = 1.0;
    for (unsigned ls = 0; ls < options_.maxLineSearchSteps; ++ls, alpha *= 0.5)
    {
        trialStates_[0] = x0;
        jNew = 0.0;
        for (std::size_t k = 0; k < n; ++k)
        {
            Control u = nominalControls_[k] + alpha * feedforward_[k] +
                        gains_[k] * (trialStates_[k] - nominalStates_[k]);
            u = u.cwiseMax(params.minRotorForce).cwiseMin(params.maxRotorForce);
            trialControls_[k] = u;
            jNew += cost.running(k, trialStates_[k], u);
            trialStates_[k + 1] = model_.step(trialStates_[k], u, dt);
        }
        jNew += cost.terminal(trialStates_[n]);
        const double expected = -(alpha * dv1 + alpha * alpha * dv2);
        if (std::isfinite(jNew) && jNew < j && (expected <= 0.0 || (j - jNew) >= options_.armijo * expected))
            return true;
    }
    return false;
}

double ILQRSolver::nominalCost(ILQRCost& cost)
{
    // The cost may depend on the nominal (nearest obstacles): re-evaluate it there before comparing.
    const std::size_t n = nominalControls_.size();
    cost.setNominal(nominalStates_);
    double j = cost.terminal(nominalStates_[n]);
    for (std::size_t k = 0; k < n; ++k)
        j += cost.running(k, nominalStates_[k], nominalControls_[k]);
    return j;
}

ILQRSolver::Result ILQRSolver::solve(const State& x0, double dt, ILQRCost& cost, Controls& controls,
                                     States& states, const ompl::base::PlannerTerminationCondition& ptc)
{
    if (controls.empty())
        throw std::invalid_argument("ILQRSolver::solve: the horizon is empty (no controls)");
    args::requirePositive("ILQRSolver::solve", "dt", dt);
    if (!x0.allFinite())
        throw std::invalid_argument("ILQRSolver::solve: the initial state is not finite");

    const std::size_t n = controls.size();
    double j = initialise(x0, dt, cost, controls);
    Result result;
    result.initialCost = j;
    double mu = options_.initialRegularization;
    while (std::isfinite(j) && result.iterations < options_.maxIterations)
    {
        if (ptc())
        {
            result.terminated = true;
            break;
        }
        ++result.iterations;
        for (std::size_t k = 0; k < n; ++k)
            model_.step(nominalStates_[k], nominalControls_[k], dt, a_[k], b_[k]);

        double dv1 = 0.0, dv2 = 0.0;
        bool backward = false;
        while (!(backward = backwardPass(cost, mu, dv1, dv2)) && mu < options_.maxRegularization)
            mu = std::max(mu * options_.regularizationFactor, options_.minRegularization);
        if (!backward)
            break;

        // Feed-forward steps this small cannot change the cost beyond round-off: a stationary point.
        if (-dv1 < options_.relativeTolerance * 1e-3 * std::max(1.0, j))
        {
            result.converged = true;
            break;
        }

        double jNew = j;
        if (!lineSearch(x0, dt, cost, j, dv1, dv2, jNew))
        {
            mu = std::max(mu * options_.regularizationFactor, options_.minRegularization);
            if (mu > options_.maxRegularization)
                break;
            continue;
        }
        std::swap(nominalStates_, trialStates_);
        std::swap(nominalControls_, trialControls_);
        mu = mu / options_.regularizationFactor;
        if (mu < options_.minRegularization)
            mu = 0.0;
        const double decrease = j - jNew;
        j = nominalCost(cost);
        if (decrease < options_.relativeTolerance * j)
        {
            result.converged = true;
            break;
        }
    }
    result.finalCost = j;
    controls = nominalControls_;
    states = nominalStates_;
    return result;
}

} // namespace ompl_mav
