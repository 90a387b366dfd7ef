#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/environment/World.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/smoothing/ILQRSmoother.h>
#include <ompl_mav/smoothing/ILQRSolver.h>
#include <ompl_mav/smoothing/SmoothingCost.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <octomap/OcTree.h>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

using namespace ompl_mav;
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace
{

class QuietLogs : public ::testing::Environment
{
public:
    void SetUp() override { ompl::msg::setLogLevel(ompl::msg::LOG_WARN); }
};
const auto* const quiet = ::testing::AddGlobalTestEnvironment(new QuietLogs);

/** A free R3 space: every in-bounds state is valid. */
ob::SpaceInformationPtr freeSpace()
{
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(-20.0, 20.0);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([si = si.get()](const ob::State* s) { return si->satisfiesBounds(s); });
    si->setStateValidityCheckingResolution(0.001);
    si->setup();
    return si;
}

og::PathGeometric makePath(const ob::SpaceInformationPtr& si, const std::vector<Eigen::Vector3d>& points)
{
    og::PathGeometric path(si);
    ob::State* s = si->allocState();
    for (const auto& p : points)
    {
        if (si->getStateSpace()->getType() == ob::STATE_SPACE_SE3)
        {
            auto* se3 = s->as<ob::SE3StateSpace::StateType>();
            se3->setXYZ(p.x(), p.y(), p.z());
            se3->rotation().setIdentity();
        }
        else
            for (int a = 0; a < 3; ++a)
                s->as<ob::RealVectorStateSpace::StateType>()->values[a] = p[a];
        path.append(s);
    }
    si->freeState(s);
    return path;
}

Eigen::Vector3d position(const ob::State* s, bool se3)
{
    if (se3)
    {
        const auto* t = s->as<ob::SE3StateSpace::StateType>();
        return {t->getX(), t->getY(), t->getZ()};
    }
    const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    return {v[0], v[1], v[2]};
}

std::vector<Eigen::Vector3d> positions(const og::PathGeometric& path, bool se3 = false)
{
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
        out.push_back(position(path.getState(i), se3));
    return out;
}

/** Largest turning angle (rad) between consecutive segments of a polyline. */
double maxTurn(const std::vector<Eigen::Vector3d>& p)
{
    double worst = 0.0;
    for (std::size_t i = 1; i + 1 < p.size(); ++i)
    {
        const Eigen::Vector3d a = p[i] - p[i - 1], b = p[i + 1] - p[i];
        worst = std::max(worst, std::atan2(a.cross(b).norm(), a.dot(b)));
    }
    return worst;
}

double polylineLength(const std::vector<Eigen::Vector3d>& p)
{
    double l = 0.0;
    for (std::size_t i = 1; i < p.size(); ++i)
        l += (p[i] - p[i - 1]).norm();
    return l;
}

/** Minimum clearance (m) of a polyline from the true obstacle shapes, sampled every 1 cm. */
double minClearance(const World& world, const std::vector<Eigen::Vector3d>& p, double radius)
{
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < p.size(); ++i)
    {
        const int n = std::max(1, static_cast<int>(std::ceil((p[i] - p[i - 1]).norm() / 0.01)));
        for (int j = 0; j <= n; ++j)
            best = std::min(best, world.distanceToObstacles(p[i - 1] + (p[i] - p[i - 1]) * (double(j) / n)) -
                                      radius);
    }
    return best;
}

void expectWindowsWithinBounds(const ILQRSmoother& smoother)
{
    for (const auto& w : smoother.windows())
        for (const auto& u : w.controls)
            EXPECT_TRUE(smoother.model().withinBounds(u)) << u.transpose();
}

World cornerWorld(const std::vector<Box>& boxes)
{
    World w;
    w.name = "corner";
    w.lower = Eigen::Vector3d(-1.0, -2.0, -1.0);
    w.upper = Eigen::Vector3d(6.0, 5.0, 3.0);
    w.boxes = boxes;
    w.tree = voxelise(w, 0.05);
    return w;
}

/** Two point obstacles, so nearest() has exact closest points. */
struct TwoPoints : ObstacleDistance
{
    TwoPoints(const Eigen::Vector3d& first, const Eigen::Vector3d& second) : a(first), b(second) {}
    double distance(const Eigen::Vector3d& p) const override
    {
        return std::min((p - a).norm(), (p - b).norm());
    }
    std::size_t nearest(const Eigen::Vector3d& p, std::size_t k, ObstacleProximity* out) const override
    {
        ObstacleProximity pa{(p - a).norm(), a}, pb{(p - b).norm(), b};
        if (pb.distance < pa.distance)
            std::swap(pa, pb);
        if (k > 0)
            out[0] = pa;
        if (k > 1)
            out[1] = pb;
        return std::min<std::size_t>(k, 2);
    }
    Eigen::Vector3d a, b;
};

} // namespace

