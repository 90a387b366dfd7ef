// MapMotionValidator (sphere tracing against the Replanner's map) against a brute-force sweep of the
// segment, on an analytic obstacle distance: spheres, whose exact distance is known in closed form.
#include <ompl_mav/collision/MapMotionValidator.h>
#include <ompl_mav/collision/MapValidityChecker.h>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/RandomNumbers.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

namespace ob = ompl::base;
using ompl_mav::MapMotionValidator;
using ompl_mav::MapValidityChecker;

namespace
{
/** Distance to a set of solid balls: |p - c| - r, 0 inside. */
class Balls : public ompl_mav::ObstacleDistance
{
public:
    struct Ball
    {
        Eigen::Vector3d centre;
        double radius;
    };
    explicit Balls(std::vector<Ball> balls) : balls_(std::move(balls)) {}
    double distance(const Eigen::Vector3d& p) const override
    {
        double d = std::numeric_limits<double>::infinity();
        for (const Ball& b : balls_)
            d = std::min(d, std::max(0.0, (p - b.centre).norm() - b.radius));
        return d;
    }
    std::size_t nearest(const Eigen::Vector3d&, std::size_t, ompl_mav::ObstacleProximity*) const override
    {
        return 0;
    }

private:
    std::vector<Ball> balls_;
};

constexpr double kRadius = 0.3;
constexpr double kMinStep = 0.02;

struct SphereWorld
{
    std::shared_ptr<ob::SpaceInformation> si;
    std::shared_ptr<MapValidityChecker> checker;
};

SphereWorld makeSphereWorld(std::vector<Balls::Ball> balls)
{
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds bounds(3);
    bounds.setLow(0.0);
    bounds.setHigh(10.0);
    space->setBounds(bounds);
    SphereWorld s;
    s.si = std::make_shared<ob::SpaceInformation>(space);
    s.checker =
        std::make_shared<MapValidityChecker>(s.si, std::make_shared<Balls>(std::move(balls)), kRadius);
    s.si->setStateValidityChecker(s.checker);
    s.si->setMotionValidator(std::make_shared<MapMotionValidator>(s.si, s.checker, kMinStep));
    s.si->setup();
    return s;
}

void set(ob::State* s, const Eigen::Vector3d& p)
{
    double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    v[0] = p.x();
    v[1] = p.y();
    v[2] = p.z();
}
} // namespace

TEST(MapMotionValidator, AgreesWithABruteForceSweepOnRandomSegments)
{
    ompl::RNG rng(7);
    std::vector<Balls::Ball> balls;
    for (int i = 0; i < 12; ++i)
        balls.push_back({Eigen::Vector3d(rng.uniformReal(1, 9), rng.uniformReal(1, 9), rng.uniformReal(1, 9)),
                         rng.uniformReal(0.2, 1.0)});
    const SphereWorld s = makeSphereWorld(balls);
    ob::State *a = s.si->allocState(), *b = s.si->allocState(), *last = s.si->allocState();
    int valid = 0, invalid = 0;
    for (int trial = 0; trial < 2000; ++trial)
    {
        Eigen::Vector3d pa, pb;
        do
            pa = Eigen::Vector3d(rng.uniformReal(0, 10), rng.uniformReal(0, 10), rng.uniformReal(0, 10));
        while (s.checker->clearance(pa) <= kMinStep);
        pb = Eigen::Vector3d(rng.uniformReal(0, 10), rng.uniformReal(0, 10), rng.uniformReal(0, 10));
        set(a, pa);
        set(b, pb);
        // brute force: 1 mm samples; the first sample in collision, and the smallest clearance
        const double length = (pb - pa).norm();
        const int n = std::max(1, static_cast<int>(length / 1e-3));
        double firstHit = 2.0, minClearance = std::numeric_limits<double>::infinity();
        for (int i = 0; i <= n; ++i)
        {
            const double t = static_cast<double>(i) / n;
            const double c = s.checker->clearance(Eigen::Vector3d(pa + t * (pb - pa)));
            minClearance = std::min(minClearance, c);
            if (c <= 0.0 && firstHit > 1.0)
                firstHit = t;
        }
        std::pair<ob::State*, double> lastValid(last, -1.0);
        const bool ok = s.si->getMotionValidator()->checkMotion(a, b, lastValid);
        EXPECT_EQ(ok, s.si->checkMotion(a, b));
        if (ok)
        {
            ++valid;
            EXPECT_GT(firstHit, 1.0) << "a collision the walk missed, trial " << trial;
        }
        else
        {
            ++invalid;
            // false collisions only within minStep of a surface
            EXPECT_LT(minClearance, kMinStep + 1e-9) << "trial " << trial;
            // the last valid state is free and lies before the first collision
            EXPECT_TRUE(s.si->isValid(last)) << "trial " << trial;
            EXPECT_GE(lastValid.second, 0.0);
            EXPECT_LT(lastValid.second, std::min(firstHit, 1.0));
            const Eigen::Vector3d q = s.checker->position(last);
            EXPECT_LT((q - (pa + lastValid.second * (pb - pa))).norm(), 1e-9);
        }
    }
    // both outcomes are exercised
    EXPECT_GT(valid, 200);
    EXPECT_GT(invalid, 200);
    s.si->freeState(a);
    s.si->freeState(b);
    s.si->freeState(last);
}

