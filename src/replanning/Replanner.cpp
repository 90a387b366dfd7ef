#include "Text.h"

#include <ompl_mav/collision/MapValidityChecker.h>
#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/environment/ObstacleDistance.h>
#include <ompl_mav/replanning/LatencyClock.h>
#include <ompl_mav/replanning/Replanner.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/util/Console.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace ompl_mav
{

namespace
{
using replanning_text::fmt;

/** The slope limit of planned motions (0: none); see ReplannerSettings::climbFovFraction. */
double maxSlopeOf(const ReplannerSettings& s)
{
    return s.climbFovFraction > 0.0 ? std::tan(s.climbFovFraction * 0.5 * s.camera.verticalFov) : 0.0;
}

GenVehicle genVehicleOf(const ReplannerSettings& s)
{
    GenVehicle v;
    v.lower = s.lower;
    v.upper = s.upper;
    v.robotRadius = s.robotRadius;
    v.planningMargin = s.planningMargin;
    v.safetyClearance = s.safetyClearance;
    v.maxSlope = maxSlopeOf(s);
    // Most of the camera's vertical half field of view (the planned motions keep climbFovFraction of it).
    v.maxTrajectorySlope = std::tan(0.9 * 0.5 * s.camera.verticalFov);
    v.clock = s.clock;
    v.trajectory = s.trajectory;
    return v;
}
} // namespace

const char* toString(ReplannerState state)
{
    switch (state)
    {
    case ReplannerState::Wait:
        return "Wait";
    case ReplannerState::Gen:
        return "Gen";
    case ReplannerState::Exec:
        return "Exec";
    }
    return "?";
}

ReplannerSettings Replanner::resolved(const ReplannerSettings& settings)
{
    ReplannerSettings s = settings;
    const std::string owner = "Replanner";
    if (!s.lower.allFinite() || !s.upper.allFinite() || !(s.lower.array() < s.upper.array()).all())
        throw std::invalid_argument("Replanner: bounds must be finite with lower < upper, got lower " +
                                    fmt(s.lower) + " upper " + fmt(s.upper));
    args::requirePositive(owner, "setting robotRadius", s.robotRadius);
    args::requireNonNegative(owner, "setting planningMargin", s.planningMargin);
    if (s.routeFailures == 0)
        throw std::invalid_argument("Replanner: setting routeFailures must be at least 1, got 0");
    if (!(s.passageMargin >= 0.0 && s.passageMargin <= s.planningMargin))
        throw std::invalid_argument("Replanner: setting passageMargin must be in [0, planningMargin = " +
                                    std::to_string(s.planningMargin) + "], got " +
                                    std::to_string(s.passageMargin));
    args::requireNonNegative(owner, "setting safetyClearance", s.safetyClearance);
    args::requireNonNegative(owner, "setting replanDistance", s.replanDistance);
    args::requirePositive(owner, "setting goalTolerance", s.goalTolerance);
    args::requirePositive(owner, "setting sensorTimeout", s.sensorTimeout);
    args::requireNonNegative(owner, "setting joinLatency", s.joinLatency);
    args::requireNonNegative(owner, "setting waitRetryPeriod", s.waitRetryPeriod);
    args::requireNonNegative(owner, "setting brakeDistance", s.brakeDistance);
    args::requireNonNegative(owner, "setting climbFovFraction", s.climbFovFraction);
    args::requireNonNegative(owner, "setting modelledCycleTime", s.modelledCycleTime);
    if (s.climbFovFraction * s.camera.verticalFov >= kPi)
        throw std::invalid_argument("Replanner: setting climbFovFraction times the vertical field of view "
                                    "must be below 180 deg, got " +
                                    std::to_string(s.climbFovFraction));
    args::requireNonNegative(owner, "setting stopTime", s.stopTime);
    args::requireNonNegative(owner, "setting alignTolerance", s.alignTolerance);
    args::requireNonNegative(owner, "setting alignLookAhead", s.alignLookAhead);
    args::requireNonNegative(owner, "setting alignTimeout", s.alignTimeout);
    if (!(s.mapRange <= 0.0 || std::isfinite(s.mapRange)))
        throw std::invalid_argument("Replanner: setting mapRange must be finite");
    if (s.mapRange <= 0.0)
        s.mapRange = s.target.horizon + 2.0;
    if (s.limitSpeedToSensing)
    {
        const double cap = sensingSpeedLimit(s);
        if (!(cap > 0.0))
            throw std::invalid_argument("Replanner: the camera's range (" +
                                        std::to_string(s.camera.maxRange) +
                                        " m) leaves no room to stop beyond robotRadius + planningMargin");
        if (cap < s.trajectory.vMax)
        {
            OMPL_INFORM("Replanner: flying at %.2f m/s instead of %.2f: the fastest at which the camera's "
                        "%.1f m range leaves room to stop (limitSpeedToSensing)",
                        cap, s.trajectory.vMax, s.camera.maxRange);
            s.trajectory.vMax = cap;
        }
    }
    return s;
}

double sensingSpeedLimit(const ReplannerSettings& s)
{
    const double d = s.camera.maxRange - (s.robotRadius + s.planningMargin);
    const double tau = s.stopTime + s.joinLatency;
    const double a = s.trajectory.aMax;
    if (!(d > 0.0) || !(a > 0.0))
        return 0.0;
    return a * (std::sqrt(tau * tau + 2.0 * d / a) - tau);
}

Replanner::Replanner(const ReplannerSettings& settings)
    : settings_(resolved(settings)), map_(std::make_shared<InstanceMap>()),
      observations_(settings_.camera, settings_.observation, map_),
      targets_(settings_.target, settings_.lower, settings_.upper,
               settings_.robotRadius + settings_.planningMargin, settings_.safetyClearance,
               maxSlopeOf(settings_), map_),
      pipeline_(settings_.gen, genVehicleOf(settings_), map_),
      monitor_(settings_.monitor, settings_.robotRadius, settings_.planningMargin, settings_.trajectory.vMax,
               map_, observations_),
      route_(settings_.route, settings_.lower, settings_.upper,
             settings_.robotRadius + settings_.passageMargin)
{
    // A planned climb or descent in the own column flies where the level camera never looks: only into
    // space the map knows (ObservationHistory::columnKnown). Read-only on the tree: safe from the planners'
    // threads, as the tree is not written during step().
    if (settings_.observation.vertical)
        route_.setCameraSlope(std::tan(0.5 * settings_.camera.verticalFov));
    if (maxSlopeOf(settings_) > 0.0 && settings_.observation.vertical)
        pipeline_.setColumnTest([this](const Eigen::Vector3d& a, const Eigen::Vector3d& b)
                                { return observations_.columnKnown(a, b, settings_.robotRadius); });
}

Replanner::~Replanner() = default;

namespace
{
/** Drops the oldest half of `records` once they reach twice `limit` (0: no limit). */
template <typename T> void keepLast(std::vector<T>& records, std::size_t limit)
{
    if (limit > 0 && records.size() >= 2 * limit)
        records.erase(records.begin(), records.begin() + static_cast<std::ptrdiff_t>(records.size() - limit));
}
} // namespace

void Replanner::record(const ReplannerTransition& transition)
{
    transitions_.push_back(transition);
    keepLast(transitions_, settings_.historyLimit);
}

void Replanner::transition(double time, ReplannerState to, const std::string& reason)
{
    record({time, state_, to, reason});
    OMPL_DEBUG("Replanner %.2f s: %s -> %s (%s)", time, toString(state_), toString(to), reason.c_str());
    state_ = to;
}

bool Replanner::setGoal(double time, const Eigen::Vector3d& goal)
{
    const ReplannerSettings& s = settings_;
    if (!goal.allFinite() || (goal.array() < s.lower.array()).any() || (goal.array() > s.upper.array()).any())
    {
        record({time, state_, state_,
                "goal " + fmt(goal) + " refused: outside the map bounds " + fmt(s.lower) + " - " +
                    fmt(s.upper)});
        return false;
    }
    const Eigen::Vector3d previous = goal_;
    const bool had = hasGoal_;
    goal_ = goal;
    if (goalOccupied())
    {
        goal_ = previous;
        record({time, state_, state_, "goal " + fmt(goal) + " refused: occupied in the map"});
        return false;
    }
    hasGoal_ = true;
    reached_ = false;
    retryAfterWait_ = false;
    routeMisses_ = 0;
    passageMisses_ = 0;
    route_.clearAvoided();
    if (state_ == ReplannerState::Exec || (had && state_ == ReplannerState::Gen))
    {
        attempts_ = 0;
        transition(time, ReplannerState::Gen, "new goal " + fmt(goal));
    }
    return true;
}

void Replanner::clearGoal(double time, const std::string& reason)
{
    hasGoal_ = false;
    if (state_ != ReplannerState::Wait)
    {
        hold(time);
        transition(time, ReplannerState::Wait, reason);
    }
    else
        record({time, state_, state_, reason});
}

void Replanner::onOdometry(double time, const RegulatorOdometry& odometry)
{
    odometry_ = odometry;
    lastOdometry_ = time;
}

void Replanner::onMap(double time, const octomap::OcTree& tree)
{
    onMap(time, tree, odometry_.position, odometry_.yaw);
}

void Replanner::onMap(double time, const octomap::OcTree& tree, const Eigen::Vector3d& origin, double yaw)
{
    observations_.add(origin, yaw);
    observations_.setTree(&tree);
    tree_ = &tree;
    lastScan_ = time;
    mapDirty_ = true;
    mapFresh_ = true;
}

bool Replanner::sensorsLive(double time) const
{
    return time - lastScan_ <= settings_.sensorTimeout && time - lastOdometry_ <= settings_.sensorTimeout;
}

bool Replanner::goalOccupied() const
{
    if (!tree_)
        return false;
    const double r = settings_.robotRadius;
    const octomap::point3d lo(static_cast<float>(goal_.x() - r), static_cast<float>(goal_.y() - r),
                              static_cast<float>(goal_.z() - r));
    const octomap::point3d hi(static_cast<float>(goal_.x() + r), static_cast<float>(goal_.y() + r),
                              static_cast<float>(goal_.z() + r));
    for (auto it = tree_->begin_leafs_bbx(lo, hi), end = tree_->end_leafs_bbx(); it != end; ++it)
    {
        if (!tree_->isNodeOccupied(*it))
            continue;
        const double half = 0.5 * it.getSize();
        const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
        const Eigen::Vector3d d = ((goal_ - c).cwiseAbs().array() - half).cwiseMax(0.0);
        if (d.norm() < r)
            return true;
    }
    return false;
}

void Replanner::updateMap()
{
    if (!tree_ || !odometry_.position.allFinite())
        return;
    map_->update(*tree_, odometry_.position, settings_.mapRange);
    mapDirty_ = false;
}

const Replanner::Flown* Replanner::flownAt(double time) const
{
    if (hasPending_ && time >= pending_.effective)
        return &pending_;
    if (!holding_ && active_.trajectory)
        return &active_;
    return nullptr;
}

void Replanner::holdAt(const Eigen::Vector3d& position)
{
    braking_ = false;
    holding_ = true;
    hasPending_ = false;
    holdSet_ = true;
    holdPosition_ = position;
}

void Replanner::hold(double /*time*/)
{
    holdAt(odometry_.position);
    holdYaw_ = odometry_.yaw;
    const Eigen::Vector3d stop = odometry_.position + settings_.stopTime * odometry_.velocity;
    if (!stop.allFinite())
        return;
    // Stop at the stopping point, or as far towards it as the map leaves the planning clearance (5 cm
    // steps), so that the next plan starts where it has room.
    const double free = settings_.robotRadius + settings_.planningMargin;
    const double length = (stop - odometry_.position).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / 0.05)));
    for (int i = 1; i <= n; ++i)
    {
        const Eigen::Vector3d q =
            odometry_.position + (static_cast<double>(i) / n) * (stop - odometry_.position);
        if (map_->distance(q) <= free || !pipeline_.inBounds(q))
            break;
        holdPosition_ = q;
    }
}

