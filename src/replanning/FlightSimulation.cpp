#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/replanning/FlightSimulation.h>

#include <ompl/util/RandomNumbers.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace ompl_mav
{

namespace
{
using Clock = std::chrono::steady_clock;

std::string fmt(const Eigen::Vector3d& p)
{
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f)", p.x(), p.y(), p.z());
    return buf;
}

void requirePositive(double v, const char* name)
{
    if (!(v > 0.0) || !std::isfinite(v))
        throw std::invalid_argument(std::string("FlightSimulation: ") + name +
                                    " must be finite and > 0, got " + std::to_string(v));
}

void requireNonNegative(double v, const char* name)
{
    if (!(v >= 0.0) || !std::isfinite(v))
        throw std::invalid_argument(std::string("FlightSimulation: ") + name +
                                    " must be finite and >= 0, got " + std::to_string(v));
}

void checkPoint(const World& world, const std::function<double(const Eigen::Vector3d&)>& distance,
                const Eigen::Vector3d& p, double radius, const char* what)
{
    if (!p.allFinite() || (p.array() < world.lower.array()).any() || (p.array() > world.upper.array()).any())
        throw std::invalid_argument(std::string(what) + " " + fmt(p) + " is outside the map bounds " +
                                    fmt(world.lower) + " - " + fmt(world.upper));
    if (distance(p) <= radius)
        throw std::invalid_argument(std::string(what) + " " + fmt(p) + " is inside an obstacle (within " +
                                    std::to_string(radius) + " m of one)");
}

std::string jsonEscape(const std::string& s)
{
    std::string out;
    for (char c : s)
    {
        if (c == '"' || c == '\\')
        {
            out += '\\';
            out += c;
        }
        else if (static_cast<unsigned char>(c) < 0x20)
        {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
            out += buf;
        }
        else
            out += c;
    }
    return out;
}

std::string num(double v)
{
    if (!std::isfinite(v))
        return "null";
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}
} // namespace

DurationStatistics DurationStatistics::of(std::vector<double> values)
{
    DurationStatistics s;
    s.count = values.size();
    if (values.empty())
        return s;
    std::sort(values.begin(), values.end());
    // Nearest-rank percentiles.
    auto rank = [&](double q)
    {
        const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
        return values[std::min(values.size() - 1, k == 0 ? 0 : k - 1)];
    };
    s.p50 = rank(0.50);
    s.p95 = rank(0.95);
    s.max = values.back();
    double sum = 0.0;
    for (double v : values)
        sum += v;
    s.mean = sum / static_cast<double>(values.size());
    return s;
}

FlightSimulation::FlightSimulation(const World& world, const FlightSettings& settings)
    : world_(world), settings_(settings)
{
    const FlightSettings& s = settings_;
    requirePositive(s.robotRadius, "robotRadius");
    requirePositive(s.timeConstant, "timeConstant");
    requirePositive(s.integrationRate, "integrationRate");
    requirePositive(s.odometryRate, "odometryRate");
    requirePositive(s.depthRate, "depthRate");
    requirePositive(s.maxFlightTime, "maxFlightTime");
    requirePositive(s.recordRate, "recordRate");
    requirePositive(s.hoverTimeout, "hoverTimeout");
    requireNonNegative(s.faults.dropoutLength, "dropout length");
    requireNonNegative(s.faults.dropoutPeriod, "dropout period");
    requireNonNegative(s.faults.odometryPositionNoise, "odometry position noise");
    requireNonNegative(s.faults.odometryVelocityNoise, "odometry velocity noise");
    if (s.faults.dropoutLength > 0.0 && s.faults.dropoutPeriod > 0.0 &&
        s.faults.dropoutLength >= s.faults.dropoutPeriod)
        throw std::invalid_argument("FlightSimulation: dropout length must be shorter than its period");
    if (world.boxes.empty() && world.cylinders.empty())
    {
        // A loaded map: its voxels are the truth the camera sees and collisions are measured against.
        if (!world.tree)
            throw std::invalid_argument("FlightSimulation: the world has neither shapes nor an OcTree");
        const auto si = makeSpaceInformation(world, s.robotRadius);
        auto checker = std::static_pointer_cast<const OctoMapValidityChecker>(si->getStateValidityChecker());
        truthSpace_ = si;
        truthChecker_ = checker;
        distance_ = [checker](const Eigen::Vector3d& p) { return checker->centreDistance(p); };
    }
    else
        distance_ = [&world](const Eigen::Vector3d& p) { return world.distanceToObstacles(p); };
    checkPoint(world, distance_, s.start, s.robotRadius, "start");
    checkPoint(world, distance_, s.goal, s.robotRadius, "goal");
    settings_.replanner.lower = world.lower;
    settings_.replanner.upper = world.upper;
    settings_.replanner.robotRadius = s.robotRadius;
}