TEST(MapMotionValidator, StopsWithinTwoStepsOfAWallAndRejectsLeavingTheBounds)
{
    // a ball of radius 1 at x = 5: the vehicle (0.3 m) collides from x = 3.7 on along y = z = 5
    const SphereWorld s = makeSphereWorld({{Eigen::Vector3d(5, 5, 5), 1.0}});
    ob::State *a = s.si->allocState(), *b = s.si->allocState(), *last = s.si->allocState();
    set(a, Eigen::Vector3d(1, 5, 5));
    set(b, Eigen::Vector3d(9, 5, 5));
    std::pair<ob::State*, double> lastValid(last, 0.0);
    EXPECT_FALSE(s.si->getMotionValidator()->checkMotion(a, b, lastValid));
    const double x = s.checker->position(last).x();
    EXPECT_LT(x, 3.7);
    EXPECT_GE(x, 3.7 - 2 * kMinStep - 1e-9);
    set(b, Eigen::Vector3d(3.65, 5, 5));
    EXPECT_TRUE(s.si->checkMotion(a, b));
    // an end state outside the bounds is not a valid motion, however free the space
    set(b, Eigen::Vector3d(1, 5, 11));
    EXPECT_FALSE(s.si->checkMotion(a, b));
    EXPECT_THROW(MapMotionValidator(s.si, s.checker, 0.0), std::invalid_argument);
    EXPECT_THROW(MapMotionValidator(s.si, nullptr, 0.02), std::invalid_argument);
    s.si->freeState(a);
    s.si->freeState(b);
    s.si->freeState(last);
}

TEST(MapMotionValidator, AMotionWithinItsStartsFreeBallIsValidHoweverCloseToTheSurface)
{
    // The vehicle at x = 3.69 has a clearance of 1 cm (below the 2 cm minStep) from the ball at x = 5: a
    // fitted curve's last millimetre steps into such a target must be valid motions, as sphere tracing
    // proves them free (the ball of 1 cm around the start is). Motions leaving that ball near the surface
    // are still refused (false collisions within minStep of a surface), and a motion into the ball is.
    const SphereWorld s = makeSphereWorld({{Eigen::Vector3d(5, 5, 5), 1.0}});
    ob::State *a = s.si->allocState(), *b = s.si->allocState();
    set(a, Eigen::Vector3d(3.69, 5, 5));
    ASSERT_NEAR(s.checker->clearance(Eigen::Vector3d(3.69, 5, 5)), 0.01, 1e-9);
    for (const Eigen::Vector3d& to :
         {Eigen::Vector3d(3.685, 5, 5), Eigen::Vector3d(3.69, 5.006, 5.006), Eigen::Vector3d(3.69, 5, 5)})
    {
        set(b, to);
        EXPECT_TRUE(s.si->checkMotion(a, b)) << to.transpose();
        EXPECT_TRUE(s.si->checkMotion(b, a)) << to.transpose();
    }
    // 9 mm towards the surface is within a's free ball; back from there, 1 mm from the surface, is not
    // within that point's own ball
    set(b, Eigen::Vector3d(3.699, 5, 5));
    EXPECT_TRUE(s.si->checkMotion(a, b));
    EXPECT_FALSE(s.si->checkMotion(b, a));
    set(b, Eigen::Vector3d(3.69, 5.03, 5)); // 3 cm along the surface: beyond the free ball
    EXPECT_FALSE(s.si->checkMotion(a, b));
    set(b, Eigen::Vector3d(3.71, 5, 5)); // into the ball
    EXPECT_FALSE(s.si->checkMotion(a, b));
    s.si->freeState(a);
    s.si->freeState(b);
}

