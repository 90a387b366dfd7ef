#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/environment/ObstacleDistance.h>
#include <ompl_mav/planners/ClearanceObjective.h>
#include <ompl_mav/planners/MultiRRTstar.h>
#include <ompl_mav/replanning/LatencyClock.h>
#include <ompl_mav/replanning/MapMotionValidator.h>
#include <ompl_mav/replanning/MapValidityChecker.h>
#include <ompl_mav/replanning/Replanner.h>
#include <ompl_mav/smoothing/ILQRSmoother.h>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ompl_mav
{

namespace
{
std::string fmt(const Eigen::Vector3d& p)
{
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.2f, %.2f, %.2f)", p.x(), p.y(), p.z());
    return buf;
}

std::string fmt(double v, int precision = 2)
{
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*f", precision, v);
    return buf;
}

void setPosition(ob::State* s, const Eigen::Vector3d& p)
{
    double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    v[0] = p.x();
    v[1] = p.y();
    v[2] = p.z();
}

void requirePositive(double v, const char* name)
{
    if (!(v > 0.0) || !std::isfinite(v))
        throw std::invalid_argument(std::string("Replanner: setting ") + name +
                                    " must be finite and > 0, got " + std::to_string(v));
}

void requireNonNegative(double v, const char* name)
{
    if (!(v >= 0.0) || !std::isfinite(v))
        throw std::invalid_argument(std::string("Replanner: setting ") + name +
                                    " must be finite and >= 0, got " + std::to_string(v));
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

Replanner::Replanner(const ReplannerSettings& settings) : settings_(settings)
{
    const ReplannerSettings& s = settings_;
    if (!s.lower.allFinite() || !s.upper.allFinite() || !(s.lower.array() < s.upper.array()).all())
        throw std::invalid_argument("Replanner: bounds must be finite with lower < upper, got lower " +
                                    fmt(s.lower) + " upper " + fmt(s.upper));
    requirePositive(s.robotRadius, "robotRadius");
    requireNonNegative(s.planningMargin, "planningMargin");
    requireNonNegative(s.safetyClearance, "safetyClearance");
    requireNonNegative(s.clearanceWeight, "clearanceWeight");
    if (std::find(objectiveNames().begin(), objectiveNames().end(), s.objective) == objectiveNames().end())
        throw std::invalid_argument("Replanner: unknown objective '" + s.objective +
                                    "' (known: length, clearance)");
    if (s.objective == "clearance" && !(s.safetyClearance > 0.0))
        throw std::invalid_argument("Replanner: objective 'clearance' needs safetyClearance > 0");
    requirePositive(s.horizon, "horizon");
    requirePositive(s.planningTime, "planningTime");
    requirePositive(s.budgetWallFactor, "budgetWallFactor");
    requireNonNegative(s.smoothingTime, "smoothingTime");
    requireNonNegative(s.replanDistance, "replanDistance");
    requirePositive(s.goalTolerance, "goalTolerance");
    requirePositive(s.sensorTimeout, "sensorTimeout");
    requireNonNegative(s.joinLatency, "joinLatency");
    requireNonNegative(s.waitRetryPeriod, "waitRetryPeriod");
    requireNonNegative(s.brakeDistance, "brakeDistance");
    requireNonNegative(s.unseenLookahead, "unseenLookahead");
    requireNonNegative(s.unseenGap, "unseenGap");
    if (s.observedScans < 1 || s.observedScans > 64)
        throw std::invalid_argument("Replanner: setting observedScans must be in [1, 64], got " +
                                    std::to_string(s.observedScans));
    requirePositive(s.cameraHorizontalFov, "cameraHorizontalFov");
    requirePositive(s.cameraVerticalFov, "cameraVerticalFov");
    requirePositive(s.cameraRange, "cameraRange");
    requireNonNegative(s.cameraMinRange, "cameraMinRange");
    requireNonNegative(s.levelWeight, "levelWeight");
    requireNonNegative(s.climbFovFraction, "climbFovFraction");
    if (s.climbFovFraction * s.cameraVerticalFov >= 3.14159265358979323846)
        throw std::invalid_argument("Replanner: setting climbFovFraction times the vertical field of view "
                                    "must be below 180 deg, got " +
                                    std::to_string(s.climbFovFraction));
    requireNonNegative(s.stopTime, "stopTime");
    requireNonNegative(s.alignTolerance, "alignTolerance");
    requireNonNegative(s.alignLookAhead, "alignLookAhead");
    requireNonNegative(s.alignTimeout, "alignTimeout");
    if (!(s.mapRange <= 0.0 || std::isfinite(s.mapRange)))
        throw std::invalid_argument("Replanner: setting mapRange must be finite");
    if (s.mapRange <= 0.0)
        settings_.mapRange = s.horizon + 2.0;

    map_ = std::make_shared<InstanceMap>();
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds bounds(3);
    for (int a = 0; a < 3; ++a)
    {
        // The whole sphere stays inside the map.
        const double shrink = s.upper[a] - s.lower[a] > 4.0 * s.robotRadius ? s.robotRadius : 0.0;
        bounds.setLow(a, s.lower[a] + shrink);
        bounds.setHigh(a, s.upper[a] - shrink);
        planLower_[a] = s.lower[a] + shrink;
        planUpper_[a] = s.upper[a] - shrink;
    }
    space->setBounds(bounds);
    si_ = std::make_shared<ob::SpaceInformation>(space);
    checker_ = std::make_shared<MapValidityChecker>(si_, map_, s.robotRadius + s.planningMargin);
    si_->setStateValidityChecker(checker_);
    auto motions = std::make_shared<MapMotionValidator>(si_, checker_, 0.02);
    if (s.climbFovFraction > 0.0)
        maxSlope_ = std::tan(s.climbFovFraction * 0.5 * s.cameraVerticalFov);
    motions->setMaxSlope(maxSlope_, s.robotRadius);
    si_->setMotionValidator(motions);
    si_->setup();

    planner_ = std::make_shared<MultiRRTstar>(si_, s.instances);
    planner_->setSafetyClearance(s.safetyClearance);
    planner_->setShareCostBound(s.shareCostBound);
    // The horizon is applied by planningTarget(): every target is within reach, so AdaptiveRRTstar plans
    // exact paths (its own horizon mode ranks vertices by eq. (3), which ties along a straight line and
    // can end a path anywhere short of the horizon).
    planner_->setInstanceParameter("horizon", "0");
    planner_->setInstanceParameter("range", "1.5");
    // 30 ms budgets with the map's checker: session 3's planner (Karaman and Frazzoli's k constant, no
    // informed sampling). With OMPL's 16x larger k, 100-seed flights had 1-3 colliding flights, CPU p95
    // up to 120 ms and a drop-out flight stalling; without, 0 and 62-83 ms (docs/flight.md, session 4).
    planner_->setInstanceParameter("ompl_k_constant", "0");
    planner_->setInstanceParameter("informed_sampling", "0");
    // The flights of docs/flight.md (session 5) were measured with the plain k-nearest neighbourhood; the
    // neighbour radius (session 6) was measured on the 1 s benchmarks only.
    planner_->setInstanceParameter("neighbour_radius_factor", "0");
    planner_->setup();

    smoother_ = std::make_unique<ILQRSmoother>(si_);
    smoother_->setObstacleDistance(map_);
    smoother_->setRobotRadius(s.robotRadius + s.planningMargin);
    smoother_->setCruiseSpeed(std::min(1.0, s.trajectory.vMax));
}

Replanner::~Replanner() = default;

ob::PlannerTerminationCondition Replanner::budgetCondition(double budget, unsigned threads) const
{
    return latencyTerminationCondition(settings_.clock, budget, settings_.budgetWallFactor * budget + 0.5,
                                       threads);
}

void Replanner::transition(double time, ReplannerState to, const std::string& reason)
{
    transitions_.push_back({time, state_, to, reason});
    OMPL_DEBUG("Replanner %.2f s: %s -> %s (%s)", time, toString(state_), toString(to), reason.c_str());
    state_ = to;
}

bool Replanner::setGoal(double time, const Eigen::Vector3d& goal)
{
    const ReplannerSettings& s = settings_;
    if (!goal.allFinite() || (goal.array() < s.lower.array()).any() || (goal.array() > s.upper.array()).any())
    {
        transitions_.push_back({time, state_, state_,
                                "goal " + fmt(goal) + " refused: outside the map bounds " + fmt(s.lower) +
                                    " - " + fmt(s.upper)});
        return false;
    }
    const Eigen::Vector3d previous = goal_;
    const bool had = hasGoal_;
    goal_ = goal;
    if (goalOccupied())
    {
        goal_ = previous;
        transitions_.push_back({time, state_, state_, "goal " + fmt(goal) + " refused: occupied in the map"});
        return false;
    }
    hasGoal_ = true;
    reached_ = false;
    retryAfterWait_ = false;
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
        transitions_.push_back({time, state_, state_, reason});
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
    if (origin.allFinite() && std::isfinite(yaw))
    {
        scans_[scanNext_] = {origin, yaw};
        scanNext_ = (scanNext_ + 1) % scans_.size();
        scanCount_ = std::min<std::size_t>(scanCount_ + 1,
                                           std::min<std::size_t>(scans_.size(), settings_.observedScans));
    }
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

void Replanner::updateMap(double /*time*/)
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

void Replanner::hold(double /*time*/)
{
    holding_ = true;
    hasPending_ = false;
    holdSet_ = true;
    holdPosition_ = odometry_.position;
    holdYaw_ = odometry_.yaw;
    const Eigen::Vector3d stop = odometry_.position + settings_.stopTime * odometry_.velocity;
    if (!stop.allFinite() || !map_)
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
        if (map_->distance(q) <= free || !inPlanningBounds(q))
            break;
        holdPosition_ = q;
    }
}

bool Replanner::inPlanningBounds(const Eigen::Vector3d& p) const
{
    return (p.array() >= planLower_.array()).all() && (p.array() <= planUpper_.array()).all();
}

Eigen::Vector3d Replanner::intoPlanningBounds(const Eigen::Vector3d& p) const
{
    const Eigen::Vector3d inset = (0.5 * (planUpper_ - planLower_)).cwiseMin(Eigen::Vector3d::Constant(0.01));
    return p.cwiseMax(planLower_ + inset).cwiseMin(planUpper_ - inset);
}

bool Replanner::observed(const Eigen::Vector3d& p) const
{
    const double tanH = std::tan(0.5 * settings_.cameraHorizontalFov);
    const double tanV = std::tan(0.5 * settings_.cameraVerticalFov);
    const bool checkVertical = settings_.unseenVertical;
    for (std::size_t k = 0; k < scanCount_; ++k)
    {
        const ScanPose& pose = scans_[(scanNext_ + scans_.size() - 1 - k) % scans_.size()];
        const Eigen::Vector3d r = p - pose.origin;
        const double c = std::cos(pose.yaw), sn = std::sin(pose.yaw);
        const double forward = c * r.x() + sn * r.y();
        const double left = -sn * r.x() + c * r.y();
        // (the vertical field of view is required unless unseenVertical is off: the planned motions keep
        // within it, see climbFovFraction)
        if (forward < settings_.cameraMinRange || forward > settings_.cameraRange ||
            std::abs(left) > forward * tanH || (checkVertical && std::abs(r.z()) > forward * tanV))
            continue;
        // In the field of view; seen unless an occupied voxel lies on the line of sight (sphere tracing
        // with the map's exact distance).
        const double length = r.norm();
        const Eigen::Vector3d dir = r / length;
        bool clear = true;
        for (double t = 0.0; t < length;)
        {
            const double d = map_->distance(pose.origin + t * dir);
            if (d < 0.02)
            {
                clear = false;
                break;
            }
            t += d;
        }
        if (clear)
            return true;
    }
    return false;
}

bool Replanner::gapObserved(const Eigen::Vector3d& p, Eigen::Vector3d& where) const
{
    const ReplannerSettings& s = settings_;
    if (s.unseenGap <= 0.0)
        return true;
    ObstacleProximity nearest{};
    if (map_->nearest(p, 1, &nearest) == 0 || nearest.distance >= s.robotRadius + s.unseenGap)
        return true;
    Eigen::Vector3d towards = nearest.closestPoint - p;
    if (towards.norm() < 1e-9)
        return false;
    towards.normalize();
    // The sphere's point towards the nearest voxel, and the two 45 deg either side about the vertical.
    const double c = std::sqrt(0.5);
    const Eigen::Vector3d turned[3] = {
        towards,
        Eigen::Vector3d(c * towards.x() - c * towards.y(), c * towards.x() + c * towards.y(), towards.z()),
        Eigen::Vector3d(c * towards.x() + c * towards.y(), -c * towards.x() + c * towards.y(), towards.z())};
    for (const Eigen::Vector3d& u : turned)
    {
        const Eigen::Vector3d q = p + s.robotRadius * u;
        if (!observed(q))
        {
            where = q;
            return false;
        }
    }
    return true;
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
        if (!inPlanningBounds(q))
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

DesiredState Replanner::desired(double time) const
{
    DesiredState d;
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

double Replanner::collisionAhead(double time) const
{
    const Flown* f = flownAt(time);
    if (!f)
        return std::numeric_limits<double>::infinity();
    const BSplineTrajectory& traj = *f->trajectory;
    const double threshold =
        std::min(settings_.robotRadius + 0.5 * settings_.planningMargin, f->radius - 0.01);
    // (not while a trajectory from rest waits for the vehicle to turn to it: it does not move yet)
    const bool checkUnseen = settings_.unseenLookahead > 0.0 && scanCount_ > 0 && f->aligned;
    aheadUnseen_ = false;
    aheadGap_ = false;
    const double dt = 0.05 / std::max(0.1, settings_.trajectory.vMax);
    double along = 0.0;
    Eigen::Vector3d last = traj.position(std::clamp(time - f->start, 0.0, traj.duration()));
    for (double tau = std::max(0.0, time - f->start);; tau += dt)
    {
        const double t = std::min(tau, traj.duration());
        const Eigen::Vector3d p = traj.position(t);
        along += (p - last).norm();
        last = p;
        if (map_->distance(p) <= threshold)
        {
            aheadPoint_ = p;
            return along;
        }
        // Unknown space counts as free for planning (as in the paper), but the vehicle does not fly into
        // space the camera has not observed: within unseenLookahead of the vehicle (beyond its own sphere)
        // a sample whose voxel is unknown in the OcTree counts as a collision there.
        // "Beyond its own sphere" is beyond its own column: a point straight above or below the vehicle is
        // at the apex of every scan's wedge and never counts as seen (a vertical descent braked at 0.3 m
        // for 60 s, creeping down).
        const Eigen::Vector3d off = p - odometry_.position;
        const double own = off.head<2>().norm();
        if (checkUnseen && along <= settings_.unseenLookahead && own > settings_.robotRadius)
        {
            Eigen::Vector3d gap;
            if (!observed(p))
            {
                aheadUnseen_ = true;
                aheadPoint_ = p;
                return along;
            }
            // (the gap of a sample less than a diameter ahead is beside the camera, which cannot see it;
            // the check a scan earlier covered it, and the vehicle can still stop before it)
            if (own > 2.0 * settings_.robotRadius && !gapObserved(p, gap))
            {
                aheadUnseen_ = true;
                aheadGap_ = true;
                aheadPoint_ = gap;
                return along;
            }
        }
        if (t >= traj.duration())
            break;
    }
    return std::numeric_limits<double>::infinity();
}

bool Replanner::generate(double time, std::string& why)
{
    const ReplannerSettings& s = settings_;
    const LatencyStopwatch cycleWatch(s.clock);
    const auto wallStart = std::chrono::steady_clock::now();
    GenCycleTiming timing;
    timing.time = time;
    auto finish = [&](bool ok)
    {
        timing.total = cycleWatch.seconds();
        timing.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
        timing.success = ok;
        cycles_.push_back(timing);
        checker_->setRadius(s.robotRadius + s.planningMargin);
        return ok;
    };

    // 1. InstanceMap around the vehicle.
    LatencyStopwatch stage(s.clock);
    const bool newScan = mapDirty_;
    updateMap(time);
    timing.mapUpdate = stage.seconds();

    // 2. Where the new trajectory starts: on the one being flown, joinLatency ahead, or at rest here.
    // (holding: where the vehicle comes to rest, which it is flying to)
    Eigen::Vector3d start = holding_ && holdSet_ ? holdPosition_ : odometry_.position;
    Eigen::Vector3d v0 = Eigen::Vector3d::Zero(), a0 = Eigen::Vector3d::Zero();
    bool joined = false;
    double startTime = time;
    Eigen::Vector3d planStart = start;
    if (const Flown* f = flownAt(time))
    {
        const double tau = time + s.joinLatency - f->start;
        if (tau < f->trajectory->duration())
        {
            start = f->trajectory->position(tau);
            v0 = f->trajectory->velocity(tau);
            a0 = f->trajectory->acceleration(tau);
            joined = true;
            startTime = time + s.joinLatency;
            // Plan from a little further along the trajectory being flown, so that the new trajectory
            // leaves the join along v0 for a while before it turns (a sharp turn right at the join cannot
            // be followed at speed).
            planStart = start;
            const double lead = tau + s.leadTime;
            if (lead < f->trajectory->duration())
            {
                const Eigen::Vector3d q = f->trajectory->position(lead);
                if (map_->distance(q) > s.robotRadius + s.planningMargin && (q - start).norm() > 0.05)
                    planStart = q;
            }
        }
        else
            start = f->trajectory->position(f->trajectory->duration());
    }
    if (!joined)
        planStart = start;
    if (!start.allFinite())
    {
        why = "start " + fmt(start) + " is not finite";
        return finish(false);
    }
    // A start outside the planning bounds (the sphere leaves the map: e.g. a stop overshooting towards
    // the floor) is an invalid start for every solve: a flight held there for ever. Plan from the lead
    // point only if it is inside; at rest, first move just inside the bounds and plan from there.
    if (joined && !inPlanningBounds(planStart))
        planStart = start;
    if (!inPlanningBounds(planStart))
    {
        const Eigen::Vector3d inside = intoPlanningBounds(start);
        if (joined)
            hold(time); // next cycle plans from rest
        else
        {
            holding_ = true;
            hasPending_ = false;
            holdSet_ = true;
            holdPosition_ = inside;
        }
        why = "start " + fmt(planStart) + " is outside the planning bounds " + fmt(planLower_) + " - " +
              fmt(planUpper_) + (joined ? ": holding position" : ": moving inside them to " + fmt(inside));
        return finish(false);
    }
    // A start closer than radius + margin to the updated map (the map moved, or the vehicle drifted).
    const double startDistance = std::min(map_->distance(start), map_->distance(planStart));
    // (at rest, a start with less than 4 cm to spare is moved too: the tree of a sphere that just touches
    // the planning clearance hardly grows either)
    if (startDistance <= s.robotRadius + s.planningMargin + (joined ? 0.0 : 0.04))
    {
        // At rest (or holding): first move straight away from the nearest voxel to where the planning
        // clearance is kept, and plan from there. Planning from a sphere that touches the map fails: every
        // motion with a component towards the obstacle is invalid at once, and the sampler aims at the
        // target, which usually lies beyond it (flights held for ever with every solve's tree at 1
        // vertex).
        Eigen::Vector3d escape;
        if (!joined && escapePoint(start, escape) && (escape - start).norm() > 0.01)
        {
            holding_ = true;
            hasPending_ = false;
            holdSet_ = true;
            holdPosition_ = escape;
            why = "start " + fmt(start) + " is " + fmt(startDistance) +
                  " m from the map (less than radius + margin): moving away from it to " + fmt(escape);
            return finish(false);
        }
        // Joined to the trajectory being flown: plan with the margin it still has, as long as the vehicle
        // itself is free. The map's voxels cover surfaces conservatively (up to half a voxel diagonal), so
        // a map distance below the radius need not be a collision: down to half the vehicle's radius.
        if (startDistance - 0.02 < 0.5 * s.robotRadius)
        {
            why = "start " + fmt(start) + " is in collision with the map (distance " + fmt(startDistance) +
                  " m)";
            return finish(false);
        }
        checker_->setRadius(startDistance - 0.02);
    }

    // 3. MultiRRTstar towards the goal, or, beyond the horizon, towards the freest point on the horizon.
    stage.restart();
    bool towardsGoal = true;
    const Eigen::Vector3d target = planningTarget(planStart, towardsGoal);
    // A retry after the planner found nothing, from the same start to the same target on the same map and
    // radius, continues the instances' trees (OMPL's repeated solve()) with one more budget; otherwise the
    // k-th retry is a fresh problem with (k + 1) budgets (capping that at 2 budgets kept every cycle short
    // but dropped forest flight success from ~97 % to 86 %: dense forests need the longer searches).
    const bool resume = attempts_ > 0 && plannerFailed_ && !newScan && planStart == lastPlanStart_ &&
                        target == lastTarget_ && checker_->radius() == lastRadius_;
    if (!resume)
    {
        // A fresh problem (another start, target, radius or map): AdaptiveRRTstar keeps its tree when the
        // start is unchanged (a vehicle holding still), but that tree was checked against an older map;
        // start afresh. (Keeping it left flights holding for ever with every solve timing out.)
        planner_->clear();
        auto pdef = std::make_shared<ob::ProblemDefinition>(si_);
        ob::State* st = si_->allocState();
        setPosition(st, planStart);
        pdef->addStartState(st);
        setPosition(st, target);
        pdef->setGoalState(st, 1e-3);
        si_->freeState(st);
        pdef->setOptimizationObjective(planningObjective());
        planner_->setProblemDefinition(pdef);
        lastPlanStart_ = planStart;
        lastTarget_ = target;
        lastRadius_ = checker_->radius();
    }
    timing.resumed = resume;
    const double budget = s.planningTime * (resume ? 1.0 : 1.0 + attempts_);
    const ob::PlannerStatus status = planner_->solve(budgetCondition(budget, planner_->getInstanceCount()));
    timing.plan = stage.seconds();
    plannerFailed_ =
        !(status == ob::PlannerStatus::EXACT_SOLUTION || status == ob::PlannerStatus::APPROXIMATE_SOLUTION) ||
        planner_->selectedIndex() < 0;
    if (plannerFailed_)
    {
        why = std::string("MultiRRTstar: ") + status.asString() + " from " + fmt(planStart) + " (clearance " +
              fmt(map_->distance(planStart) - checker_->radius()) + " m) to " + fmt(target) + " (clearance " +
              fmt(map_->distance(target) - checker_->radius()) + " m)";
        return finish(false);
    }

    // 4-5. Smooth the selected path and fit the trajectory; reject the selection when that fails.
    std::shared_ptr<BSplineTrajectory> trajectory;
    bool endsAtGoal = false;
    const std::size_t candidates = planner_->candidates().size();
    for (std::size_t attempt = 0; attempt < candidates && !trajectory; ++attempt)
    {
        const ParallelPlan::Candidate& c = planner_->candidates()[planner_->selectedIndex()];
        if (c.rejected || c.clearance <= 0.0)
            break;
        // An approximate path (the target was not reached) must at least bring the vehicle closer to it.
        if (!c.exact && (planStart - target).norm() - c.goalDistance < s.minProgress)
        {
            plannerFailed_ = true; // the search found no way on: a retry may continue it
            why = "best path gets only " + fmt((planStart - target).norm() - c.goalDistance) +
                  " m closer to the target";
            break;
        }
        og::PathGeometric raw(*c.path);
        if (planStart != start)
        {
            ob::State* js = si_->allocState();
            setPosition(js, start);
            raw.prepend(js);
            si_->freeState(js);
        }
        endsAtGoal =
            towardsGoal && (MapValidityChecker::position(raw.getStates().back()) - goal_).norm() < 1e-3;
        if (raw.length() < 0.05 && !endsAtGoal)
        {
            why = "selected path is shorter than 5 cm";
            if (!planner_->rejectSelected() && planner_->selectedIndex() < 0)
                break;
            continue;
        }
        og::PathGeometric smoothed(raw);
        stage.restart();
        bool changed = false;
        if (s.smoothingTime > 0.0 && smoothed.getStateCount() >= 3)
        {
            try
            {
                changed = smoother_->smooth(smoothed, budgetCondition(s.smoothingTime, 1));
            }
            catch (const std::exception& e)
            {
                OMPL_WARN("Replanner: smoothing failed (%s); using the unsmoothed path", e.what());
                changed = false;
            }
        }
        timing.smooth += stage.seconds();
        stage.restart();
        // Cruise a little below vMax so that later joins (whose first knot interval is fixed by the start
        // state) stay within the limits; then retry at the full limit.
        for (int variant = changed ? 0 : 2; variant < 4 && !trajectory; ++variant)
        {
            BSplineTrajectoryOptions options = s.trajectory;
            if (variant % 2 == 0)
                options.vMax *= 0.95;
            try
            {
                trajectory =
                    std::make_shared<BSplineTrajectory>(variant < 2 ? smoothed : raw, options, v0, a0);
                // The smoother may straighten a path that the slope limit made gentle into a steeper
                // one beyond the camera's view: then fit the raw path instead (kept if it is steep too).
                if (variant < 2 && maxSlope_ > 0.0 && steepestChord(*trajectory) > maxTrajectorySlope())
                {
                    trajectory.reset();
                    variant = 1;
                }
            }
            catch (const std::exception& e)
            {
                why = std::string("trajectory: ") + e.what();
            }
        }
        timing.trajectory += stage.seconds();
        if (!trajectory)
        {
            const bool safe = planner_->rejectSelected();
            const int sel = planner_->selectedIndex();
            if (sel < 0 || planner_->candidates()[sel].rejected ||
                (!safe && planner_->candidates()[sel].clearance <= 0))
                break;
        }
    }
    if (!trajectory)
    {
        if (why.empty())
            why = "no usable candidate path";
        return finish(false);
    }

    const double elapsed = cycleWatch.seconds();
    pending_.trajectory = trajectory;
    pending_.effective = time + elapsed;
    pending_.start = joined ? startTime : pending_.effective;
    pending_.endsAtGoal = endsAtGoal;
    pending_.radius = checker_->radius();
    pending_.aligned = joined;
    hasPending_ = true;
    std::vector<Eigen::Vector3d> samples;
    for (double t = 0.0; t < trajectory->duration(); t += 0.1)
        samples.push_back(trajectory->position(t));
    samples.push_back(trajectory->position(trajectory->duration()));
    planned_.push_back(std::move(samples));
    why.clear();
    return finish(true);
}

ob::OptimizationObjectivePtr Replanner::planningObjective() const
{
    if (settings_.objective == "length")
        return std::make_shared<ob::PathLengthOptimizationObjective>(si_);
    ClearanceObjective::Settings objective;
    objective.robotRadius = checker_->radius();
    objective.safetyClearance = settings_.safetyClearance;
    objective.weight = settings_.clearanceWeight;
    return std::make_shared<ClearanceObjective>(si_, std::shared_ptr<const ObstacleDistance>(map_),
                                                objective);
}

double Replanner::maxTrajectorySlope() const
{
    // Most of the camera's vertical half field of view (the planned motions keep climbFovFraction of it).
    return std::tan(0.9 * 0.5 * settings_.cameraVerticalFov);
}

double Replanner::steepestChord(const BSplineTrajectory& traj) const
{
    // Chords over 0.5 s (about the unseen check's look-ahead at cruise speed) that leave the own column.
    constexpr double step = 0.1, window = 0.5;
    double steepest = 0.0;
    for (double t = 0.0; t + window <= traj.duration(); t += step)
    {
        const Eigen::Vector3d d = traj.position(t + window) - traj.position(t);
        const double horizontal = d.head<2>().norm();
        if (horizontal > settings_.robotRadius)
            steepest = std::max(steepest, std::abs(d.z()) / horizontal);
    }
    return steepest;
}

Eigen::Vector3d Replanner::planningTarget(const Eigen::Vector3d& start, bool& towardsGoal) const
{
    const ReplannerSettings& s = settings_;
    const Eigen::Vector3d toGoal = goal_ - start;
    towardsGoal = toGoal.norm() <= s.horizon;
    if (towardsGoal)
        return goal_;
    // The authors' rule: the freest point on rings around the horizon point, nearest ring first; the
    // horizon shrinks when a whole disc is blocked.
    const Eigen::Vector3d d = toGoal.normalized();
    Eigen::Vector3d u = d.cross(Eigen::Vector3d::UnitZ());
    if (u.norm() < 1e-6)
        u = Eigen::Vector3d::UnitX();
    u.normalize();
    const Eigen::Vector3d w = d.cross(u).normalized();
    const double free = s.robotRadius + s.planningMargin;
    const Eigen::Vector3d lo = s.lower.array() + free, hi = s.upper.array() - free;
    constexpr double kPi = 3.14159265358979323846;
    Eigen::Vector3d fallback = start + s.horizon * d;
    for (double shrink : {1.0, 0.8, 0.6, 0.4})
    {
        const Eigen::Vector3d centre = start + shrink * s.horizon * d;
        for (double ring : {0.0, 0.4, 0.8, 1.2, 1.6, 2.0, 2.5, 3.0})
        {
            double best = -std::numeric_limits<double>::infinity();
            Eigen::Vector3d bestPoint = centre;
            const int count = ring == 0.0 ? 1 : 16;
            for (int k = 0; k < count; ++k)
            {
                const double a = 2.0 * kPi * k / count;
                const Eigen::Vector3d p = centre + ring * (std::cos(a) * u + std::sin(a) * w);
                if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any())
                    continue;
                // (a target steeper than the planned motions may climb is out of direct reach)
                if (maxSlope_ > 0.0 && std::abs(p.z() - start.z()) > maxSlope_ * (p - start).head<2>().norm())
                    continue;
                const double c = map_->distance(p) - free;
                if (!(c > s.safetyClearance))
                    continue;
                // Freest, capped at 1 m so that open space ties, and level with the horizon point.
                const double score = std::min(c, 1.0) - s.levelWeight * std::abs(p.z() - centre.z());
                if (score > best)
                {
                    best = score;
                    bestPoint = p;
                }
            }
            if (std::isfinite(best))
                return bestPoint;
        }
    }
    return fallback;
}

double Replanner::step(double time)
{
    const LatencyStopwatch stepWatch(settings_.clock);
    const ReplannerSettings& s = settings_;
    if (hasPending_ && time >= pending_.effective)
    {
        active_ = pending_;
        hasPending_ = false;
        holding_ = false;
    }
    // A trajectory from rest is held at its t = 0 while the vehicle turns to face its way out.
    if (!holding_ && active_.trajectory && !active_.aligned)
    {
        if (std::abs(PDRegulator::angleDifference(heading(active_), odometry_.yaw)) > s.alignTolerance &&
            time - active_.effective < s.alignTimeout)
            active_.start = time;
        else
            active_.aligned = true;
    }

    if (state_ == ReplannerState::Wait)
    {
        // After a failed Gen, retry once waitRetryPeriod has passed; after a sensor stop, as soon as depth
        // and odometry are live again (the stop itself was the wait: waiting longer only holds the vehicle).
        if (!hasGoal_ || !sensorsLive(time) ||
            (retryAfterWait_ && !sensorStop_ && time - waitSince_ < s.waitRetryPeriod))
            return stepWatch.seconds();
        if (goalOccupied())
        {
            clearGoal(time, "goal " + fmt(goal_) + " refused: occupied in the map");
            return stepWatch.seconds();
        }
        attempts_ = 0;
        transition(time, ReplannerState::Gen,
                   retryAfterWait_ ? (sensorStop_ ? "have goal, sensors live again after the interruption"
                                                  : "have goal, sensors live: retry after waiting")
                                   : "have goal " + fmt(goal_));
        retryAfterWait_ = false;
        sensorStop_ = false;
    }

    if (state_ == ReplannerState::Gen)
    {
        if (!sensorsLive(time))
        {
            hold(time);
            retryAfterWait_ = true;
            sensorStop_ = true;
            waitSince_ = time;
            transition(time, ReplannerState::Wait, "sensor stream interrupted while planning");
            return stepWatch.seconds();
        }
        if (goalOccupied())
        {
            clearGoal(time, "goal " + fmt(goal_) + " became occupied in the updated map");
            return stepWatch.seconds();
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
            checker_->setRadius(s.robotRadius + s.planningMargin);
        }
        if (generated)
        {
            ++plans_;
            attempts_ = 0;
            mapFresh_ = false;
            const GenCycleTiming& c = cycles_.back();
            transition(time, ReplannerState::Exec,
                       "success: trajectory of " + fmt(pending_.trajectory->duration()) + " s" +
                           (pending_.endsAtGoal ? " to the goal" : " to the horizon") + " in " +
                           fmt(1e3 * c.total, 1) + " ms");
        }
        else if (++attempts_ <= s.retryBudget && !holding_ && std::isfinite(collisionAhead(time)))
        {
            hold(time);
            transition(time, ReplannerState::Gen,
                       "not successful (attempt " + std::to_string(attempts_) + " of " +
                           std::to_string(s.retryBudget + 1) + "): " + why +
                           "; the trajectory being flown collides ahead: holding position");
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
            transition(time, ReplannerState::Gen,
                       "not successful (attempt " + std::to_string(attempts_) + " of " +
                           std::to_string(s.retryBudget + 1) + "): " + why);
        return stepWatch.seconds();
    }

    if (state_ == ReplannerState::Exec)
    {
        if (!sensorsLive(time))
        {
            hold(time);
            retryAfterWait_ = true;
            sensorStop_ = true;
            waitSince_ = time;
            const double depthGap = time - lastScan_, odometryGap = time - lastOdometry_;
            const bool depthLost = depthGap > s.sensorTimeout;
            transition(time, ReplannerState::Wait,
                       std::string("sensor stream interrupted (no ") + (depthLost ? "depth" : "odometry") +
                           " for " + fmt(depthLost ? depthGap : odometryGap) + " s)");
            return stepWatch.seconds();
        }
        const Flown* f = flownAt(time);
        if (!f && hasPending_)
            return stepWatch.seconds(); // the new trajectory takes effect once its planning latency passed
        if (!f)
        {
            attempts_ = 0;
            transition(time, ReplannerState::Gen, "no trajectory to execute");
            return stepWatch.seconds();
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
            return stepWatch.seconds();
        }
        if (mapFresh_)
        {
            const LatencyStopwatch check(s.clock);
            mapFresh_ = false;
            if (mapDirty_)
                updateMap(time);
            const double ahead = collisionAhead(time);
            checks_.push_back(check.seconds());
            if (std::isfinite(ahead))
            {
                if (ahead < s.brakeDistance)
                    hold(time);
                attempts_ = 0;
                transition(
                    time, ReplannerState::Gen,
                    std::string(aheadGap_ ? "remaining trajectory passes unobserved space beside the map "
                                : aheadUnseen_ ? "remaining trajectory enters unobserved space "
                                               : "remaining trajectory collides with the updated map ") +
                        fmt(ahead) + " m ahead at " + fmt(aheadPoint_) + " (vehicle at " +
                        fmt(odometry_.position) + ", yaw " + fmt(odometry_.yaw) + ")" +
                        (ahead < s.brakeDistance ? " (holding position)" : ""));
                return stepWatch.seconds();
            }
        }
        if (!f->endsAtGoal && (end - odometry_.position).norm() < s.replanDistance)
        {
            attempts_ = 0;
            transition(time, ReplannerState::Gen,
                       "horizon end near (" + fmt((end - odometry_.position).norm()) + " m left)");
            return stepWatch.seconds();
        }
        if (f->endsAtGoal && tau >= traj.duration() + 3.0)
        {
            attempts_ = 0;
            transition(time, ReplannerState::Gen,
                       "trajectory finished " + fmt((odometry_.position - goal_).norm()) +
                           " m from the goal");
        }
    }
    return stepWatch.seconds();
}

} // namespace ompl_mav
