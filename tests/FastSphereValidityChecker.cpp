#include "support/BruteForce.h"
#include "support/States.h"

#include <ompl_mav/collision/ClearanceMotionValidator.h>
#include <ompl_mav/collision/DistanceField.h>
#include <ompl_mav/collision/FastSphereValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <gtest/gtest.h>

#include <limits>
#include <random>

using namespace ompl_mav;
namespace ob = ompl::base;
using ompl_mav::test::positionOf;
using ompl_mav::test::setPosition;

namespace
{
constexpr double kRadius = 0.3;
constexpr double kStep = 0.05;

Eigen::Vector3d uniformIn(const World& w, std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> u(0.0, 1.0);
    return w.lower + (w.upper - w.lower).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
}

class FastWorlds : public ::testing::TestWithParam<const char*>
{
};
} // namespace

TEST_P(FastWorlds, DistanceFieldBoundIsBelowTheExactDistanceAndTight)
{
    const World w = makeWorld(GetParam(), 31, 0.1, kRadius);
    const DistanceField field(*w.tree, w.lower, w.upper, 1.3);
    const auto voxels = test::occupiedBoxes(*w.tree);
    std::mt19937_64 rng(1);
    for (int i = 0; i < 3000; ++i)
    {
        const Eigen::Vector3d p = uniformIn(w, rng);
        const double exact = test::bruteDistance(voxels, p);
        const double bound = field.lowerBound(p);
        EXPECT_LE(bound, exact + 1e-12) << p.transpose();
        EXPECT_GE(field.upperBound(p), exact - 1e-5) << p.transpose();
        // the slack is sqrt(3) resolution plus the cell's own extent: never worse than 2 sqrt(3) res
        EXPECT_GE(bound, std::min(exact, 1.3) - 2 * std::sqrt(3.0) * 0.1 - 1e-5) << p.transpose();
    }
}

// The bit-grid search that decides the band near surfaces: exact (to 1e-9 m) against brute force over
// every voxel wherever it answers, +inf exactly when no voxel is within the search distance; and the
// checker's exact distance (bit grid or OcTree) equals brute force near obstacles as well as far.
TEST_P(FastWorlds, ExactDistanceFromTheBitGridEqualsBruteForce)
{
    const World w = makeWorld(GetParam(), 35, 0.1, kRadius);
    const auto si = makeSpaceInformation(w, kRadius, kStep, CollisionBackend::DistanceField);
    const auto checker =
        std::dynamic_pointer_cast<const FastSphereValidityChecker>(si->getStateValidityChecker());
    ASSERT_TRUE(checker);
    const auto voxels = test::occupiedBoxes(*w.tree);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> reach(0.0, 1.2);
    std::normal_distribution<double> jitter(0.0, 0.4);
    int answered = 0, withinReach = 0, insideVoxel = 0;
    for (int i = 0; i < 5000; ++i)
    {
        Eigen::Vector3d p = uniformIn(w, rng);
        if (i % 2) // near a voxel: where the band lies
        {
            const auto& v = voxels[rng() % voxels.size()];
            p = (0.5 * (v.min + v.max) + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng)))
                    .cwiseMax(w.lower)
                    .cwiseMin(w.upper);
        }
        const double exact = test::bruteDistance(voxels, p);
        insideVoxel += exact == 0.0;
        const double r = reach(rng);
        double d = -1.0;
        if (checker->field().exactDistance(p, r, d))
        {
            ++answered;
            if (exact <= r)
            {
                ++withinReach;
                EXPECT_NEAR(d, exact, 1e-9) << p.transpose() << " within " << r;
            }
            else
                EXPECT_TRUE(std::isinf(d))
                    << p.transpose() << " within " << r << " gave " << d << ", exact " << exact;
        }
        EXPECT_NEAR(checker->exactCentreDistance(p), exact, 1e-9) << p.transpose();
    }
    EXPECT_GT(answered, 4000);
    EXPECT_GT(withinReach, 1000);
    EXPECT_GT(insideVoxel, 50);
    // outside the grid nothing is known
    double d = 0.0;
    EXPECT_FALSE(
        checker->field().exactDistance(checker->field().origin() - Eigen::Vector3d::Constant(0.05), 0.1, d));
}

