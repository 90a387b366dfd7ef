#pragma once

#include <ompl_mav/collision/MapMotionValidator.h>
#include <ompl_mav/replanning/LatencyClock.h>
#include <ompl_mav/trajectory/BSplineTrajectory.h>

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>

#include <Eigen/Core>

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace ompl_mav
{
class InstanceMap;
class MapValidityChecker;
class MultiRRTstar;
class ILQRSmoother;

/** Settings of a GenPipeline (lengths in m, times in s). */
struct GenPipelineSettings
{
    /** What MultiRRTstar's instances optimise: "length" (default; the flights of docs/flight.md) or
     *  "clearance" (ClearanceObjective over the instance map, band safetyClearance beyond the planning
     *  radius, weight clearanceWeight). */
    std::string objective{"length"};
    double clearanceWeight{10.0};
    /** MultiRRTstar instances (0 = one per hardware thread). */
    unsigned instances{2};
    /** ParallelPlan's share_cost_bound (instances reject samples outside the informed ellipsoid of the
     *  best cost any instance found). Off: the Replanner wants diverse candidates for its safe selection,
     *  and 100-seed forest flights with it on reached the goal less often (see docs/flight.md). */
    bool shareCostBound{false};
    /** Budget (s, on the clock) of one solve. A retry continues the search (same start, target, radius
     *  and map) with one more budget, or else starts afresh with (k + 1) budgets after k cycles in a row
     *  whose planner found nothing (one budget after a cycle whose trajectory fit failed). */
    double planningTime{0.03};
    /** A solve on the ThreadCpu or Wall clock ends before its budget once the search has converged
     *  (ParallelPlan::setConvergenceIterations: every instance has a path, or one has had one for 4 times
     *  this many iterations, and the best cost fell by less than 1 % over this many iterations of all
     *  instances), so that a cycle costs what its problem needs; 0 = always the whole budget
     *  (docs/flight.md, "Fast flights", measures both). */
    unsigned convergenceIterations{300};
    /** With the Deterministic clock, the iterations of each instance per budget (ParallelPlan::
     *  setIterationLimit), in place of planningTime; convergence is then not used. */
    unsigned planningIterations{2000};
    /** Budget (s, on the clock) of the iLQR smoothing of one path; 0 turns smoothing off. With the
     *  Deterministic clock only its wall cap bounds it (the smoother's own convergence and attempts end it).
     */
    double smoothingTime{0.03};
    /** An approximate path (not reaching the target) is used only if it ends this much closer to it. */
    double minProgress{0.5};
    /** Whatever the clock, a budgeted stage stops after budgetWallFactor * budget + 0.5 s of wall time
     *  (a guard against a thread starved by other load; it makes a ThreadCpu flight load-dependent only
     *  when the machine gives the planner less than about 1 / budgetWallFactor of a core). */
    double budgetWallFactor{30.0};
};

/** What a GenPipeline plans for: the vehicle, the map's bounds and the limits of its trajectories. */
struct GenVehicle
{
    Eigen::Vector3d lower{Eigen::Vector3d::Constant(-1.0)}; ///< the map's bounds (m)
    Eigen::Vector3d upper{Eigen::Vector3d::Constant(1.0)};
    double robotRadius{0.3};        ///< m
    double planningMargin{0.15};    ///< m, added to the radius for planning (hard)
    double safetyClearance{0.25};   ///< m beyond radius + margin, MultiRRTstar's safety_clearance (soft)
    double maxSlope{0.0};           ///< |dz| / |dxy| of planned motions outside the own column (0: none)
    double maxTrajectorySlope{0.0}; ///< of a fitted trajectory's 0.5 s chords outside the own column
    LatencyClock clock{LatencyClock::ThreadCpu};
    BSplineTrajectoryOptions trajectory{};
};

/** One planning problem of a Gen cycle. */
struct GenRequest
{
    Eigen::Vector3d start{Eigen::Vector3d::Zero()}; ///< where the trajectory starts (m)
    Eigen::Vector3d v0{Eigen::Vector3d::Zero()};    ///< its start velocity (m/s) and acceleration (m/s^2)
    Eigen::Vector3d a0{Eigen::Vector3d::Zero()};
    /** Where the search starts (m): `start`, or a lead point the new path reaches by a straight segment. */
    Eigen::Vector3d planStart{Eigen::Vector3d::Zero()};
    Eigen::Vector3d target{Eigen::Vector3d::Zero()};
    Eigen::Vector3d goal{Eigen::Vector3d::Zero()};
    bool towardsGoal{false}; ///< the target is the goal
    double radius{0.0};      ///< the checker radius (m) for this problem
    unsigned attempt{0};     ///< failed cycles before this one (0: first)
    bool newScan{false};     ///< the map changed since the previous cycle
    /** Waypoints (m) from planStart towards the target the instances sample along from their first
     *  iteration (AdaptiveRRTstar::setGuidePath: the Replanner's route); empty: their own guide search. */
    std::vector<Eigen::Vector3d> guide;
};

/** The outcome of GenPipeline::run(): a trajectory, or the reason there is none. */
struct GenResult
{
    std::shared_ptr<const BSplineTrajectory> trajectory; ///< null on failure
    bool endsAtGoal{false};
    std::string why;     ///< empty on success
    double budget{0.0};  ///< s on the clock the planner was given
    double plan{0.0};    ///< s on the clock: MultiRRTstar solve + safe selection
    double smooth{0.0};  ///< s: ILQRSmoother
    double fit{0.0};     ///< s: BSplineTrajectory fit (and re-selection after a failed fit)
    bool resumed{false}; ///< the planner continued the previous problem's search
};

/**
 * The plan -> smooth -> fit pipeline of a Gen cycle: MultiRRTstar (safe selection over its instances'
 * paths) from planStart to the target on the InstanceMap, the selected path prefixed by the straight
 * segment from start, ILQRSmoother, and a BSplineTrajectory from (start, v0, a0). When the smoothed path or
 * its trajectory is unusable the selected path is rejected (ParallelPlan::rejectSelected) and the next
 * candidate is tried. It owns the planning space (the map's bounds shrunk by the radius, a
 * MapValidityChecker and MapMotionValidator with the slope limit), the planner and the smoother.
 */
class GenPipeline
{
public:
    /** Throws std::invalid_argument naming a bad setting. */
    GenPipeline(const GenPipelineSettings& settings, const GenVehicle& vehicle,
                std::shared_ptr<InstanceMap> map);
    ~GenPipeline();
    GenPipeline(const GenPipeline&) = delete;
    GenPipeline& operator=(const GenPipeline&) = delete;

    /** Plans, smooths and fits; the checker's radius is request.radius during the call and
     *  radius + margin after it. Exceptions of the stages propagate. */
    GenResult run(const GenRequest& request);

    /** Whether p lies in the planning space's bounds (the map's, shrunk by the radius). */
    bool inBounds(const Eigen::Vector3d& p) const;
    /** p moved just inside the planning bounds (1 cm). */
    Eigen::Vector3d intoBounds(const Eigen::Vector3d& p) const;
    const Eigen::Vector3d& lower() const { return planLower_; }
    const Eigen::Vector3d& upper() const { return planUpper_; }
    /** The nominal planning radius: robot radius + planning margin (m). */
    double nominalRadius() const { return vehicle_.robotRadius + vehicle_.planningMargin; }
    const MapValidityChecker& checker() const { return *checker_; }
    /** Judges the planned motions straight up or down within the own column, which the slope limit exempts
     *  (MapMotionValidator::setColumnTest; empty: all pass). Not to be called during run(). */
    void setColumnTest(MapMotionValidator::ColumnTest test) { motions_->setColumnTest(std::move(test)); }
    const GenPipelineSettings& settings() const { return settings_; }

    /** The steepest |dz| / |dxy| of the trajectory's 0.5 s chords that move beyond the own column. */
    double steepestChord(const BSplineTrajectory& trajectory) const;

private:
    /** Stops after `budget` s on the clock, each of `threads` planning threads counted on its own. */
    ompl::base::PlannerTerminationCondition budgetCondition(double budget, unsigned threads) const;
    ompl::base::OptimizationObjectivePtr planningObjective() const;
    void setUpPlanner();
    /** A fresh problem, or the continued one; false (why set) when the planner found nothing. */
    bool solve(const GenRequest& request, GenResult& out);
    /** Smooths and fits the selected candidates until one gives a trajectory. */
    void selectAndFit(const GenRequest& request, GenResult& out);
    /** The fitted trajectory of `raw` (smoothed first); null when none fits. */
    std::shared_ptr<const BSplineTrajectory> smoothAndFit(const ompl::geometric::PathGeometric& raw,
                                                          const GenRequest& request, GenResult& out);

    GenPipelineSettings settings_;
    GenVehicle vehicle_;
    std::shared_ptr<InstanceMap> map_;
    Eigen::Vector3d planLower_{Eigen::Vector3d::Zero()};
    Eigen::Vector3d planUpper_{Eigen::Vector3d::Zero()};
    ompl::base::SpaceInformationPtr si_;
    std::shared_ptr<MapValidityChecker> checker_;
    std::shared_ptr<MapMotionValidator> motions_;
    std::shared_ptr<MultiRRTstar> planner_;
    std::unique_ptr<ILQRSmoother> smoother_;

    /** The last problem, and whether the planner found nothing for it. */
    Eigen::Vector3d lastPlanStart_{Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())};
    Eigen::Vector3d lastTarget_{Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())};
    double lastRadius_{0.0};
    bool plannerFailed_{false};
    unsigned plannerMisses_{0}; ///< cycles in a row (of one Gen attempt series) whose planner found nothing
};

} // namespace ompl_mav
