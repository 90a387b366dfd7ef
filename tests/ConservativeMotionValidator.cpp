#include "support/BruteForce.h"
#include "support/States.h"
#include "support/Throws.h"

#include <ompl_mav/collision/ConservativeMotionValidator.h>
#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <random>
#include <stdexcept>

using namespace ompl_mav;
namespace ob = ompl::base;
using ompl_mav::test::positionOf;
using ompl_mav::test::setPosition;

namespace
{
constexpr double kRadius = 0.3;
constexpr double kStep = 0.05;

class MotionWorlds : public ::testing::TestWithParam<const char*>
{
};
} // namespace

// 10,000 random segments from valid states, up to 3 m long, against the exact minimum distance from the
// segment to the voxel boxes: a segment that comes within the radius is never valid, and a segment is
// only ever rejected when it comes within radius + step/2 (2.5 cm) of a voxel.
TEST_P(MotionWorlds, NeverMissesACollision)
{
    const World w = makeWorld(GetParam(), 21, 0.1, kRadius);
    const auto si = makeSpaceInformation(w, kRadius, kStep);
    const auto voxels = test::occupiedBoxes(*w.tree);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0), dir(-1.0, 1.0);
    ob::State *a = si->allocState(), *b = si->allocState(), *last = si->allocState();
    int segments = 0, colliding = 0;
    while (segments < 10000)
    {
        const Eigen::Vector3d p =
            w.lower + (w.upper - w.lower).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
        Eigen::Vector3d d(dir(rng), dir(rng), dir(rng));
        const Eigen::Vector3d q = (p + 3.0 * u(rng) * d.normalized()).cwiseMax(w.lower).cwiseMin(w.upper);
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
            // the variant reporting the last valid state agrees, and that state is reachable
            std::pair<ob::State*, double> lastValid(last, -1.0);
            EXPECT_FALSE(si->getMotionValidator()->checkMotion(a, b, lastValid));
            ASSERT_GE(lastValid.second, 0.0);
            ASSERT_LT(lastValid.second, 1.0);
            EXPECT_TRUE(si->isValid(last));
            EXPECT_GE(test::bruteSegmentDistance(voxels, p, positionOf(last), kRadius + kStep),
                      kRadius - 1e-9);
            EXPECT_LE((positionOf(last) - (p + lastValid.second * (q - p))).norm(), 1e-9);
        }
    }
    EXPECT_GT(colliding, 500);
    si->freeState(a);
    si->freeState(b);
    si->freeState(last);
}

INSTANTIATE_TEST_SUITE_P(BothWorlds, MotionWorlds, ::testing::Values("paper-boxes", "forest"));

TEST(ConservativeMotionValidator, LastValidStateAgainstAFineSweep)
{
    // A wall at x in [5, 5.1]: from x = 1 towards x = 9 the last valid point lies within one step of
    // where the inflated sphere first touches the wall.
    World w;
    w.lower = Eigen::Vector3d::Zero();
    w.upper = Eigen::Vector3d::Constant(10.0);
    w.boxes.push_back({Eigen::Vector3d(5.0, 0.0, 0.0), Eigen::Vector3d(5.1, 10.0, 10.0)});
    w.tree = voxelise(w, 0.1);
    const auto si = makeSpaceInformation(w, kRadius, kStep);
    ob::State *a = si->allocState(), *b = si->allocState(), *last = si->allocState();
    setPosition(a, Eigen::Vector3d(1, 5, 5));
    setPosition(b, Eigen::Vector3d(9, 5, 5));
    std::pair<ob::State*, double> lastValid(last, 0.0);
    EXPECT_FALSE(si->getMotionValidator()->checkMotion(a, b, lastValid));
    const double x = positionOf(last).x();
    // fine sweep: the true last free x is 5 - radius = 4.7; the conservative answer is at most one step
    // (plus the inflation) before it
    EXPECT_LE(x, 4.7);
    EXPECT_GE(x, 4.7 - kStep - 0.5 * kStep - 1e-9);
    setPosition(b, Eigen::Vector3d(4.6, 5, 5));
    EXPECT_TRUE(si->checkMotion(a, b));
    si->freeState(a);
    si->freeState(b);
    si->freeState(last);
}

// A path of 5 cm motions (as the smoother's output is checked) costs one FCL query per motion: the
// interval's midpoint with the sphere grown by 2.5 cm, and s1 is not checked again. A 12 cm motion is cut
// into three intervals, three queries.
TEST(ConservativeMotionValidator, OneQueryPerIntervalAndNoneForTheStart)
{
    World w;
    w.lower = Eigen::Vector3d::Zero();
    w.upper = Eigen::Vector3d::Constant(10.0);
    w.boxes.push_back({Eigen::Vector3d(5.0, 0.0, 0.0), Eigen::Vector3d(5.1, 10.0, 10.0)});
    w.tree = voxelise(w, 0.1);
    const auto si = makeSpaceInformation(w, kRadius, kStep);
    const auto checker = std::dynamic_pointer_cast<OctoMapValidityChecker>(si->getStateValidityChecker());
    ASSERT_TRUE(checker);
    ob::State *a = si->allocState(), *b = si->allocState();
    setPosition(a, Eigen::Vector3d(2.0, 5.0, 5.0));
    setPosition(b, Eigen::Vector3d(2.0, 5.0, 5.05));
    ASSERT_TRUE(si->isValid(a));
    checker->resetCounters();
    EXPECT_TRUE(si->checkMotion(a, b));
    EXPECT_EQ(checker->collisionChecks(), 1u);
    setPosition(b, Eigen::Vector3d(2.0, 5.12, 5.0));
    checker->resetCounters();
    EXPECT_TRUE(si->checkMotion(a, b));
    EXPECT_EQ(checker->collisionChecks(), 3u);
    si->freeState(a);
    si->freeState(b);
}

