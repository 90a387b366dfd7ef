#pragma once

#include <ompl_mav/environment/DepthCamera.h>
#include <ompl_mav/replanning/GenPipeline.h>
#include <ompl_mav/replanning/GlobalRoute.h>
#include <ompl_mav/replanning/HorizonTargetSearch.h>
#include <ompl_mav/replanning/LatencyClock.h>
#include <ompl_mav/replanning/ObservationHistory.h>
#include <ompl_mav/replanning/PDRegulator.h>
#include <ompl_mav/replanning/TrajectoryMonitor.h>
#include <ompl_mav/trajectory/BSplineTrajectory.h>

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace octomap
{
class OcTree;
}

namespace ompl_mav
{
class InstanceMap;

/** The three states of the paper's Fig. 2. */
enum class ReplannerState
{
    Wait,
    Gen,
    Exec,
};
const char* toString(ReplannerState state);

/** Settings of the Replanner; lengths in m, times in s. The parts' own settings are in their structs. */
struct ReplannerSettings
{
    /** The map's bounds: goals outside are refused, plans stay inside. */
    Eigen::Vector3d lower{Eigen::Vector3d::Constant(-1.0)};
    Eigen::Vector3d upper{Eigen::Vector3d::Constant(1.0)};
    double robotRadius{0.3};
    /** Added to the radius for planning (hard: a plan never comes closer than radius + margin, except in
     *  a narrow passage on the route: passageMargin). */
    double planningMargin{0.15};
    /** The least margin (m) in a narrow passage: a Gen cycle whose route passes, within the horizon, a
     *  place (a door) with less clearance than radius + planningMargin plans with that place's clearance
     *  less 4 cm, down to radius + passageMargin (a door 0.8 m wide leaves a 0.3 m vehicle 0.1 m). In
     *  [0, planningMargin]. */
    double passageMargin{0.05};
    /** MultiRRTstar's safety_clearance beyond radius + margin (soft: the safest path is taken if none
     *  keeps it), and the clearance a horizon target must have. */
    double safetyClearance{0.25};
    /** The clock of the planning budgets and of the planning latency step() returns (see LatencyClock):
     *  ThreadCpu (default) makes a budget so many CPU seconds of each planning thread and the latency the
     *  CPU time of the calling thread, independent of other load on the machine; Wall uses wall time;
     *  Deterministic bounds planning by iterations and charges every Gen cycle modelledCycleTime. */
    LatencyClock clock{LatencyClock::ThreadCpu};
    /** The latency (s) of one Gen cycle with the Deterministic clock (what step() returns for it, and the
     *  delay before its trajectory takes effect): about a cycle's CPU time on the 2-core test machine. */
    double modelledCycleTime{0.02};
    /** Records kept of each kind (transitions, Gen cycle timings, Exec checks, planned trajectories) for a
     *  long-lived Replanner: at least the last historyLimit of each and at most twice as many (the oldest
     *  half is dropped when 2 x historyLimit is reached). 0 (default) keeps every record, as a flight's
     *  report needs; they grow with the length of the flight. */
    std::size_t historyLimit{0};
    /** The depth camera (x forward along the yaw, level): its fields of view and depth range are what the
     *  ObservationHistory counts as seen; the defaults are DepthCameraSettings' (a D435). */
    DepthCameraSettings camera{};
    /** The plan -> smooth -> fit pipeline (planner, budgets, objective). */
    GenPipelineSettings gen{};
    /** The planning horizon and the ranking of horizon targets. */
    HorizonTargetSettings target{};
    /** The route the horizon targets follow (on by default; off: the straight line to the goal). The goal
     *  is dropped as unreachable after routeFailures (>= 1) Gen cycles in a row find no route in the known
     *  map. */
    GlobalRouteSettings route{};
    unsigned routeFailures{3};
    /** Failed Gen cycles in a row, with the route passing a narrow place within 1.5 m of the start, after
     *  which the route avoids that place (a gap no plan gets through; GlobalRoute::avoid, 0.5 m around
     *  it). 0: never. */
    unsigned passageFailures{10};
    /** Which depth scans count as what the camera has seen. */
    ObservationSettings observation{};
    /** The Exec check's look-ahead into unobserved space. */
    TrajectoryMonitorSettings monitor{};
    /** InstanceMap range around the vehicle; <= 0 means target.horizon + 2 m. */
    double mapRange{0.0};
    /** Gen -> Gen retries before Gen -> Wait. */
    unsigned retryBudget{4};
    /** Exec -> Gen when the trajectory ends short of the goal and less than this path length is left. */
    double replanDistance{3.0};
    /** The goal is reached when the trajectory ending at it is finished and the vehicle is this close. */
    double goalTolerance{0.3};
    /** Sensors count as stopped when no depth scan or no odometry came for this long. */
    double sensorTimeout{0.4};
    /** A replan joins the trajectory being flown this far ahead of the time it starts planning. */
    double joinLatency{0.15};
    /** A joined replan plans from the point this far (s) beyond the join on the trajectory being flown,
     *  and the new path starts with the straight segment from the join to it. */
    double leadTime{0.4};
    /** In Wait with a goal held after a failed Gen, Gen is retried after this long (after a sensor stop,
     *  as soon as depth and odometry are live again). */
    double waitRetryPeriod{0.5};
    /** When the remaining trajectory collides closer than this (along the trajectory), the vehicle holds
     *  position while it replans instead of flying on. */
    double brakeDistance{2.0};
    /** Planned motions climb or descend at most at this fraction of the camera's vertical half field of
     *  view (slope tan(fraction * camera.verticalFov / 2): 0.8 of 29 deg is 0.43 m per m), except straight
     *  up or down within the vehicle's own column (MapMotionValidator::setMaxSlope); horizon targets
     *  steeper than that from the start are skipped. 0 = no limit. The camera looks level, so a steeper
     *  path flies into space it never saw. */
    double climbFovFraction{0.8};
    /** Holding position means stopping where the vehicle comes to rest: p + v * stopTime (s), the
     *  stopping distance of a velocity loop with that first-order lag, or as far towards it as the map
     *  leaves radius + planningMargin. Holding the current position instead overshoots and flies back. */
    double stopTime{0.2};
    /** When the sensors stop while a trajectory is flown, the desired state brakes along that trajectory's
     *  curve at trajectory.aMax (the curve was free in the map it was planned in) and holds where it comes
     *  to rest. false: it holds at the straight stop ahead of the last odometry (see stopTime), which at
     *  speed leaves the curve: about 0.8 m at 3 m/s on a vehicle that flew on for hoverTimeout. */
    bool brakeAlongTrajectory{true};
    /** A trajectory that starts from rest waits, the vehicle turning on the spot, until the yaw is within
     *  alignTolerance (rad) of the heading the trajectory leaves along (its yaw after alignLookAhead s), so
     *  that the depth camera sees where the vehicle goes before it goes there (unknown space counts as
     *  free); it starts anyway after alignTimeout s. */
    double alignTolerance{0.35};
    double alignLookAhead{0.5};
    double alignTimeout{3.0};
    /** Dynamic limits of the trajectories flown. */
    BSplineTrajectoryOptions trajectory{};
    /** No faster than the camera can see and stop: trajectory.vMax is lowered to sensingSpeedLimit() of
     *  these settings where that is lower (Replanner::settings() reports the speed flown). */
    bool limitSpeedToSensing{true};
};

/**
 * The highest speed (m/s) at which a vehicle of these settings stops within what its camera has seen: it
 * reacts after stopTime + joinLatency s (the velocity loop's lag and the join ahead of a replan) and then
 * brakes at trajectory.aMax, within camera.maxRange less robotRadius + planningMargin:
 * v * tau + v^2 / (2 aMax) = d, so v = aMax * (sqrt(tau^2 + 2 d / aMax) - tau). The default camera (4.5 m)
 * gives 3.4 m/s at 2 m/s^2 and 4.0 m/s at 3 m/s^2; 0 when the range leaves no room.
 */
double sensingSpeedLimit(const ReplannerSettings& settings);

/** One logged transition of the state machine (time in s of the caller's clock). */
struct ReplannerTransition
{
    double time;
    ReplannerState from;
    ReplannerState to;
    std::string reason;
};

/** Durations (s) of one Gen cycle's stages, on the Replanner's clock (ReplannerSettings::clock), and the
 *  cycle's wall time. */
struct GenCycleTiming
{
    double time{0.0};       ///< caller's clock when the cycle ran (s)
    double mapUpdate{0.0};  ///< InstanceMap update around the vehicle
    double plan{0.0};       ///< horizon target search + MultiRRTstar solve + safe selection
    double smooth{0.0};     ///< ILQRSmoother
    double trajectory{0.0}; ///< BSplineTrajectory fit (and re-selection after a failed fit)
    double total{0.0};      ///< the whole cycle
    double wall{0.0};       ///< the whole cycle, wall clock (equals total with the Wall clock)
    bool success{false};
    bool resumed{false}; ///< the planner continued the previous cycle's search (same problem and map)
};

/** The set point for the regulator: position (m), velocity (m/s), yaw (rad), yaw rate (rad/s). */
struct DesiredState
{
    RegulatorOdometry odometry;
    /** No trajectory: hold `odometry.position` (velocity zero). */
    bool hold{true};
};

/**
 * The replanner of the paper's Fig. 2: a Wait/Gen/Exec state machine that turns odometry, depth-built maps
 * and a goal into the trajectory the PD regulator tracks. Every transition is logged with its time and
 * reason. Its parts: the InstanceMap around the vehicle, an ObservationHistory (what the camera has seen),
 * a HorizonTargetSearch (where to plan to), a GenPipeline (plan -> smooth -> fit) and a TrajectoryMonitor
 * (the Exec check); the Replanner holds the state and the trajectories.
 *
 * - Wait: no goal, or the sensor stream was interrupted. Wait -> Gen when a goal inside the map and not
 *   occupied is held and the sensors are live (after a failed Gen once waitRetryPeriod has passed; after a
 *   sensor stop as soon as depth and odometry are live again). A goal outside the bounds or inside a
 *   mapped obstacle is refused (logged as Wait -> Wait).
 * - Gen: one planning cycle per step(): InstanceMap update around the vehicle -> the start (the point of
 *   the current trajectory joinLatency ahead, or the vehicle at rest; a start outside the planning bounds
 *   or too near the map first moves the vehicle) -> the target (the goal, or the horizon target towards
 *   it) -> GenPipeline, the trajectory joined C^2 to the one being flown. Gen -> Exec on success, Gen ->
 *   Gen on failure up to retryBudget (braking first when the trajectory being flown collides ahead),
 *   Gen -> Wait when no path can be found.
 * - Exec: after each new map, the remaining trajectory is checked (TrajectoryMonitor): Exec -> Gen when it
 *   is obstructed (braking when that is nearer than brakeDistance) or when the horizon end is near (less
 *   than replanDistance left and the goal not at its end); Exec -> Wait when the sensors stop or at the
 *   goal.
 *
 * The caller drives it with onOdometry(), onMap() and step() on one thread, and reads desired(t) for the
 * regulator; times are the caller's (simulated) clock in s, durations are measured on settings.clock
 * (the calling thread's CPU time by default, or wall time). A new trajectory becomes effective at the
 * caller's time plus the cycle's measured duration (the planning latency), so a synchronous simulation
 * stays honest.
 */
class Replanner
{
public:
    /** Throws std::invalid_argument naming a bad setting. */
    explicit Replanner(const ReplannerSettings& settings);
    ~Replanner();
    Replanner(const Replanner&) = delete;
    Replanner& operator=(const Replanner&) = delete;

