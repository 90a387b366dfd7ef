#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/replanning/FlightSimulation.h>

#include "support/BusyThreads.h"
#include "support/DeadEnd.h"
#include "support/SmallForest.h"

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

using namespace ompl_mav;

namespace
{
/** A 12 x 6 x 3 m world with three pillars between start (1, 0, 1) and goal (11, 0, 1). */
World smallForest()
{
    World w = test::smallForestShapes();
    w.tree = voxelise(w, 0.1);
    return w;
}

FlightSettings settingsFor(const World& w)
{
    FlightSettings s;
    s.start = w.start;
    s.goal = w.goal;
    s.maxFlightTime = 60.0;
    s.camera.width = 106;
    s.camera.height = 60;
    s.mapper.resolution = 0.2;
    s.mapper.maxRange = s.camera.maxRange;
    s.mapper.discretize = true;
    s.replanner.trajectory.vMax = 1.5;
    s.replanner.trajectory.aMax = 2.0;
    return s;
}

std::size_t count(const std::string& text, const std::string& what)
{
    std::size_t n = 0;
    for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1))
        ++n;
    return n;
}

/** Brute force: the distance (m) from `p` to the nearest segment of any of the planned trajectories'
 *  10 Hz polylines. */
double offPlan(const std::vector<std::vector<Eigen::Vector3d>>& planned, const Eigen::Vector3d& p)
{
    double best = std::numeric_limits<double>::infinity();
    for (const auto& curve : planned)
        for (std::size_t i = 1; i < curve.size(); ++i)
        {
            const Eigen::Vector3d e = curve[i] - curve[i - 1];
            const double t = e.squaredNorm() > 0.0
                                 ? std::clamp((p - curve[i - 1]).dot(e) / e.squaredNorm(), 0.0, 1.0)
                                 : 0.0;
            best = std::min(best, (curve[i - 1] + t * e - p).norm());
        }
    return best;
}

class FlightSimulationTest : public ::testing::Test
{
protected:
    void SetUp() override
    {
        ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
        ompl::RNG::setSeed(3);
    }
};
} // namespace

TEST_F(FlightSimulationTest, ShortFlightReachesTheGoalWithoutCollision)
{
    const World w = smallForest();
    FlightSimulation sim(w, settingsFor(w));
    const FlightResult r = sim.run();
    ASSERT_TRUE(r.reached) << r.failure;
    EXPECT_EQ(r.collisions, 0u);
    EXPECT_GT(r.minClearance, 0.0);
    // Brute force over the recorded samples against the true shapes.
    double minClearance = 1e9;
    for (const FlightSample& s : r.samples)
    {
        double d = 1e9;
        for (const Cylinder& c : w.cylinders)
            d = std::min(d, c.distance(s.position));
        EXPECT_NEAR(s.clearance, d - 0.3, 1e-9);
        minClearance = std::min(minClearance, d - 0.3);
        double dd = 1e9;
        for (const Cylinder& c : w.cylinders)
            dd = std::min(dd, c.distance(s.desired));
        EXPECT_NEAR(s.desiredClearance, dd - 0.3, 1e-9);
        // The map holds only what the camera saw: never more obstacle than the truth's voxel cover, so
        // its distance is at least the true one less a voxel diagonal (0.2 m voxels).
        if (std::isfinite(s.mapClearance))
        {
            EXPECT_GT(s.mapClearance, s.clearance - 0.35);
        }
    }
    EXPECT_GE(minClearance, r.minClearance - 1e-12);
    EXPECT_EQ(r.closest.clearance, r.minClearance);
    EXPECT_NEAR(r.closest.clearance, w.distanceToObstacles(r.closest.position) - 0.3, 1e-9);
    EXPECT_LT((r.samples.back().position - w.goal).norm(), 0.3 + 0.05);
    // Physics: the path is at least the straight line, and the PD regulator caps the horizontal speed at
    // 2 m/s, so the 10 m take at least 5 s.
    EXPECT_GE(r.pathLength, (w.goal - w.start).norm() - 0.3);
    EXPECT_GE(r.flightTime, 5.0);
    EXPECT_GE(r.plans, 1u);
    EXPECT_EQ(r.replans, r.plans - 1);
    EXPECT_FALSE(r.cycles.empty());
    EXPECT_EQ(r.transitions.front().from, ReplannerState::Wait);
    EXPECT_EQ(r.transitions.back().to, ReplannerState::Wait);
    EXPECT_NE(r.transitions.back().reason.find("goal reached"), std::string::npos);
    // Braking for what the camera revealed, against the 20 Hz samples (speed falling faster than
    // 0.5 m/s^2 farther from the goal than the stopping distance + 1 m), to within a few samples.
    double braking = 0.0;
    for (std::size_t k = 1; k < r.samples.size(); ++k)
    {
        const FlightSample &a = r.samples[k - 1], &b = r.samples[k];
        const double v = b.velocity.norm(), dt = b.time - a.time;
        if (dt > 0.0 && v - a.velocity.norm() < -0.5 * dt && (b.position - w.goal).norm() > v * v / 4.0 + 1.0)
            braking += dt;
    }
    EXPECT_NEAR(r.brakingTime, braking, 0.3);
    // Sensors at their rates: depth 6 Hz over the flight.
    EXPECT_NEAR(static_cast<double>(r.scans), 6.0 * r.flightTime, 2.0);
}