TEST(ConservativeMotionValidator, BadStepIsAnError)
{
    const World w = makePaperBoxes(0, 0.4);
    const auto si = makeSpaceInformation(w, kRadius);
    const auto checker =
        std::static_pointer_cast<const OctoMapValidityChecker>(si->getStateValidityChecker());
    EXPECT_THROW(ConservativeMotionValidator(si, checker, 0.0), std::invalid_argument);
    EXPECT_THROW(ConservativeMotionValidator(si, nullptr, 0.05), std::invalid_argument);
    for (const double step : {1e-9, -1.0, std::nan(""), std::numeric_limits<double>::infinity()})
        EXPECT_THROW(ConservativeMotionValidator(si, checker, step), std::invalid_argument) << step;
    EXPECT_THROW(makeSpaceInformation(w, kRadius, 1e-9), std::invalid_argument);
    EXPECT_NO_THROW(ConservativeMotionValidator(si, checker, ompl_mav::kMinMotionStep));
}

// The interval count never overflows: a motion of any length takes at most kMaxMotionSegments checks, and
// one whose length is not finite is invalid (0 intervals).
TEST(ConservativeMotionValidator, IntervalCountIsBounded)
{
    using ompl_mav::kMaxMotionSegments;
    using ompl_mav::motionSegments;
    EXPECT_EQ(motionSegments(0.0, 0.05), 1u);
    EXPECT_EQ(motionSegments(0.1, 0.05), 2u);
    EXPECT_EQ(motionSegments(0.1000001, 0.05), 3u);
    EXPECT_EQ(motionSegments(1e6, 1e-4), kMaxMotionSegments);
    EXPECT_EQ(motionSegments(1e300, 1e-300), kMaxMotionSegments);
    EXPECT_EQ(motionSegments(std::nan(""), 0.05), 0u);
    EXPECT_EQ(motionSegments(std::numeric_limits<double>::infinity(), 0.05), 0u);
}

// A box whose sides are over kMaxWorldExtent (100 km) is an error naming the bounds; one just inside is
// accepted. (A fuzz input's box of 1e57 m made every motion a million sphere checks.)
TEST(ConservativeMotionValidator, WorldLongerThanTheMaximumExtentIsAnError)
{
    World w = makePaperBoxes(0, 0.4);
    w.lower = Eigen::Vector3d(0.0, 0.0, -1.36e57);
    EXPECT_THROW_MESSAGE(makeSpaceInformation(w, kRadius), std::invalid_argument, "sides of at most");
    w.lower = Eigen::Vector3d(0.0, 0.0, w.upper.z() - 1.01 * kMaxWorldExtent);
    EXPECT_THROW(makeSpaceInformation(w, kRadius), std::invalid_argument);
    w.lower = Eigen::Vector3d(0.0, 0.0, w.upper.z() - 0.99 * kMaxWorldExtent);
    EXPECT_NO_THROW(makeSpaceInformation(w, kRadius));
}

// An 8 km motion past a pillar at the 5 cm step would be 160,000 intervals: it takes kMaxMotionSegments
// checks, and with the longer intervals' larger spheres it still never passes within the radius of the
// pillar (the voxels cover the true cylinder, so a true distance below the radius is a collision).
TEST(ConservativeMotionValidator, MotionLongerThanTheIntervalCapStaysConservative)
{
    World w;
    w.name = "pillar";
    w.lower = Eigen::Vector3d(-5000.0, -5000.0, 0.0);
    w.upper = Eigen::Vector3d(5000.0, 5000.0, 2.0);
    w.cylinders.push_back({Eigen::Vector2d(0.0, 0.0), 0.4, 0.0, 2.0});
    w.tree = voxelise(w, 0.1);
    const auto si = makeSpaceInformation(w, kRadius, kStep);
    const auto checker = std::dynamic_pointer_cast<OctoMapValidityChecker>(si->getStateValidityChecker());
    ASSERT_TRUE(checker);
    ob::State* a = si->allocState();
    ob::State* b = si->allocState();
    for (const double y : {0.0, 0.5, 0.69, 3.0})
    {
        setPosition(a, Eigen::Vector3d(-4000.0, y, 1.0));
        setPosition(b, Eigen::Vector3d(4000.0, y, 1.0));
        checker->resetCounters();
        const bool free = si->checkMotion(a, b);
        EXPECT_EQ(free, y - 0.4 > kRadius) << "y " << y;
        EXPECT_LE(checker->collisionChecks(), kMaxMotionSegments) << "y " << y;
        if (free)
        {
            EXPECT_EQ(checker->collisionChecks(), kMaxMotionSegments);
        }
    }
    si->freeState(a);
    si->freeState(b);
}