bool Replanner::escapePoint(const Eigen::Vector3d& from, Eigen::Vector3d& escape) const
{
    ObstacleProximity nearest{};
    if (map_->nearest(from, 1, &nearest) == 0)
        return false;
    Eigen::Vector3d away = from - nearest.closestPoint;
    if (away.norm() < 1e-6)
        return false;
    away.normalize();
    // 2 cm steps up to 0.6 m away, as long as the distance to the map keeps growing and the point stays in
    // the planning bounds; the first point that keeps radius + margin + 5 cm, else the farthest one reached.
    const double wanted = settings_.robotRadius + settings_.planningMargin + 0.05;
    double last = map_->distance(from);
    bool moved = false;
    for (int i = 1; i <= 30; ++i)
    {
        const Eigen::Vector3d q = from + 0.02 * i * away;
        if (!pipeline_.inBounds(q))
            break;
        const double d = map_->distance(q);
        if (d < last)
            break;
        last = d;
        escape = q;
        moved = true;
        if (d >= wanted)
            break;
    }
    return moved;
}

bool Replanner::brakeAlong(double time)
{
    const Flown* f = flownAt(time);
    if (!f || !f->aligned)
        return false;
    const BSplineTrajectory& traj = *f->trajectory;
    const double tau = std::clamp(time - f->start, 0.0, traj.duration());
    const double speed = traj.velocity(tau).norm();
    const double aMax = settings_.trajectory.aMax;
    if (!(speed > 1e-3) || !(aMax > 0.0) || !std::isfinite(speed / aMax))
        return false;
    Brake b{f->trajectory, time, tau, speed / aMax};
    holdAt(traj.position(std::min(traj.duration(), tau + 0.5 * b.duration)));
    holdYaw_ = traj.yaw(std::min(traj.duration(), tau + 0.5 * b.duration));
    brake_ = std::move(b);
    braking_ = true;
    return true;
}