TEST(MapMotionValidator, TheSlopeLimitRejectsSteeperMotionsOutsideTheVerticalColumn)
{
    // Free space; slope limit 0.5 m per m outside a 0.3 m column. Random motions against the analytic rule
    // |dz| <= 0.5 |dxy| or |dxy| <= 0.3, and the limit off accepts them all.
    const SphereWorld s = makeSphereWorld({});
    auto validator = std::static_pointer_cast<MapMotionValidator>(s.si->getMotionValidator());
    ob::State *a = s.si->allocState(), *b = s.si->allocState(), *last = s.si->allocState();
    ompl::RNG rng(11);
    int steep = 0, gentle = 0;
    for (int trial = 0; trial < 500; ++trial)
    {
        const Eigen::Vector3d pa(rng.uniformReal(2, 8), rng.uniformReal(2, 8), rng.uniformReal(2, 8));
        const Eigen::Vector3d pb =
            pa + Eigen::Vector3d(rng.uniformReal(-1.5, 1.5), rng.uniformReal(-1.5, 1.5),
                                 rng.uniformReal(-1.5, 1.5));
        set(a, pa);
        set(b, pb);
        validator->setMaxSlope(0.0, 0.0);
        EXPECT_TRUE(s.si->checkMotion(a, b)) << "trial " << trial;
        validator->setMaxSlope(0.5, 0.3);
        const double horizontal = std::hypot(pb.x() - pa.x(), pb.y() - pa.y());
        const bool expected = std::abs(pb.z() - pa.z()) <= 0.5 * horizontal || horizontal <= 0.3;
        (expected ? gentle : steep) += 1;
        EXPECT_EQ(s.si->checkMotion(a, b), expected) << "trial " << trial;
        std::pair<ob::State*, double> lastValid(last, -1.0);
        EXPECT_EQ(validator->checkMotion(a, b, lastValid), expected);
        if (!expected)
        {
            // nothing of a steep motion is valid: the last valid state is its start
            EXPECT_EQ(lastValid.second, 0.0);
            EXPECT_LT((s.checker->position(last) - pa).norm(), 1e-12);
        }
    }
    EXPECT_GT(steep, 100);
    EXPECT_GT(gentle, 100);
    // exact cases: a level motion, one just within and one just beyond the limit, straight up
    set(a, Eigen::Vector3d(5, 5, 5));
    set(b, Eigen::Vector3d(7, 5, 5.99));
    EXPECT_TRUE(s.si->checkMotion(a, b));
    set(b, Eigen::Vector3d(7, 5, 6.01));
    EXPECT_FALSE(s.si->checkMotion(a, b));
    set(b, Eigen::Vector3d(5.2, 5.2, 8));
    EXPECT_TRUE(s.si->checkMotion(a, b));
    EXPECT_THROW(validator->setMaxSlope(-0.1, 0.3), std::invalid_argument);
    EXPECT_THROW(validator->setMaxSlope(0.5, std::numeric_limits<double>::infinity()), std::invalid_argument);
    s.si->freeState(a);
    s.si->freeState(b);
    s.si->freeState(last);
}

TEST(MapMotionValidator, TheColumnTestJudgesOnlyTheSteepMotionsTheColumnExempts)
{
    // Slope 0.5 outside a 0.3 m column; the column test lets a steep motion climb only below z = 6. Random
    // motions against that rule; the test is asked for the steep motions within the column only.
    const SphereWorld s = makeSphereWorld({});
    auto validator = std::static_pointer_cast<MapMotionValidator>(s.si->getMotionValidator());
    validator->setMaxSlope(0.5, 0.3);
    std::atomic<int> asked{0};
    validator->setColumnTest(
        [&asked](const Eigen::Vector3d& p1, const Eigen::Vector3d& p2)
        {
            ++asked;
            return std::max(p1.z(), p2.z()) < 6.0;
        });
    ob::State *a = s.si->allocState(), *b = s.si->allocState();
    ompl::RNG rng(12);
    int columnMotions = 0, columnPassed = 0;
    for (int trial = 0; trial < 500; ++trial)
    {
        const Eigen::Vector3d pa(rng.uniformReal(2, 8), rng.uniformReal(2, 8), rng.uniformReal(2, 8));
        const Eigen::Vector3d pb =
            pa + Eigen::Vector3d(rng.uniformReal(-0.5, 0.5), rng.uniformReal(-0.5, 0.5),
                                 rng.uniformReal(-1.5, 1.5));
        set(a, pa);
        set(b, pb);
        const double horizontal = std::hypot(pb.x() - pa.x(), pb.y() - pa.y());
        const bool gentle = std::abs(pb.z() - pa.z()) <= 0.5 * horizontal;
        const bool column = !gentle && horizontal <= 0.3;
        const bool expected = gentle || (column && std::max(pa.z(), pb.z()) < 6.0);
        const int before = asked;
        EXPECT_EQ(s.si->checkMotion(a, b), expected) << "trial " << trial;
        EXPECT_EQ(asked - before, column ? 1 : 0) << "trial " << trial;
        columnMotions += column ? 1 : 0;
        columnPassed += column && expected ? 1 : 0;
    }
    EXPECT_GT(columnMotions, 50);
    EXPECT_GT(columnPassed, 10);
    EXPECT_LT(columnPassed, columnMotions);
    // An empty test exempts the column again.
    validator->setColumnTest({});
    set(a, Eigen::Vector3d(5, 5, 5));
    set(b, Eigen::Vector3d(5, 5, 7.5));
    EXPECT_TRUE(s.si->checkMotion(a, b));
    s.si->freeState(a);
    s.si->freeState(b);
}
