#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/trajectory/BSplineTrajectory.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include <gtest/gtest.h>
#include <unsupported/Eigen/Splines>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <random>

namespace ob = ompl::base;
namespace og = ompl::geometric;
using ompl_mav::BSplineTrajectory;
using Vec3 = Eigen::Vector3d;

namespace
{

constexpr double kRadius = 0.3;

/** A random zig-zag of `n` waypoints with segments 0.5-4 m long and turns up to ~150 degrees. */
std::vector<Vec3> zigzag(unsigned seed, int n)
{
    std::mt19937 gen(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_real_distribution<double> len(0.5, 4.0);
    std::vector<Vec3> w{Vec3::Zero()};
    for (int i = 1; i < n; ++i)
        w.push_back(w.back() + Vec3(u(gen), u(gen), 0.5 * u(gen)).normalized() * len(gen));
    return w;
}

std::vector<BSplineTrajectory::Options> optionVariants()
{
    BSplineTrajectory::Options cubic;
    BSplineTrajectory::Options quintic;
    quintic.degree = 5;
    BSplineTrajectory::Options jerk;
    jerk.limitJerk = true;
    BSplineTrajectory::Options quinticJerk = jerk;
    quinticJerk.degree = 5;
    return {cubic, quintic, jerk, quinticJerk};
}

/** An R^3 SpaceInformation over a box with an optional set of spherical obstacles (no OctoMap needed). */
ob::SpaceInformationPtr sphereWorld(const std::vector<std::pair<Vec3, double>>& obstacles, double lo,
                                    double hi)
{
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(lo, hi);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(
        [space, obstacles](const ob::State* s)
        {
            if (!space->satisfiesBounds(s))
                return false;
            const double* x = s->as<ob::RealVectorStateSpace::StateType>()->values;
            const Vec3 p(x[0], x[1], x[2]);
            for (const auto& [c, r] : obstacles)
                if ((p - c).norm() < r + kRadius)
                    return false;
            return true;
        });
    si->setStateValidityCheckingResolution(0.001);
    si->setup();
    return si;
}

} // namespace

TEST(BSplineTrajectory, DerivativesMatchFiniteDifferences)
{
    for (const auto& opt : optionVariants())
    {
        const BSplineTrajectory traj(zigzag(1, 6), nullptr, opt);
        const double h = 1e-5;
        const auto knots = traj.knotTimes();
        for (double t = 0.013; t < traj.duration() - 0.01; t += 0.0377)
        {
            // stay away from knots, where the cubic's jerk jumps
            const double frac = std::fmod(t / traj.knotInterval(), 1.0);
            if (frac < 1e-3 || frac > 1.0 - 1e-3)
                continue;
            const Vec3 fdV = (traj.position(t + h) - traj.position(t - h)) / (2 * h);
            const Vec3 fdA = (traj.velocity(t + h) - traj.velocity(t - h)) / (2 * h);
            const Vec3 fdJ = (traj.acceleration(t + h) - traj.acceleration(t - h)) / (2 * h);
            EXPECT_LT((fdV - traj.velocity(t)).norm(), 1e-6) << "t " << t;
            EXPECT_LT((fdA - traj.acceleration(t)).norm(), 1e-5) << "t " << t;
            EXPECT_LT((fdJ - traj.jerk(t)).norm(), 1e-4) << "t " << t;
        }
        EXPECT_GT(knots.size(), 10u);
    }
}

TEST(BSplineTrajectory, MatchesEigenSplineReference)
{
    for (unsigned degree : {3u, 5u})
    {
        BSplineTrajectory::Options opt;
        opt.degree = degree;
        const BSplineTrajectory traj(zigzag(2, 5), nullptr, opt);
        const auto& cp = traj.controlPoints();
        const int n = static_cast<int>(cp.size());
        const int p = static_cast<int>(degree);
        // Eigen's spline on the same uniform knots 0, 1, ..., n + p (parameter u = p + t / dt).
        Eigen::Array<double, 1, Eigen::Dynamic> knots(n + p + 1);
        for (int i = 0; i <= n + p; ++i)
            knots[i] = i;
        Eigen::Matrix<double, 3, Eigen::Dynamic> ctrl(3, n);
        for (int i = 0; i < n; ++i)
            ctrl.col(i) = cp[static_cast<std::size_t>(i)];
        const Eigen::Spline<double, 3> ref(knots, ctrl);
        const double dt = traj.knotInterval();
        for (double t = 0.0; t <= traj.duration(); t += 0.0731)
        {
            const Eigen::Matrix<double, 3, Eigen::Dynamic> d = ref.derivatives(p + t / dt, 3).matrix();
            EXPECT_LT((traj.position(t) - d.col(0)).norm(), 1e-9);
            EXPECT_LT((traj.velocity(t) - d.col(1) / dt).norm(), 1e-8);
            EXPECT_LT((traj.acceleration(t) - d.col(2) / (dt * dt)).norm(), 1e-7);
            EXPECT_LT((traj.jerk(t) - d.col(3) / (dt * dt * dt)).norm(), 1e-6);
        }
    }
}

TEST(BSplineTrajectory, LimitsHoldAtTenKilohertzAndFromControlPoints)
{
    for (const auto& opt : optionVariants())
        for (unsigned seed = 0; seed < 4; ++seed)
        {
            const BSplineTrajectory traj(zigzag(10 + seed, 8), nullptr, opt);
            const auto& b = traj.derivativeBounds();
            EXPECT_LE(b.velocity, opt.vMax);
            EXPECT_LE(b.acceleration, opt.aMax);
            if (opt.limitJerk)
            {
                EXPECT_LE(b.jerk, opt.jMax);
            }
            // Reference: the bounds computed here from the control points, independently of the class.
            const auto& cp = traj.controlPoints();
            const double dt = traj.knotInterval();
            double v = 0, a = 0, j = 0;
            for (std::size_t i = 0; i + 1 < cp.size(); ++i)
                v = std::max(v, (cp[i + 1] - cp[i]).norm() / dt);
            for (std::size_t i = 0; i + 2 < cp.size(); ++i)
                a = std::max(a, (cp[i + 2] - 2 * cp[i + 1] + cp[i]).norm() / (dt * dt));
            for (std::size_t i = 0; i + 3 < cp.size(); ++i)
                j = std::max(j, (cp[i + 3] - 3 * cp[i + 2] + 3 * cp[i + 1] - cp[i]).norm() / (dt * dt * dt));
            EXPECT_NEAR(b.velocity, v, 1e-9);
            EXPECT_NEAR(b.acceleration, a, 1e-9);
            EXPECT_NEAR(b.jerk, j, 1e-9);
            double sv = 0, sa = 0, sj = 0;
            for (const auto& s : traj.sample(10000.0))
            {
                sv = std::max(sv, s.velocity.norm());
                sa = std::max(sa, s.acceleration.norm());
                sj = std::max(sj, s.jerk.norm());
            }
            EXPECT_LE(sv, b.velocity + 1e-12);
            EXPECT_LE(sa, b.acceleration + 1e-12);
            EXPECT_LE(sj, b.jerk + 1e-12);
            EXPECT_LE(sv, opt.vMax);
            EXPECT_LE(sa, opt.aMax);
            if (opt.limitJerk)
            {
                EXPECT_LE(sj, opt.jMax);
            }
        }
}

TEST(BSplineTrajectory, DurationRespectsLowerBoundAndIsCloseOnALine)
{
    // A straight 20 m line: the lower bound is L / v + v / a; the profile only adds the spline's ramp.
    const std::vector<Vec3> line{Vec3::Zero(), Vec3(20, 0, 0)};
    const BSplineTrajectory traj(line, nullptr);
    const double lb = BSplineTrajectory::restToRestLowerBound(20.0, 2.0, 3.0);
    EXPECT_NEAR(lb, 20.0 / 2.0 + 2.0 / 3.0, 1e-12);
    EXPECT_GE(traj.duration(), lb);
    EXPECT_LE(traj.duration(), 1.05 * lb);
    // A short line takes the triangle profile's time 2 sqrt(L / a) at least.
    EXPECT_NEAR(BSplineTrajectory::restToRestLowerBound(0.5, 2.0, 3.0), 2 * std::sqrt(0.5 / 3.0), 1e-12);
    const BSplineTrajectory shortTraj(std::vector<Vec3>{Vec3::Zero(), Vec3(0.5, 0, 0)}, nullptr);
    EXPECT_GE(shortTraj.duration(), 2 * std::sqrt(0.5 / 3.0));
}

TEST(BSplineTrajectory, EndpointsAndRestBoundaries)
{
    for (const auto& opt : optionVariants())
    {
        const auto w = zigzag(3, 5);
        const BSplineTrajectory traj(w, nullptr, opt);
        const double T = traj.duration();
        EXPECT_LT((traj.position(0.0) - w.front()).norm(), 1e-12);
        EXPECT_LT((traj.position(T) - w.back()).norm(), 1e-12);
        for (double t : {0.0, T})
        {
            EXPECT_LT(traj.velocity(t).norm(), 1e-12);
            EXPECT_LT(traj.acceleration(t).norm(), 1e-9);
        }
        // clamping outside [0, T]
        EXPECT_EQ(traj.position(-3.0), traj.position(0.0));
        EXPECT_EQ(traj.position(T + 5.0), traj.position(T));
        EXPECT_EQ(traj.velocity(T + 5.0), traj.velocity(T));
    }
}

TEST(BSplineTrajectory, SecondOrderContinuousAtEveryKnot)
{
    for (const auto& opt : optionVariants())
    {
        const BSplineTrajectory traj(zigzag(4, 6), nullptr, opt);
        const double e = 1e-7;
        const auto knots = traj.knotTimes();
        ASSERT_NEAR(knots.back(), traj.duration(), 1e-9);
        for (std::size_t k = 1; k + 1 < knots.size(); ++k)
        {
            const double t = knots[k];
            // each jump is at most the next derivative's bound times the gap 2e (plus rounding)
            const auto& b = traj.derivativeBounds();
            EXPECT_LE((traj.position(t + e) - traj.position(t - e)).norm(), 2 * e * b.velocity + 1e-12);
            EXPECT_LE((traj.velocity(t + e) - traj.velocity(t - e)).norm(), 2 * e * b.acceleration + 1e-10);
            EXPECT_LE((traj.acceleration(t + e) - traj.acceleration(t - e)).norm(), 2 * e * b.jerk + 1e-8);
            if (opt.degree == 5)
            {
                EXPECT_LE((traj.jerk(t + e) - traj.jerk(t - e)).norm(), 1e-4);
            }
        }
    }
}

TEST(BSplineTrajectory, ReplanningJoinIsSecondOrderContinuous)
{
    // Every degree and option: fly `first` until tj (at a knot, where a replanner should join, and at two
    // arbitrary times), then a new plan from the state there, going on roughly in the direction of travel.
    for (const auto& opt : optionVariants())
    {
        int joins = 0, refused = 0;
        for (unsigned seed = 5; seed < 15; ++seed)
        {
            const BSplineTrajectory first(zigzag(seed, 6), nullptr, opt);
            const auto knots = first.knotTimes();
            for (double tj : {knots[knots.size() / 2], 0.37 * first.duration(), 0.61 * first.duration()})
            {
                const Vec3 p0 = first.position(tj);
                const Vec3 v0 = first.velocity(tj);
                const Vec3 a0 = first.acceleration(tj);
                const std::vector<Vec3> path{p0, p0 + 3.0 * v0.normalized() + Vec3(0, 0.5, 0),
                                             p0 + 6.0 * v0.normalized() + Vec3(1, 2, 0)};
                std::unique_ptr<BSplineTrajectory> made;
                try
                {
                    made = std::make_unique<BSplineTrajectory>(path, nullptr, opt, v0, a0);
                }
                catch (const std::runtime_error& e)
                {
                    // The only refusal allowed: the new path turns too soon after the join for the start
                    // speed (the quintic flies the start's quadratic for two knot intervals first).
                    ++refused;
                    EXPECT_NE(std::string(e.what()).find("cannot follow the path from start speed"),
                              std::string::npos)
                        << e.what();
                    continue;
                }
                ++joins;
                const BSplineTrajectory& second = *made;
                EXPECT_LT((second.position(0) - p0).norm(), 1e-9);
                EXPECT_LT((second.velocity(0) - v0).norm(), 1e-9);
                EXPECT_LT((second.acceleration(0) - a0).norm(), 1e-7);
                EXPECT_LT((second.position(second.duration()) - path.back()).norm(), 1e-12);
                EXPECT_LT(second.velocity(second.duration()).norm(), 1e-12);
                const auto& b = second.derivativeBounds();
                EXPECT_LE(b.velocity, opt.vMax);
                EXPECT_LE(b.acceleration, opt.aMax);
                if (opt.limitJerk)
                {
                    EXPECT_LE(b.jerk, opt.jMax);
                }
                // Flying first until tj and then second: no jump in position, velocity or acceleration
                // (each changes over 2e at most by the proved bound of its derivative).
                const double e = 1e-6;
                const double jerk = std::max(b.jerk, first.derivativeBounds().jerk);
                EXPECT_LT((second.position(e) - first.position(tj - e)).norm(), 2 * e * opt.vMax + 1e-9);
                EXPECT_LT((second.velocity(e) - first.velocity(tj - e)).norm(), 2 * e * opt.aMax + 1e-9);
                EXPECT_LT((second.acceleration(e) - first.acceleration(tj - e)).norm(), 2 * e * jerk + 1e-7);
            }
        }
        // Cubic, quintic and jerk-limited cubic join in every case; the jerk-limited quintic (0.4 s knots)
        // in most (docs/trajectory.md).
        if (opt.degree == 5 && opt.limitJerk)
        {
            EXPECT_GE(joins, 24) << "refused " << refused;
        }
        else
        {
            EXPECT_EQ(refused, 0) << "degree " << opt.degree << (opt.limitJerk ? " jerk-limited" : "");
        }
    }
}

TEST(BSplineTrajectory, JoinNearTheSpeedLimitShrinksTheKnotInterval)
{
    // Cruising at 1.95 m/s while braking: the cubic's start derivative points v0 -/+ a0 dt / 2 leave vMax at
    // 0.1 s knots; the knot interval is halved until they fit.
    const Vec3 v0(1.95, 0.0, 0.0), a0(-1.5, 1.0, 0.0);
    ASSERT_GT((v0 - 0.05 * a0).norm(), 2.0);
    for (const auto& opt : optionVariants())
    {
        if (opt.limitJerk)
            continue;
        const std::vector<Vec3> path{{0, 0, 0}, {6, 0.5, 0}, {9, 3, 0}};
        const BSplineTrajectory t(path, nullptr, opt, v0, a0);
        EXPECT_LT(t.knotInterval(), 0.1);
        EXPECT_LT((t.velocity(0) - v0).norm(), 1e-9);
        EXPECT_LT((t.acceleration(0) - a0).norm(), 1e-7);
        EXPECT_LE(t.derivativeBounds().velocity, opt.vMax);
        EXPECT_LE(t.derivativeBounds().acceleration, opt.aMax);
    }
}

// A join whose start speed cannot be braked for the path's first turn throws TrajectoryStartInfeasible,
// after knot intervals down to a 0.025 s handover, and a higher vMax does not rescue it (the premise of the
// Replanner's skipped full-vMax retry): random sharp turns 0.3-2.5 m after a start at 2-2.9 m/s, fitted
// at 0.95 vMax and then at vMax.
TEST(BSplineTrajectory, AStartSpeedTooHighForTheFirstTurnFailsAtAnyVMax)
{
    std::mt19937 gen(11);
    std::uniform_real_distribution<double> speed(2.0, 2.9), lead(0.3, 2.5), turn(1.0, 2.9), leg(0.5, 4.0);
    BSplineTrajectory::Options opt;
    opt.vMax = 3.0;
    opt.aMax = 3.0;
    BSplineTrajectory::Options slower = opt;
    slower.vMax = 0.95 * opt.vMax;
    int infeasible = 0, fitted = 0;
    for (int k = 0; k < 300; ++k)
    {
        const Vec3 v0(speed(gen), 0.0, 0.0);
        const double l = lead(gen), angle = turn(gen), l2 = leg(gen);
        const Vec3 corner(l, 0.0, 0.0);
        const std::vector<Vec3> path{
            Vec3::Zero(), corner, corner + l2 * Vec3(std::cos(angle), std::sin(angle), 0.0),
            corner + l2 * Vec3(std::cos(angle), std::sin(angle), 0.0) + Vec3(0, 2, 0)};
        try
        {
            const BSplineTrajectory t(path, nullptr, slower, v0, Vec3::Zero());
            ++fitted;
            continue;
        }
        catch (const ompl_mav::TrajectoryStartInfeasible& e)
        {
            ++infeasible;
            EXPECT_NE(std::string(e.what()).find("cannot follow the path from start speed"),
                      std::string::npos);
            // the cubic's handover, one knot interval, halved down to 0.025 s only
            EXPECT_NE(std::string(e.what()).find("down to 0.025000 s"), std::string::npos) << e.what();
        }
        catch (const std::exception&)
        {
            continue; // (another refusal: the retry at vMax stays for it)
        }
        EXPECT_THROW(BSplineTrajectory(path, nullptr, opt, v0, Vec3::Zero()),
                     ompl_mav::TrajectoryStartInfeasible)
            << "start speed " << v0.x() << ", turn " << angle << " rad " << l << " m ahead";
    }
    EXPECT_GE(infeasible, 30);
    EXPECT_GE(fitted, 30);
}

TEST(BSplineTrajectory, StopsAMillimetreApartTakeFiniteTime)
{
    // Two reversals 8 mm apart: the speed profile stops at both. With one grid interval between two stops
    // the profile would never move (a 1.6e10 s time allocation, 2 * 8 mm / 1e-12); with at least two the
    // vehicle accelerates to the segment's middle and brakes, within the lower bound of each rest-to-rest
    // piece.
    const std::vector<Vec3> w{{0, 0, 0}, {1, 0, 0}, {0.992, 0, 0}, {2, 0, 0}};
    for (auto opt : optionVariants())
    {
        opt.simplifyTolerance = 0.0; // keep the 8 mm segment
        for (const Vec3& v0 : {Vec3(0, 0, 0), Vec3(0.5, 0, 0)})
        {
            const BSplineTrajectory t(w, nullptr, opt, v0);
            double lower = 0.0;
            for (std::size_t i = 1; i < w.size(); ++i)
                lower +=
                    BSplineTrajectory::restToRestLowerBound((w[i] - w[i - 1]).norm(), opt.vMax, opt.aMax);
            EXPECT_GE(t.duration(), 0.8 * lower);
            EXPECT_LE(t.duration(), 2.5 * lower) << "degree " << opt.degree << " jerk " << opt.limitJerk;
            EXPECT_LE(t.derivativeBounds().velocity, opt.vMax);
            EXPECT_LE(t.derivativeBounds().acceleration, opt.aMax);
            EXPECT_LT((t.position(t.duration()) - w.back()).norm(), 1e-12);
        }
    }
}

TEST(BSplineTrajectory, YawFacesTravelAndHoldsWhenStopped)
{
    const std::vector<Vec3> w{Vec3(0, 0, 1), Vec3(0, 5, 1), Vec3(-5, 5, 1)};
    const BSplineTrajectory traj(w, nullptr);
    EXPECT_NEAR(traj.yaw(0.0), ompl_mav::kPi / 2, 1e-9); // at rest: the first heading ahead
    EXPECT_NEAR(traj.yaw(0.5), ompl_mav::kPi / 2, 1e-9);
    EXPECT_NEAR(std::abs(traj.yaw(traj.duration() - 0.3)), ompl_mav::kPi, 1e-6);
    EXPECT_NEAR(std::abs(traj.yaw(traj.duration())), ompl_mav::kPi, 1e-6); // held at the end
    double prev = traj.yaw(0.0);
    for (double t = 0.001; t <= traj.duration(); t += 0.001)
    {
        const double y = traj.yaw(t);
        EXPECT_LT(std::abs(std::remainder(y - prev, 2 * ompl_mav::kPi)), 0.05) << "t " << t; // no jumps
        const Vec3 v = traj.velocity(t);
        if (std::hypot(v.x(), v.y()) > 1e-3)
        {
            EXPECT_NEAR(std::cos(y), v.x() / std::hypot(v.x(), v.y()), 1e-9);
            EXPECT_NEAR(std::sin(y), v.y() / std::hypot(v.x(), v.y()), 1e-9);
        }
        prev = y;
    }
    // vertical flight: no horizontal motion, heading 0 held throughout
    const BSplineTrajectory up(std::vector<Vec3>{Vec3::Zero(), Vec3(0, 0, 3)}, nullptr);
    EXPECT_EQ(up.yaw(1.0), 0.0);
}

// A crawl: 100 m at 2 cm/s lasts about 5,000 s, a million steps of the held yaw's 5 ms table (a fuzz input's
// trajectory of 26,617 s built its table in 23 s under ASan). The table is capped and its step grows; the
// yaw still faces the travel (+x, then +y after the corner) and holds at the ends.
TEST(BSplineTrajectory, YawOfAVeryLongTrajectoryFacesTravel)
{
    BSplineTrajectory::Options opt;
    opt.vMax = 0.02;
    opt.knotInterval = 1.0;
    const std::vector<Vec3> w{Vec3(0, 0, 1), Vec3(50, 0, 1), Vec3(50, 50, 1)};
    const BSplineTrajectory traj(w, nullptr, opt);
    ASSERT_GT(traj.duration(), 4000.0);
    for (double f : {0.0, 0.1, 0.3, 0.45})
        EXPECT_NEAR(traj.yaw(f * traj.duration()), 0.0, 1e-6) << f;
    for (double f : {0.55, 0.7, 0.9, 1.0})
        EXPECT_NEAR(traj.yaw(f * traj.duration()), ompl_mav::kPi / 2, 1e-6) << f;
}

TEST(BSplineTrajectory, SampleAtFixedRate)
{
    const BSplineTrajectory traj(zigzag(6, 4), nullptr);
    const auto s = traj.sample(50.0);
    ASSERT_GE(s.size(), 2u);
    EXPECT_EQ(s.front().t, 0.0);
    EXPECT_DOUBLE_EQ(s.back().t, traj.duration());
    for (std::size_t i = 1; i + 1 < s.size(); ++i)
        EXPECT_NEAR(s[i].t, i / 50.0, 1e-12);
    EXPECT_LE(s.back().t - s[s.size() - 2].t, 1.0 / 50.0 + 1e-12);
    EXPECT_EQ(s[3].position, traj.position(s[3].t));
    EXPECT_EQ(s[3].jerk, traj.jerk(s[3].t));
}

TEST(BSplineTrajectory, RefinesACutCornerUntilFree)
{
    // An L-shaped path around a spherical obstacle that sits just inside the corner: the rounded corner
    // would cut through it; the fit must refine until the vehicle sphere stays clear.
    const std::vector<Vec3> w{Vec3(0, 0, 5), Vec3(6, 0, 5), Vec3(6, 6, 5)};
    const Vec3 obstacle(5.2, 0.8, 5.0);
    const double r = 0.5; // the corner (6, 0) is 1.13 m from the centre: the path clears it by 0.33 m
    const auto si = sphereWorld({{obstacle, r}}, -2.0, 12.0);
    BSplineTrajectory::Options noCheck;
    noCheck.checkCollision = false;
    const BSplineTrajectory unchecked(w, si, noCheck);
    bool uncheckedCollides = false;
    for (const auto& s : unchecked.sample(1000.0))
        uncheckedCollides |= (s.position - obstacle).norm() < r + kRadius;
    ASSERT_TRUE(uncheckedCollides) << "the test needs a corner the unrefined curve cuts";

    const BSplineTrajectory traj(w, si);
    EXPECT_GT(traj.refinements(), 0u);
    for (const auto& s : traj.sample(1000.0))
        EXPECT_GE((s.position - obstacle).norm(), r + kRadius) << "t " << s.t;
    EXPECT_LE(traj.derivativeBounds().acceleration, 3.0);
}

TEST(BSplineTrajectory, ThrowsWhenThePathItselfCollides)
{
    const std::vector<Vec3> w{Vec3(0, 0, 5), Vec3(10, 0, 5)};
    const auto si = sphereWorld({{Vec3(5, 0, 5), 0.5}}, -2.0, 12.0);
    EXPECT_THROW(BSplineTrajectory(w, si), std::runtime_error);
}

TEST(BSplineTrajectory, CollisionFreeOnPlannerPathsInBothWorlds)
{
    for (const std::string name : {"paper-boxes", "forest"})
        for (std::uint64_t seed : {0u})
        {
            const auto world = ompl_mav::makeWorld(name, seed, 0.2, kRadius);
            const auto si = ompl_mav::makeSpaceInformation(world, kRadius);
            og::SimpleSetup ss(si);
            ss.setStartAndGoalStates(
                [&]
                {
                    ob::ScopedState<> s(si);
                    for (int a = 0; a < 3; ++a)
                        s[a] = world.start[a];
                    return s;
                }(),
                [&]
                {
                    ob::ScopedState<> g(si);
                    for (int a = 0; a < 3; ++a)
                        g[a] = world.goal[a];
                    return g;
                }());
            // Stop at the first solution (OMPL's convention: a cost threshold of +inf; RRTstar only adds
            // its solution to the problem definition when solve() ends, so a condition on the problem
            // definition would never fire).
            auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
            objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
            ss.setOptimizationObjective(objective);
            ss.setPlanner(std::make_shared<og::RRTstar>(si));
            const auto status = ss.solve(30.0);
            ASSERT_TRUE(status == ob::PlannerStatus::EXACT_SOLUTION) << name << " " << seed;
            const og::PathGeometric& path = ss.getSolutionPath();
            for (const auto& opt : optionVariants())
            {
                const BSplineTrajectory traj(path, opt);
                // Reference: the true world shapes at 1 cm spacing along the curve (the OcTree covers them).
                const double step = 0.01 / opt.vMax;
                for (double t = 0.0; t <= traj.duration(); t += step)
                {
                    const Vec3 p = traj.position(t);
                    ASSERT_FALSE(world.sphereCollides(p, kRadius)) << name << " " << seed << " t " << t;
                    ASSERT_TRUE((p.array() >= world.lower.array()).all() &&
                                (p.array() <= world.upper.array()).all());
                }
                EXPECT_LE(traj.derivativeBounds().velocity, opt.vMax);
                EXPECT_LE(traj.derivativeBounds().acceleration, opt.aMax);
                EXPECT_GE(traj.duration(), BSplineTrajectory::restToRestLowerBound(
                                               (world.goal - world.start).norm(), opt.vMax, opt.aMax));
            }
        }
}

TEST(BSplineTrajectory, AcceptsSE3Paths)
{
    auto space = std::make_shared<ob::SE3StateSpace>();
    ob::RealVectorBounds bounds(3);
    bounds.setLow(-10);
    bounds.setHigh(10);
    space->setBounds(bounds);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State*) { return true; });
    si->setup();
    og::PathGeometric path(si);
    for (const Vec3& p : {Vec3(0, 0, 0), Vec3(3, 0, 1), Vec3(3, 4, 1)})
    {
        ob::ScopedState<ob::SE3StateSpace> s(si);
        s->setXYZ(p.x(), p.y(), p.z());
        s->rotation().setIdentity();
        path.append(s.get());
    }
    const BSplineTrajectory traj(path);
    EXPECT_LT((traj.position(0) - Vec3(0, 0, 0)).norm(), 1e-12);
    EXPECT_LT((traj.position(traj.duration()) - Vec3(3, 4, 1)).norm(), 1e-12);
}