// 100,000 random states: the fast checker gives FCL's answer. Only states whose exact voxel distance is
// within 1e-6 m of the radius (FCL's contact tolerance) may differ.
TEST_P(FastWorlds, AgreesWithTheFclCheckerOnStates)
{
    const World w = makeWorld(GetParam(), 32, 0.1, kRadius);
    const auto fcl = makeSpaceInformation(w, kRadius, kStep, CollisionBackend::Fcl);
    const auto fast = makeSpaceInformation(w, kRadius, kStep, CollisionBackend::DistanceField);
    const auto checker =
        std::dynamic_pointer_cast<const FastSphereValidityChecker>(fast->getStateValidityChecker());
    ASSERT_TRUE(checker);
    std::mt19937_64 rng(2);
    std::normal_distribution<double> jitter(0.0, 0.3);
    ob::State* s = fast->allocState();
    int disagreements = 0, invalid = 0;
    for (int i = 0; i < 100000; ++i)
    {
        Eigen::Vector3d p = uniformIn(w, rng);
        if (i % 2 && !w.boxes.empty()) // half of them near a box corner region, where it matters
        {
            const Box& b = w.boxes[rng() % w.boxes.size()];
            p = (0.5 * (b.min + b.max) +
                 0.5 * (b.max - b.min)
                           .cwiseProduct(Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng)) * 3.0))
                    .cwiseMax(w.lower)
                    .cwiseMin(w.upper);
        }
        else if (i % 2)
        {
            const Cylinder& c = w.cylinders[rng() % w.cylinders.size()];
            p = Eigen::Vector3d(c.centre.x() + jitter(rng), c.centre.y() + jitter(rng), p.z())
                    .cwiseMax(w.lower)
                    .cwiseMin(w.upper);
        }
        setPosition(s, p);
        const bool a = fcl->isValid(s), b = fast->isValid(s);
        invalid += !b;
        if (a != b && std::abs(checker->centreDistance(p) - kRadius) > 1e-6)
            ++disagreements;
    }
    EXPECT_EQ(disagreements, 0);
    EXPECT_GT(invalid, 5000);
    fast->freeState(s);
}

TEST_P(FastWorlds, ClearanceEqualsBruteForce)
{
    const World w = makeWorld(GetParam(), 33, 0.1, kRadius);
    const auto si = makeSpaceInformation(w, kRadius, kStep, CollisionBackend::DistanceField);
    const auto voxels = test::occupiedBoxes(*w.tree);
    std::mt19937_64 rng(3);
    ob::State* s = si->allocState();
    for (int i = 0; i < 2000; ++i)
    {
        const Eigen::Vector3d p = uniformIn(w, rng);
        setPosition(s, p);
        EXPECT_NEAR(si->getStateValidityChecker()->clearance(s), test::bruteDistance(voxels, p) - kRadius,
                    1e-9);
    }
    si->freeState(s);
}

// 10,000 random segments: sphere tracing never accepts a segment that comes within the radius of a voxel
// (exact segment distance), rejects only within minStep of one, and its last valid state is free.
TEST_P(FastWorlds, SphereTracingNeverMissesACollision)
{
    const World w = makeWorld(GetParam(), 34, 0.1, kRadius);
    const auto si = makeSpaceInformation(w, kRadius, kStep, CollisionBackend::DistanceField);
    const auto voxels = test::occupiedBoxes(*w.tree);
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> u(0.0, 1.0), dir(-1.0, 1.0);
    ob::State *a = si->allocState(), *b = si->allocState(), *last = si->allocState();
    int segments = 0, colliding = 0;
    while (segments < 10000)
    {
        const Eigen::Vector3d p = uniformIn(w, rng);
        const Eigen::Vector3d q =
            (p + 4.0 * u(rng) * Eigen::Vector3d(dir(rng), dir(rng), dir(rng)).normalized())
                .cwiseMax(w.lower)
                .cwiseMin(w.upper);
        setPosition(a, p);
        setPosition(b, q);
        if (!si->isValid(a))
            continue;
        ++segments;
        const double exact = test::bruteSegmentDistance(voxels, p, q, kRadius + kStep);
        const bool valid = si->checkMotion(a, b);
        if (exact < kRadius - 1e-9)
        {
            ++colliding;
            EXPECT_FALSE(valid) << "missed collision " << p.transpose() << " -> " << q.transpose();
        }
        if (!valid)
        {
            EXPECT_LT(exact, kRadius + 0.5 * kStep + 1e-9) << "false collision far from any voxel";
            std::pair<ob::State*, double> lastValid(last, -1.0);
            EXPECT_FALSE(si->getMotionValidator()->checkMotion(a, b, lastValid));
            ASSERT_GE(lastValid.second, 0.0);
            EXPECT_TRUE(si->isValid(last));
            EXPECT_GE(test::bruteSegmentDistance(voxels, p, positionOf(last), kRadius + kStep),
                      kRadius - 1e-9);
        }
    }
    EXPECT_GT(colliding, 500);
    si->freeState(a);
    si->freeState(b);
    si->freeState(last);
}

