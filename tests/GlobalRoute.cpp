// GlobalRoute: the coarse route the Replanner's horizon targets follow, on small worlds of boxes voxelised at
// 0.1 m. Checked against the true boxes (every point of the route, densely, keeps the relaxed radius),
// against the geometry's own shortest way round (a lower bound from the corners it must pass), and when the
// map changes (a door closed).
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/replanning/GlobalRoute.h>

#include "support/DeadEnd.h"
#include "support/Throws.h"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

using ompl_mav::Box;
using ompl_mav::GlobalRoute;
using ompl_mav::GlobalRouteSettings;
using ompl_mav::World;

namespace
{
constexpr double kRadius = 0.3;
constexpr double kResolution = 0.3;

Box box(double x0, double y0, double x1, double y1, double z1 = 3.0)
{
    return Box{Eigen::Vector3d(x0, y0, 0.0), Eigen::Vector3d(x1, y1, z1)};
}

World deadEnd()
{
    return ompl_mav::test::deadEndShapes();
}

double polylineLength(const std::vector<Eigen::Vector3d>& p)
{
    double l = 0.0;
    for (std::size_t i = 1; i < p.size(); ++i)
        l += (p[i] - p[i - 1]).norm();
    return l;
}

/** The least true clearance (distance to the boxes) along the route, every 2 cm. */
double leastClearance(const World& w, const std::vector<Eigen::Vector3d>& route)
{
    double least = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < route.size(); ++i)
    {
        const int n = std::max(1, static_cast<int>(std::ceil((route[i] - route[i - 1]).norm() / 0.02)));
        for (int k = 0; k <= n; ++k)
            least = std::min(least,
                             w.distanceToObstacles(route[i - 1] + (route[i] - route[i - 1]) * (1.0 * k / n)));
    }
    return least;
}

/** x where the route first crosses the height of a slab's middle, 3.05 m (NaN if it does not). */
double slabCrossingX(const std::vector<Eigen::Vector3d>& r)
{
    for (std::size_t i = 1; i < r.size(); ++i)
        if ((r[i - 1].z() - 3.05) * (r[i].z() - 3.05) <= 0.0 && r[i].z() != r[i - 1].z())
        {
            const double t = (3.05 - r[i - 1].z()) / (r[i].z() - r[i - 1].z());
            return r[i - 1].x() + t * (r[i].x() - r[i - 1].x());
        }
    return std::numeric_limits<double>::quiet_NaN();
}

/** Whether the route passes within `r` of p (horizontally). */
bool passesNear(const std::vector<Eigen::Vector3d>& route, const Eigen::Vector2d& p, double r)
{
    for (std::size_t i = 1; i < route.size(); ++i)
    {
        const Eigen::Vector2d a = route[i - 1].head<2>(), b = route[i].head<2>();
        const double t = std::clamp((p - a).dot(b - a) / std::max(1e-12, (b - a).squaredNorm()), 0.0, 1.0);
        if ((a + t * (b - a) - p).norm() < r)
            return true;
    }
    return false;
}
} // namespace