FlightSettings demoFlightSettings()
{
    FlightSettings s;
    s.replanner.trajectory.vMax = 1.5;
    s.replanner.trajectory.aMax = 2.0;
    s.mapper.resolution = 0.2;
    s.mapper.maxRange = s.camera.maxRange;
    s.mapper.discretize = true;
    return s;
}

bool FlightSimulation::inDropout(double t) const
{
    const FlightFaults& f = settings_.faults;
    if (f.dropoutLength <= 0.0 || f.dropoutPeriod <= 0.0 || t < f.dropoutPeriod)
        return false;
    return std::fmod(t, f.dropoutPeriod) < f.dropoutLength;
}

FlightResult FlightSimulation::run(const std::function<void(const FlightStatus&)>& status)
{
    const Clock::time_point wallStart = Clock::now();
    const FlightSettings& s = settings_;
    FlightResult result;
    result.clock = s.replanner.clock;
    result.minClearance = std::numeric_limits<double>::infinity();

    ReplannerSettings replannerSettings = s.replanner;
    if (s.compensateLag)
        replannerSettings.stopTime = s.timeConstant;
    replannerSettings.camera = s.camera;
    Replanner replanner(replannerSettings);
    PDRegulatorGains gains = s.gains;
    if (s.compensateLag)
        gains.accelerationLead = s.timeConstant;
    PDRegulator regulator(gains);
    DepthCamera camera(s.camera, s.seed);
    OctoMapMapper mapper(s.mapper);
    ompl::RNG noise(s.seed + 7919u);

    const double dt = 1.0 / s.integrationRate;
    const double lag = 1.0 - std::exp(-dt / s.timeConstant);
    Eigen::Vector3d p = s.start, v = Eigen::Vector3d::Zero();
    double yaw = std::atan2(s.goal.y() - s.start.y(), s.goal.x() - s.start.x());
    double yawRate = 0.0;
    VelocityCommand cmd;
    RegulatorOdometry odom;
    odom.position = p;
    odom.yaw = yaw;
    double lastOdometry = -1e300;
    double nextOdometry = 0.0, nextDepth = 0.0, nextRecord = 0.0, nextStatus = 0.0, busyUntil = 0.0;
    bool inCollision = false, wasDropped = false;
    DepthScan scan;

    replanner.setGoal(0.0, s.goal);
    const auto steps = static_cast<long>(std::ceil(s.maxFlightTime * s.integrationRate));
    double t = 0.0;
    // The vehicle now, with `clearance` (m) and the diagnosis columns: the desired position's true
    // clearance and the vehicle's clearance in the Replanner's map.
    const auto sample = [&](double clearance)
    {
        const Eigen::Vector3d desired = replanner.desired(t).odometry.position;
        FlightSample f{t, p, v, yaw, desired, replanner.state(), clearance};
        f.desiredClearance = distance_(desired) - s.robotRadius;
        f.mapClearance = replanner.instanceMap().distance(p) - s.robotRadius;
        return f;
    };
    for (long k = 0; k <= steps; ++k)
    {
        t = static_cast<double>(k) * dt;
        const bool dropped = inDropout(t);
        if (dropped && !wasDropped)
            ++result.dropouts;
        wasDropped = dropped;

        if (t + 1e-9 >= nextOdometry)
        {
            nextOdometry += 1.0 / s.odometryRate;
            if (!dropped)
            {
                odom.position = p;
                odom.velocity = v;
                for (int a = 0; a < 3; ++a)
                {
                    if (s.faults.odometryPositionNoise > 0.0)
                        odom.position[a] += noise.gaussian(0.0, s.faults.odometryPositionNoise);
                    if (s.faults.odometryVelocityNoise > 0.0)
                        odom.velocity[a] += noise.gaussian(0.0, s.faults.odometryVelocityNoise);
                }
                odom.yaw = yaw;
                odom.yawRate = yawRate;
                lastOdometry = t;
                replanner.onOdometry(t, odom);
                cmd = regulator.compute(replanner.desired(t).odometry, odom);
            }
        }
        if (t - lastOdometry > s.hoverTimeout)
            cmd = VelocityCommand{};

        if (t + 1e-9 >= nextDepth)
        {
            nextDepth += 1.0 / s.depthRate;
            if (!dropped)
            {
                if (truthChecker_)
                    camera.scan(*world_.tree, DepthCamera::pose(p, yaw), scan);
                else
                    camera.scan(world_, DepthCamera::pose(p, yaw), scan);
                const Eigen::Vector3d error = odom.position - p;
                scan.origin += error;
                for (auto& q : scan.points)
                    q += error;
                const LatencyStopwatch insertion(replannerSettings.clock);
                mapper.insert(scan);
                result.mapping.push_back(insertion.seconds());
                ++result.scans;
                replanner.onMap(t, mapper.tree(), scan.origin, yaw);
            }
        }

        if (t >= busyUntil)
            busyUntil = t + replanner.step(t);
        if (replanner.goalReached())
        {
            result.reached = true;
            break;
        }
        if (!replanner.hasGoal() && replanner.state() == ReplannerState::Wait && k > 0)
        {
            result.failure =
                "the replanner dropped the goal: " +
                (replanner.transitions().empty() ? std::string("?") : replanner.transitions().back().reason);
            break;
        }

        // Vehicle: first-order lag of velocity and yaw rate to the command.
        const Eigen::Vector3d previous = p;
        const Eigen::Vector3d vOld = v;
        v += lag * (cmd.velocity - v);
        p += 0.5 * (v + vOld) * dt;
        const double yawRateOld = yawRate;
        yawRate += lag * (cmd.yawRate - yawRate);
        yaw = std::remainder(yaw + 0.5 * (yawRate + yawRateOld) * dt, 2.0 * 3.14159265358979323846);
        result.pathLength += (p - previous).norm();

        const double clearance = distance_(p) - s.robotRadius;
        const bool outside =
            (p.array() < world_.lower.array()).any() || (p.array() > world_.upper.array()).any();
        if (clearance < result.minClearance)
        {
            result.minClearance = clearance;
            result.closest = sample(clearance);
            result.closestInDropout = dropped;
        }
        const bool colliding = clearance < 0.0 || outside;
        if (colliding && !inCollision)
            ++result.collisions;
        inCollision = colliding;

        if (t + 1e-9 >= nextRecord)
        {
            nextRecord += 1.0 / s.recordRate;
            result.samples.push_back(sample(clearance));
        }
        if (status && t + 1e-9 >= nextStatus)
        {
            nextStatus += 0.25;
            status({t, p, replanner.state(), replanner.plans(), (p - s.goal).norm(), result.minClearance});
        }
    }
    result.flightTime = t;
    if (!result.reached && result.failure.empty())
        result.failure = "goal not reached within " + std::to_string(s.maxFlightTime) + " s";
    result.samples.push_back(sample(distance_(p) - s.robotRadius));
    result.plans = replanner.plans();
    result.replans = result.plans > 0 ? result.plans - 1 : 0;
    result.transitions = replanner.transitions();
    result.cycles = replanner.genCycles();
    result.execChecks = replanner.execChecks();
    result.planned = replanner.plannedTrajectories();
    result.wallTime = std::chrono::duration<double>(Clock::now() - wallStart).count();
    return result;
}