    /** Sets the goal (m). Returns false, logs a Wait -> Wait transition with the reason, and keeps no goal
     *  when it is outside the bounds (or, in a map already received, occupied). */
    bool setGoal(double time, const Eigen::Vector3d& goal);
    void clearGoal(double time, const std::string& reason);

    void onOdometry(double time, const RegulatorOdometry& odometry);
    /** A depth scan was inserted into `tree`; the tree must outlive the next step(). */
    void onMap(double time, const octomap::OcTree& tree);
    /** The same, saying the pose (m, rad; the odometry's estimate) the scan was taken from (the form
     *  above takes the last odometry). */
    void onMap(double time, const octomap::OcTree& tree, const Eigen::Vector3d& origin, double yaw);

    /** Runs the state machine at `time`; returns the seconds it spent on settings().clock (the planning
     *  latency). */
    double step(double time);

    /** The set point at `time`. */
    DesiredState desired(double time) const;

    ReplannerState state() const { return state_; }
    const std::vector<ReplannerTransition>& transitions() const { return transitions_; }
    const std::vector<GenCycleTiming>& genCycles() const { return cycles_; }
    /** Seconds (on settings().clock) of every Exec check of the remaining trajectory (map update + check). */
    const std::vector<double>& execChecks() const { return checks_; }
    bool hasGoal() const { return hasGoal_; }
    bool goalReached() const { return reached_; }
    const Eigen::Vector3d& goal() const { return goal_; }
    /** Successful Gen cycles (trajectories produced); replans are those after the first. */
    unsigned plans() const { return plans_; }
    /** The settings, with mapRange resolved. */
    const ReplannerSettings& settings() const { return settings_; }
    /** The InstanceMap the planner sees. */
    const InstanceMap& instanceMap() const { return *map_; }
    /** Positions (m) of every trajectory produced, sampled at 10 Hz, for pictures. */
    const std::vector<std::vector<Eigen::Vector3d>>& plannedTrajectories() const { return planned_; }
    /** The route of the last Gen cycle (empty before one, or when it found none). */
    const GlobalRoute& route() const { return route_; }
    /** The trajectory being flown (null before the first plan) and its start time (s). */
    std::shared_ptr<const BSplineTrajectory> trajectory() const { return active_.trajectory; }

private:
    struct Flown
    {
        std::shared_ptr<const BSplineTrajectory> trajectory;
        double start{0.0};     ///< caller's time of the trajectory's t = 0
        double effective{0.0}; ///< caller's time from which it is flown
        bool endsAtGoal{false};
        double radius{0.0}; ///< the checker radius (m) it was planned with
        bool aligned{true}; ///< false: starts from rest and waits until the camera faces its way out
    };
    /** Where a Gen cycle's trajectory starts. */
    struct GenStart
    {
        Eigen::Vector3d start{Eigen::Vector3d::Zero()};     ///< the join point, or where the vehicle rests
        Eigen::Vector3d planStart{Eigen::Vector3d::Zero()}; ///< the lead point the search starts from
        Eigen::Vector3d v0{Eigen::Vector3d::Zero()};
        Eigen::Vector3d a0{Eigen::Vector3d::Zero()};
        double startTime{0.0}; ///< caller's time of `start`
        bool joined{false};    ///< joined to the trajectory being flown
        double radius{0.0};    ///< the checker radius for the cycle (m)
    };