TEST(BSplineTrajectory, RejectsBadInput)
{
    const std::vector<Vec3> ok{Vec3::Zero(), Vec3(1, 0, 0), Vec3(2, 1, 0)};
    auto expectMessage = [](auto&& make, const std::string& fragment)
    {
        try
        {
            make();
            ADD_FAILURE() << "no exception, expected one mentioning '" << fragment << "'";
        }
        catch (const std::invalid_argument& e)
        {
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    };
    expectMessage([] { BSplineTrajectory(std::vector<Vec3>{Vec3::Zero()}, nullptr); },
                  "at least 2 waypoints");
    expectMessage([] { BSplineTrajectory(std::vector<Vec3>{}, nullptr); }, "at least 2 waypoints");
    expectMessage(
        [] {
            BSplineTrajectory(std::vector<Vec3>{Vec3::Zero(), Vec3(1, 0, 0), Vec3(1, 0, 0)}, nullptr);
        },
        "waypoint 2 repeats waypoint 1");
    expectMessage(
        [] {
            BSplineTrajectory(std::vector<Vec3>{Vec3::Zero(), Vec3(NAN, 0, 0)}, nullptr);
        },
        "waypoint 1 is not finite");
    for (const auto& [field, value] : std::vector<std::pair<std::string, double>>{
             {"vMax", 0.0}, {"vMax", -1.0}, {"aMax", 0.0}, {"jMax", -2.0}, {"aMax", INFINITY}, {"vMax", NAN}})
    {
        BSplineTrajectory::Options o;
        (field == "vMax" ? o.vMax : field == "aMax" ? o.aMax : o.jMax) = value;
        expectMessage([&] { BSplineTrajectory(ok, nullptr, o); }, field);
    }
    BSplineTrajectory::Options deg4;
    deg4.degree = 4;
    expectMessage([&] { BSplineTrajectory(ok, nullptr, deg4); }, "degree");
    BSplineTrajectory::Options badKnot;
    badKnot.knotInterval = -0.1;
    expectMessage([&] { BSplineTrajectory(ok, nullptr, badKnot); }, "knotInterval");
    expectMessage([&] { BSplineTrajectory(ok, nullptr, {}, Vec3(NAN, 0, 0)); }, "start velocity");
    expectMessage([&] { BSplineTrajectory(ok, nullptr, {}, Vec3::Zero(), Vec3(0, INFINITY, 0)); },
                  "start acceleration");
    // Too long for the speed profile's grid (a fuzz finding: 1e140 m overflowed the grid's size).
    expectMessage(
        [] {
            BSplineTrajectory(std::vector<Vec3>{Vec3::Zero(), Vec3(1e140, 0, 0)}, nullptr);
        },
        "m long; at most 20000");
    expectMessage(
        [] {
            BSplineTrajectory(std::vector<Vec3>{Vec3::Zero(), Vec3(1.5e4, 0, 0), Vec3(0, 1, 0)}, nullptr);
        },
        "m long; at most");
    // Too many dense checks for the step asked (a fuzz finding: 5e300 samples overflowed the count).
    BSplineTrajectory::Options tinyStep;
    tinyStep.checkStep = 1e-9;
    const auto open = sphereWorld({}, -5.0, 5.0);
    expectMessage([&] { BSplineTrajectory(ok, open, tinyStep); }, "raise checkStep");
    expectMessage([&] { BSplineTrajectory(ok, nullptr, {}, Vec3(5, 0, 0)); }, "exceeds vMax");
    expectMessage([&] { BSplineTrajectory(ok, nullptr, {}, Vec3::Zero(), Vec3(0, 4, 0)); }, "exceeds aMax");
    const BSplineTrajectory traj(ok, nullptr);
    expectMessage([&] { traj.sample(0.0); }, "sample rate");
    // A path in a space that has no position.
    auto so2 = std::make_shared<ob::RealVectorStateSpace>(2);
    so2->setBounds(-1, 1);
    auto si2 = std::make_shared<ob::SpaceInformation>(so2);
    si2->setup();
    og::PathGeometric p2(si2);
    expectMessage([&] { BSplineTrajectory{p2}; }, "RealVectorStateSpace(3)");
}

namespace
{
/** A dense polyline like the iLQR smoother's output: 5 m along x, a quarter circle of radius 2 m, 5 m
 *  along y, states 5 cm apart, with a 1 cm sideways step wherever two windows were snapped together
 *  (every 1.25 m), and a 2 mm segment at one of them. */
std::vector<Vec3> densePolyline()
{
    std::vector<Vec3> w;
    auto add = [&](const Vec3& p, const Vec3& side, int i)
    { w.push_back(i % 25 == 24 ? Vec3(p + 0.01 * side) : p); };
    for (int i = 0; i <= 100; ++i)
        add(Vec3(0.05 * i, 0.0, 5.0), Vec3::UnitY(), i);
    w.emplace_back(5.002, 0.0005, 5.0);
    for (int i = 1; i <= 63; ++i)
    {
        const double phi = 0.5 * ompl_mav::kPi * i / 63.0;
        add(Vec3(5.0 + 2.0 * std::sin(phi), 2.0 - 2.0 * std::cos(phi), 5.0),
            Vec3(-std::sin(phi), std::cos(phi), 0.0), i);
    }
    for (int i = 1; i <= 100; ++i)
        add(Vec3(7.0, 2.0 + 0.05 * i, 5.0), Vec3::UnitX(), i);
    return w;
}

double polylineLength(const std::vector<Vec3>& w)
{
    double l = 0.0;
    for (std::size_t i = 1; i < w.size(); ++i)
        l += (w[i] - w[i - 1]).norm();
    return l;
}
} // namespace

TEST(BSplineTrajectory, DensePolylineIsFittedAtSpeed)
{
    // Without the waypoint reduction, every 5 cm vertex (and the 2 mm step) slows the profile; with it,
    // the duration is close to the lower bound, the limits are still proved, the ends exact, and the
    // curve stays near the path and clear of an obstacle inside the turn.
    const auto w = densePolyline();
    const Vec3 obstacle(5.0, 2.0, 5.0);
    const auto si = sphereWorld({{obstacle, 1.3}}, -2.0, 12.0);
    const double lb = BSplineTrajectory::restToRestLowerBound(polylineLength(w), 2.0, 3.0);
    for (auto opt : optionVariants())
    {
        const BSplineTrajectory fast(w, si, opt);
        opt.simplifyTolerance = 0.0;
        const BSplineTrajectory slow(w, si, opt);
        // The lower bound ignores jerk: the jerk-limited fits get more room.
        EXPECT_LE(fast.duration(), (opt.limitJerk ? 1.4 : 1.3) * lb)
            << "degree " << opt.degree << " jerk " << opt.limitJerk;
        EXPECT_GE(fast.duration(), lb);
        EXPECT_LT(fast.duration(), 0.8 * slow.duration()) << "degree " << opt.degree;
        EXPECT_LE(fast.derivativeBounds().velocity, opt.vMax);
        EXPECT_LE(fast.derivativeBounds().acceleration, opt.aMax);
        if (opt.limitJerk)
        {
            EXPECT_LE(fast.derivativeBounds().jerk, opt.jMax);
        }
        EXPECT_LE((fast.position(0.0) - w.front()).norm(), 1e-9);
        EXPECT_LE((fast.position(fast.duration()) - w.back()).norm(), 1e-9);
        for (const auto& s : fast.sample(200.0))
        {
            double nearest = std::numeric_limits<double>::infinity();
            for (std::size_t i = 1; i < w.size(); ++i)
            {
                const Vec3 d = w[i] - w[i - 1];
                const double t = std::clamp((s.position - w[i - 1]).dot(d) / d.squaredNorm(), 0.0, 1.0);
                nearest = std::min(nearest, (s.position - (w[i - 1] + t * d)).norm());
            }
            EXPECT_LE(nearest, 0.25) << "t " << s.t;
            EXPECT_GE((s.position - obstacle).norm(), 1.3 + kRadius) << "t " << s.t;
        }
    }
}

TEST(BSplineTrajectory, ReductionKeepsChordsValid)
{
    // A tolerance larger than the obstacle's clearance: the chords that would cut through it are invalid
    // motions, so they are split, and the fit stays collision-free without throwing.
    const auto w = densePolyline();
    const Vec3 obstacle(5.0, 2.0, 5.0);
    const auto si = sphereWorld({{obstacle, 1.3}}, -2.0, 12.0);
    BSplineTrajectory::Options opt;
    opt.simplifyTolerance = 1.0;
    const BSplineTrajectory traj(w, si, opt);
    for (const auto& s : traj.sample(500.0))
        EXPECT_GE((s.position - obstacle).norm(), 1.3 + kRadius) << "t " << s.t;
    opt.simplifyTolerance = -0.1;
    EXPECT_THROW(BSplineTrajectory(w, si, opt), std::invalid_argument);
}

namespace
{

/** `w` resampled to states at most `spacing` m apart (the iLQR smoother's output is like this). */
std::vector<Vec3> densify(const std::vector<Vec3>& w, double spacing)
{
    std::vector<Vec3> out{w.front()};
    for (std::size_t i = 0; i + 1 < w.size(); ++i)
    {
        const int steps = std::max(1, static_cast<int>(std::ceil((w[i + 1] - w[i]).norm() / spacing)));
        for (int j = 1; j <= steps; ++j)
            out.push_back(w[i] + (w[i + 1] - w[i]) * (static_cast<double>(j) / steps));
    }
    return out;
}

/** Checks a built join: C^2 at t = 0 to round-off, proved bounds within the limits, and the limits at
 *  10 kHz samples. */
void expectGoodJoin(const BSplineTrajectory& second, const BSplineTrajectory::Options& opt, const Vec3& p0,
                    const Vec3& v0, const Vec3& a0)
{
    EXPECT_LT((second.position(0) - p0).norm(), 1e-9);
    EXPECT_LT((second.velocity(0) - v0).norm(), 1e-9);
    EXPECT_LT((second.acceleration(0) - a0).norm(), 1e-7);
    const auto& b = second.derivativeBounds();
    EXPECT_LE(b.velocity, opt.vMax);
    EXPECT_LE(b.acceleration, opt.aMax);
    if (opt.limitJerk)
    {
        EXPECT_LE(b.jerk, opt.jMax);
    }
    double v = 0.0, a = 0.0, j = 0.0;
    for (const auto& s : second.sample(10000.0))
    {
        v = std::max(v, s.velocity.norm());
        a = std::max(a, s.acceleration.norm());
        j = std::max(j, s.jerk.norm());
    }
    EXPECT_LE(v, b.velocity + 1e-9);
    EXPECT_LE(a, b.acceleration + 1e-9);
    EXPECT_LE(j, b.jerk + 1e-9);
}

} // namespace

TEST(BSplineTrajectory, JerkLimitedJoinsOnADensePathAreBuilt)
{
    // A replanning join on the pipeline's paths: states 5 cm apart, the flown position p0 on the old
    // curve's rounded corner, off the polyline, and the next state a few centimetres ahead. The start's
    // quadratic is flown for (p - 1) / 2 knot intervals (0.4 s / 0.8 s with the jerk limit); the state right
    // after p0 is often already behind by then, and following the path from it (first legs centimetres
    // long and sharply turned) refuses 7-43 % of the jerk-limited joins ("cannot follow the path from start
    // speed"). The profile merges onto the path where it can follow it, the jerk limit lowers the
    // acceleration only where the jerk is high, and a failing start may keep turning and brake: 40, 40, 40
    // and 32 of these 40 joins are built (cubic, quintic, jerk-limited cubic, jerk-limited quintic), each
    // C^2 at t = 0, bounds proved.
    for (const auto& opt : optionVariants())
    {
        int built = 0;
        for (unsigned seed = 20; seed < 30; ++seed)
        {
            std::vector<Vec3> corners{Vec3::Zero()};
            std::mt19937 gen(seed);
            std::uniform_real_distribution<double> turn(-0.9, 0.9);
            double heading = 0.0;
            for (int i = 0; i < 6; ++i)
            {
                heading += turn(gen);
                corners.push_back(corners.back() + 3.0 * Vec3(std::cos(heading), std::sin(heading), 0.1));
            }
            const auto dense = densify(corners, 0.05);
            const BSplineTrajectory first(dense, nullptr, opt);
            for (double fraction : {0.25, 0.4, 0.55, 0.7})
            {
                const double tj = fraction * first.duration();
                const Vec3 p0 = first.position(tj), v0 = first.velocity(tj), a0 = first.acceleration(tj);
                // The rest of the path from the state after the segment nearest to p0 (as a replanner or
                // bench_trajectory does).
                std::size_t next = 1;
                double best = std::numeric_limits<double>::infinity();
                for (std::size_t i = 0; i + 1 < dense.size(); ++i)
                {
                    const Vec3 d = dense[i + 1] - dense[i];
                    const double u = std::clamp((p0 - dense[i]).dot(d) / d.squaredNorm(), 0.0, 1.0);
                    if ((dense[i] + u * d - p0).norm() < best)
                    {
                        best = (dense[i] + u * d - p0).norm();
                        next = i + 1;
                    }
                }
                std::vector<Vec3> rest{p0};
                for (std::size_t i = next; i < dense.size(); ++i)
                    if ((dense[i] - rest.back()).norm() > 0.01)
                        rest.push_back(dense[i]);
                std::unique_ptr<BSplineTrajectory> second;
                try
                {
                    second = std::make_unique<BSplineTrajectory>(rest, nullptr, opt, v0, a0);
                }
                catch (const std::runtime_error& e)
                {
                    // Only the jerk-limited quintic may refuse, and only saying that it cannot follow the
                    // path from the start speed or fit the limits (its start flies 0.8 s before the profile
                    // takes over; docs/trajectory.md).
                    const std::string what = e.what();
                    EXPECT_TRUE(opt.degree == 5 && opt.limitJerk)
                        << "degree " << opt.degree << (opt.limitJerk ? " jerk-limited" : "") << " seed "
                        << seed << " at " << fraction << " of the flight, |v0| " << v0.norm() << ", |a0| "
                        << a0.norm() << ": " << what;
                    EXPECT_TRUE(what.find("cannot follow the path from start speed") != std::string::npos ||
                                what.find("no fit within the limits") != std::string::npos)
                        << what;
                    continue;
                }
                ++built;
                expectGoodJoin(*second, opt, p0, v0, a0);
                EXPECT_LT((second->position(second->duration()) - rest.back()).norm(), 1e-12);
            }
        }
        // 40, 40, 40 and 32 of 40 are built (cubic, quintic, jerk-limited cubic, quintic).
        EXPECT_GE(built, opt.degree == 5 && opt.limitJerk ? 30 : 40)
            << "degree " << opt.degree << (opt.limitJerk ? " jerk-limited" : "");
    }
}

TEST(BSplineTrajectory, PinnedCornerFollowsTheLegsWhereEveryRoundingCollides)
{
    // The corner of an L whose inside is blocked to within 10 micrometres of both legs (the legs themselves
    // are valid motions): every rounded or sharp curve cuts into it, so refining the corners alone ends in
    // "the fitted curve collides ... after N refinements". The last resort pins the corner: p equal control
    // points there, so the curve follows both legs exactly and stops at the corner.
    constexpr double eps = 1e-5;
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(-5.0, 5.0);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(
        [space](const ob::State* s)
        {
            const double* x = s->as<ob::RealVectorStateSpace::StateType>()->values;
            return space->satisfiesBounds(s) && !(x[0] < -eps && x[1] > eps);
        });
    si->setStateValidityCheckingResolution(0.001);
    si->setup();
    const std::vector<Vec3> path{{-3.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 3.0, 0.0}};
    for (const auto& opt : optionVariants())
    {
        std::unique_ptr<BSplineTrajectory> t;
        ASSERT_NO_THROW(t = std::make_unique<BSplineTrajectory>(path, si, opt))
            << "degree " << opt.degree << (opt.limitJerk ? " jerk-limited" : "");
        EXPECT_GT(t->refinements(), 0u);
        const auto& b = t->derivativeBounds();
        EXPECT_LE(b.velocity, opt.vMax);
        EXPECT_LE(b.acceleration, opt.aMax);
        if (opt.limitJerk)
        {
            EXPECT_LE(b.jerk, opt.jMax);
        }
        // Every 10 kHz sample is on one of the legs (and so valid), and the vehicle passes the corner at
        // rest.
        double offLeg = 0.0, speedAtCorner = std::numeric_limits<double>::infinity();
        for (const auto& s : t->sample(10000.0))
        {
            offLeg = std::max(offLeg, std::min(std::abs(s.position.y()), std::abs(s.position.x())));
            EXPECT_LE(s.velocity.norm(), b.velocity + 1e-9);
            EXPECT_LE(s.acceleration.norm(), b.acceleration + 1e-9);
            if (s.position.norm() < 1e-3)
                speedAtCorner = std::min(speedAtCorner, s.velocity.norm());
        }
        EXPECT_LT(offLeg, 1e-12);
        EXPECT_LT(speedAtCorner, 1e-3);
        EXPECT_LT(t->duration(),
                  2.0 * (BSplineTrajectory::restToRestLowerBound(3.0, opt.vMax, opt.aMax) + 3.0));
    }
}

namespace
{
ompl_mav::World boxWorld(const std::vector<ompl_mav::Box>& boxes)
{
    ompl_mav::World w;
    w.name = "boxes";
    w.lower = Vec3(-1.0, -2.0, -1.0);
    w.upper = Vec3(6.0, 5.0, 3.0);
    w.boxes = boxes;
    w.tree = ompl_mav::voxelise(w, 0.05);
    return w;
}

/** Minimum clearance (m) against the true shapes: of a polyline at 1 cm, of a trajectory at 100 Hz. */
double polylineClearance(const ompl_mav::World& world, const std::vector<Vec3>& p)
{
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < p.size(); ++i)
    {
        const int n = std::max(1, static_cast<int>(std::ceil((p[i] - p[i - 1]).norm() / 0.01)));
        for (int j = 0; j <= n; ++j)
            best = std::min(best, world.distanceToObstacles(p[i - 1] + (p[i] - p[i - 1]) * (double(j) / n)) -
                                      kRadius);
    }
    return best;
}

double trajectoryClearance(const ompl_mav::World& world, const BSplineTrajectory& traj)
{
    double best = std::numeric_limits<double>::infinity();
    for (const auto& s : traj.sample(100.0))
        best = std::min(best, world.distanceToObstacles(s.position) - kRadius);
    return best;
}
} // namespace