// Trajectories at 3 m/s: the regulator's speed bounds grow with the limits (vMax + timeConstant * aMax =
// 3.6 m/s), so the vehicle flies the trajectory's speed; with the authors' 2 m/s bound it lags behind it.
TEST_F(FlightSimulationTest, AtThreeMetresPerSecondTheVehicleFliesTheTrajectorysSpeed)
{
    World w;
    w.name = "open field";
    w.lower = Eigen::Vector3d(0, -4, 0);
    w.upper = Eigen::Vector3d(30, 4, 3);
    w.start = Eigen::Vector3d(1, 0, 1);
    w.goal = Eigen::Vector3d(29, 0, 1);
    w.tree = voxelise(w, 0.1);
    FlightSettings s = settingsFor(w);
    s.replanner.trajectory.vMax = 3.0;
    s.replanner.trajectory.aMax = 3.0;
    const FlightResult fast = FlightSimulation(w, s).run();
    ASSERT_TRUE(fast.reached) << fast.failure;
    EXPECT_GT(fast.peakSpeed, 2.7);
    EXPECT_LT(fast.peakSpeed, 3.0 * 1.05);
    // Brute force over the 20 Hz samples: the peak is at least theirs, and the average speed is the
    // path over the time.
    double sampledPeak = 0.0;
    for (const FlightSample& f : fast.samples)
        sampledPeak = std::max(sampledPeak, f.velocity.norm());
    EXPECT_GE(fast.peakSpeed, sampledPeak - 1e-12);
    EXPECT_LT(fast.peakSpeed, sampledPeak + 0.05);
    const std::string json = flightSummaryJson(fast);
    std::ostringstream average;
    average << "\"average_speed\": " << fast.pathLength / fast.flightTime;
    EXPECT_NE(json.find(average.str().substr(0, 22)), std::string::npos) << json;
    EXPECT_NE(json.find("\"peak_speed\": "), std::string::npos);
    EXPECT_NE(json.find("\"hold_time\": "), std::string::npos);
    // Nothing to brake for in an open field: the desired state held position only before the first plan,
    // and the vehicle slowed down only to stop at the goal.
    EXPECT_LT(fast.holdTime, 0.1);
    EXPECT_LT(fast.brakingTime, 0.05);
    EXPECT_NE(json.find("\"braking_time\": "), std::string::npos);

    s.scaleRegulatorLimits = false;
    const FlightResult capped = FlightSimulation(w, s).run();
    ASSERT_TRUE(capped.reached) << capped.failure;
    EXPECT_LT(capped.peakSpeed, 2.05); // the horizontal bound, and a little vertical speed
    EXPECT_GT(capped.flightTime, fast.flightTime + 1.0);
}