TEST(GlobalRoute, GoesRoundADeadEnd)
{
    World w = deadEnd();
    w.tree = ompl_mav::voxelise(w, 0.1);
    GlobalRoute route(GlobalRouteSettings{}, w.lower, w.upper, kRadius);
    ASSERT_TRUE(route.update(*w.tree, w.start, w.goal));
    const auto& r = route.route();
    ASSERT_GE(r.size(), 3u);
    EXPECT_EQ(r.front(), w.start);
    EXPECT_EQ(r.back(), w.goal);
    EXPECT_NEAR(route.length(), polylineLength(r), 1e-9);
    // Through the door, never through a wall: every point keeps the relaxed radius from the true boxes
    // (less the voxels' rounding, half a voxel diagonal), start and goal joins aside.
    EXPECT_TRUE(passesNear(r, Eigen::Vector2d(3.5, 6.1), 0.5));
    EXPECT_GT(leastClearance(w, r), kRadius - 0.5 * kResolution - 0.09);
    // The shortest way round passes the door and the wall's north-east corner (12.2, 6.2): at least the
    // lengths start -> door -> corner -> goal; the weighted search stays within 1.5 times that.
    const double lower = (Eigen::Vector2d(3.5, 6.1) - w.start.head<2>()).norm() +
                         (Eigen::Vector2d(12.2, 6.2) - Eigen::Vector2d(3.5, 6.1)).norm() +
                         (w.goal.head<2>() - Eigen::Vector2d(12.2, 6.2)).norm();
    EXPECT_GE(route.length(), lower - 0.5);
    EXPECT_LE(route.length(), 1.5 * lower);
    // Along the route: its start, a point on it, its end beyond the length.
    EXPECT_EQ(route.pointAlong(0.0), w.start);
    EXPECT_EQ(route.pointAlong(route.length() + 5.0), w.goal);
    EXPECT_TRUE(passesNear(r, route.pointAlong(0.5 * route.length()).head<2>(), 1e-6));
}

TEST(GlobalRoute, FollowsTheMapWhenADoorCloses)
{
    World w = deadEnd();
    w.boxes.push_back(box(0, 8, 16, 8.2)); // the hall's north side: the door is the only way out
    w.tree = ompl_mav::voxelise(w, 0.1);
    GlobalRoute route(GlobalRouteSettings{}, w.lower, w.upper, kRadius);
    ASSERT_TRUE(route.update(*w.tree, w.start, w.goal));
    EXPECT_TRUE(passesNear(route.route(), Eigen::Vector2d(3.5, 6.1), 0.5));
    // The door closes: no way remains in the known map (the outer walls, the bounds, close the rest).
    w.boxes.push_back(box(3, 6, 4, 6.2));
    w.tree = ompl_mav::voxelise(w, 0.1);
    EXPECT_FALSE(route.update(*w.tree, w.start, w.goal));
    EXPECT_TRUE(route.route().empty());
    EXPECT_TRUE(std::isinf(route.length()));
    EXPECT_THROW(route.pointAlong(1.0), std::logic_error);
    // A new door further east (x in [8, 9]), the first one still closed: the route takes it.
    w.boxes[2] = box(4, 6, 8, 6.2);
    w.boxes.push_back(box(9, 6, 12.2, 6.2));
    w.tree = ompl_mav::voxelise(w, 0.1);
    ASSERT_TRUE(route.update(*w.tree, w.start, w.goal));
    EXPECT_TRUE(passesNear(route.route(), Eigen::Vector2d(8.5, 6.1), 0.5));
    EXPECT_FALSE(passesNear(route.route(), Eigen::Vector2d(3.5, 6.1), 0.3));
    EXPECT_GT(leastClearance(w, route.route()), kRadius - 0.5 * kResolution - 0.09);
    // That door avoided (as the Replanner does when no plan gets through it): no way is left; forgotten,
    // the door is taken again.
    route.avoid(Eigen::Vector3d(8.5, 6.1, 1.5), 2.0); // the whole opening, floor to top
    EXPECT_FALSE(route.update(*w.tree, w.start, w.goal));
    route.clearAvoided();
    EXPECT_TRUE(route.update(*w.tree, w.start, w.goal));
    EXPECT_THROW(route.avoid(Eigen::Vector3d(NAN, 0, 0), 1.0), std::invalid_argument);
    EXPECT_THROW(route.avoid(Eigen::Vector3d::Zero(), 0.0), std::invalid_argument);
}

TEST(GlobalRoute, UnknownSpaceIsFree)
{
    // An empty map: the straight line (start, goal and no turn between).
    World w = deadEnd();
    w.boxes.clear();
    w.tree = ompl_mav::voxelise(w, 0.1);
    GlobalRoute route(GlobalRouteSettings{}, w.lower, w.upper, kRadius);
    ASSERT_TRUE(route.update(*w.tree, w.start, w.goal));
    EXPECT_NEAR(route.length(), (w.goal - w.start).norm(), 0.5);
}