DesiredState Replanner::braking(double time) const
{
    const BSplineTrajectory& traj = *brake_.trajectory;
    const double T = brake_.duration;
    const auto phase = [&](double u)
    {
        u = std::clamp(u, 0.0, T);
        return std::min(traj.duration(), brake_.tau + u - 0.5 * u * u / T);
    };
    const double u = std::clamp(time - brake_.start, 0.0, T);
    const double phi = phase(u);
    const double rate = phi < traj.duration() ? 1.0 - u / T : 0.0; // d phi / d time
    DesiredState d;
    d.odometry.position = traj.position(phi);
    d.odometry.velocity = rate * traj.velocity(phi);
    d.odometry.acceleration =
        rate > 0.0 ? Eigen::Vector3d(rate * rate * traj.acceleration(phi) - traj.velocity(phi) / T)
                   : Eigen::Vector3d::Zero();
    d.odometry.yaw = traj.yaw(phi);
    constexpr double h = 0.05;
    d.odometry.yawRate =
        u < T ? PDRegulator::angleDifference(traj.yaw(phase(u + h)), d.odometry.yaw) / h : 0.0;
    d.hold = false;
    return d;
}

DesiredState Replanner::desired(double time) const
{
    DesiredState d;
    if (braking_ && time < brake_.start + brake_.duration)
        return braking(time);
    const Flown* f = flownAt(time);
    if (!f)
    {
        d.odometry.position = holdSet_ ? holdPosition_ : odometry_.position;
        d.odometry.yaw = holdSet_ ? holdYaw_ : odometry_.yaw;
        d.hold = true;
        return d;
    }
    const BSplineTrajectory& traj = *f->trajectory;
    if (!f->aligned &&
        std::abs(PDRegulator::angleDifference(heading(*f), odometry_.yaw)) > settings_.alignTolerance &&
        time - f->effective < settings_.alignTimeout)
    {
        // waiting at the start, turning to the heading it leaves along
        d.odometry.position = traj.position(0.0);
        d.odometry.yaw = heading(*f);
        d.hold = false;
        return d;
    }
    const double tau = std::clamp(time - f->start, 0.0, traj.duration());
    d.odometry.position = traj.position(tau);
    d.odometry.velocity = traj.velocity(tau);
    d.odometry.acceleration = traj.acceleration(tau);
    d.odometry.yaw = traj.yaw(tau);
    constexpr double h = 0.05;
    d.odometry.yawRate = tau + h <= traj.duration()
                             ? PDRegulator::angleDifference(traj.yaw(tau + h), d.odometry.yaw) / h
                             : 0.0;
    d.hold = false;
    return d;
}