// The Deterministic clock: iteration budgets and a modelled latency, so the same seed flies the same
// flight bit for bit, here once on an idle machine and once beside two threads that spin.
TEST_F(FlightSimulationTest, TheDeterministicClockFliesTheSameFlightBitForBitUnderLoad)
{
    const World w = smallForest();
    FlightSettings s = settingsFor(w);
    s.replanner.clock = LatencyClock::Deterministic;
    auto fly = [&]
    {
        ompl::RNG::setSeed(11);
        return FlightSimulation(w, s).run();
    };
    const FlightResult quiet = fly();
    const FlightResult busy = [&]
    {
        const test::BusyThreads load(2);
        return fly();
    }();
    ASSERT_TRUE(quiet.reached) << quiet.failure;
    ASSERT_EQ(quiet.samples.size(), busy.samples.size());
    for (std::size_t k = 0; k < quiet.samples.size(); ++k)
    {
        ASSERT_EQ(quiet.samples[k].position, busy.samples[k].position) << "sample " << k;
        ASSERT_EQ(quiet.samples[k].velocity, busy.samples[k].velocity) << "sample " << k;
    }
    ASSERT_EQ(quiet.transitions.size(), busy.transitions.size());
    for (std::size_t k = 0; k < quiet.transitions.size(); ++k)
        EXPECT_EQ(quiet.transitions[k].reason, busy.transitions[k].reason) << "transition " << k;
    // Every Gen cycle is charged the modelled latency.
    ASSERT_FALSE(quiet.cycles.empty());
    for (const GenCycleTiming& c : quiet.cycles)
        EXPECT_EQ(c.total, s.replanner.modelledCycleTime);
}

// With exact odometry the map is the truth seen. In the office, whose boxes lie on the 0.1 m voxel grid, an
// occupied voxel of the map a flight built overlaps the interior of a true box (the mapper puts each hit
// 1 mm behind the surface) or, for a hit within 1 mm of a box's edge pushed out through the next face,
// touches one (at most 0.2 % of the voxels in 40 such flights). Registered with the last 20 Hz odometry
// message instead, the 6 Hz depth frames were shifted by the distance flown since it (up to 7 cm at
// 1.5 m/s): 3,592 of 11,858 occupied voxels met no box, and 0.8 m doors mapped 0.7 m wide.
TEST_F(FlightSimulationTest, WithExactOdometryTheMappedVoxelsAreTheTrueBoxes)
{
    const World w = makeOffice(9);
    FlightSettings s = settingsFor(w);
    s.maxFlightTime = 6.0;
    s.mapper.resolution = 0.1;
    s.mapper.surfaceDepth = 0.001;
    FlightSimulation sim(w, s);
    const FlightResult r = sim.run();
    ASSERT_TRUE(r.map);
    const double res = r.map->getResolution();
    // whether [lo, hi] overlaps a box's interior (margin > 0) or touches a box (margin < 0)
    const auto meetsABox = [&w](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double margin)
    {
        return std::any_of(w.boxes.begin(), w.boxes.end(),
                           [&](const Box& b) {
                               return (lo.array() < b.max.array() - margin).all() &&
                                      (hi.array() > b.min.array() + margin).all();
                           });
    };
    std::size_t voxels = 0, outside = 0;
    for (auto it = r.map->begin_leafs(), end = r.map->end_leafs(); it != end; ++it)
    {
        if (!r.map->isNodeOccupied(*it))
            continue;
        // a pruned leaf is checked voxel by voxel
        const Eigen::Vector3d corner =
            Eigen::Vector3d(it.getX(), it.getY(), it.getZ()).array() - 0.5 * it.getSize();
        const int n = static_cast<int>(std::lround(it.getSize() / res));
        for (int a = 0; a < n; ++a)
            for (int b = 0; b < n; ++b)
                for (int c = 0; c < n; ++c)
                {
                    const Eigen::Vector3d lo = corner + res * Eigen::Vector3d(a, b, c);
                    const Eigen::Vector3d hi = lo + Eigen::Vector3d::Constant(res);
                    ++voxels;
                    if (meetsABox(lo, hi, 1e-6))
                        continue;
                    ++outside;
                    EXPECT_TRUE(meetsABox(lo, hi, -1e-6)) << "a voxel off every box at " << lo.transpose();
                }
    }
    EXPECT_GT(voxels, 1000u);
    EXPECT_LE(outside, voxels / 100) << "of " << voxels << " occupied voxels";
}