TEST(SmoothingCost, DerivativesMatchFiniteDifferences)
{
    const TwoPoints points(Eigen::Vector3d(1.0, 0.5, 0.0), Eigen::Vector3d(-0.3, 1.2, 0.4));
    ILQRSolver::States ref(3, QuadrotorModel::State::Zero());
    ref[1].head<3>() = Eigen::Vector3d(0.2, 0.3, 0.1);
    SmoothingCost::Weights w;
    w.obstacle = 2.0;
    w.obstacleSharpness = 3.0;
    w.obstacleCount = 2;
    SmoothingCost cost;
    cost.setProblem(ref, QuadrotorModel::Control::Constant(1.2), w);
    cost.setObstacles(&points, 0.1);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    ILQRSolver::States nominal(3);
    for (auto& x : nominal)
        for (int i = 0; i < 12; ++i)
            x(i) = uni(rng);
    cost.setNominal(nominal);
    const QuadrotorModel::State x = nominal[1];
    const QuadrotorModel::Control u(1.0, 0.5, 2.0, 1.5);
    QuadrotorModel::State lx;
    QuadrotorModel::Control lu;
    ILQRCost::StateHessian lxx;
    ILQRCost::ControlHessian luu;
    cost.runningDerivatives(1, x, u, lx, lu, lxx, luu);
    const double h = 1e-6;
    for (int i = 0; i < 12; ++i)
    {
        QuadrotorModel::State xp = x, xm = x;
        xp(i) += h;
        xm(i) -= h;
        EXPECT_NEAR(lx(i), (cost.running(1, xp, u) - cost.running(1, xm, u)) / (2 * h),
                    1e-6 * (1 + std::abs(lx(i))));
    }
    for (int i = 0; i < 4; ++i)
    {
        QuadrotorModel::Control up = u, um = u;
        up(i) += h;
        um(i) -= h;
        EXPECT_NEAR(lu(i), (cost.running(1, x, up) - cost.running(1, x, um)) / (2 * h), 1e-6);
    }
    // The Gauss-Newton Hessian is symmetric positive semi-definite.
    EXPECT_LE((lxx - lxx.transpose()).norm(), 1e-14);
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<ILQRCost::StateHessian>(lxx).eigenvalues().minCoeff(), -1e-12);
}

TEST(ILQRSolver, RegulatesToHoverAndHonoursTightBoundsExactly)
{
    // Start 1 m below and 0.5 m beside a hover point with rotor bounds so tight the climb saturates them.
    QuadrotorModel::Parameters p;
    p.maxRotorForce = 1.4;
    p.minRotorForce = 1.0;
    QuadrotorModel model(p);
    ILQRSolver solver(model);
    const unsigned n = 60;
    QuadrotorModel::State target = QuadrotorModel::State::Zero();
    target.head<3>() = Eigen::Vector3d(0.5, 0.0, 1.0);
    ILQRSolver::States ref(n + 1, target);
    SmoothingCost::Weights w;
    w.position = 10.0;
    SmoothingCost cost;
    const QuadrotorModel::Control hover = QuadrotorModel::Control::Constant(model.hoverForce());
    cost.setProblem(ref, hover, w);
    ILQRSolver::Controls u(n, hover);
    ILQRSolver::States x;
    const auto r =
        solver.solve(QuadrotorModel::State::Zero(), 0.05, cost, u, x, ob::plannerNonTerminatingCondition());
    EXPECT_LT(r.finalCost, 0.2 * r.initialCost);
    EXPECT_GT(r.iterations, 1u);
    ASSERT_EQ(x.size(), n + 1);
    ASSERT_EQ(u.size(), n);
    bool saturated = false;
    for (const auto& c : u)
    {
        EXPECT_TRUE(model.withinBounds(c)) << c.transpose();
        saturated = saturated || (c.array() == p.maxRotorForce).any() || (c.array() == p.minRotorForce).any();
    }
    EXPECT_TRUE(saturated) << "the test should exercise the bounds";
    // The returned states are the rollout of the returned controls.
    QuadrotorModel::State y = QuadrotorModel::State::Zero();
    for (unsigned k = 0; k < n; ++k)
        y = model.step(y, u[k], 0.05);
    EXPECT_LE((y - x.back()).norm(), 1e-12);
    EXPECT_LT((x.back().head<3>() - target.head<3>()).norm(), 0.3);
}

// Controls whose rollout is not finite (a fuzz finding: the cost then asked its obstacle distance for
// NaN positions): solve() returns at once, no iteration run and the cost not evaluated on the rollout.
TEST(ILQRSolver, NonFiniteRolloutIsReturnedWithoutIterating)
{
    QuadrotorModel model;
    ILQRSolver solver(model);
    const unsigned n = 10;
    ILQRSolver::States ref(n + 1, QuadrotorModel::State::Zero());
    SmoothingCost cost;
    const QuadrotorModel::Control hover = QuadrotorModel::Control::Constant(model.hoverForce());
    cost.setProblem(ref, hover, SmoothingCost::Weights{});
    ILQRSolver::Controls u(n, hover);
    u[3] = QuadrotorModel::Control::Constant(std::numeric_limits<double>::quiet_NaN());
    ILQRSolver::States x;
    const auto r =
        solver.solve(QuadrotorModel::State::Zero(), 0.05, cost, u, x, ob::plannerNonTerminatingCondition());
    EXPECT_EQ(r.iterations, 0u);
    EXPECT_FALSE(std::isfinite(r.initialCost));
    EXPECT_FALSE(r.converged);
    ASSERT_EQ(x.size(), n + 1);
    EXPECT_FALSE(x.back().allFinite());
}