double Replanner::heading(const Flown& f) const
{
    return f.trajectory->yaw(std::min(f.trajectory->duration(), settings_.alignLookAhead));
}

Obstruction Replanner::obstructionAhead(double time) const
{
    const Flown* f = flownAt(time);
    if (!f)
        return {};
    // (no unseen checks while a trajectory from rest waits for the vehicle to turn to it: it does not
    // move yet)
    return monitor_.firstObstruction(*f->trajectory, time - f->start, f->radius, odometry_.position,
                                     f->aligned);
}

bool Replanner::genStart(double time, GenStart& g, std::string& why)
{
    const ReplannerSettings& s = settings_;
    // On the trajectory being flown, joinLatency ahead, or at rest here (holding: where the vehicle comes
    // to rest, which it is flying to).
    g.start = holding_ && holdSet_ ? holdPosition_ : odometry_.position;
    g.startTime = time;
    g.radius = pipeline_.nominalRadius();
    if (const Flown* f = flownAt(time))
    {
        const BSplineTrajectory& traj = *f->trajectory;
        const double tau = time + s.joinLatency - f->start;
        if (tau < traj.duration())
        {
            g.start = traj.position(tau);
            g.v0 = traj.velocity(tau);
            g.a0 = traj.acceleration(tau);
            g.joined = true;
            g.startTime = time + s.joinLatency;
            // Plan from a little further along the trajectory being flown, so that the new trajectory
            // leaves the join along v0 for a while before it turns (a sharp turn right at the join cannot
            // be followed at speed).
            g.planStart = g.start;
            const double lead = tau + s.leadTime;
            if (lead < traj.duration())
            {
                const Eigen::Vector3d q = traj.position(lead);
                if (map_->distance(q) > s.robotRadius + s.planningMargin && (q - g.start).norm() > 0.05)
                    g.planStart = q;
            }
        }
        else
            g.start = traj.position(traj.duration());
    }
    if (!g.joined)
        g.planStart = g.start;
    if (!g.start.allFinite())
    {
        why = "start " + fmt(g.start) + " is not finite";
        return false;
    }
    return true;
}

