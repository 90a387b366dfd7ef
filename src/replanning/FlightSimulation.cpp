#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/replanning/FlightSimulation.h>
#include <ompl_mav/util/Arguments.h>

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

void checkPoint(const World& world, const std::function<double(const Eigen::Vector3d&)>& distance,
                const Eigen::Vector3d& p, double radius, const std::string& what)
{
    if (!p.allFinite() || (p.array() < world.lower.array()).any() || (p.array() > world.upper.array()).any())
        throw std::invalid_argument(what + " " + fmt(p) + " is outside the map bounds " + fmt(world.lower) +
                                    " - " + fmt(world.upper));
    if (distance(p) <= radius)
        throw std::invalid_argument(what + " " + fmt(p) + " is inside an obstacle (within " +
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
    args::requirePositive("FlightSimulation", "robotRadius", s.robotRadius);
    args::requirePositive("FlightSimulation", "timeConstant", s.timeConstant);
    args::requirePositive("FlightSimulation", "integrationRate", s.integrationRate);
    args::requirePositive("FlightSimulation", "odometryRate", s.odometryRate);
    args::requirePositive("FlightSimulation", "depthRate", s.depthRate);
    args::requirePositive("FlightSimulation", "maxFlightTime", s.maxFlightTime);
    args::requirePositive("FlightSimulation", "recordRate", s.recordRate);
    args::requirePositive("FlightSimulation", "hoverTimeout", s.hoverTimeout);
    args::requireNonNegative("FlightSimulation", "dropout length", s.faults.dropoutLength);
    args::requireNonNegative("FlightSimulation", "dropout period", s.faults.dropoutPeriod);
    args::requireNonNegative("FlightSimulation", "odometry position noise", s.faults.odometryPositionNoise);
    args::requireNonNegative("FlightSimulation", "odometry velocity noise", s.faults.odometryVelocityNoise);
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
    for (std::size_t k = 0; k < s.nextGoals.size(); ++k)
        checkPoint(world, distance_, s.nextGoals[k], s.robotRadius, "next goal " + std::to_string(k));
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
    // the camera's hits lie exactly on the world's surfaces: mark the voxel behind each
    // (OctoMapMapperSettings)
    s.mapper.surfaceDepth = 0.001;
    return s;
}

double flightMapResolution(const World& world)
{
    return world.name == "office" || world.name == "storeys" ? 0.1 : demoFlightSettings().mapper.resolution;
}

namespace
{
/** Whether the sensors are in a drop-out at time t (s). */
bool inDropout(const FlightFaults& f, double t)
{
    if (f.dropoutLength <= 0.0 || f.dropoutPeriod <= 0.0 || t < f.dropoutPeriod)
        return false;
    return std::fmod(t, f.dropoutPeriod) < f.dropoutLength;
}

ReplannerSettings replannerSettingsOf(const FlightSettings& s)
{
    ReplannerSettings r = s.replanner;
    if (s.compensateLag)
        r.stopTime = s.timeConstant;
    r.camera = s.camera;
    return r;
}

PDRegulatorGains gainsOf(const FlightSettings& s)
{
    PDRegulatorGains gains = s.gains;
    if (s.compensateLag)
        gains.accelerationLead = s.timeConstant;
    const double needed = s.replanner.trajectory.vMax + s.timeConstant * s.replanner.trajectory.aMax;
    if (s.scaleRegulatorLimits && needed > gains.horizontalMaxSpeed)
    {
        gains.verticalMaxSpeed *= needed / gains.horizontalMaxSpeed;
        gains.horizontalMaxSpeed = needed;
    }
    return gains;
}

/** One flight of FlightSimulation::run(): the loop's state and one function per thing it does in a step. */
class Flight
{
public:
    Flight(const World& world, const FlightSettings& settings,
           const std::function<double(const Eigen::Vector3d&)>& distance, bool castIntoTree)
        : world_(world), s_(settings), distance_(distance), castIntoTree_(castIntoTree),
          replannerSettings_(replannerSettingsOf(settings)), replanner_(replannerSettings_),
          regulator_(gainsOf(settings)), camera_(settings.camera, settings.seed), mapper_(settings.mapper),
          noise_(settings.seed + 7919u), dt_(1.0 / settings.integrationRate),
          lag_(1.0 - std::exp(-dt_ / settings.timeConstant)), p_(settings.start),
          yaw_(std::atan2(settings.goal.y() - settings.start.y(), settings.goal.x() - settings.start.x()))
    {
        result_.clock = s_.replanner.clock;
        result_.minClearance = std::numeric_limits<double>::infinity();
        odom_.position = p_;
        odom_.yaw = yaw_;
    }

    FlightResult fly(const std::function<void(const FlightStatus&)>& status)
    {
        replanner_.setGoal(0.0, s_.goal);
        const auto steps = static_cast<long>(std::ceil(s_.maxFlightTime * s_.integrationRate));
        for (long k = 0; k <= steps; ++k)
        {
            t_ = static_cast<double>(k) * dt_;
            const bool dropped = inDropout(s_.faults, t_);
            if (dropped && !wasDropped_)
                ++result_.dropouts;
            wasDropped_ = dropped;
            odometry(dropped);
            depth(dropped);
            if (!replan(k))
                break;
            move();
            measure(dropped);
            if (status && t_ + 1e-9 >= nextStatus_)
            {
                nextStatus_ += 0.25;
                status({t_, p_, replanner_.state(), replanner_.plans(), (p_ - legGoal()).norm(),
                        result_.minClearance, result_.legsReached});
            }
        }
        return finish();
    }

private:
    /** The vehicle now, with `clearance` (m) and the diagnosis columns: the desired position's true
     *  clearance and the vehicle's clearance in the Replanner's map. */
    FlightSample sample(double clearance) const
    {
        const Eigen::Vector3d desired = replanner_.desired(t_).odometry.position;
        FlightSample f{t_, p_, v_, yaw_, desired, replanner_.state(), clearance};
        f.desiredClearance = distance_(desired) - s_.robotRadius;
        f.mapClearance = replanner_.instanceMap().distance(p_) - s_.robotRadius;
        return f;
    }

    /** At the odometry rate: the (noisy) odometry to the Replanner and the regulator's command; once
     *  odometry is hoverTimeout late, the plan's feed-forward or a hover (feedForwardWithoutOdometry). */
    void odometry(bool dropped)
    {
        if (t_ + 1e-9 >= nextOdometry_)
        {
            nextOdometry_ += 1.0 / s_.odometryRate;
            if (!dropped)
            {
                odom_.position = p_;
                odom_.velocity = v_;
                for (int a = 0; a < 3; ++a)
                {
                    if (s_.faults.odometryPositionNoise > 0.0)
                        odom_.position[a] += noise_.gaussian(0.0, s_.faults.odometryPositionNoise);
                    if (s_.faults.odometryVelocityNoise > 0.0)
                        odom_.velocity[a] += noise_.gaussian(0.0, s_.faults.odometryVelocityNoise);
                }
                odom_.yaw = yaw_;
                odom_.yawRate = yawRate_;
                odomError_ = odom_.position - p_;
                lastOdometry_ = t_;
                replanner_.onOdometry(t_, odom_);
                cmd_ = regulator_.compute(replanner_.desired(t_).odometry, odom_);
            }
        }
        if (t_ - lastOdometry_ > s_.hoverTimeout)
        {
            if (s_.feedForwardWithoutOdometry)
            {
                const RegulatorOdometry d = replanner_.desired(t_).odometry;
                cmd_ = regulator_.compute(d, d); // no error to close: the feed-forward alone
            }
            else
                cmd_ = VelocityCommand{};
        }
    }

    /** At the depth rate: a scan, registered with the odometry's position, into the map. */
    void depth(bool dropped)
    {
        if (t_ + 1e-9 < nextDepth_)
            return;
        nextDepth_ += 1.0 / s_.depthRate;
        if (dropped)
            return;
        if (castIntoTree_)
            camera_.scan(*world_.tree, DepthCamera::pose(p_, yaw_), scan_);
        else
            camera_.scan(world_, DepthCamera::pose(p_, yaw_), scan_);
        // Registered with the position estimate's error at the last odometry message (its noise), not
        // with the distance flown since that message: a depth frame is registered with the pose at its own
        // time stamp, and a 20 Hz odometry is up to 50 ms (7 cm at 1.5 m/s) older than a 6 Hz frame.
        const Eigen::Vector3d& error = odomError_;
        scan_.origin += error;
        for (auto& q : scan_.points)
            q += error;
        const LatencyStopwatch insertion(replannerSettings_.clock);
        mapper_.insert(scan_);
        result_.mapping.push_back(insertion.seconds());
        ++result_.scans;
        replanner_.onMap(t_, mapper_.tree(), scan_.origin, yaw_);
    }

    /** The Replanner's step once it is no longer busy; false when the flight ends (goal reached or
     *  dropped). */
    bool replan(long k)
    {
        if (t_ >= busyUntil_)
            busyUntil_ = t_ + replanner_.step(t_);
        if (replanner_.goalReached())
        {
            ++result_.legsReached;
            if (result_.legsReached > s_.nextGoals.size())
            {
                result_.reached = true;
                return false;
            }
            if (!replanner_.setGoal(t_, legGoal()))
            {
                result_.failure =
                    "the replanner refused the goal of leg " + std::to_string(result_.legsReached);
                return false;
            }
        }
        if (!replanner_.hasGoal() && replanner_.state() == ReplannerState::Wait && k > 0)
        {
            result_.failure = "the replanner dropped the goal: " +
                              (replanner_.transitions().empty() ? std::string("?")
                                                                : replanner_.transitions().back().reason);
            return false;
        }
        return true;
    }

    /** The goal of the leg being flown. */
    const Eigen::Vector3d& legGoal() const
    {
        return result_.legsReached == 0 ? s_.goal : s_.nextGoals[result_.legsReached - 1];
    }

    /** The vehicle: first-order lag of velocity and yaw rate to the command. */
    void move()
    {
        const Eigen::Vector3d previous = p_;
        const Eigen::Vector3d vOld = v_;
        v_ += lag_ * (cmd_.velocity - v_);
        p_ += 0.5 * (v_ + vOld) * dt_;
        const double yawRateOld = yawRate_;
        yawRate_ += lag_ * (cmd_.yawRate - yawRate_);
        yaw_ = std::remainder(yaw_ + 0.5 * (yawRate_ + yawRateOld) * dt_, 2.0 * kPi);
        result_.pathLength += (p_ - previous).norm();
    }

    /** Clearance to the truth, collisions, and the recorded samples. */
    void measure(bool dropped)
    {
        const double clearance = distance_(p_) - s_.robotRadius;
        const bool outside =
            (p_.array() < world_.lower.array()).any() || (p_.array() > world_.upper.array()).any();
        if (clearance < result_.minClearance)
        {
            result_.minClearance = clearance;
            result_.closest = sample(clearance);
            result_.closestInDropout = dropped;
        }
        const double speed = v_.norm();
        result_.peakSpeed = std::max(result_.peakSpeed, speed);
        const double stopping = speed * speed / (2.0 * s_.replanner.trajectory.aMax);
        if (speed - lastSpeed_ < -0.5 * dt_ && (p_ - legGoal()).norm() > stopping + 1.0)
            result_.brakingTime += dt_;
        lastSpeed_ = speed;
        if (replanner_.desired(t_).hold)
            result_.holdTime += dt_;
        const bool colliding = clearance < 0.0 || outside;
        if (colliding && !inCollision_)
            ++result_.collisions;
        inCollision_ = colliding;
        if (t_ + 1e-9 >= nextRecord_)
        {
            nextRecord_ += 1.0 / s_.recordRate;
            result_.samples.push_back(sample(clearance));
        }
    }

    FlightResult finish()
    {
        result_.flightTime = t_;
        if (!result_.reached && result_.failure.empty())
            result_.failure = "goal not reached within " + std::to_string(s_.maxFlightTime) + " s";
        result_.samples.push_back(sample(distance_(p_) - s_.robotRadius));
        result_.plans = replanner_.plans();
        result_.replans = result_.plans > 0 ? result_.plans - 1 : 0;
        result_.transitions = replanner_.transitions();
        result_.cycles = replanner_.genCycles();
        result_.execChecks = replanner_.execChecks();
        result_.planned = replanner_.plannedTrajectories();
        result_.map = mapper_.treePtr();
        return std::move(result_);
    }

    const World& world_;
    const FlightSettings& s_;
    const std::function<double(const Eigen::Vector3d&)>& distance_;
    const bool castIntoTree_;
    const ReplannerSettings replannerSettings_;
    Replanner replanner_;
    PDRegulator regulator_;
    DepthCamera camera_;
    OctoMapMapper mapper_;
    ompl::RNG noise_;
    const double dt_;
    const double lag_;
    Eigen::Vector3d p_;
    Eigen::Vector3d odomError_{Eigen::Vector3d::Zero()}; // the last odometry message's position error (m)
    Eigen::Vector3d v_{Eigen::Vector3d::Zero()};
    double lastSpeed_{0.0}; ///< |v| at the last integration step (m/s)
    double yaw_;
    double yawRate_{0.0};
    VelocityCommand cmd_;
    RegulatorOdometry odom_;
    double lastOdometry_{-1e300};
    double nextOdometry_{0.0}, nextDepth_{0.0}, nextRecord_{0.0}, nextStatus_{0.0}, busyUntil_{0.0};
    bool inCollision_{false}, wasDropped_{false};
    DepthScan scan_;
    double t_{0.0};
    FlightResult result_;
};
} // namespace

FlightResult FlightSimulation::run(const std::function<void(const FlightStatus&)>& status)
{
    const Clock::time_point wallStart = Clock::now();
    Flight flight(world_, settings_, distance_, static_cast<bool>(truthChecker_));
    FlightResult result = flight.fly(status);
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
    o << ", \"average_speed\": " << num(r.flightTime > 0.0 ? r.pathLength / r.flightTime : 0.0)
      << ", \"peak_speed\": " << num(r.peakSpeed) << ", \"hold_time\": " << num(r.holdTime)
      << ", \"braking_time\": " << num(r.brakingTime);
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
