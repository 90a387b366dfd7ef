// HorizonTargetSearch against a brute-force evaluation of its rule over every candidate: the first tier
// (horizon point at 1, 0.8, 0.6, 0.4 of the horizon; rings of 0 to 3 m around it) with an admissible
// point gives the point of highest score (clearance capped at 1 m, minus levelWeight times the height off
// the horizon point), on maps of random balls.
#include <ompl_mav/replanning/HorizonTargetSearch.h>
#include <ompl_mav/util/Arguments.h>

#include "support/Balls.h"

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>

using namespace ompl_mav;
using ompl_mav::test::Balls;

namespace
{
const Eigen::Vector3d kLower(0.0, -6.0, 0.0), kUpper(20.0, 6.0, 4.0);
constexpr double kFree = 0.45, kRequired = 0.25;

struct Reference
{
    Eigen::Vector3d point;
    bool found;
};

/** The rule written out: nested loops over shrinks, rings and ring points. */
Reference bruteForce(const ObstacleDistance& map, const HorizonTargetSettings& s, double maxSlope,
                     const Eigen::Vector3d& start, const Eigen::Vector3d& goal)
{
    const Eigen::Vector3d d = (goal - start).normalized();
    Eigen::Vector3d u = d.cross(Eigen::Vector3d::UnitZ());
    if (u.norm() < 1e-6)
        u = Eigen::Vector3d::UnitX();
    u.normalize();
    const Eigen::Vector3d w = d.cross(u).normalized();
    for (double shrink : {1.0, 0.8, 0.6, 0.4})
    {
        const Eigen::Vector3d centre = start + shrink * s.horizon * d;
        for (double ring : {0.0, 0.4, 0.8, 1.2, 1.6, 2.0, 2.5, 3.0})
        {
            const int count = ring == 0.0 ? 1 : 16;
            double best = -std::numeric_limits<double>::infinity();
            Eigen::Vector3d arg = centre;
            for (int k = 0; k < count; ++k)
            {
                const double a = 2.0 * kPi * k / count;
                const Eigen::Vector3d p = centre + ring * (std::cos(a) * u + std::sin(a) * w);
                const bool inside = (p.array() >= kLower.array() + kFree).all() &&
                                    (p.array() <= kUpper.array() - kFree).all();
                const bool gentle =
                    maxSlope <= 0.0 || std::abs(p.z() - start.z()) <= maxSlope * (p - start).head<2>().norm();
                const double clearance = map.distance(p) - kFree;
                if (!inside || !gentle || !(clearance > kRequired))
                    continue;
                const double score = std::min(clearance, 1.0) - s.levelWeight * std::abs(p.z() - centre.z());
                if (score > best)
                {
                    best = score;
                    arg = p;
                }
            }
            if (std::isfinite(best))
                return {arg, true};
        }
    }
    return {start + s.horizon * d, false};
}

std::shared_ptr<Balls> randomBalls(std::mt19937& gen, int n)
{
    std::uniform_real_distribution<double> x(2.0, 18.0), y(-5.0, 5.0), z(0.0, 4.0), r(0.2, 1.5);
    std::vector<Balls::Ball> balls;
    for (int i = 0; i < n; ++i)
        balls.push_back({Eigen::Vector3d(x(gen), y(gen), z(gen)), r(gen)});
    return std::make_shared<Balls>(std::move(balls));
}
} // namespace

TEST(HorizonTargetSearch, TheGoalWithinTheHorizonIsTheTarget)
{
    const HorizonTargetSearch search({}, kLower, kUpper, kFree, kRequired, 0.0, std::make_shared<Balls>());
    const auto t = search.find({1.0, 0.0, 1.0}, {6.5, 1.0, 1.5});
    EXPECT_TRUE(t.isGoal);
    EXPECT_TRUE(t.found);
    EXPECT_EQ(t.point, Eigen::Vector3d(6.5, 1.0, 1.5));
}

TEST(HorizonTargetSearch, InFreeSpaceTheTargetIsTheHorizonPoint)
{
    const HorizonTargetSearch search({}, kLower, kUpper, kFree, kRequired, 0.0, std::make_shared<Balls>());
    const auto t = search.find({1.0, 0.0, 1.0}, {19.0, 0.0, 1.0});
    EXPECT_FALSE(t.isGoal);
    EXPECT_TRUE(t.found);
    EXPECT_NEAR((t.point - Eigen::Vector3d(7.0, 0.0, 1.0)).norm(), 0.0, 1e-12);
}