TEST(GlobalRoute, BadSettingsAreRefusedNamingThem)
{
    GlobalRouteSettings s;
    s.resolution = 0.0;
    EXPECT_THROW(GlobalRoute(s, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), kRadius),
                 std::invalid_argument);
    EXPECT_THROW(
        GlobalRoute(GlobalRouteSettings{}, Eigen::Vector3d::Ones(), Eigen::Vector3d::Zero(), kRadius),
        std::invalid_argument);
    EXPECT_THROW(GlobalRoute(GlobalRouteSettings{}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), -1.0),
                 std::invalid_argument);
    for (const double weight : {0.5, double(NAN), double(INFINITY)})
        for (double GlobalRouteSettings::*field :
             {&GlobalRouteSettings::climbWeight, &GlobalRouteSettings::unknownWeight,
              &GlobalRouteSettings::unknownClimbWeight})
        {
            s = GlobalRouteSettings{};
            s.*field = weight;
            EXPECT_THROW(GlobalRoute(s, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), kRadius),
                         std::invalid_argument)
                << weight;
        }
    for (const auto& [field, value] : {std::pair{&GlobalRouteSettings::hysteresis, -0.1},
                                       std::pair{&GlobalRouteSettings::hysteresis, double(INFINITY)},
                                       std::pair{&GlobalRouteSettings::keepWidth, 0.0},
                                       std::pair{&GlobalRouteSettings::keepWidth, double(NAN)}})
    {
        s = GlobalRouteSettings{};
        s.*field = value;
        EXPECT_THROW_MESSAGE(GlobalRoute(s, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), kRadius),
                             std::invalid_argument,
                             field == &GlobalRouteSettings::hysteresis ? "hysteresis" : "keepWidth");
    }
}

// A partition 2.2 m high under a ceiling the camera has not seen (unknown, so free): over its top is the
// shorter way (about 4.8 m), through its door 2.5 m to the side the level one (about 6.4 m). With vertical
// moves at their length the route slips over the wall; at the default climb weights it keeps its height.
TEST(GlobalRoute, ClimbWeightKeepsTheRouteLevelThroughADoor)
{
    World w;
    w.name = "partition";
    w.lower = Eigen::Vector3d(0, 0, 0);
    w.upper = Eigen::Vector3d(10, 8, 3);
    w.start = Eigen::Vector3d(3, 2, 1.2);
    w.goal = Eigen::Vector3d(7, 2, 1.2);
    w.boxes.push_back(Box{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 8, 0.2)}); // the floor
    w.boxes.push_back(box(5, 0, 5.2, 4, 2.2));
    w.boxes.push_back(box(5, 5, 5.2, 8, 2.2));
    w.boxes.push_back(Box{Eigen::Vector3d(5, 4, 2.0), Eigen::Vector3d(5.2, 5, 2.2)}); // the door's lintel
    w.tree = ompl_mav::voxelise(w, 0.1);
    const auto highest = [](const std::vector<Eigen::Vector3d>& r)
    {
        double z = -std::numeric_limits<double>::infinity();
        for (const Eigen::Vector3d& p : r)
            z = std::max(z, p.z());
        return z;
    };
    GlobalRouteSettings level;
    level.climbWeight = 1.0;
    level.unknownClimbWeight = 1.0;
    GlobalRoute over(level, w.lower, w.upper, kRadius);
    ASSERT_TRUE(over.update(*w.tree, w.start, w.goal));
    ASSERT_GT(highest(over.route()), 2.2) << "the premise: at weight 1 the route goes over the wall";

    GlobalRoute route(GlobalRouteSettings{}, w.lower, w.upper, kRadius);
    ASSERT_TRUE(route.update(*w.tree, w.start, w.goal));
    EXPECT_LT(highest(route.route()), 2.0);
    bool throughDoor = false;
    for (const Eigen::Vector3d& p : route.route())
        throughDoor = throughDoor || (p.y() > 3.9 && p.y() < 5.1);
    EXPECT_TRUE(throughDoor);
    EXPECT_LT(route.length(), 8.0);
}