bool Replanner::startUsable(double time, GenStart& g, std::string& why)
{
    const ReplannerSettings& s = settings_;
    // A start outside the planning bounds (the sphere leaves the map: e.g. a stop overshooting towards
    // the floor) is an invalid start for every solve: a flight held there for ever. Plan from the lead
    // point only if it is inside; at rest, first move just inside the bounds and plan from there.
    if (g.joined && !pipeline_.inBounds(g.planStart))
        g.planStart = g.start;
    if (!pipeline_.inBounds(g.planStart))
    {
        const Eigen::Vector3d inside = pipeline_.intoBounds(g.start);
        if (g.joined)
            hold(time); // next cycle plans from rest
        else
            holdAt(inside);
        why = "start " + fmt(g.planStart) + " is outside the planning bounds " + fmt(pipeline_.lower()) +
              " - " + fmt(pipeline_.upper()) +
              (g.joined ? ": holding position" : ": moving inside them to " + fmt(inside));
        return false;
    }
    // A start closer than radius + margin to the updated map (the map moved, or the vehicle drifted). At
    // rest, a start with less than 4 cm to spare is moved too: the tree of a sphere that just touches the
    // planning clearance hardly grows either.
    const double startDistance = std::min(map_->distance(g.start), map_->distance(g.planStart));
    if (startDistance > g.radius + (g.joined ? 0.0 : 0.04))
        return true;
    // At rest (or holding): first move straight away from the nearest voxel to where the planning clearance
    // is kept, and plan from there. Planning from a sphere that touches the map fails: every motion with a
    // component towards the obstacle is invalid at once, and the sampler aims at the target, which usually
    // lies beyond it (flights held for ever with every solve's tree at 1 vertex).
    Eigen::Vector3d escape;
    if (!g.joined && escapePoint(g.start, escape) && (escape - g.start).norm() > 0.01)
    {
        holdAt(escape);
        why = "start " + fmt(g.start) + " is " + fmt(startDistance) +
              " m from the map (less than radius + margin): moving away from it to " + fmt(escape);
        return false;
    }
    // Joined to the trajectory being flown: plan with the margin it still has, as long as the vehicle itself
    // is free. The map's voxels cover surfaces conservatively (up to half a voxel diagonal), so a map
    // distance below the radius need not be a collision: down to half the vehicle's radius.
    if (startDistance - 0.02 < 0.5 * s.robotRadius)
    {
        why =
            "start " + fmt(g.start) + " is in collision with the map (distance " + fmt(startDistance) + " m)";
        return false;
    }
    g.radius = startDistance - 0.02;
    return true;
}

bool Replanner::generate(double time, std::string& why)
{
    const ReplannerSettings& s = settings_;
    const LatencyStopwatch cycleWatch(s.clock);
    const auto wallStart = std::chrono::steady_clock::now();
    GenCycleTiming timing;
    timing.time = time;
    const bool modelled = s.clock == LatencyClock::Deterministic;
    auto finish = [&](bool ok)
    {
        timing.total = modelled ? s.modelledCycleTime : cycleWatch.seconds();
        modelledSpent_ += modelled ? s.modelledCycleTime : 0.0;
        timing.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
        timing.success = ok;
        cycles_.push_back(timing);
        keepLast(cycles_, settings_.historyLimit);
        return ok;
    };

    LatencyStopwatch stage(s.clock);
    const bool newScan = mapDirty_;
    updateMap();
    timing.mapUpdate = stage.seconds();

    GenStart g;
    hasNarrowest_ = false;
    if (!genStart(time, g, why))
        return finish(false);

    stage.restart();
    HorizonTargetSearch::Target target;
    if (!horizonTarget(g.planStart, target, why))
        return finish(false);
    if (s.route.enabled && !route_.route().empty())
        g.radius = passageRadius(g.radius);
    const double search = stage.seconds();
    if (!startUsable(time, g, why))
        return finish(false);
    GenRequest request;
    request.start = g.start;
    request.v0 = g.v0;
    request.a0 = g.a0;
    request.planStart = g.planStart;
    request.target = target.point;
    request.goal = goal_;
    request.towardsGoal = target.isGoal;
    request.radius = g.radius;
    request.attempt = attempts_;
    request.newScan = newScan;
    if (s.route.enabled && !route_.route().empty())
        request.guide = routeGuide(target.isGoal ? route_.length() : targets_.settings().horizon, g.planStart,
                                   target.point);
    const GenResult result = pipeline_.run(request);
    timing.plan = search + result.plan;
    timing.smooth = result.smooth;
    timing.trajectory = result.fit;
    timing.resumed = result.resumed;
    if (!result.trajectory)
    {
        why = result.why;
        return finish(false);
    }
    producePending(time, modelled ? s.modelledCycleTime : cycleWatch.seconds(), g, result);
    why.clear();
    return finish(true);
}

bool Replanner::horizonTarget(const Eigen::Vector3d& from, HorizonTargetSearch::Target& target,
                              std::string& why)
{
    if (!settings_.route.enabled || !tree_)
    {
        target = targets_.find(from, goal_);
        return true;
    }
    if (!updateRoute(from))
    {
        ++routeMisses_;
        why = "no route to the goal in the known map";
        return false;
    }
    routeMisses_ = 0;
    // The route's point a horizon along it gives the direction and the distance of the horizon point;
    // a route shorter than the horizon (or one that turns back onto the start) leaves eq. (3) as it is.
    const double horizon = targets_.settings().horizon;
    const Eigen::Vector3d ahead = route_.pointAlong(horizon) - from;
    if (route_.length() <= horizon || ahead.norm() < route_.settings().resolution)
        target = targets_.find(from, goal_);
    else
        target = targets_.search(from, ahead.normalized(), ahead.norm());
    return true;
}