// The dead end: the corridor from the start is closed at its far end, 2 m before the goal; the
// camera (4.5 m range) sees that only on the way. The route then turns back to the door in the corridor's
// north wall and round through the hall: the flight reaches the goal without collision, on a path longer
// than the way round alone (about 17 m): it first flew east until the camera saw the dead end (x >= 7.5)
// and came back to the door, at least 8 m more.
TEST_F(FlightSimulationTest, FlightGoesRoundADeadEnd)
{
    World w = test::deadEndShapes();
    w.tree = voxelise(w, 0.1);
    FlightSettings s = settingsFor(w);
    s.mapper.resolution = 0.1;
    s.mapper.surfaceDepth = 0.001;
    s.maxFlightTime = 120.0;
    s.replanner.clock = LatencyClock::Deterministic; // the same flight under any load
    FlightSimulation sim(w, s);
    const FlightResult r = sim.run();
    EXPECT_EQ(r.collisions, 0u) << "closest at " << r.closest.position.transpose();
    ASSERT_TRUE(r.reached) << r.failure;
    EXPECT_GT(r.pathLength, 20.0);
    // It went through the door: some sample in the door's opening (x in [3, 4], y across the wall).
    bool throughDoor = false;
    for (const FlightSample& f : r.samples)
        throughDoor = throughDoor || (f.position.x() > 3.0 && f.position.x() < 4.0 && f.position.y() > 5.9 &&
                                      f.position.y() < 6.3);
    EXPECT_TRUE(throughDoor);
}

// Two storeys of a 10 x 6 m house, joined by a shaft at its east end (x in [7, 9.8]); the start on the
// ground storey 5 m west of it, the goal straight above the start on the upper storey. The level camera
// never sees the slab straight above the start: a flight whose route and plans climbed through that unseen
// patch (as storeys seed 0 did) touched the ceiling; this one flies to the shaft, climbs where the camera
// saw the space free and comes back, without collision.
TEST_F(FlightSimulationTest, ChangesStoreyWhereTheCameraSawTheSpaceFree)
{
    World w;
    w.name = "two-storey house";
    w.lower = Eigen::Vector3d(0, 0, 0);
    w.upper = Eigen::Vector3d(10, 6, 6);
    w.start = Eigen::Vector3d(2, 3, 1.2);
    w.goal = Eigen::Vector3d(2, 3, 4.2);
    const auto box = [&w](double x0, double y0, double z0, double x1, double y1, double z1) {
        w.boxes.push_back(Box{Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1)});
    };
    box(0, 0, 0, 10, 6, 0.2);  // ground floor
    box(0, 0, 2.9, 7, 6, 3.2); // the slab between the storeys, open over x in [7, 9.8]
    box(0, 0, 5.9, 10, 6, 6);  // roof
    box(0, 0, 0, 0.2, 6, 6);   // exterior walls
    box(9.8, 0, 0, 10, 6, 6);
    box(0.2, 0, 0, 9.8, 0.2, 6);
    box(0.2, 5.8, 0, 9.8, 6, 6);
    w.tree = voxelise(w, 0.1);
    FlightSettings s = settingsFor(w);
    s.mapper.resolution = 0.1;
    s.mapper.surfaceDepth = 0.001;
    s.maxFlightTime = 90.0;
    s.replanner.clock = LatencyClock::Deterministic;
    FlightSimulation sim(w, s);
    const FlightResult r = sim.run();
    EXPECT_EQ(r.collisions, 0u) << "closest at " << r.closest.position.transpose();
    EXPECT_GT(r.minClearance, 0.0);
    ASSERT_TRUE(r.reached) << r.failure;
    // It changed storey in the shaft: every sample between the storeys' heights is over the opening.
    for (const FlightSample& f : r.samples)
    {
        if (f.position.z() > 2.9 - 0.3 && f.position.z() < 3.2 + 0.3)
        {
            EXPECT_GT(f.position.x(), 7.0) << "at " << f.position.transpose();
        }
    }
}

TEST_F(FlightSimulationTest, SensorDropOutsStopTheVehicleAndTheFlightResumes)
{
    const World w = smallForest();
    FlightSettings s = settingsFor(w);
    s.faults.dropoutLength = 0.8;
    s.faults.dropoutPeriod = 3.0;
    FlightSimulation sim(w, s);
    const FlightResult r = sim.run();
    EXPECT_GE(r.dropouts, 1u);
    bool sawStop = false;
    for (const auto& t : r.transitions)
        // from Exec, or from Gen when a drop-out begins while it plans (how often depends on the load)
        sawStop = sawStop || (t.from != ReplannerState::Wait && t.to == ReplannerState::Wait &&
                              t.reason.find("sensor stream interrupted") != std::string::npos);
    EXPECT_TRUE(sawStop);
    EXPECT_TRUE(r.reached) << r.failure;
    EXPECT_EQ(r.collisions, 0u);
}