// A room whose air the camera has seen (free voxels up to 2.5 m) under a ceiling slab (2.9-3.2 m) seen
// everywhere but a 1.2 m patch straight above the start, as a level camera leaves it; above the slab,
// unknown. The goal is 3 m above the start. Allowed to, the route climbs straight up through the patch;
// by default no move of it goes straight up or down into unknown space (where no plan flies), and it
// still climbs through the patch, moving across as it does.
TEST(GlobalRoute, NoStraightClimbIntoUnknownSpace)
{
    octomap::OcTree tree(0.1);
    const auto inPatch = [](double x, double y)
    { return std::abs(x - 3.0) < 0.6 && std::abs(y - 3.0) < 0.6; };
    for (double x = 0.05; x < 6.0; x += 0.1)
        for (double y = 0.05; y < 6.0; y += 0.1)
        {
            for (double z = 0.25; z < 2.5; z += 0.1)
                tree.updateNode(octomap::point3d(x, y, z), false);
            if (!inPatch(x, y))
                for (double z = 2.95; z < 3.2; z += 0.1)
                    tree.updateNode(octomap::point3d(x, y, z), true);
        }
    const Eigen::Vector3d lower(0, 0, 0), upper(6, 6, 6), start(3, 3, 1.2), goal(3, 3, 4.2);
    // Whether a segment of the route goes straight up or down through a point no leaf of the tree covers.
    const auto straightIntoUnknown = [&tree](const std::vector<Eigen::Vector3d>& r)
    {
        for (std::size_t i = 1; i < r.size(); ++i)
        {
            if ((r[i] - r[i - 1]).head<2>().norm() > 1e-9)
                continue;
            for (double t = 0.0; t <= 1.0; t += 0.01)
            {
                const Eigen::Vector3d p = r[i - 1] + t * (r[i] - r[i - 1]);
                if (!tree.search(p.x(), p.y(), p.z()))
                    return true;
            }
        }
        return false;
    };
    GlobalRouteSettings straight;
    straight.verticalIntoUnknown = true;
    GlobalRoute up(straight, lower, upper, kRadius);
    ASSERT_TRUE(up.update(tree, start, goal));
    ASSERT_TRUE(straightIntoUnknown(up.route())) << "the premise: allowed to, the route climbs straight up";

    GlobalRoute route(GlobalRouteSettings{}, lower, upper, kRadius);
    ASSERT_TRUE(route.update(tree, start, goal));
    EXPECT_FALSE(straightIntoUnknown(route.route()));
    // Through the patch: the route crosses the slab's height within it.
    bool throughPatch = false;
    const std::vector<Eigen::Vector3d> dense = [&]
    {
        std::vector<Eigen::Vector3d> d;
        for (std::size_t i = 1; i < route.route().size(); ++i)
            for (double t = 0.0; t <= 1.0; t += 0.01)
                d.push_back(route.route()[i - 1] + t * (route.route()[i] - route.route()[i - 1]));
        return d;
    }();
    for (const Eigen::Vector3d& p : dense)
        throughPatch = throughPatch || (std::abs(p.z() - 3.05) < 0.1 && inPatch(p.x(), p.y()));
    EXPECT_TRUE(throughPatch);
    EXPECT_LT(route.length(), 6.0);
}