TEST(ILQRSolver, FindsTheLQOptimumOfALinearisedProblem)
{
    // Near hover with loose bounds the problem is nearly LQ: iLQR must converge and its cost must not be
    // beaten by random perturbations of its controls (a local optimum, checked by sampling).
    QuadrotorModel model;
    ILQRSolver solver(model);
    const unsigned n = 30;
    QuadrotorModel::State target = QuadrotorModel::State::Zero();
    target.head<3>() = Eigen::Vector3d(0.05, -0.05, 0.02);
    ILQRSolver::States ref(n + 1, target);
    SmoothingCost cost;
    const QuadrotorModel::Control hover = QuadrotorModel::Control::Constant(model.hoverForce());
    cost.setProblem(ref, hover, SmoothingCost::Weights{});
    ILQRSolver::Controls u(n, hover);
    ILQRSolver::States x;
    const auto r =
        solver.solve(QuadrotorModel::State::Zero(), 0.05, cost, u, x, ob::plannerNonTerminatingCondition());
    EXPECT_TRUE(r.converged);
    auto total = [&](const ILQRSolver::Controls& c)
    {
        QuadrotorModel::State y = QuadrotorModel::State::Zero();
        double j = 0.0;
        for (unsigned k = 0; k < n; ++k)
        {
            j += cost.running(k, y, c[k]);
            y = model.step(y, c[k], 0.05);
        }
        return j + cost.terminal(y);
    };
    EXPECT_NEAR(total(u), r.finalCost, 1e-9 * (1.0 + r.finalCost));
    std::mt19937_64 rng(8);
    std::normal_distribution<double> noise(0.0, 1e-3);
    for (int t = 0; t < 50; ++t)
    {
        ILQRSolver::Controls v = u;
        for (auto& c : v)
            for (int i = 0; i < 4; ++i)
                c(i) += noise(rng);
        EXPECT_GE(total(v), r.finalCost * (1.0 - 1e-4));
    }
}

