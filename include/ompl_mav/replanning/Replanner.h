#pragma once

#include <ompl_mav/replanning/LatencyClock.h>
#include <ompl_mav/replanning/PDRegulator.h>
#include <ompl_mav/trajectory/BSplineTrajectory.h>

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/SpaceInformation.h>

#include <Eigen/Core>

#include <array>
#include <limits>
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
class MapValidityChecker;
class MultiRRTstar;
class ILQRSmoother;

/** The three states of the paper's Fig. 2. */
enum class ReplannerState
{
    Wait,
    Gen,
    Exec,
};
const char* toString(ReplannerState state);

/** Settings of the Replanner; lengths in m, times in s. */
struct ReplannerSettings
{
    /** The map's bounds: goals outside are refused, plans stay inside. */
    Eigen::Vector3d lower{Eigen::Vector3d::Constant(-1.0)};
    Eigen::Vector3d upper{Eigen::Vector3d::Constant(1.0)};
    double robotRadius{0.3};
    /** Added to the radius for planning (hard: a plan never comes closer than radius + margin). */
    double planningMargin{0.15};
    /** MultiRRTstar's safety_clearance beyond radius + margin (soft: the safest path is taken if none
     *  keeps it). */
    double safetyClearance{0.25};
    /** What MultiRRTstar's instances optimise: "length" (default; the flights of docs/flight.md) or
     *  "clearance" (ClearanceObjective over the instance map, band safetyClearance beyond the planning
     *  radius, weight clearanceWeight). */
    std::string objective{"length"};
    double clearanceWeight{10.0};
    /** The planning horizon: a goal farther away is replaced by the freest point on rings around the
     *  horizon point towards it (the authors' rule; AdaptiveRRTstar then plans an exact path to it). */
    double horizon{6.0};
    /** InstanceMap range around the vehicle; <= 0 means horizon + 2 m. */
    double mapRange{0.0};
    /** The clock of the budgets below and of the planning latency step() returns (see LatencyClock):
     *  ThreadCpu (default) makes a budget so many CPU seconds of each planning thread and the latency the
     *  CPU time of the calling thread, independent of other load on the machine; Wall uses wall time. */
    LatencyClock clock{LatencyClock::ThreadCpu};
    /** Whatever the clock, a budgeted stage stops after budgetWallFactor * budget + 0.5 s of wall time
     *  (a guard against a thread starved by other load; it makes a ThreadCpu flight load-dependent only
     *  when the machine gives the planner less than about 1 / budgetWallFactor of a core). */
    double budgetWallFactor{30.0};
    /** MultiRRTstar instances (0 = one per hardware thread) and budget (s, on `clock`) of one solve. A
     *  retry continues the search (same start, target and map) with one more budget, or else the k-th
     *  retry starts afresh with (k + 1) budgets. */
    unsigned instances{2};
    /** ParallelPlan's share_cost_bound (instances reject samples outside the informed ellipsoid of the
     *  best cost any instance found). Off: the Replanner wants diverse candidates for its safe selection,
     *  and 100-seed forest flights with it on reached the goal less often (see docs/flight.md). */
    bool shareCostBound{false};
    double planningTime{0.03};
    /** Budget (s, on `clock`) of the iLQR smoothing of one path; 0 turns smoothing off. */
    double smoothingTime{0.03};
    /** An approximate path (not reaching the target) is used only if it ends this much closer to it. */
    double minProgress{0.5};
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
    /** The Exec check also counts as a collision a trajectory sample within this length (m) ahead that
     *  none of the last observedScans depth scans saw (outside each one's field of view, or behind an
     *  occupied voxel on the line of sight): planning treats unknown space as free, but the vehicle
     *  brakes rather than fly into space its camera has not seen (e.g. climbing beyond the camera's
     *  vertical field of view, or turning faster than the yaw follows). 0 turns the check off. */
    double unseenLookahead{1.0};
    unsigned observedScans{18};
    /** Within unseenLookahead, a sample whose sphere comes within unseenGap (m) of the map must also
     *  have the gap seen: the points of its sphere towards the nearest mapped voxel (and 45 deg either
     *  side, horizontally) must each have been observed, or the sample counts as unobserved. The centre
     *  alone being seen does not show that the obstacle ends where the map does: flights passed pillars
     *  on sides the camera never faced (the map held only the far face, 0.2-0.4 m away) and collided.
     *  0 turns this off. */
    double unseenGap{0.3};
    /** Whether "seen" also requires the camera's vertical field of view (with planned motions kept
     *  within it by climbFovFraction; the vehicle's own column, horizontal distance below its radius,
     *  counts as seen either way). Off, a point above or below the camera's view counted as seen, and
     *  flights collided with the unseen parts of pillars above or below where they had been seen. */
    bool unseenVertical{true};
    /** Planned motions climb or descend at most at this fraction of the camera's vertical half field of
     *  view (slope tan(fraction * cameraVerticalFov / 2): 0.8 of 29 deg is 0.43 m per m), except straight
     *  up or down within the vehicle's own column (MapMotionValidator::setMaxSlope); horizon targets
     *  steeper than that from the start are skipped. 0 = no limit. The camera looks level, so a steeper
     *  path flies into space it never saw. */
    double climbFovFraction{0.8};
    /** The depth camera (x forward along the yaw, level): full fields of view (rad) and depth range (m);
     *  the defaults are DepthCameraSettings' (a D435). */
    double cameraHorizontalFov{85.2 * 3.14159265358979323846 / 180.0};
    double cameraVerticalFov{58.0 * 3.14159265358979323846 / 180.0};
    double cameraMinRange{0.2};
    double cameraRange{4.5};
    /** Horizon targets: a ring point's score is its clearance (capped at 1 m) minus levelWeight times its
     *  height above or below the horizon point (the camera sees only +-29 deg vertically, so climbing
     *  flies into unseen space). */
    double levelWeight{1.0};
    /** Holding position means stopping where the vehicle comes to rest: p + v * stopTime (s), the
     *  stopping distance of a velocity loop with that first-order lag, or as far towards it as the map
     *  leaves radius + planningMargin. Holding the current position instead overshoots and flies back. */
    double stopTime{0.2};
    /** A trajectory that starts from rest waits, the vehicle turning on the spot, until the yaw is within
     *  alignTolerance (rad) of the heading the trajectory leaves along (its yaw after alignLookAhead s), so
     *  that the depth camera sees where the vehicle goes before it goes there (unknown space counts as
     *  free); it starts anyway after alignTimeout s. */
    double alignTolerance{0.35};
    double alignLookAhead{0.5};
    double alignTimeout{3.0};
    /** Dynamic limits of the trajectories flown. */
    BSplineTrajectoryOptions trajectory{};
};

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
    double plan{0.0};       ///< MultiRRTstar solve + safe selection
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
 * reason.
 *
 * - Wait: no goal, or the sensor stream was interrupted. Wait -> Gen when a goal inside the map and not
 *   occupied is held and the sensors are live (after a failed Gen once waitRetryPeriod has passed; after
 *   a sensor stop as soon as depth and odometry are live again). A goal outside the bounds or inside a mapped
 * obstacle is refused (logged as Wait -> Wait).
 * - Gen: one planning cycle per step(): InstanceMap update around the vehicle -> MultiRRTstar to the goal,
 *   or to the freest point on the horizon towards it (from the point of the current trajectory joinLatency
 * ahead, or from the vehicle at rest) -> safe selection -> ILQRSmoother -> BSplineTrajectory joined C^2 to
 * the trajectory being flown; when the smoothed path or its trajectory is unusable the selected path is
 * rejected (ParallelPlan::rejectSelected) and the next candidate is tried. Gen -> Exec on success, Gen -> Gen
 * on failure up to retryBudget, Gen -> Wait when no path can be found.
 * - Exec: after each new map, the remaining trajectory is checked against it: Exec -> Gen when it collides
 *   or when the horizon end is near (less than replanDistance left and the goal not at its end);
 *   Exec -> Wait when the sensors stop or at the goal.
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
    const ReplannerSettings& settings() const { return settings_; }
    /** The InstanceMap the planner sees. */
    const InstanceMap& instanceMap() const { return *map_; }
    /** Positions (m) of every trajectory produced, sampled at 10 Hz, for pictures. */
    const std::vector<std::vector<Eigen::Vector3d>>& plannedTrajectories() const { return planned_; }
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

    void transition(double time, ReplannerState to, const std::string& reason);
    /** Stops after `budget` s on settings_.clock, each of `threads` planning threads counted on its own. */
    ompl::base::PlannerTerminationCondition budgetCondition(double budget, unsigned threads) const;
    /** The steepest |dz| / |dxy| of the trajectory's 0.5 s chords that move beyond the own column, and the
     *  largest a fitted trajectory should have (most of the camera's vertical half field of view). */
    double steepestChord(const BSplineTrajectory& traj) const;
    double maxTrajectorySlope() const;
    /** The objective of a new planning problem (settings' objective, at the checker's current radius). */
    ompl::base::OptimizationObjectivePtr planningObjective() const;
    /** The yaw (rad) a trajectory leaves its start along. */
    double heading(const Flown& f) const;
    void updateMap(double time);
    /** One Gen cycle; returns whether a trajectory was produced; `why` says why not. */
    bool generate(double time, std::string& why);
    /** Distance (m) along the remaining trajectory to its first sample in collision (or, within
     *  unseenLookahead, in unobserved space: aheadUnseen_ says which), or +inf. */
    double collisionAhead(double time) const;
    bool sensorsLive(double time) const;
    /** The goal when it is within the horizon (towardsGoal true), else the planning target on it. */
    Eigen::Vector3d planningTarget(const Eigen::Vector3d& start, bool& towardsGoal) const;
    bool goalOccupied() const;
    const Flown* flownAt(double time) const;
    void hold(double time);
    /** A point straight away from the map's nearest voxel to `from` (at most 0.6 m), where the distance
     *  to the map has grown to radius + margin + 5 cm, or as far as it kept growing; false if none. */
    bool escapePoint(const Eigen::Vector3d& from, Eigen::Vector3d& escape) const;
    /** Whether p lies in the planning space's bounds (the map's, shrunk by the radius), and p moved just
     *  inside them (1 cm). */
    bool inPlanningBounds(const Eigen::Vector3d& p) const;
    Eigen::Vector3d intoPlanningBounds(const Eigen::Vector3d& p) const;
    /** Whether one of the recent scans saw p (in its field of view, nothing occupied in between). */
    bool observed(const Eigen::Vector3d& p) const;
    /** Whether the gap between the sphere at p and the map is observed (see unseenGap); `where` is set to
     *  the first unobserved point. */
    bool gapObserved(const Eigen::Vector3d& p, Eigen::Vector3d& where) const;
    struct ScanPose
    {
        Eigen::Vector3d origin{Eigen::Vector3d::Zero()};
        double yaw{0.0};
    };
    std::array<ScanPose, 64> scans_{};
    std::size_t scanNext_{0};
    std::size_t scanCount_{0};

    ReplannerSettings settings_;
    std::shared_ptr<InstanceMap> map_;
    Eigen::Vector3d planLower_{Eigen::Vector3d::Zero()}; ///< the planning space's bounds (m)
    Eigen::Vector3d planUpper_{Eigen::Vector3d::Zero()};
    ompl::base::SpaceInformationPtr si_;
    std::shared_ptr<MapValidityChecker> checker_;
    double maxSlope_{0.0}; ///< of planned motions (0: none)
    std::shared_ptr<MultiRRTstar> planner_;
    std::unique_ptr<ILQRSmoother> smoother_;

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
    Eigen::Vector3d holdPosition_{Eigen::Vector3d::Zero()};
    double holdYaw_{0.0};
    /** The last Gen cycle's planning problem, and whether the planner found nothing for it. */
    Eigen::Vector3d lastPlanStart_{Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())};
    Eigen::Vector3d lastTarget_{Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())};
    double lastRadius_{0.0};
    bool plannerFailed_{false};
    bool holdSet_{false};
    mutable bool aheadUnseen_{false}; ///< the last collisionAhead() stopped at unobserved space
    mutable bool aheadGap_{false};    ///< ... in the gap between the trajectory's sphere and the map
    mutable Eigen::Vector3d aheadPoint_{Eigen::Vector3d::Zero()}; ///< where it stopped (m)
};

} // namespace ompl_mav