// Two storeys: the lower one's air seen free (x in [0, 12], z up to 2.9), its ceiling slab (2.9-3.2 m)
// seen over x in [2.2, 5] and unseen beyond, where the vehicle is (x = 6: the patch a level camera leaves
// above it); a shaft at x in [0.2, 2.2] seen free up to 6 m; the upper storey unknown. The goal is on the
// upper storey at x = 11. Climbing through the unseen slab at the start is the shorter way (about 30 m
// at the other weights); at the default unknownClimbWeight the route goes back to the shaft (about 33 m),
// where the camera has seen the space free.
TEST(GlobalRoute, ClimbsWhereTheMapHasSeenTheSpaceFree)
{
    octomap::OcTree tree(0.1);
    for (double x = 0.05; x < 12.0; x += 0.1)
        for (double y = 0.05; y < 4.0; y += 0.1)
        {
            const bool shaft = x > 0.2 && x < 2.2;
            for (double z = 0.25; z < (shaft ? 6.0 : 2.9); z += 0.1)
                tree.updateNode(octomap::point3d(x, y, z), false);
            if (!shaft && x < 5.0)
                for (double z = 2.95; z < 3.2; z += 0.1)
                    tree.updateNode(octomap::point3d(x, y, z), true);
        }
    const Eigen::Vector3d lower(0, 0, 0), upper(12, 4, 6), start(6, 2, 1.2), goal(11, 2, 4.2);
    GlobalRouteSettings unseen;
    unseen.unknownClimbWeight = 1.0;
    GlobalRoute through(unseen, lower, upper, kRadius);
    ASSERT_TRUE(through.update(tree, start, goal));
    ASSERT_GT(slabCrossingX(through.route()), 5.0) << "the premise: at weight 1 the route climbs where it is";

    GlobalRoute route(GlobalRouteSettings{}, lower, upper, kRadius);
    ASSERT_TRUE(route.update(tree, start, goal));
    const double x = slabCrossingX(route.route());
    EXPECT_GT(x, 0.2);
    EXPECT_LT(x, 2.2);
    EXPECT_LT(route.length(), 1.3 * (4.8 + 3.0 + 9.8));
}

// The room of NoStraightClimbIntoUnknownSpace, 12 m long, with two unseen patches in its ceiling: one
// straight above the start (x = 3), one 5 m away (x in [7.4, 8.6]). Without a camera slope the route
// climbs through the first; with the camera's (tan 29 deg) that patch lies in the blind cone above the
// start, which the level camera cannot reveal, and the route takes the second, which the vehicle sees as
// it goes. With the second patch seen closed too, the first is the only way and the route takes it.
TEST(GlobalRoute, TheBlindConeAboveTheStartIsTakenOnlyWhenThereIsNoOtherWay)
{
    const auto room = [](bool secondOpen)
    {
        auto tree = std::make_unique<octomap::OcTree>(0.1);
        for (double x = 0.05; x < 12.0; x += 0.1)
            for (double y = 0.05; y < 6.0; y += 0.1)
            {
                for (double z = 0.25; z < 2.5; z += 0.1)
                    tree->updateNode(octomap::point3d(x, y, z), false);
                const bool patch = std::abs(y - 3.0) < 0.6 &&
                                   (std::abs(x - 3.0) < 0.6 || (secondOpen && std::abs(x - 8.0) < 0.6));
                if (!patch)
                    for (double z = 2.95; z < 3.2; z += 0.1)
                        tree->updateNode(octomap::point3d(x, y, z), true);
            }
        return tree;
    };
    const Eigen::Vector3d lower(0, 0, 0), upper(12, 6, 6), start(3, 3, 1.2), goal(3, 3, 4.2);
    const auto open = room(true);
    GlobalRoute plain(GlobalRouteSettings{}, lower, upper, kRadius);
    ASSERT_TRUE(plain.update(*open, start, goal));
    EXPECT_LT(std::abs(slabCrossingX(plain.route()) - 3.0), 0.6) << "the premise: it climbs straight up";

    GlobalRoute seeing(GlobalRouteSettings{}, lower, upper, kRadius);
    seeing.setCameraSlope(std::tan(0.5 * 58.0 * M_PI / 180.0));
    ASSERT_TRUE(seeing.update(*open, start, goal));
    EXPECT_LT(std::abs(slabCrossingX(seeing.route()) - 8.0), 0.6);

    const auto closed = room(false);
    ASSERT_TRUE(seeing.update(*closed, start, goal));
    EXPECT_LT(std::abs(slabCrossingX(seeing.route()) - 3.0), 0.6);
    EXPECT_THROW(seeing.setCameraSlope(-1.0), std::invalid_argument);
}