TEST(BSplineTrajectory, SafetyClearanceIsKeptWhereThePathHadIt)
{
    // An L whose legs pass a box inside its corner at the safety clearance (0.1 m), or 0.45 m away: the
    // rounded corner cuts towards the box's edge; with the safety clearance the curve keeps min(safety, the
    // path's clearance) - 1 cm. And a path through a gap of 5 cm clearance just before its corner: the
    // bound is then the path's own clearance. `cut` lists the option variants (optionVariants) whose fit
    // without the option falls below the bound with the FCL checker: the cubic and quintic (0.070, 0.068 m)
    // at 0.45 m, the jerk-limited cubic in the gap (0.017 m).
    constexpr double safety = 0.1;
    const std::vector<Vec3> path{{0, 0, 1}, {3, 0, 1}, {3, 3, 1}};
    const double half = kRadius + 0.05;
    const auto corner = [](double face) {
        return boxWorld({{Vec3(1.0, face, -1.0), Vec3(3.0 - face, 3.0, 3.0)}});
    };
    struct Case
    {
        std::string name;
        ompl_mav::World world;
        std::vector<std::size_t> cut;
    };
    const std::vector<Case> cases{{"corner at the margin", corner(kRadius + safety), {}},
                                  {"corner 0.45 m away", corner(kRadius + 0.45), {0, 1}},
                                  {"gap",
                                   boxWorld({{Vec3(1.6, half, -1.0), Vec3(2.5, 2.0, 3.0)},
                                             {Vec3(1.6, -2.0, -1.0), Vec3(2.5, -half, 3.0)}}),
                                   {2}}};
    // Both checkers: the FCL one (the OcTree's exact distance) and the distance field's.
    for (const auto backend : {ompl_mav::CollisionBackend::Fcl, ompl_mav::CollisionBackend::DistanceField})
    {
        for (const auto& [name, world, cut] : cases)
        {
            const bool fcl = backend == ompl_mav::CollisionBackend::Fcl;
            const auto si = ompl_mav::makeSpaceInformation(world, kRadius, 0.05, backend);
            const double input = polylineClearance(world, path);
            const double bound = std::min(safety, input) - 0.01;
            const auto variants = optionVariants();
            for (std::size_t v = 0; v < variants.size(); ++v)
            {
                auto opt = variants[v];
                const std::string what = name + ", degree " + std::to_string(opt.degree) +
                                         (opt.limitJerk ? " jerk-limited" : "") +
                                         (fcl ? "" : ", distance field");
                const BSplineTrajectory old(path, si, opt);
                opt.safetyClearance = safety;
                std::unique_ptr<BSplineTrajectory> kept;
                ASSERT_NO_THROW(kept = std::make_unique<BSplineTrajectory>(path, si, opt)) << what;
                const double before = trajectoryClearance(world, old),
                             after = trajectoryClearance(world, *kept);
                EXPECT_GE(after, bound) << what << ": old " << before;
                if (fcl && std::find(cut.begin(), cut.end(), v) != cut.end())
                {
                    EXPECT_LT(before, bound) << what << ": the case needs a fit that cuts below the bound";
                }
                EXPECT_LE(kept->derivativeBounds().velocity, opt.vMax);
                EXPECT_LE(kept->derivativeBounds().acceleration, opt.aMax);
                EXPECT_LT((kept->position(kept->duration()) - path.back()).norm(), 1e-9);
                std::cout << what << ": path " << input << " m, safety 0: " << before << " m, safety "
                          << safety << ": " << after << " m (bound " << bound << "), duration "
                          << old.duration() << " / " << kept->duration() << " s\n";
            }
        }
    }
}

TEST(BSplineTrajectory, SafetyClearanceNeedsACheckerWithClearance)
{
    // A validity checker without a clearance (a plain function): the option changes nothing.
    const std::vector<Vec3> w{Vec3(0, 0, 5), Vec3(6, 0, 5), Vec3(6, 6, 5)};
    const auto si = sphereWorld({{Vec3(5.2, 0.8, 5.0), 0.5}}, -2.0, 12.0);
    BSplineTrajectory::Options opt;
    const BSplineTrajectory plain(w, si, opt);
    opt.safetyClearance = 0.2;
    const BSplineTrajectory same(w, si, opt);
    EXPECT_EQ(plain.controlPoints(), same.controlPoints());
    for (double bad : {-0.1, std::nan(""), std::numeric_limits<double>::infinity()})
    {
        opt.safetyClearance = bad;
        try
        {
            BSplineTrajectory t(w, si, opt);
            FAIL() << "expected an exception for " << bad;
        }
        catch (const std::invalid_argument& e)
        {
            EXPECT_NE(std::string(e.what()).find("safetyClearance"), std::string::npos) << e.what();
        }
    }
}
