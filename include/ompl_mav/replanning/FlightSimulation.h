#pragma once

#include <ompl_mav/environment/DepthCamera.h>
#include <ompl_mav/environment/OctoMapMapper.h>
#include <ompl_mav/environment/World.h>
#include <ompl_mav/replanning/PDRegulator.h>
#include <ompl_mav/replanning/Replanner.h>

#include <ompl/base/SpaceInformation.h>

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace ompl_mav
{
class OctoMapValidityChecker;

/** Faults injected into a simulated flight (s, m, m/s). */
struct FlightFaults
{
    /** Every `dropoutPeriod` s (first at dropoutPeriod) depth and odometry stop for `dropoutLength` s;
     *  0 length or period: none. */
    double dropoutLength{0.0};
    double dropoutPeriod{0.0};
    /** Standard deviation of zero-mean Gaussian noise on each odometry position axis (m) and velocity
     *  axis (m/s). The depth cloud is registered with the noisy position, so the map inherits the error. */
    double odometryPositionNoise{0.0};
    double odometryVelocityNoise{0.0};
};

/** Settings of a FlightSimulation (SI units). */
struct FlightSettings
{
    Eigen::Vector3d start{Eigen::Vector3d::Zero()};
    Eigen::Vector3d goal{Eigen::Vector3d::Zero()};
    /** Further goals (m) flown in order after `goal` by the same Replanner, each set once the one before
     *  is reached (a mission of legs; maxFlightTime bounds the whole mission). Empty: one leg. */
    std::vector<Eigen::Vector3d> nextGoals;
    double robotRadius{0.3};
    /** The vehicle's velocity (and yaw rate) follows the command with this first-order lag (s). */
    double timeConstant{0.2};
    double integrationRate{100.0}; ///< Hz
    double odometryRate{20.0};     ///< Hz; the regulator runs on each odometry message
    double depthRate{6.0};         ///< Hz
    double maxFlightTime{120.0};   ///< s of simulated time before the flight counts as failed
    double recordRate{20.0};       ///< Hz of the recorded samples
    /** When odometry is this late (s) the regulator stops closing the loop on it: 1.5 periods of the 20 Hz
     *  odometry (keeping the last command 0.2 s flew ~0.3 m blind at 1.5 m/s). It then commands the
     *  desired state's feed-forward (see feedForwardWithoutOdometry) or a hover. */
    double hoverTimeout{0.075};
    /** Without odometry (hoverTimeout late), the command is the desired state's feed-forward (velocity +
     *  lead * acceleration, and its yaw rate), open loop: the autopilot's velocity loop flies on along the
     *  plan, which brakes along its trajectory once the Replanner sees the sensors stopped
     *  (ReplannerSettings::brakeAlongTrajectory). false: a hover (zero velocity and yaw rate), which
     *  coasts straight on along the velocity, off a curving trajectory (0.8 m at 3 m/s). */
    bool feedForwardWithoutOdometry{true};
    std::uint32_t seed{0}; ///< camera and odometry noise
    DepthCameraSettings camera{};
    OctoMapMapperSettings mapper{};
    /** Bounds and robot radius are taken from the world and robotRadius. */
    ReplannerSettings replanner{};
    PDRegulatorGains gains{};
    /** The autopilot's velocity loop is known (identified as a first-order lag of timeConstant): the
     *  regulator's acceleration lead and the replanner's stopTime are set to it, overriding
     *  gains.accelerationLead and replanner.stopTime; false flies the settings as given. */
    bool compensateLag{true};
    /** The regulator's speed bounds admit what the trajectories ask for: where vMax + timeConstant * aMax
     *  (the largest feed-forward command on a trajectory within replanner.trajectory's limits) exceeds
     *  gains.horizontalMaxSpeed, the horizontal bound becomes that speed and the vertical bound grows by the
     *  same factor. At the default limits (1.5 m/s, 2 m/s^2, 0.2 s: 1.9 m/s) the authors' bounds stand;
     *  false keeps them at any limits (the vehicle then lags a faster trajectory). */
    bool scaleRegulatorLimits{true};
    FlightFaults faults{};
};

/**
 * The settings mav_fly and bench_flight fly with (start, goal and seed still to set): trajectories within
 * 1.5 m/s and 2 m/s^2, an OctoMap at 0.2 m (the authors' instance-map resolution; flightMapResolution()
 * for the indoor worlds) with discretized insertion, rays cut at the camera's range and end points 1 mm
 * behind the surfaces the simulated camera hits (OctoMapMapperSettings::surfaceDepth).
 */
FlightSettings demoFlightSettings();

/** The resolution (m) mav_fly and bench_flight map a generated world at: 0.1 for the indoor worlds
 *  (`office`, `storeys`), whose 0.8-1.0 m doors a 0.2 m map narrows to 0.6 m, the 0.3 m vehicle's own
 *  width, so that no plan passes them; demoFlightSettings()'s 0.2 otherwise. */
double flightMapResolution(const World& world);

/** One recorded instant of a flight. */
struct FlightSample
{
    double time;
    Eigen::Vector3d position;
    Eigen::Vector3d velocity;
    double yaw;
    Eigen::Vector3d desired;
    ReplannerState state;
    double clearance; ///< to the true obstacles, minus the radius (m)
    /** The same for the desired position (m): a trajectory passing too close, rather than tracking error. */
    double desiredClearance{std::numeric_limits<double>::quiet_NaN()};
    /** The vehicle's distance to the Replanner's map (its InstanceMap) minus the radius (m): what the
     *  planner believed; above `clearance` by the map's error there (+inf: nothing mapped in range). */
    double mapClearance{std::numeric_limits<double>::quiet_NaN()};
};

/** What the live status line shows. */
struct FlightStatus
{
    double time;
    Eigen::Vector3d position;
    ReplannerState state;
    unsigned plans;
    double distanceToGoal; ///< to the goal of the leg being flown
    double minClearance;
    unsigned leg; ///< the leg being flown: 0 for `goal`, k for nextGoals[k - 1]
};

/** Order statistics of a list of durations (s). */
struct DurationStatistics
{
    std::size_t count{0};
    double p50{0.0};
    double p95{0.0};
    double max{0.0};
    double mean{0.0};
    static DurationStatistics of(std::vector<double> values);
};

/** The outcome of one flight. */
struct FlightResult
{
    bool reached{false};     ///< every leg's goal reached
    std::string failure;     ///< empty when reached
    unsigned legsReached{0}; ///< goals reached (1 + nextGoals.size() when reached)
    /** Times the vehicle's sphere entered a true obstacle (or left the bounds). */
    unsigned collisions{0};
    double minClearance{0.0}; ///< m, over the flight, to the true shapes minus the radius
    /** Where minClearance was reached (to diagnose a collision or a near miss): the vehicle's sample then,
     *  and whether a sensor drop-out was on. */
    FlightSample closest{0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                         0.0, Eigen::Vector3d::Zero(), ReplannerState::Wait,
                         0.0};
    bool closestInDropout{false};
    double flightTime{0.0}; ///< s of simulated time until the goal was reached (or the end)
    double pathLength{0.0}; ///< m flown
    double peakSpeed{0.0};  ///< m/s, the largest speed of the vehicle (100 Hz integration steps)
    /** s of the flight the desired state held position (braking to rest and hovering until a plan came:
     *  after the trajectory ahead was found to pass unseen or occupied space, after a failed Gen cycle,
     *  during a sensor stop); the average speed is pathLength / flightTime. */
    double holdTime{0.0};
    /** s of the flight the vehicle was slowing down (speed falling faster than 0.5 m/s^2) farther from the
     *  leg's goal than its stopping distance + 1 m: braking for what the camera revealed, not to stop at
     *  the goal. */
    double brakingTime{0.0};
    unsigned plans{0};
    unsigned replans{0};
    unsigned scans{0};
    unsigned dropouts{0};
    /** The clock of the durations below and of the planning latency (the Replanner's). */
    LatencyClock clock{LatencyClock::ThreadCpu};
    std::vector<ReplannerTransition> transitions;
    std::vector<GenCycleTiming> cycles;
    std::vector<double> execChecks; ///< s (on `clock`) per Exec map check
    std::vector<double> mapping;    ///< s (on `clock`) per OctoMap insertion of a depth scan
    std::vector<FlightSample> samples;
    std::vector<std::vector<Eigen::Vector3d>> planned; ///< every trajectory produced, 10 Hz samples
    double wallTime{0.0};                              ///< s the simulation took
    /** The map the flight built: the mapper's OcTree after the last scan (world frame, m). */
    std::shared_ptr<const octomap::OcTree> map;
};

/**
 * A closed-loop flight of the paper's whole system (Fig. 2 and Fig. 4) in a World whose true shapes only
 * the simulated depth camera sees: depth at 6 Hz -> OctoMapMapper (incremental) -> Replanner -> desired
 * state -> PDRegulator at the 20 Hz odometry rate -> velocity commands -> a vehicle whose velocity and yaw
 * rate follow the commands with a first-order lag, integrated at 100 Hz. Collisions and clearance are
 * measured against the true shapes with the vehicle radius.
 *
 * A world without shapes (a loaded .bt map) is its own truth: the camera casts rays through its OcTree
 * and clearance is the exact distance to its occupied voxels.
 *
 * Planning is synchronous: the Replanner's step() runs inside the loop and measures its duration on
 * replanner.clock; the vehicle keeps flying the previous trajectory for that long of simulated time (the
 * replanner is busy until then, and a new trajectory takes effect only then). With the default
 * ThreadCpu clock (the CPU-time latency model) the latency is the planning thread's CPU time and the
 * budgets are CPU time, so a flight does not depend on other load on the machine; with the Wall clock
 * the figures are those of this machine, load included. Sensor drop-outs stop depth and
 * odometry; once odometry is hoverTimeout late the regulator flies the plan open loop
 * (feedForwardWithoutOdometry) or commands a hover.
 */
class FlightSimulation
{
public:
    /** Throws std::invalid_argument saying what is wrong: start or goal outside the world's bounds or
     *  within robotRadius of a true obstacle, a non-positive rate, time constant or flight time, negative
     *  fault settings. */
    FlightSimulation(const World& world, const FlightSettings& settings);

    /** Flies once; `status` (optional) is called about every 0.25 s of simulated time. */
    FlightResult run(const std::function<void(const FlightStatus&)>& status = {});

    const FlightSettings& settings() const { return settings_; }

private:
    const World& world_;
    FlightSettings settings_;
    /** Distance (m) from a point to the true obstacles: the shapes, or a loaded map's voxels. */
    std::function<double(const Eigen::Vector3d&)> distance_;
    ompl::base::SpaceInformationPtr truthSpace_;
    std::shared_ptr<const OctoMapValidityChecker> truthChecker_;
};

/** The JSON summary of a flight (reached, collisions, min_clearance, flight_time, path_length, replans,
 *  transitions, stage times p50/p95 in ms on the clock named by "stage_clock", the cycles' wall time as
 *  "cycle_wall", ...); `extra` is inserted verbatim as leading members
 *  (e.g. "\"seed\": 3, "), it must end with a comma or be empty. */
std::string flightSummaryJson(const FlightResult& result, const std::string& extra = "");

/** CSV of the recorded samples: t,x,y,z,vx,vy,vz,yaw,xd,yd,zd,state,clearance,desired_clearance,
 *  map_clearance. */
void writeFlightCsv(const FlightResult& result, std::ostream& out);

} // namespace ompl_mav