    /** The settings checked (std::invalid_argument naming a bad one), mapRange resolved. */
    static ReplannerSettings resolved(const ReplannerSettings& s);
    void transition(double time, ReplannerState to, const std::string& reason);
    /** Appends to transitions(), within settings().historyLimit. */
    void record(const ReplannerTransition& transition);
    /** The yaw (rad) a trajectory leaves its start along. */
    double heading(const Flown& f) const;
    void updateMap();
    bool sensorsLive(double time) const;
    bool goalOccupied() const;
    const Flown* flownAt(double time) const;

    /** step()'s work before the states: a pending trajectory taking effect, a trajectory from rest held
     *  at its start while the vehicle turns to it. */
    void adoptPending(double time);
    /** The states; stepWait() returns whether it entered Gen (Gen then runs in the same step). */
    bool stepWait(double time);
    void stepGen(double time);
    void stepExec(double time);
    /** Gen or Exec -> Wait because the sensors stopped, braking. */
    void stopForSensors(double time, const std::string& reason);
    /** Exec: the check of the remaining trajectory after a new map; true when it left Exec. */
    bool checkAhead(double time);
    /** Braking: holds where the vehicle comes to rest (see stopTime). */
    void hold(double time);
    /** Braking along the trajectory flown at `time` (brakeAlongTrajectory); false when there is none to
     *  brake along (at rest, or waiting at its start). */
    bool brakeAlong(double time);
    /** The desired state `time` s into brake_. */
    DesiredState braking(double time) const;
    /** Holds at `position` (a point the vehicle moves to before it plans). */
    void holdAt(const Eigen::Vector3d& position);