INSTANTIATE_TEST_SUITE_P(BothWorlds, FastWorlds, ::testing::Values("paper-boxes", "forest"));

// Points the field cannot hold (NaN, far beyond any grid: a fuzz finding was a NaN cast to an index): the
// bounds say nothing is known (lower 0, upper +inf) and the exact search declines, with no cast overflow
// (UBSan checks in the sanitizer build).
TEST(DistanceField, NonFiniteAndFarPointsAreUnknown)
{
    const World w = makeWorld("paper-boxes", 31, 0.1, kRadius);
    const DistanceField field(*w.tree, w.lower, w.upper, 1.3);
    const double nan = std::numeric_limits<double>::quiet_NaN(),
                 inf = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(nan, 1, 1), Eigen::Vector3d(1, inf, 1),
                                     Eigen::Vector3d(1e300, 1, 1), Eigen::Vector3d(-1e300, -1e300, 1e300)})
    {
        EXPECT_EQ(field.lowerBound(p), 0.0) << p.transpose();
        EXPECT_EQ(field.upperBound(p), inf) << p.transpose();
        double d = -1.0;
        EXPECT_FALSE(field.exactDistance(p, 0.5, d)) << p.transpose();
        EXPECT_EQ(d, -1.0);
    }
}

TEST(ClearanceMotionValidator, LastValidStateAgainstAFineSweep)
{
    World w;
    w.lower = Eigen::Vector3d::Zero();
    w.upper = Eigen::Vector3d::Constant(10.0);
    w.boxes.push_back({Eigen::Vector3d(5.0, 0.0, 0.0), Eigen::Vector3d(5.1, 10.0, 10.0)});
    w.tree = voxelise(w, 0.1);
    const auto si = makeSpaceInformation(w, kRadius, kStep, CollisionBackend::DistanceField);
    ob::State *a = si->allocState(), *b = si->allocState(), *last = si->allocState();
    setPosition(a, Eigen::Vector3d(1, 5, 5));
    setPosition(b, Eigen::Vector3d(9, 5, 5));
    std::pair<ob::State*, double> lastValid(last, 0.0);
    EXPECT_FALSE(si->getMotionValidator()->checkMotion(a, b, lastValid));
    // fine sweep: free up to x = 5 - radius = 4.7; the walk stops within two minimum steps of it
    const double x = positionOf(last).x();
    EXPECT_LT(x, 4.7);
    EXPECT_GE(x, 4.7 - 2 * 0.5 * kStep - 1e-9);
    setPosition(b, Eigen::Vector3d(4.65, 5, 5));
    EXPECT_TRUE(si->checkMotion(a, b));
    si->freeState(a);
    si->freeState(b);
    si->freeState(last);
}

TEST(CollisionBackend, NamesRoundTripAndUnknownIsAnError)
{
    EXPECT_EQ(parseCollisionBackend(toString(CollisionBackend::Fcl)), CollisionBackend::Fcl);
    EXPECT_EQ(parseCollisionBackend(toString(CollisionBackend::DistanceField)),
              CollisionBackend::DistanceField);
    EXPECT_THROW(parseCollisionBackend("gjk"), std::invalid_argument);
}