// Through a drop-out at 3 m/s the vehicle flies its plan open loop and brakes along it, so it stays on the
// desired state (which moves on along the curve) instead of coasting straight on while the desired state
// jumps to a stop ahead of the last odometry, 1.2 m behind the vehicle.
TEST_F(FlightSimulationTest, InADropOutAtSpeedTheVehicleStaysOnItsPlan)
{
    // a slalom: pillars of 1 m radius on alternate sides of the straight line, 4 m apart
    World w;
    w.name = "slalom";
    w.lower = Eigen::Vector3d(0, -5, 0);
    w.upper = Eigen::Vector3d(30, 5, 3);
    w.start = Eigen::Vector3d(1, 0, 1);
    w.goal = Eigen::Vector3d(29, 0, 1);
    for (int i = 0; i < 6; ++i)
        w.cylinders.push_back({Eigen::Vector2d(5.0 + 4.0 * i, i % 2 ? -0.8 : 0.8), 1.0, 0.0, 3.0});
    w.tree = voxelise(w, 0.1);
    FlightSettings s = settingsFor(w);
    s.replanner.trajectory.vMax = 3.0;
    s.replanner.trajectory.aMax = 3.0;
    s.faults.dropoutLength = 0.5;
    s.replanner.clock = LatencyClock::Deterministic; // the same flights on any machine
    // per drop-out that began above 2 m/s: the farthest the vehicle got in it from the curves planned
    // before it began
    std::vector<double> off[2];
    for (const double period : {1.3, 1.5, 1.7, 1.9})
        for (const bool along : {true, false})
        {
            ompl::RNG::setSeed(3);
            s.faults.dropoutPeriod = period;
            s.feedForwardWithoutOdometry = along;
            s.replanner.brakeAlongTrajectory = along;
            const FlightResult r = FlightSimulation(w, s).run();
            EXPECT_TRUE(r.reached) << r.failure;
            EXPECT_EQ(r.collisions, 0u);
            // the k-th successful cycle produced planned[k]
            std::vector<double> producedAt;
            for (const GenCycleTiming& c : r.cycles)
                if (c.success)
                    producedAt.push_back(c.time);
            ASSERT_EQ(producedAt.size(), r.planned.size());
            double current = -1.0, began = -1.0;
            for (const FlightSample& f : r.samples)
            {
                const double start = std::floor(f.time / period) * period;
                if (start < period || f.time - start >= s.faults.dropoutLength)
                    continue;
                if (start != began)
                {
                    if (current >= 0.0)
                        off[along ? 0 : 1].push_back(current);
                    began = start;
                    current = f.velocity.norm() > 2.0 ? 0.0 : -1.0;
                }
                if (current < 0.0)
                    continue;
                const auto known =
                    std::lower_bound(producedAt.begin(), producedAt.end(), began) - producedAt.begin();
                const std::vector<std::vector<Eigen::Vector3d>> before(r.planned.begin(),
                                                                       r.planned.begin() + known);
                current = std::max(current, offPlan(before, f.position));
            }
            if (current >= 0.0)
                off[along ? 0 : 1].push_back(current);
        }
    ASSERT_GE(off[0].size(), 6u) << "drop-outs at speed";
    ASSERT_GE(off[1].size(), 6u);
    const auto mean = [](const std::vector<double>& v)
    { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); };
    std::printf(
        "off the curves planned before a drop-out, in it (%zu and %zu drop-outs): mean %.3f, max %.3f m "
        "flying the plan; mean %.3f, max %.3f m hovering\n",
        off[0].size(), off[1].size(), mean(off[0]), *std::max_element(off[0].begin(), off[0].end()),
        mean(off[1]), *std::max_element(off[1].begin(), off[1].end()));
    EXPECT_LT(*std::max_element(off[0].begin(), off[0].end()), 0.1) << "flying the plan";
    EXPECT_LT(mean(off[0]), 0.7 * mean(off[1]))
        << "hovering coasts straight on, across the inside of the curve";
}