    /** One Gen cycle; returns whether a trajectory was produced; `why` says why not. */
    bool generate(double time, std::string& why);
    /** The cycle's horizon target: along the route (settings().route), else towards the goal. False (why
     *  set) when the route search finds no way to the goal. */
    bool horizonTarget(const Eigen::Vector3d& from, HorizonTargetSearch::Target& target, std::string& why);
    /** Searches the route from `from`, then repairs it: where its first horizon (+ 1 m) passes a place
     *  whose clearance in the map (widest point of the cross-section, refinedClearance) is below radius +
     *  passageMargin, which no plan can pass (a hole in a wall that grazing rays carved, a door the
     *  map's voxels narrow), the place is blocked for this cycle and the route searched again, up to
     *  kRouteRepairs times. False when no route is left. */
    bool updateRoute(const Eigen::Vector3d& from);
    /** The least map clearance (m) of the route over its first `length` m, each point judged by the best
     *  of itself and half a route cell to either side across the route; `where` gets that point. */
    double routeNarrowest(double length, Eigen::Vector3d& where) const;
    /** The route's turns within `length` (m) of its start: the plan's guide (GenRequest::guide) when the
     *  route from `from` through them to `to` is a detour (1.3 times the straight line or more); else
     *  empty. */
    std::vector<Eigen::Vector3d> routeGuide(double length, const Eigen::Vector3d& from,
                                            const Eigen::Vector3d& to) const;
    /** The largest map clearance (m) in the route's cross-section within 0.2 m of `at` (2.5 cm steps). */
    double refinedClearance(const Eigen::Vector3d& at) const;
    /** The start of a Gen cycle; false (why set, the vehicle possibly moved) when it cannot plan yet. */
    bool genStart(double time, GenStart& g, std::string& why);
    /** genStart()'s checks of a start against the planning bounds and the map (moving the vehicle away
     *  first, or planning with a smaller radius). */
    bool startUsable(double time, GenStart& g, std::string& why);
    /** The cycle's checker radius (m) where the route passes a narrow place: the least clearance of the
     *  route's first horizon less 4 cm, within [radius + passageMargin, nominal]. Records that place in
     *  narrowest_ (hasNarrowest_ when it is below nominal and within 1.5 m of the start). */
    double passageRadius(double nominal);
    /** After a failed Gen cycle: counts it, and after passageFailures in a row makes the route avoid the
     *  narrow place it passes. */
    void notePassageFailure(double time);
    /** Makes a produced trajectory pending (effective after the cycle's latency). */
    void producePending(double time, double elapsed, const GenStart& g, const GenResult& result);
    /** The first obstruction of the trajectory flown at `time` (TrajectoryMonitor), or none. */
    Obstruction obstructionAhead(double time) const;
    /** A point straight away from the map's nearest voxel to `from` (at most 0.6 m), where the distance
     *  to the map has grown to radius + margin + 5 cm, or as far as it kept growing; false if none. */
    bool escapePoint(const Eigen::Vector3d& from, Eigen::Vector3d& escape) const;