std::string flightSummaryJson(const FlightResult& r, const std::string& extra)
{
    std::ostringstream o;
    o << "{" << extra;
    o << "\"reached\": " << (r.reached ? "true" : "false") << ", \"failure\": \"" << jsonEscape(r.failure)
      << "\"";
    o << ", \"collisions\": " << r.collisions << ", \"min_clearance\": " << num(r.minClearance);
    o << ", \"flight_time\": " << num(r.flightTime) << ", \"path_length\": " << num(r.pathLength);
    o << ", \"plans\": " << r.plans << ", \"replans\": " << r.replans << ", \"scans\": " << r.scans
      << ", \"dropouts\": " << r.dropouts << ", \"wall_time\": " << num(r.wallTime);
    const FlightSample& c = r.closest;
    o << ", \"closest_approach\": {\"time\": " << num(c.time) << ", \"position\": [" << num(c.position.x())
      << ", " << num(c.position.y()) << ", " << num(c.position.z()) << "], \"velocity\": ["
      << num(c.velocity.x()) << ", " << num(c.velocity.y()) << ", " << num(c.velocity.z())
      << "], \"yaw\": " << num(c.yaw) << ", \"desired\": [" << num(c.desired.x()) << ", "
      << num(c.desired.y()) << ", " << num(c.desired.z()) << "], \"state\": \"" << toString(c.state)
      << "\", \"clearance\": " << num(c.clearance) << ", \"desired_clearance\": " << num(c.desiredClearance)
      << ", \"map_clearance\": " << num(c.mapClearance)
      << ", \"in_dropout\": " << (r.closestInDropout ? "true" : "false") << "}";
    std::vector<double> map, plan, smooth, traj, total, wall;
    for (const auto& c : r.cycles)
    {
        map.push_back(c.mapUpdate);
        plan.push_back(c.plan);
        smooth.push_back(c.smooth);
        traj.push_back(c.trajectory);
        total.push_back(c.total);
        wall.push_back(c.wall);
    }
    unsigned failed = 0;
    for (const auto& c : r.cycles)
        failed += c.success ? 0u : 1u;
    o << ", \"gen_cycles\": " << r.cycles.size() << ", \"failed_gen_cycles\": " << failed;
    auto stage = [&](const char* name, const std::vector<double>& v, bool comma)
    {
        const DurationStatistics st = DurationStatistics::of(v);
        o << "\"" << name << "\": {\"count\": " << st.count << ", \"p50_ms\": " << num(1e3 * st.p50)
          << ", \"p95_ms\": " << num(1e3 * st.p95) << ", \"max_ms\": " << num(1e3 * st.max) << "}"
          << (comma ? ", " : "");
    };
    // stage_times are on the Replanner's clock (stage_clock); cycle_wall is the same cycles' wall time.
    o << ", \"stage_clock\": \"" << toString(r.clock) << "\", \"stage_times\": {";
    stage("map_update", map, true);
    stage("plan", plan, true);
    stage("smooth", smooth, true);
    stage("trajectory", traj, true);
    stage("cycle", total, true);
    stage("cycle_wall", wall, true);
    stage("exec_check", r.execChecks, true);
    stage("octomap_insert", r.mapping, false);
    o << "}, \"transitions\": [";
    for (std::size_t i = 0; i < r.transitions.size(); ++i)
    {
        const auto& tr = r.transitions[i];
        o << (i ? ", " : "") << "{\"time\": " << num(tr.time) << ", \"from\": \"" << toString(tr.from)
          << "\", \"to\": \"" << toString(tr.to) << "\", \"reason\": \"" << jsonEscape(tr.reason) << "\"}";
    }
    o << "]}";
    return o.str();
}

void writeFlightCsv(const FlightResult& r, std::ostream& out)
{
    out << "t,x,y,z,vx,vy,vz,yaw,xd,yd,zd,state,clearance,desired_clearance,map_clearance\n";
    char buf[400];
    for (const auto& s : r.samples)
    {
        std::snprintf(buf, sizeof buf,
                      "%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%.4f,%.4f,%.4f\n", s.time,
                      s.position.x(), s.position.y(), s.position.z(), s.velocity.x(), s.velocity.y(),
                      s.velocity.z(), s.yaw, s.desired.x(), s.desired.y(), s.desired.z(), toString(s.state),
                      s.clearance, s.desiredClearance, s.mapClearance);
        out << buf;
    }
}

} // namespace ompl_mav