TEST_F(FlightSimulationTest, BadInputIsRefusedSayingWhat)
{
    const World w = smallForest();
    FlightSettings s = settingsFor(w);
    s.goal = Eigen::Vector3d(4.0, 0.0, 1.0); // inside the first pillar
    try
    {
        FlightSimulation sim(w, s);
        FAIL() << "accepted a goal inside an obstacle";
    }
    catch (const std::invalid_argument& e)
    {
        EXPECT_NE(std::string(e.what()).find("goal"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("inside an obstacle"), std::string::npos) << e.what();
    }
    s.goal = Eigen::Vector3d(20.0, 0.0, 1.0);
    try
    {
        FlightSimulation sim(w, s);
        FAIL() << "accepted a goal outside the map";
    }
    catch (const std::invalid_argument& e)
    {
        EXPECT_NE(std::string(e.what()).find("outside the map bounds"), std::string::npos) << e.what();
    }
    s = settingsFor(w);
    s.timeConstant = 0.0;
    EXPECT_THROW(FlightSimulation(w, s), std::invalid_argument);
    s = settingsFor(w);
    s.faults.dropoutLength = 5.0;
    s.faults.dropoutPeriod = 2.0;
    EXPECT_THROW(FlightSimulation(w, s), std::invalid_argument);
}

// A mission of three legs (goal, back to the start, the goal again) flown by one Replanner, whose records
// are bounded: every leg's goal reached in order, the status saying the leg, and no more than twice the
// history limit of each record kind kept.
TEST_F(FlightSimulationTest, MissionLegsAreFlownInOrderByOneReplanner)
{
    const World w = smallForest();
    FlightSettings s = settingsFor(w);
    s.nextGoals = {w.start, w.goal};
    s.maxFlightTime = 150.0;
    s.replanner.historyLimit = 3;
    std::vector<unsigned> legs;
    std::vector<double> farthest(3, 0.0);
    FlightSimulation sim(w, s);
    const FlightResult r = sim.run(
        [&](const FlightStatus& st)
        {
            legs.push_back(st.leg);
            ASSERT_LT(st.leg, 3u);
            farthest[st.leg] = std::max(farthest[st.leg], st.distanceToGoal);
        });
    ASSERT_TRUE(r.reached) << r.failure;
    EXPECT_EQ(r.legsReached, 3u);
    EXPECT_EQ(r.collisions, 0u);
    EXPECT_TRUE(std::is_sorted(legs.begin(), legs.end()));
    EXPECT_EQ(legs.back(), 2u);
    // each leg starts at the other end: about 10 m from its goal at some point
    for (double d : farthest)
        EXPECT_GT(d, 8.0);
    EXPECT_LT((r.samples.back().position - w.goal).norm(), 0.35);
    // three crossings of 10 m each
    EXPECT_GE(r.pathLength, 3 * ((w.goal - w.start).norm() - 0.3));
    EXPECT_LE(r.transitions.size(), 6u);
    EXPECT_LE(r.cycles.size(), 6u);
    EXPECT_LE(r.planned.size(), 6u);
    EXPECT_GE(r.plans, 3u);
    EXPECT_NE(r.transitions.back().reason.find("goal reached"), std::string::npos);
}

TEST_F(FlightSimulationTest, MissionGoalInsideAnObstacleIsRefusedNamingIt)
{
    const World w = smallForest();
    FlightSettings s = settingsFor(w);
    s.nextGoals = {w.start, Eigen::Vector3d(4.0, 0.0, 1.0)};
    try
    {
        FlightSimulation sim(w, s);
        FAIL() << "accepted a next goal inside an obstacle";
    }
    catch (const std::invalid_argument& e)
    {
        EXPECT_NE(std::string(e.what()).find("next goal 1"), std::string::npos) << e.what();
    }
}

TEST(FlightSummary, JsonHasEveryFieldWithItsValue)
{
    FlightResult r;
    r.reached = true;
    r.collisions = 2;
    r.minClearance = 0.25;
    r.closest.time = 12.5;
    r.closest.state = ReplannerState::Exec;
    r.closest.clearance = 0.25;
    r.closest.desiredClearance = 0.125;
    r.closest.mapClearance = 0.375;
    r.closestInDropout = true;
    r.flightTime = 41.5;
    r.pathLength = 43.25;
    r.plans = 8;
    r.replans = 7;
    for (int k = 1; k <= 20; ++k)
    {
        GenCycleTiming c;
        c.total = 0.001 * k; // 1 .. 20 ms: nearest-rank p50 = 10 ms, p95 = 19 ms
        c.plan = 0.0005 * k;
        c.success = k != 3;
        r.cycles.push_back(c);
    }
    r.transitions.push_back({0.0, ReplannerState::Wait, ReplannerState::Gen, "have \"goal\""});
    r.transitions.push_back({0.1, ReplannerState::Gen, ReplannerState::Exec, "success"});
    const std::string json = flightSummaryJson(r, "\"seed\": 4, ");
    for (const char* field :
         {"\"seed\": 4", "\"reached\": true", "\"collisions\": 2", "\"min_clearance\": 0.25",
          "\"flight_time\": 41.5", "\"path_length\": 43.25", "\"replans\": 7", "\"plans\": 8",
          "\"closest_approach\": {\"time\": 12.5",
          "\"state\": \"Exec\", \"clearance\": 0.25, \"desired_clearance\": 0.125, \"map_clearance\": 0.375, "
          "\"in_dropout\": true}",
          "\"gen_cycles\": 20", "\"failed_gen_cycles\": 1", "\"stage_times\"", "\"map_update\"",
          "\"plan\": {\"count\": 20, \"p50_ms\": 5, \"p95_ms\": 9.5",
          "\"cycle\": {\"count\": 20, \"p50_ms\": 10, \"p95_ms\": 19", "\"transitions\": [",
          "{\"time\": 0, \"from\": \"Wait\", \"to\": \"Gen\", \"reason\": \"have \\\"goal\\\"\"}"})
        EXPECT_NE(json.find(field), std::string::npos) << field << "\n" << json;
    EXPECT_EQ(json.front(), '{');
    EXPECT_EQ(json.back(), '}');
    EXPECT_EQ(count(json, "{"), count(json, "}"));
    EXPECT_EQ(count(json, "["), count(json, "]"));

    const DurationStatistics st = DurationStatistics::of({5.0, 1.0, 3.0, 2.0, 4.0});
    EXPECT_DOUBLE_EQ(st.p50, 3.0);
    EXPECT_DOUBLE_EQ(st.p95, 5.0);
    EXPECT_DOUBLE_EQ(st.max, 5.0);
    EXPECT_DOUBLE_EQ(st.mean, 3.0);
}

TEST(FlightSummary, CsvHasAHeaderAndOneRowPerSample)
{
    FlightResult r;
    for (int k = 0; k < 3; ++k)
        r.samples.push_back({0.05 * k, Eigen::Vector3d(k, 0, 1), Eigen::Vector3d::Zero(), 0.0,
                             Eigen::Vector3d(k, 0, 1), ReplannerState::Exec, 1.0});
    std::ostringstream out;
    writeFlightCsv(r, out);
    const std::string csv = out.str();
    EXPECT_EQ(csv.rfind("t,x,y,z,vx,vy,vz,yaw,xd,yd,zd,state,clearance,desired_clearance,map_clearance\n", 0),
              0u);
    EXPECT_EQ(count(csv, "\n"), 4u);
    EXPECT_NE(csv.find("0.100,2.0000,0.0000,1.0000"), std::string::npos) << csv;
}

// The indoor worlds are mapped at 0.1 m: their doors are 0.8-1.0 m wide, and a 0.2 m map, which can take a
// voxel from each side of an opening, could leave less than 2 x (radius + passage margin) = 0.7 m of them.
TEST(FlightMapResolution, IndoorWorldsAtATenthOfAMetreOthersAtTheDemoResolution)
{
    EXPECT_DOUBLE_EQ(flightMapResolution(makeOffice(0, 0.1, 0.3)), 0.1);
    EXPECT_DOUBLE_EQ(flightMapResolution(makeForest(0, 0.1, 0.3)), demoFlightSettings().mapper.resolution);
    EXPECT_DOUBLE_EQ(demoFlightSettings().mapper.resolution, 0.2);
    EXPECT_GT(demoFlightSettings().mapper.surfaceDepth, 0.0);
    const World office = makeOffice(0, 0.1, 0.3);
    ASSERT_FALSE(office.layout.doors.empty());
    for (const auto& door : office.layout.doors)
    {
        const Eigen::Vector3d size = door.opening.max - door.opening.min;
        const double width = std::max(size.x(), size.y());
        EXPECT_GE(width, 0.8 - 1e-9);
        // a 0.2 m voxel grid can take up to one voxel from each side of the opening
        EXPECT_LT(width - 2 * 0.2, 2 * 0.35);
    }
}