    ReplannerSettings settings_;
    std::shared_ptr<InstanceMap> map_;
    ObservationHistory observations_;
    HorizonTargetSearch targets_;
    GenPipeline pipeline_;
    TrajectoryMonitor monitor_;
    GlobalRoute route_;
    unsigned routeMisses_{0};   ///< Gen cycles in a row whose route search failed
    unsigned passageMisses_{0}; ///< failed Gen cycles in a row with a narrow place on the route
    bool hasNarrowest_{false};
    Eigen::Vector3d narrowest_{Eigen::Vector3d::Zero()}; ///< the last cycle's narrow place on the route

    ReplannerState state_{ReplannerState::Wait};
    std::vector<ReplannerTransition> transitions_;
    std::vector<GenCycleTiming> cycles_;
    std::vector<double> checks_;
    std::vector<std::vector<Eigen::Vector3d>> planned_;

    Eigen::Vector3d goal_{Eigen::Vector3d::Zero()};
    bool hasGoal_{false};
    bool reached_{false};
    RegulatorOdometry odometry_;
    double lastOdometry_{-1e300};
    double lastScan_{-1e300};
    const octomap::OcTree* tree_{nullptr};
    bool mapDirty_{false};
    bool mapFresh_{false};
    unsigned attempts_{0};
    double waitSince_{0.0};
    bool retryAfterWait_{false};
    bool sensorStop_{false}; ///< the Wait was entered because the sensors stopped
    unsigned plans_{0};

    Flown active_;
    Flown pending_;
    bool hasPending_{false};
    bool holding_{true};
    double modelledSpent_{0.0}; ///< Deterministic clock: the modelled latency of this step's Gen cycles
    bool holdSet_{false};
    Eigen::Vector3d holdPosition_{Eigen::Vector3d::Zero()};
    double holdYaw_{0.0};
    /** A brake along a trajectory (brakeAlongTrajectory): from caller's time `start`, the trajectory's
     *  time runs as tau + u - u^2 / (2 duration), u the time since, so that its speed falls linearly to 0. */
    struct Brake
    {
        std::shared_ptr<const BSplineTrajectory> trajectory;
        double start{0.0};
        double tau{0.0};
        double duration{0.0};
    };
    Brake brake_;
    bool braking_{false};
};

} // namespace ompl_mav