TEST(ILQRSmoother, StraightPathStaysStraight)
{
    auto si = freeSpace();
    og::PathGeometric path = makePath(si, {{0, 0, 1}, {2, 0, 1}, {3.5, 0, 1}, {7, 0, 1}});
    ILQRSmoother smoother(si);
    smoother.setShortcutFirst(false); // the paper's windows on every waypoint
    smoother.smooth(path);
    ASSERT_EQ(smoother.windows().size(), 2u);
    for (const auto& w : smoother.windows())
        EXPECT_TRUE(w.statistics.accepted) << w.statistics.rejection;
    for (const auto& p : positions(path))
        EXPECT_LE(std::hypot(p.y(), p.z() - 1.0), 0.01) << p.transpose();
    const auto out = positions(path);
    EXPECT_LE((out.front() - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
    EXPECT_LE((out.back() - Eigen::Vector3d(7, 0, 1)).norm(), 1e-12);
    expectWindowsWithinBounds(smoother);
}

TEST(ILQRSmoother, RightAngleCornerIsRoundedCollisionFreeAndWithinBounds)
{
    const World world = cornerWorld({{Eigen::Vector3d(3.6, -1.0, -1.0), Eigen::Vector3d(4.5, 4.0, 3.0)}});
    auto si = makeSpaceInformation(world, 0.2, 0.05);
    const std::vector<Eigen::Vector3d> input{{0, 0, 1}, {3, 0, 1}, {3, 3, 1}};
    og::PathGeometric path = makePath(si, input);
    ASSERT_TRUE(path.check());
    ILQRSmoother smoother(si);
    smoother.setShortcutFirst(false); // the paper's windows on every waypoint
    EXPECT_TRUE(smoother.smooth(path));
    ASSERT_EQ(smoother.windows().size(), 1u);
    EXPECT_TRUE(smoother.windows()[0].statistics.accepted) << smoother.windows()[0].statistics.rejection;
    const auto out = positions(path);
    // Rounded: no sharp turn left, and the path no longer passes through the corner.
    EXPECT_LT(maxTurn(out), 10.0 * ompl_mav::kPi / 180.0);
    double closest = std::numeric_limits<double>::infinity();
    for (const auto& p : out)
        closest = std::min(closest, (p - input[1]).norm());
    EXPECT_GT(closest, 0.05);
    EXPECT_LT(polylineLength(out), polylineLength(input));
    EXPECT_TRUE(path.check());
    EXPECT_GT(minClearance(world, out, 0.2), 0.0);
    expectWindowsWithinBounds(smoother);
    EXPECT_LE((out.front() - input.front()).norm(), 1e-12);
    EXPECT_LE((out.back() - input.back()).norm(), 1e-12);
}

TEST(ILQRSmoother, ObstacleTermIncreasesClearance)
{
    // A box inside the corner: cutting the corner approaches it.
    const World world = cornerWorld({{Eigen::Vector3d(1.9, 0.6, -1.0), Eigen::Vector3d(2.4, 1.2, 3.0)}});
    auto si = makeSpaceInformation(world, 0.2, 0.05);
    const std::vector<Eigen::Vector3d> input{{0, 0, 1}, {3, 0, 1}, {3, 3, 1}};
    // The paper's instance map (one box per voxel, the term sums over the 4 nearest voxels), and the
    // smoother's default distances (merged boxes built per grid cell: the term sums over the nearest merged
    // boxes, here the one box, so it is weaker at the same q).
    auto voxels = std::make_shared<InstanceMap>(InstanceMap::BoxMode::Voxels);
    voxels->update(*world.tree, Eigen::Vector3d(2, 1, 1), 6.0);
    auto run = [&](double q, bool defaultDistance)
    {
        og::PathGeometric path = makePath(si, input);
        ILQRSmoother smoother(si);
        smoother.setShortcutFirst(false); // the paper's windows on every waypoint
        if (!defaultDistance)
            smoother.setObstacleDistance(voxels);
        SmoothingCost::Weights w = smoother.getWeights();
        w.obstacle = q;
        w.obstacleSharpness = 5.0;
        smoother.setWeights(w);
        smoother.setMaxAttempts(1);
        smoother.smooth(path);
        EXPECT_TRUE(smoother.windows()[0].statistics.accepted) << "q = " << q;
        EXPECT_EQ(smoother.obstacleDistance() != nullptr, q > 0.0);
        EXPECT_TRUE(path.check());
        return minClearance(world, positions(path), 0.2);
    };
    const double without = run(0.0, false);
    EXPECT_NEAR(run(0.0, true), without, 1e-12); // q = 0: the distances play no part
    const double withVoxels = run(0.02, false);
    EXPECT_GT(withVoxels, without + 0.05) << "without " << without << " with " << withVoxels;
    const double withDefault = run(0.02, true);
    EXPECT_GT(withDefault, without + 0.02) << "without " << without << " with " << withDefault;
}

TEST(ILQRSmoother, RejectedWindowKeepsItsInput)
{
    // Only the input polyline itself is valid: every smoothed window must be rejected.
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(-20.0, 20.0);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(
        [](const ob::State* s)
        {
            const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
            const bool onFirst = std::abs(v[1]) < 1e-6 && v[0] <= 3.0 + 1e-6;
            const bool onSecond = std::abs(v[0] - 3.0) < 1e-6 && v[1] >= -1e-6;
            return std::abs(v[2] - 1.0) < 1e-6 && (onFirst || onSecond);
        });
    si->setup();
    og::PathGeometric path = makePath(si, {{0, 0, 1}, {3, 0, 1}, {3, 3, 1}});
    ILQRSmoother smoother(si);
    smoother.setShortcutFirst(false); // the paper's windows on every waypoint
    EXPECT_FALSE(smoother.smooth(path));
    ASSERT_EQ(smoother.windows().size(), 1u);
    const auto& stats = smoother.windows()[0].statistics;
    EXPECT_FALSE(stats.accepted);
    EXPECT_FALSE(stats.rejection.empty());
    EXPECT_EQ(stats.attempts, smoother.getMaxAttempts());
    ASSERT_EQ(path.getStateCount(), 3u);
    EXPECT_LE((positions(path)[1] - Eigen::Vector3d(3, 0, 1)).norm(), 0.0);
}

TEST(ILQRSmoother, WorksOnSE3Paths)
{
    auto space = std::make_shared<ob::SE3StateSpace>();
    ob::RealVectorBounds bounds(3);
    bounds.setLow(-20.0);
    bounds.setHigh(20.0);
    space->setBounds(bounds);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([si = si.get()](const ob::State* s) { return si->satisfiesBounds(s); });
    si->setup();
    og::PathGeometric path = makePath(si, {{0, 0, 1}, {3, 0, 1}, {3, 3, 1}, {6, 3, 2}});
    ILQRSmoother smoother(si);
    smoother.setShortcutFirst(false); // the paper's windows on every waypoint
    EXPECT_TRUE(smoother.smooth(path));
    EXPECT_EQ(smoother.acceptedWindows(), 2u);
    const auto out = positions(path, true);
    EXPECT_LT(maxTurn(out), 10.0 * ompl_mav::kPi / 180.0);
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
    {
        const auto& r = path.getState(i)->as<ob::SE3StateSpace::StateType>()->rotation();
        EXPECT_NEAR(r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w, 1.0, 1e-12);
    }
}

TEST(ILQRSmoother, ResultsAreReadable)
{
    auto si = freeSpace();
    og::PathGeometric path = makePath(si, {{0, 0, 1}, {2, 0, 1}, {2, 2, 2}});
    ILQRSmoother smoother(si);
    smoother.setShortcutFirst(false); // the paper's windows on every waypoint
    smoother.setCruiseSpeed(1.5);
    smoother.setTimeStep(0.04);
    ASSERT_TRUE(smoother.smooth(path));
    const auto& w = smoother.windows().at(0);
    EXPECT_EQ(w.states.size(), w.controls.size() + 1);
    EXPECT_EQ(w.statistics.steps, w.controls.size());
    EXPECT_GT(w.statistics.iterations, 0u);
    EXPECT_LT(w.statistics.finalCost, w.statistics.initialCost);
    EXPECT_DOUBLE_EQ(smoother.getTimeStep(), 0.04);
    // The states are the RK4 rollout of the controls from the window's start.
    QuadrotorModel::State x = w.states[0];
    for (const auto& u : w.controls)
        x = smoother.model().step(x, u, 0.04);
    EXPECT_LE((x - w.states.back()).norm(), 1e-12);
    // The window starts at the first segment's midpoint, in steady flight at the cruise speed.
    EXPECT_LE((w.states[0].head<3>() - Eigen::Vector3d(1, 0, 1)).norm(), 1e-12);
    EXPECT_NEAR(w.states[0].segment<3>(3).norm(), 1.5, 1e-12);
}

TEST(ILQRSmoother, OutputHoldsTheModelsStatesBetweenSolverSteps)
{
    // dt 0.1 with 2 output substeps: between solver states k and k + 1 the path holds the model's state
    // half a step after x_k under u_k, so the path has a state every 0.05 s of the flown trajectory.
    auto si = freeSpace();
    og::PathGeometric path = makePath(si, {{0, 0, 1}, {2, 0, 1}, {2, 2, 2}});
    ILQRSmoother smoother(si);
    smoother.setShortcutFirst(false);
    EXPECT_DOUBLE_EQ(smoother.getTimeStep(), 0.1);
    EXPECT_EQ(smoother.getOutputSubsteps(), 2u);
    ASSERT_TRUE(smoother.smooth(path));
    const auto& w = smoother.windows().at(0);
    const auto out = positions(path);
    std::size_t first = 0;
    while (first < out.size() && (out[first] - w.states[0].head<3>()).norm() > 1e-12)
        ++first;
    ASSERT_LT(first, out.size());
    const std::size_t steps = w.controls.size();
    ASSERT_GE(out.size(), first + 2 * steps + 1);
    for (std::size_t k = 0; k < steps; ++k)
    {
        EXPECT_LE((out[first + 2 * k] - w.states[k].head<3>()).norm(), 1e-12) << k;
        const QuadrotorModel::State half = smoother.model().step(w.states[k], w.controls[k], 0.05);
        EXPECT_LE((out[first + 2 * k + 1] - half.head<3>()).norm(), 1e-12) << k;
    }
    // One output state per step with substeps 1.
    og::PathGeometric coarse = makePath(si, {{0, 0, 1}, {2, 0, 1}, {2, 2, 2}});
    smoother.setOutputSubsteps(1);
    ASSERT_TRUE(smoother.smooth(coarse));
    EXPECT_EQ(coarse.getStateCount() + steps, path.getStateCount());
    EXPECT_THROW(smoother.setOutputSubsteps(0), std::invalid_argument);
}

TEST(ILQRSmoother, DefaultDistancesAreExactWithinTheirReach)
{
    // The default distances (a TiledInstanceMap: InstanceMaps built per grid cell on demand) against one map
    // of the whole world: equal where the obstacle is within the term's reach, never above it elsewhere.
    const World world = cornerWorld({{Eigen::Vector3d(1.9, 0.6, -1.0), Eigen::Vector3d(2.4, 1.2, 3.0)},
                                     {Eigen::Vector3d(3.6, -1.0, -1.0), Eigen::Vector3d(4.5, 4.0, 3.0)}});
    auto si = makeSpaceInformation(world, 0.2, 0.05);
    og::PathGeometric path = makePath(si, {{0, 0, 1}, {3, 0, 1}, {3, 3, 1}});
    ILQRSmoother smoother(si);
    smoother.smooth(path);
    const ObstacleDistance* cells = smoother.obstacleDistance();
    ASSERT_NE(cells, nullptr);
    InstanceMap all(InstanceMap::BoxMode::Voxels);
    all.update(*world.tree, 0.5 * (world.lower + world.upper), (world.upper - world.lower).norm());
    const double reach = smoother.getWeights().obstacleCutoff + 0.2 + world.tree->getResolution();
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> x(-0.5, 4.0), y(-0.5, 3.5), z(0.2, 1.8);
    int near = 0;
    for (int i = 0; i < 300; ++i)
    {
        const Eigen::Vector3d p(x(rng), y(rng), z(rng));
        const double exact = all.distance(p), d = cells->distance(p);
        if (exact < reach)
        {
            ++near;
            EXPECT_NEAR(d, exact, 1e-12) << p.transpose();
        }
        else
            EXPECT_LE(d, exact + 1e-12) << p.transpose();
        EXPECT_LE(d, reach + 1e-12);
        ObstacleProximity found[4];
        const std::size_t n = cells->nearest(p, 4, found);
        ASSERT_GE(n, 1u);
        EXPECT_NEAR(found[0].distance, std::min(exact, reach), 1e-12) << p.transpose();
    }
    EXPECT_GT(near, 50);
}

TEST(ILQRSmoother, BadInput)
{
    auto si = freeSpace();
    ILQRSmoother smoother(si);
    og::PathGeometric two = makePath(si, {{0, 0, 1}, {2, 0, 1}});
    EXPECT_FALSE(smoother.smooth(two));
    EXPECT_EQ(two.getStateCount(), 2u);
    og::PathGeometric bad = makePath(si, {{0, 0, 1}, {2, 0, 1}, {2, std::nan(""), 1}, {3, 3, 3}});
    try
    {
        smoother.smooth(bad);
        FAIL() << "expected an exception";
    }
    catch (const std::invalid_argument& e)
    {
        EXPECT_NE(std::string(e.what()).find("state 2"), std::string::npos) << e.what();
    }
    EXPECT_THROW(smoother.setCruiseSpeed(0.0), std::invalid_argument);
    EXPECT_THROW(smoother.setTimeStep(-1.0), std::invalid_argument);

    auto space2 = std::make_shared<ob::RealVectorStateSpace>(2);
    space2->setBounds(-1.0, 1.0);
    auto si2 = std::make_shared<ob::SpaceInformation>(space2);
    si2->setStateValidityChecker([](const ob::State*) { return true; });
    si2->setup();
    og::PathGeometric flat(si2);
    ob::State* s = si2->allocState();
    for (int i = 0; i < 3; ++i)
        flat.append(s);
    si2->freeState(s);
    ILQRSmoother smoother2(si2);
    EXPECT_THROW(smoother2.smooth(flat), std::invalid_argument);
}

TEST(ILQRSmoother, TerminationConditionIsHonoured)
{
    auto si = freeSpace();
    const std::vector<Eigen::Vector3d> input{{0, 0, 1}, {3, 0, 1}, {3, 3, 1}, {6, 3, 1}, {6, 6, 2}};
    {
        og::PathGeometric path = makePath(si, input);
        ILQRSmoother smoother(si);
        smoother.setShortcutFirst(false); // the paper's windows on every waypoint
        EXPECT_FALSE(smoother.smooth(path, ob::PlannerTerminationCondition([] { return true; })));
        EXPECT_EQ(path.getStateCount(), input.size());
        for (const auto& w : smoother.windows())
        {
            EXPECT_EQ(w.statistics.attempts, 0u);
            EXPECT_EQ(w.statistics.iterations, 0u);
        }
    }
    {
        // A condition that fires after 5 evaluations: at most a handful of iterations in total.
        std::atomic<int> calls{0};
        og::PathGeometric path = makePath(si, input);
        ILQRSmoother smoother(si);
        smoother.setShortcutFirst(false); // the paper's windows on every waypoint
        smoother.smooth(path, ob::PlannerTerminationCondition([&] { return ++calls > 5; }));
        EXPECT_LE(smoother.totalIterations(), 5u);
        og::PathGeometric full = makePath(si, input);
        ILQRSmoother unlimited(si);
        unlimited.setShortcutFirst(false);
        unlimited.smooth(full);
        EXPECT_GT(unlimited.totalIterations(), smoother.totalIterations());
        EXPECT_TRUE(path.check());
    }
}

TEST(ILQRSmoother, ShortcutFirstDropsSkippableWaypoints)
{
    // A wall between x = 2.5 and 3.5 for y < 2: the zig-zag's first corners can be skipped, the detour
    // around the wall cannot.
    const World world = cornerWorld({{Eigen::Vector3d(2.5, -2.0, -1.0), Eigen::Vector3d(3.5, 2.0, 3.0)}});
    auto si = makeSpaceInformation(world, 0.2, 0.05);
    const std::vector<Eigen::Vector3d> input{{0, 0, 1},   {0.5, 0.3, 1}, {1, 0, 1}, {1.5, 0.3, 1},
                                             {2, 2.8, 1}, {4, 2.8, 1},   {5, 0, 1}};
    og::PathGeometric path = makePath(si, input);
    ASSERT_TRUE(path.check());
    ILQRSmoother smoother(si);
    smoother.setShortcutFirst(true);
    EXPECT_TRUE(smoother.smooth(path));
    EXPECT_TRUE(path.check());
    // The windows are those of the shortcut path: fewer corners than the input's five.
    EXPECT_LT(smoother.windows().size(), input.size() - 2);
    EXPECT_GE(smoother.windows().size(), 1u);
    for (const auto& w : smoother.windows())
        EXPECT_GT(w.statistics.waypoint, 1u); // waypoints 1 and 2 can be skipped from the start
    const auto out = positions(path);
    EXPECT_LE((out.front() - input.front()).norm(), 1e-12);
    EXPECT_LE((out.back() - input.back()).norm(), 1e-12);
    EXPECT_GT(minClearance(world, out, 0.2), 0.0);
    expectWindowsWithinBounds(smoother);
}

TEST(ILQRSmoother, TrackingGuessReachesTheSameOptimumWithFewerIterations)
{
    // The closed-loop tracking guess only changes where the solver starts: the same local optimum (cost
    // within 1 %) from a far better initial cost, in fewer iterations, than the trim-force guess.
    auto si = freeSpace();
    const std::vector<Eigen::Vector3d> input{{0, 0, 1}, {3, 0, 1}, {3, 3, 1}, {6, 3, 1.5}};
    auto run = [&](bool tracking)
    {
        og::PathGeometric path = makePath(si, input);
        ILQRSmoother smoother(si);
        smoother.setShortcutFirst(false);
        smoother.setTrackingGuess(tracking);
        EXPECT_TRUE(smoother.smooth(path));
        EXPECT_EQ(smoother.acceptedWindows(), 2u);
        return std::vector<ILQRSmoother::WindowStatistics>{smoother.windows()[0].statistics,
                                                           smoother.windows()[1].statistics};
    };
    const auto tracked = run(true);
    const auto trim = run(false);
    for (std::size_t i = 0; i < 2; ++i)
    {
        EXPECT_NEAR(tracked[i].finalCost, trim[i].finalCost, 0.01 * trim[i].finalCost) << "window " << i;
        EXPECT_LT(tracked[i].initialCost, 0.1 * trim[i].initialCost) << "window " << i;
        EXPECT_LT(tracked[i].iterations, trim[i].iterations) << "window " << i;
    }
}

TEST(SmoothingCost, SafetyBandDerivativesMatchFiniteDifferences)
{
    // Two point obstacles and a safety clearance wide enough that both are inside the band.
    const TwoPoints points(Eigen::Vector3d(0.3, 0.2, 0.0), Eigen::Vector3d(-0.2, 0.4, 0.1));
    ILQRSolver::States ref(3, QuadrotorModel::State::Zero());
    SmoothingCost::Weights w;
    w.obstacle = 0.0; // the band alone
    w.obstacleCount = 2;
    w.safetyBand = 50.0;
    SmoothingCost cost;
    cost.setProblem(ref, QuadrotorModel::Control::Constant(1.2), w);
    const double radius = 0.1, safety = 3.0;
    cost.setObstacles(&points, radius, safety);
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> uni(-0.5, 0.5);
    ILQRSolver::States nominal(3);
    for (auto& x : nominal)
        for (int i = 0; i < 12; ++i)
            x(i) = uni(rng);
    cost.setNominal(nominal);
    const QuadrotorModel::State x = nominal[1];
    // The band's value: 1/2 B sum (safety - d_i)^2 over both obstacles (both within the band).
    double band = 0.0;
    for (const Eigen::Vector3d& o : {points.a, points.b})
    {
        const double d = (x.head<3>() - o).norm() - radius;
        ASSERT_LT(d, safety);
        band += 0.5 * w.safetyBand * (safety - d) * (safety - d);
    }
    EXPECT_NEAR(cost.obstacleCost(1, x.head<3>()), band, 1e-9 * band);
    const QuadrotorModel::Control u(1.0, 0.5, 2.0, 1.5);
    QuadrotorModel::State lx;
    QuadrotorModel::Control lu;
    ILQRCost::StateHessian lxx;
    ILQRCost::ControlHessian luu;
    cost.runningDerivatives(1, x, u, lx, lu, lxx, luu);
    const double h = 1e-6;
    for (int i = 0; i < 12; ++i)
    {
        QuadrotorModel::State xp = x, xm = x;
        xp(i) += h;
        xm(i) -= h;
        EXPECT_NEAR(lx(i), (cost.running(1, xp, u) - cost.running(1, xm, u)) / (2 * h),
                    1e-5 * (1 + std::abs(lx(i))));
    }
    EXPECT_LE((lxx - lxx.transpose()).norm(), 1e-12);
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<ILQRCost::StateHessian>(lxx).eigenvalues().minCoeff(), -1e-12);
    // Outside the band the term is zero: the same state with no safety clearance.
    cost.setObstacles(&points, radius, 0.0);
    cost.setNominal(nominal);
    EXPECT_EQ(cost.obstacleCost(1, x.head<3>()), 0.0);
    EXPECT_THROW(cost.setObstacles(&points, radius, -0.1), std::invalid_argument);
}

TEST(ILQRSmoother, SafetyClearanceIsValidated)
{
    auto si = freeSpace();
    ILQRSmoother smoother(si);
    EXPECT_EQ(smoother.getSafetyClearance(), 0.0);
    smoother.setSafetyClearance(0.1);
    EXPECT_EQ(smoother.getSafetyClearance(), 0.1);
    for (double bad : {-0.01, std::nan(""), std::numeric_limits<double>::infinity()})
    {
        try
        {
            smoother.setSafetyClearance(bad);
            FAIL() << "expected an exception for " << bad;
        }
        catch (const std::invalid_argument& e)
        {
            EXPECT_NE(std::string(e.what()).find("setSafetyClearance"), std::string::npos) << e.what();
        }
    }
    EXPECT_EQ(smoother.getSafetyClearance(), 0.1);
    // A space without a clearance source: the setting changes nothing but the (absent) obstacle terms.
    og::PathGeometric path = makePath(si, {{0, 0, 1}, {3, 0, 1}, {3, 3, 1}});
    og::PathGeometric plain = path;
    EXPECT_TRUE(smoother.smooth(path));
    ILQRSmoother reference(si);
    EXPECT_TRUE(reference.smooth(plain));
    ASSERT_EQ(path.getStateCount(), plain.getStateCount());
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
        EXPECT_EQ((positions(path)[i] - positions(plain)[i]).norm(), 0.0);
}

namespace
{
constexpr double kSafety = 0.1;
constexpr double kVehicle = 0.3;

/** Smooths `input` in `world` with the given safety clearance; returns the brute-force minimum clearance
 *  of the result (true shapes, 1 cm samples) and checks its validity. */
double smoothedClearance(const World& world, const std::vector<Eigen::Vector3d>& input, double safety,
                         std::size_t* accepted = nullptr, CollisionBackend backend = CollisionBackend::Fcl)
{
    auto si = makeSpaceInformation(world, kVehicle, 0.05, backend);
    og::PathGeometric path = makePath(si, input);
    EXPECT_TRUE(path.check());
    ILQRSmoother smoother(si);
    smoother.setSafetyClearance(safety);
    smoother.smooth(path);
    EXPECT_TRUE(path.check());
    if (accepted)
        *accepted = smoother.acceptedWindows();
    const auto out = positions(path);
    EXPECT_LE((out.front() - input.front()).norm(), 1e-12);
    EXPECT_LE((out.back() - input.back()).norm(), 1e-12);
    return minClearance(world, out, kVehicle);
}
} // namespace

TEST(ILQRSmoother, SafetyClearanceKeptAtACornerTheOldSmootherCuts)
{
    // A box inside the corner of an L whose legs pass it at the safety clearance plus `extra`: rounding the
    // corner approaches the box's edge. The result keeps min(safety, the input's clearance) - 1 cm.
    // With extra 0 the legs touch the margin: without a safety clearance every solve cuts into the box
    // (the window keeps its input), with it the band term keeps the rounded corner out of the band.
    // With extra 0.1 m the old smoother's rounded corner is valid but cuts far into the band.
    for (const double extra : {0.0, 0.1})
    {
        const double face = kVehicle + kSafety + extra;
        const World world =
            cornerWorld({{Eigen::Vector3d(1.0, face, -1.0), Eigen::Vector3d(3.0 - face, 3.0, 3.0)}});
        const std::vector<Eigen::Vector3d> input{{0, 0, 1}, {3, 0, 1}, {3, 3, 1}};
        const double inputClearance = minClearance(world, input, kVehicle);
        EXPECT_NEAR(inputClearance, kSafety + extra, 1e-9);
        const double bound = std::min(kSafety, inputClearance) - 0.01;
        std::size_t acceptedOld = 0, acceptedNew = 0;
        const double old = smoothedClearance(world, input, 0.0, &acceptedOld);
        const double kept = smoothedClearance(world, input, kSafety, &acceptedNew);
        EXPECT_GE(kept, bound) << "extra " << extra << ", old " << old;
        EXPECT_EQ(acceptedNew, 1u) << "extra " << extra << ": the corner should still be smoothed";
        // The same with the distance-field checker (FastSphereValidityChecker's clearance).
        std::size_t acceptedField = 0;
        const double field =
            smoothedClearance(world, input, kSafety, &acceptedField, CollisionBackend::DistanceField);
        EXPECT_GE(field, bound) << "extra " << extra << ", distance field";
        EXPECT_EQ(acceptedField, 1u) << "extra " << extra << ", distance field";
        if (extra > 0.0)
        {
            EXPECT_EQ(acceptedOld, 1u);
            EXPECT_LT(old, bound) << "the case needs a corner the old smoother cuts below the bound";
        }
        std::cout << "corner, legs at " << inputClearance << " m: safety 0: " << old << " m (" << acceptedOld
                  << " accepted), safety " << kSafety << ": " << kept << " m (bound " << bound << ")\n";
    }
}

TEST(ILQRSmoother, SafetyClearanceInAGapIsTheInputsOwn)
{
    // The first leg runs through a gap whose clearance (5 cm) is below the safety clearance, just before
    // the corner: the bound is then the input's own clearance - 1 cm.
    const double half = kVehicle + 0.05;
    const World world = cornerWorld({{Eigen::Vector3d(1.6, half, -1.0), Eigen::Vector3d(2.5, 2.0, 3.0)},
                                     {Eigen::Vector3d(1.6, -2.0, -1.0), Eigen::Vector3d(2.5, -half, 3.0)}});
    const std::vector<Eigen::Vector3d> input{{0, 0, 1}, {3, 0, 1}, {3, 3, 1}};
    const double inputClearance = minClearance(world, input, kVehicle);
    EXPECT_NEAR(inputClearance, 0.05, 1e-9);
    const double bound = std::min(kSafety, inputClearance) - 0.01;
    const double old = smoothedClearance(world, input, 0.0);
    std::size_t accepted = 0;
    const double kept = smoothedClearance(world, input, kSafety, &accepted);
    EXPECT_GE(kept, bound) << "old " << old;
    EXPECT_EQ(accepted, 1u) << "the corner after the gap should still be smoothed";
    std::cout << "gap: input " << inputClearance << " m, safety 0: " << old << " m, safety " << kSafety
              << ": " << kept << " m (bound " << bound << "), " << accepted << " window(s) accepted\n";
}

TEST(ILQRSmoother, SafetyClearanceBoundsTheShortcut)
{
    // A detour around a box the straight line passes 7 cm from: the old shortcut takes the straight line;
    // with the safety clearance the shortcut may not lower the clearance below the bound.
    const World world = cornerWorld({{Eigen::Vector3d(2.0, -2.0, -1.0), Eigen::Vector3d(3.0, -0.37, 3.0)}});
    const std::vector<Eigen::Vector3d> input{{0, 0, 1}, {1.6, 0.25, 1}, {3.4, 0.25, 1}, {5, 0, 1}};
    const double inputClearance = minClearance(world, input, kVehicle);
    EXPECT_GE(inputClearance, kSafety);
    const double bound = std::min(kSafety, inputClearance) - 0.01;
    const double old = smoothedClearance(world, input, 0.0);
    const double kept = smoothedClearance(world, input, kSafety);
    EXPECT_LT(old, bound) << "the case needs a shortcut below the bound";
    EXPECT_GE(kept, bound) << "old " << old;
    std::cout << "shortcut: input " << inputClearance << " m, safety 0: " << old << " m, safety " << kSafety
              << ": " << kept << " m (bound " << bound << ")\n";
}