namespace
{
// The route's cross-section at `at` (the route's direction d there): u level and across, w across and up.
void crossSection(const Eigen::Vector3d& d, Eigen::Vector3d& u, Eigen::Vector3d& w)
{
    u = d.cross(Eigen::Vector3d::UnitZ());
    u = u.norm() > 1e-9 ? u.normalized() : Eigen::Vector3d::UnitX();
    w = d.norm() > 1e-9 ? d.normalized().cross(u) : Eigen::Vector3d::UnitZ();
}
constexpr unsigned kRouteRepairs = 3;
// A route to the target this many times longer than the straight line is a detour the plan is guided along.
constexpr double kGuideDetour = 1.3;
} // namespace

double Replanner::routeNarrowest(double length, Eigen::Vector3d& where) const
{
    // The route's points every 0.1 m, each judged by the best of five map distances (itself and half a
    // route cell to either side, across the route): the route runs on a grid and a door's centre can lie up
    // to half a cell beside it.
    const double half = 0.5 * route_.settings().resolution;
    double least = std::numeric_limits<double>::infinity();
    where = route_.pointAlong(0.0);
    for (double at = 0.0; at <= length; at += 0.1)
    {
        const Eigen::Vector3d p = route_.pointAlong(at);
        Eigen::Vector3d u, w;
        crossSection(route_.pointAlong(at + 0.1) - p, u, w);
        double best = map_->distance(p);
        const Eigen::Vector3d offsets[4] = {half * u, -half * u, half * w, -half * w};
        for (const Eigen::Vector3d& o : offsets)
            best = std::max(best, map_->distance(p + o));
        if (best < least)
        {
            least = best;
            where = p;
        }
    }
    return least;
}

double Replanner::refinedClearance(const Eigen::Vector3d& at) const
{
    // the route's direction at its point nearest `at`
    const std::vector<Eigen::Vector3d>& r = route_.route();
    Eigen::Vector3d d = Eigen::Vector3d::UnitX();
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < r.size(); ++i)
    {
        const Eigen::Vector3d e = r[i] - r[i - 1];
        const double t =
            e.squaredNorm() > 0.0 ? std::clamp((at - r[i - 1]).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
        const double gap = (r[i - 1] + t * e - at).norm();
        if (gap < nearest && e.norm() > 1e-9)
        {
            nearest = gap;
            d = e;
        }
    }
    Eigen::Vector3d u, w;
    crossSection(d, u, w);
    double best = map_->distance(at);
    for (int i = -8; i <= 8; ++i)
        for (int j = -8; j <= 8; ++j)
            best = std::max(best, map_->distance(at + 0.025 * i * u + 0.025 * j * w));
    return best;
}

bool Replanner::updateRoute(const Eigen::Vector3d& from)
{
    const ReplannerSettings& s = settings_;
    const double passable = s.robotRadius + s.passageMargin;
    std::vector<std::pair<Eigen::Vector3d, double>> blocked;
    for (unsigned repair = 0;; ++repair)
    {
        if (!route_.update(*tree_, from, goal_, blocked))
            return false;
        if (repair == kRouteRepairs)
            return true;
        Eigen::Vector3d where;
        const double length = std::min(route_.length(), targets_.settings().horizon + 1.0);
        if (routeNarrowest(length, where) >= passable || refinedClearance(where) >= passable)
            return true;
        // (the start's own place is never blocked: startUsable moves the vehicle away from the map)
        if ((where - from).norm() < 0.5)
            return true;
        blocked.emplace_back(where, 0.3);
    }
}

std::vector<Eigen::Vector3d> Replanner::routeGuide(double length, const Eigen::Vector3d& from,
                                                   const Eigen::Vector3d& to) const
{
    // the route's turns within `length` of its start (its start and end are the plan's own)
    std::vector<Eigen::Vector3d> guide;
    const std::vector<Eigen::Vector3d>& r = route_.route();
    double along = 0.0;
    for (std::size_t i = 1; i + 1 < r.size(); ++i)
    {
        along += (r[i] - r[i - 1]).norm();
        if (along >= length)
            break;
        guide.push_back(r[i]);
    }
    // Only a detour needs it: where the way to the target is nearly straight (open space, a forest), the
    // adaptive ellipsoid between start and target is the better place to sample.
    double detour = 0.0;
    Eigen::Vector3d last = from;
    for (const Eigen::Vector3d& p : guide)
    {
        detour += (p - last).norm();
        last = p;
    }
    detour += (to - last).norm();
    if (detour < kGuideDetour * (to - from).norm())
        guide.clear();
    return guide;
}