// Hysteresis: a search prefers the last route to the same goal (its moves within keepWidth cost 1 / 1.15
// as much), so the route does not flip to the other way round a pillar when a box makes its own way a
// little longer than that one; a way far longer, or none, is given up. Checked against the same searches
// without hysteresis, which flip.
TEST(GlobalRoute, KeepsItsWayRoundAPillarUnlessTheOtherIsMuchShorter)
{
    World w;
    w.lower = Eigen::Vector3d(0, -6, 0);
    w.upper = Eigen::Vector3d(20, 10, 3);
    w.start = Eigen::Vector3d(1, 5, 1);
    w.goal = Eigen::Vector3d(19, 5, 1);
    w.boxes.push_back(box(9, 3.9, 11, 6.3)); // the south way round is a little shorter
    // the y where the route crosses x = 10
    const auto yAtPillar = [](const GlobalRoute& r)
    {
        const std::vector<Eigen::Vector3d>& p = r.route();
        for (std::size_t i = 1; i < p.size(); ++i)
            if ((p[i - 1].x() - 10.0) * (p[i].x() - 10.0) <= 0.0 && p[i].x() != p[i - 1].x())
                return p[i - 1].y() +
                       (10.0 - p[i - 1].x()) / (p[i].x() - p[i - 1].x()) * (p[i].y() - p[i - 1].y());
        return std::numeric_limits<double>::quiet_NaN();
    };
    struct Flown
    {
        double before, after, length;
    };
    // the route from the start; then, the vehicle 2 m along it, from there on a map with `more`
    const auto fly = [&](double hysteresis, const std::vector<Box>& more)
    {
        GlobalRouteSettings s;
        s.hysteresis = hysteresis;
        GlobalRoute route(s, w.lower, w.upper, kRadius);
        World now = w;
        now.tree = ompl_mav::voxelise(now, 0.1);
        EXPECT_TRUE(route.update(*now.tree, w.start, w.goal));
        const double before = yAtPillar(route);
        const Eigen::Vector3d from = route.pointAlong(2.0);
        now.boxes.insert(now.boxes.end(), more.begin(), more.end());
        now.tree = ompl_mav::voxelise(now, 0.1);
        EXPECT_TRUE(route.update(*now.tree, from, w.goal));
        EXPECT_GT(leastClearance(now, route.route()), kRadius - 0.5 * kResolution - 0.09);
        return Flown{before, yAtPillar(route), route.length()};
    };
    // A box across the south way, just past the pillar: round it, that way is a little longer.
    const std::vector<Box> detour = {box(12.5, 2.2, 13.0, 5.0)};
    const Flown plain = fly(0.0, detour);
    ASSERT_LT(plain.before, 5.0);
    EXPECT_GT(plain.after, 5.0) << "without hysteresis the new search takes the north way";
    const Flown kept = fly(GlobalRouteSettings{}.hysteresis, detour);
    EXPECT_LT(kept.before, 5.0);
    EXPECT_LT(kept.after, 5.0) << "with it the route keeps the south way, round the box";
    EXPECT_GT(kept.length, plain.length);
    EXPECT_LT(kept.length, 1.15 * plain.length);
    // The pillar grown south to y = -2: the south way is over 15 % longer, the north way is taken.
    const Flown longer = fly(GlobalRouteSettings{}.hysteresis, {box(9, -2, 11, 3.9)});
    EXPECT_GT(longer.after, 5.0);
    // The south way closed: the north way.
    const Flown closed = fly(GlobalRouteSettings{}.hysteresis, {box(9, -6, 11, 3.9)});
    EXPECT_GT(closed.after, 5.0);
}