TEST(HorizonTargetSearch, AgreesWithTheBruteForceRuleOnRandomMaps)
{
    std::mt19937 gen(3);
    std::uniform_real_distribution<double> y(-4.0, 4.0), z(0.6, 3.4);
    int onRings = 0, shrunk = 0, notFound = 0;
    for (int trial = 0; trial < 300; ++trial)
    {
        const auto map = randomBalls(gen, 5 + trial % 40);
        HorizonTargetSettings s;
        s.levelWeight = trial % 3 == 0 ? 0.0 : 1.0;
        const double maxSlope = trial % 2 == 0 ? std::tan(0.8 * 0.5 * 58.0 * kPi / 180.0) : 0.0;
        const HorizonTargetSearch search(s, kLower, kUpper, kFree, kRequired, maxSlope, map);
        const Eigen::Vector3d start(1.0, y(gen), z(gen)), goal(19.0, y(gen), z(gen));
        const Reference ref = bruteForce(*map, s, maxSlope, start, goal);
        const auto t = search.find(start, goal);
        ASSERT_EQ(t.found, ref.found) << "trial " << trial;
        ASSERT_NEAR((t.point - ref.point).norm(), 0.0, 1e-12) << "trial " << trial;
        // The same through the public candidates and their scores: the best of the first admissible tier.
        const auto all = search.candidates(start, (goal - start).normalized());
        ASSERT_EQ(all.size(), 4u * (1 + 7 * 16));
        int tier = -1;
        double best = -std::numeric_limits<double>::infinity();
        Eigen::Vector3d arg = Eigen::Vector3d::Zero();
        for (const auto& c : all)
        {
            if (tier >= 0 && c.tier != tier)
                break;
            const double score = search.score(start, c);
            if (std::isfinite(score) && score > best)
            {
                tier = c.tier;
                best = score;
                arg = c.point;
            }
        }
        if (ref.found)
        {
            ASSERT_NEAR((arg - ref.point).norm(), 0.0, 1e-12) << "trial " << trial;
            onRings += tier % 8 != 0 ? 1 : 0;
            shrunk += tier >= 8 ? 1 : 0;
        }
        else
            ++notFound;
    }
    // The maps exercise the rings and the shrinking horizon.
    EXPECT_GT(onRings, 30);
    EXPECT_GT(shrunk, 0);
    RecordProperty("not_found", notFound);
}

TEST(HorizonTargetSearch, ABlockedDiscShrinksTheHorizon)
{
    // Balls filling the plane x = 7 (the horizon point's disc); at x = 5.8 (0.8 of the horizon) the
    // clearance is 0.3 m > 0.25 m.
    std::vector<Balls::Ball> wall;
    for (double y = -6.0; y <= 6.0; y += 0.4)
        for (double z = 0.0; z <= 4.0; z += 0.4)
            wall.push_back({Eigen::Vector3d(7.0, y, z), 0.45});
    const HorizonTargetSearch search({}, kLower, kUpper, kFree, kRequired, 0.0,
                                     std::make_shared<Balls>(std::move(wall)));
    const auto t = search.find({1.0, 0.0, 1.0}, {19.0, 0.0, 1.0});
    EXPECT_TRUE(t.found);
    EXPECT_NEAR((t.point - Eigen::Vector3d(5.8, 0.0, 1.0)).norm(), 0.0, 1e-12);
}

TEST(HorizonTargetSearch, AWallAcrossTheWayGivesNoTargetAndTheHorizonPoint)
{
    // Balls filling the whole cross-section at every shrink of the horizon.
    std::vector<Balls::Ball> wall;
    for (double x = 2.0; x <= 8.0; x += 0.5)
        for (double y = -6.0; y <= 6.0; y += 1.0)
            for (double z = 0.0; z <= 4.0; z += 1.0)
                wall.push_back({Eigen::Vector3d(x, y, z), 0.9});
    const HorizonTargetSearch search({}, kLower, kUpper, kFree, kRequired, 0.0,
                                     std::make_shared<Balls>(std::move(wall)));
    const auto t = search.find({1.0, 0.0, 1.0}, {19.0, 0.0, 1.0});
    EXPECT_FALSE(t.found);
    EXPECT_NEAR((t.point - Eigen::Vector3d(7.0, 0.0, 1.0)).norm(), 0.0, 1e-12);
}

TEST(HorizonTargetSearch, BadSettingsAreRefusedByName)
{
    HorizonTargetSettings s;
    s.horizon = 0.0;
    try
    {
        HorizonTargetSearch search(s, kLower, kUpper, kFree, kRequired, 0.0, std::make_shared<Balls>());
        FAIL();
    }
    catch (const std::invalid_argument& e)
    {
        EXPECT_NE(std::string(e.what()).find("horizon"), std::string::npos) << e.what();
    }
    EXPECT_THROW(HorizonTargetSearch({}, kLower, kUpper, kFree, kRequired, 0.0, nullptr),
                 std::invalid_argument);
}