double Replanner::passageRadius(double nominal)
{
    const ReplannerSettings& s = settings_;
    Eigen::Vector3d where;
    const double least = routeNarrowest(std::min(route_.length(), targets_.settings().horizon + 1.0), where);
    // a narrow place the plans must pass now: within 1.5 m of the start (one farther off need not be why
    // a plan failed)
    hasNarrowest_ = least - 0.04 < nominal && (where - route_.pointAlong(0.0)).norm() < 1.5;
    narrowest_ = where;
    return std::clamp(least - 0.04, s.robotRadius + s.passageMargin, nominal);
}

void Replanner::producePending(double time, double elapsed, const GenStart& g, const GenResult& result)
{
    pending_.trajectory = result.trajectory;
    pending_.effective = time + elapsed;
    pending_.start = g.joined ? g.startTime : pending_.effective;
    pending_.endsAtGoal = result.endsAtGoal;
    pending_.radius = g.radius;
    pending_.aligned = g.joined;
    hasPending_ = true;
    const BSplineTrajectory& traj = *result.trajectory;
    std::vector<Eigen::Vector3d> samples;
    for (double t = 0.0; t < traj.duration(); t += 0.1)
        samples.push_back(traj.position(t));
    samples.push_back(traj.position(traj.duration()));
    planned_.push_back(std::move(samples));
    keepLast(planned_, settings_.historyLimit);
}

void Replanner::adoptPending(double time)
{
    if (hasPending_ && time >= pending_.effective)
    {
        active_ = pending_;
        hasPending_ = false;
        holding_ = false;
        braking_ = false;
    }
    // A trajectory from rest is held at its t = 0 while the vehicle turns to face its way out.
    if (!holding_ && active_.trajectory && !active_.aligned)
    {
        if (std::abs(PDRegulator::angleDifference(heading(active_), odometry_.yaw)) >
                settings_.alignTolerance &&
            time - active_.effective < settings_.alignTimeout)
            active_.start = time;
        else
            active_.aligned = true;
    }
}

double Replanner::step(double time)
{
    const LatencyStopwatch stepWatch(settings_.clock);
    modelledSpent_ = 0.0;
    adoptPending(time);
    if (state_ == ReplannerState::Wait && !stepWait(time))
        return stepWatch.seconds() + modelledSpent_;
    if (state_ == ReplannerState::Gen)
        stepGen(time);
    else if (state_ == ReplannerState::Exec)
        stepExec(time);
    return stepWatch.seconds() + modelledSpent_;
}

bool Replanner::stepWait(double time)
{
    // After a failed Gen, retry once waitRetryPeriod has passed; after a sensor stop, as soon as depth and
    // odometry are live again (the stop itself was the wait: waiting longer only holds the vehicle).
    if (!hasGoal_ || !sensorsLive(time) ||
        (retryAfterWait_ && !sensorStop_ && time - waitSince_ < settings_.waitRetryPeriod))
        return false;
    if (goalOccupied())
    {
        clearGoal(time, "goal " + fmt(goal_) + " refused: occupied in the map");
        return false;
    }
    attempts_ = 0;
    transition(time, ReplannerState::Gen,
               retryAfterWait_ ? (sensorStop_ ? "have goal, sensors live again after the interruption"
                                              : "have goal, sensors live: retry after waiting")
                               : "have goal " + fmt(goal_));
    retryAfterWait_ = false;
    sensorStop_ = false;
    return true;
}

void Replanner::stopForSensors(double time, const std::string& reason)
{
    if (!settings_.brakeAlongTrajectory || !brakeAlong(time))
        hold(time);
    retryAfterWait_ = true;
    sensorStop_ = true;
    waitSince_ = time;
    transition(time, ReplannerState::Wait, reason);
}

void Replanner::stepGen(double time)
{
    const ReplannerSettings& s = settings_;
    if (!sensorsLive(time))
    {
        stopForSensors(time, "sensor stream interrupted while planning");
        return;
    }
    if (goalOccupied())
    {
        clearGoal(time, "goal " + fmt(goal_) + " became occupied in the updated map");
        return;
    }
    std::string why;
    bool generated = false;
    try
    {
        generated = generate(time, why);
    }
    catch (const std::exception& e)
    {
        // A stage refusing its input (e.g. a non-finite state) is a failed attempt, not a crash.
        why = std::string("exception: ") + e.what();
    }
    if (generated)
    {
        ++plans_;
        attempts_ = 0;
        passageMisses_ = 0;
        mapFresh_ = false;
        transition(time, ReplannerState::Exec,
                   "success: trajectory of " + fmt(pending_.trajectory->duration()) + " s" +
                       (pending_.endsAtGoal ? " to the goal" : " to the horizon") + " in " +
                       fmt(1e3 * cycles_.back().total, 1) + " ms");
        return;
    }
    notePassageFailure(time);
    if (routeMisses_ >= s.routeFailures && s.route.enabled)
    {
        clearGoal(time, "goal " + fmt(goal_) + " unreachable: no route to it in the known map (" +
                            std::to_string(routeMisses_) + " searches in a row)");
        routeMisses_ = 0;
        return;
    }
    const std::string attempt = "not successful (attempt " + std::to_string(attempts_ + 1) + " of " +
                                std::to_string(s.retryBudget + 1) + "): ";
    if (++attempts_ <= s.retryBudget && !holding_ && obstructionAhead(time).kind != Obstruction::None)
    {
        hold(time);
        transition(time, ReplannerState::Gen,
                   attempt + why + "; the trajectory being flown collides ahead: holding position");
    }
    else if (attempts_ > s.retryBudget)
    {
        hold(time);
        retryAfterWait_ = true;
        sensorStop_ = false;
        waitSince_ = time;
        transition(time, ReplannerState::Wait,
                   "no path found after " + std::to_string(attempts_) + " attempts: " + why);
    }
    else
        transition(time, ReplannerState::Gen, attempt + why);
}

void Replanner::notePassageFailure(double time)
{
    if (!settings_.route.enabled || settings_.passageFailures == 0 || routeMisses_ > 0 || !hasNarrowest_)
    {
        passageMisses_ = 0;
        return;
    }
    if (++passageMisses_ < settings_.passageFailures)
        return;
    passageMisses_ = 0;
    route_.avoid(narrowest_, 0.5);
    record({time, state_, state_,
            "route: avoiding the narrow place at " + fmt(narrowest_) + " (" +
                std::to_string(settings_.passageFailures) +
                " Gen cycles in a row without a plan through it)"});
}

bool Replanner::checkAhead(double time)
{
    const ReplannerSettings& s = settings_;
    const LatencyStopwatch check(s.clock);
    mapFresh_ = false;
    if (mapDirty_)
        updateMap();
    const Obstruction ahead = obstructionAhead(time);
    checks_.push_back(check.seconds());
    keepLast(checks_, settings_.historyLimit);
    if (ahead.kind == Obstruction::None)
        return false;
    if (ahead.distance < s.brakeDistance)
        hold(time);
    attempts_ = 0;
    const char* what =
        ahead.kind == Obstruction::UnseenGap ? "remaining trajectory passes unobserved space beside the map "
        : ahead.kind == Obstruction::Unseen  ? "remaining trajectory enters unobserved space "
                                             : "remaining trajectory collides with the updated map ";
    transition(time, ReplannerState::Gen,
               what + fmt(ahead.distance) + " m ahead at " + fmt(ahead.point) + " (vehicle at " +
                   fmt(odometry_.position) + ", yaw " + fmt(odometry_.yaw) + ")" +
                   (ahead.distance < s.brakeDistance ? " (holding position)" : ""));
    return true;
}

void Replanner::stepExec(double time)
{
    const ReplannerSettings& s = settings_;
    if (!sensorsLive(time))
    {
        const double depthGap = time - lastScan_, odometryGap = time - lastOdometry_;
        const bool depthLost = depthGap > s.sensorTimeout;
        stopForSensors(time, std::string("sensor stream interrupted (no ") +
                                 (depthLost ? "depth" : "odometry") + " for " +
                                 fmt(depthLost ? depthGap : odometryGap) + " s)");
        return;
    }
    const Flown* f = flownAt(time);
    if (!f && hasPending_)
        return; // the new trajectory takes effect once its planning latency passed
    if (!f)
    {
        attempts_ = 0;
        transition(time, ReplannerState::Gen, "no trajectory to execute");
        return;
    }
    const BSplineTrajectory& traj = *f->trajectory;
    const double tau = time - f->start;
    const Eigen::Vector3d end = traj.position(traj.duration());
    if (f->endsAtGoal && tau >= traj.duration() && (odometry_.position - goal_).norm() <= s.goalTolerance)
    {
        reached_ = true;
        hasGoal_ = false;
        hold(time);
        holdPosition_ = goal_;
        transition(time, ReplannerState::Wait,
                   "goal reached (" + fmt((odometry_.position - goal_).norm()) + " m from it)");
        return;
    }
    if (mapFresh_ && checkAhead(time))
        return;
    if (!f->endsAtGoal && (end - odometry_.position).norm() < s.replanDistance)
    {
        attempts_ = 0;
        transition(time, ReplannerState::Gen,
                   "horizon end near (" + fmt((end - odometry_.position).norm()) + " m left)");
        return;
    }
    if (f->endsAtGoal && tau >= traj.duration() + 3.0)
    {
        attempts_ = 0;
        transition(time, ReplannerState::Gen,
                   "trajectory finished " + fmt((odometry_.position - goal_).norm()) + " m from the goal");
    }
}

} // namespace ompl_mav
