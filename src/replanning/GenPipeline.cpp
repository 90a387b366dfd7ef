#include "Text.h"

#include <ompl_mav/collision/MapMotionValidator.h>
#include <ompl_mav/collision/MapValidityChecker.h>
#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/planners/ClearanceObjective.h>
#include <ompl_mav/planners/MultiRRTstar.h>
#include <ompl_mav/replanning/GenPipeline.h>

#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/smoothing/ILQRSmoother.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ompl_mav
{

namespace
{
using replanning_text::fmt;

void setPosition(ob::State* s, const Eigen::Vector3d& p)
{
    double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    v[0] = p.x();
    v[1] = p.y();
    v[2] = p.z();
}

/** Sets the checker's radius for one call and puts the nominal one back, however the call ends. */
class RadiusScope
{
public:
    RadiusScope(MapValidityChecker& checker, double radius, double nominal)
        : checker_(checker), nominal_(nominal)
    {
        checker_.setRadius(radius);
    }
    ~RadiusScope() { checker_.setRadius(nominal_); }
    RadiusScope(const RadiusScope&) = delete;
    RadiusScope& operator=(const RadiusScope&) = delete;

private:
    MapValidityChecker& checker_;
    double nominal_;
};

void validate(const GenPipelineSettings& s, const GenVehicle& v)
{
    const std::string owner = "Replanner";
    if (std::find(objectiveNames().begin(), objectiveNames().end(), s.objective) == objectiveNames().end())
        throw std::invalid_argument("Replanner: unknown objective '" + s.objective +
                                    "' (known: length, clearance)");
    if (s.objective == "clearance" && !(v.safetyClearance > 0.0))
        throw std::invalid_argument("Replanner: objective 'clearance' needs safetyClearance > 0");
    args::requireNonNegative(owner, "setting gen.clearanceWeight", s.clearanceWeight);
    args::requirePositive(owner, "setting gen.planningTime", s.planningTime);
    args::requireNonNegative(owner, "setting gen.smoothingTime", s.smoothingTime);
    args::requirePositive(owner, "setting gen.budgetWallFactor", s.budgetWallFactor);
    if (s.planningIterations < 1 || s.planningIterations > 10000000)
        throw std::invalid_argument("Replanner: setting gen.planningIterations must be in [1, 10^7], got " +
                                    std::to_string(s.planningIterations));
    if (s.convergenceIterations > 1000000)
        throw std::invalid_argument(
            "Replanner: setting gen.convergenceIterations must be in [0, 10^6], got " +
            std::to_string(s.convergenceIterations));
}
} // namespace

GenPipeline::GenPipeline(const GenPipelineSettings& settings, const GenVehicle& vehicle,
                         std::shared_ptr<InstanceMap> map)
    : settings_(settings), vehicle_(vehicle), map_(std::move(map))
{
    validate(settings_, vehicle_);
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds bounds(3);
    for (int a = 0; a < 3; ++a)
    {
        // The whole sphere stays inside the map.
        const double extent = vehicle.upper[a] - vehicle.lower[a];
        const double shrink = extent > 4.0 * vehicle.robotRadius ? vehicle.robotRadius : 0.0;
        bounds.setLow(a, vehicle.lower[a] + shrink);
        bounds.setHigh(a, vehicle.upper[a] - shrink);
        planLower_[a] = vehicle.lower[a] + shrink;
        planUpper_[a] = vehicle.upper[a] - shrink;
    }
    space->setBounds(bounds);
    si_ = std::make_shared<ob::SpaceInformation>(space);
    checker_ = std::make_shared<MapValidityChecker>(si_, map_, nominalRadius());
    si_->setStateValidityChecker(checker_);
    motions_ = std::make_shared<MapMotionValidator>(si_, checker_, 0.02);
    motions_->setMaxSlope(vehicle.maxSlope, vehicle.robotRadius);
    si_->setMotionValidator(motions_);
    si_->setup();
    setUpPlanner();
    smoother_ = std::make_unique<ILQRSmoother>(si_);
    smoother_->setObstacleDistance(map_);
    smoother_->setRobotRadius(nominalRadius());
    smoother_->setCruiseSpeed(std::min(1.0, vehicle.trajectory.vMax));
}

GenPipeline::~GenPipeline() = default;

void GenPipeline::setUpPlanner()
{
    planner_ = std::make_shared<MultiRRTstar>(si_, settings_.instances);
    planner_->setSafetyClearance(vehicle_.safetyClearance);
    planner_->setShareCostBound(settings_.shareCostBound);
    // The horizon is applied by HorizonTargetSearch: every target is within reach, so AdaptiveRRTstar
    // plans exact paths (its own horizon mode ranks vertices by eq. (3), which ties along a straight line
    // and can end a path anywhere short of the horizon).
    planner_->setInstanceParameter("horizon", "0");
    planner_->setInstanceParameter("range", "1.5");
    // 30 ms budgets with the map's checker: Karaman and Frazzoli's k constant, no informed sampling. With
    // OMPL's 16x larger k, 100-seed flights had 1-3 colliding flights, CPU p95 up to 120 ms and a drop-out
    // flight stalling; without, 0 and 62-83 ms (docs/flight.md).
    planner_->setInstanceParameter("ompl_k_constant", "0");
    planner_->setInstanceParameter("informed_sampling", "0");
    // The flights of docs/flight.md are measured with the plain k-nearest neighbourhood; the neighbour
    // radius is measured on the 1 s benchmarks only.
    planner_->setInstanceParameter("neighbour_radius_factor", "0");
    planner_->setup();
}

ob::PlannerTerminationCondition GenPipeline::budgetCondition(double budget, unsigned threads) const
{
    return latencyTerminationCondition(vehicle_.clock, budget, settings_.budgetWallFactor * budget + 0.5,
                                       threads);
}

bool GenPipeline::inBounds(const Eigen::Vector3d& p) const
{
    return (p.array() >= planLower_.array()).all() && (p.array() <= planUpper_.array()).all();
}

Eigen::Vector3d GenPipeline::intoBounds(const Eigen::Vector3d& p) const
{
    const Eigen::Vector3d inset = (0.5 * (planUpper_ - planLower_)).cwiseMin(Eigen::Vector3d::Constant(0.01));
    return p.cwiseMax(planLower_ + inset).cwiseMin(planUpper_ - inset);
}

ob::OptimizationObjectivePtr GenPipeline::planningObjective() const
{
    if (settings_.objective == "length")
        return std::make_shared<ob::PathLengthOptimizationObjective>(si_);
    ClearanceObjective::Settings objective;
    objective.robotRadius = checker_->radius();
    objective.safetyClearance = vehicle_.safetyClearance;
    objective.weight = settings_.clearanceWeight;
    return std::make_shared<ClearanceObjective>(si_, std::shared_ptr<const ObstacleDistance>(map_),
                                                objective);
}

double GenPipeline::steepestChord(const BSplineTrajectory& traj) const
{
    // Chords over 0.5 s (about the unseen check's look-ahead at cruise speed) that leave the own column.
    constexpr double step = 0.1, window = 0.5;
    double steepest = 0.0;
    for (double t = 0.0; t + window <= traj.duration(); t += step)
    {
        const Eigen::Vector3d d = traj.position(t + window) - traj.position(t);
        const double horizontal = d.head<2>().norm();
        if (horizontal > vehicle_.robotRadius)
            steepest = std::max(steepest, std::abs(d.z()) / horizontal);
    }
    return steepest;
}

GenResult GenPipeline::run(const GenRequest& request)
{
    GenResult out;
    const RadiusScope radius(*checker_, request.radius, nominalRadius());
    if (request.attempt == 0)
        plannerMisses_ = 0;
    if (solve(request, out))
        selectAndFit(request, out);
    if (plannerFailed_)
        ++plannerMisses_;
    if (!out.trajectory && out.why.empty())
        out.why = "no usable candidate path";
    if (out.trajectory)
        out.why.clear();
    return out;
}

bool GenPipeline::solve(const GenRequest& r, GenResult& out)
{
    const LatencyStopwatch stage(vehicle_.clock);
    // A retry after the planner found nothing, from the same start to the same target on the same map and
    // radius, continues the instances' trees (OMPL's repeated solve()) with one more budget; otherwise a
    // retry after k cycles in a row whose planner found nothing is a fresh problem with (k + 1) budgets
    // (capping that at 2 budgets kept every cycle short but dropped forest flight success from ~97 % to
    // 86 %: dense forests need the longer searches). A retry after a cycle whose path the trajectory fit
    // refused keeps one budget: a longer search does not make the fit succeed (in the office, such chains of
    // five growing budgets were most of the cycles over 100 ms).
    const bool resume = r.attempt > 0 && plannerFailed_ && !r.newScan && r.planStart == lastPlanStart_ &&
                        r.target == lastTarget_ && checker_->radius() == lastRadius_;
    if (!resume)
    {
        // A fresh problem (another start, target, radius or map): AdaptiveRRTstar keeps its tree when the
        // start is unchanged (a vehicle holding still), but that tree was checked against an older map;
        // start afresh (keeping it leaves flights holding for ever with every solve timing out).
        planner_->clear();
        auto pdef = std::make_shared<ob::ProblemDefinition>(si_);
        ob::State* st = si_->allocState();
        setPosition(st, r.planStart);
        pdef->addStartState(st);
        setPosition(st, r.target);
        pdef->setGoalState(st, 1e-3);
        si_->freeState(st);
        pdef->setOptimizationObjective(planningObjective());
        for (const ob::PlannerPtr& instance : planner_->instances())
            if (auto* adaptive = dynamic_cast<AdaptiveRRTstar*>(instance.get()))
                adaptive->setGuidePath(r.guide);
        planner_->setProblemDefinition(pdef);
        lastPlanStart_ = r.planStart;
        lastTarget_ = r.target;
        lastRadius_ = checker_->radius();
    }
    out.resumed = resume;
    out.budget = settings_.planningTime * (resume ? 1.0 : 1.0 + plannerMisses_);
    const bool counted = vehicle_.clock == LatencyClock::Deterministic;
    // (k + 1) budgets of iterations after k misses, within ParallelPlan's declared 10^8
    const std::uint64_t iterations =
        std::uint64_t{settings_.planningIterations} * (resume ? 1u : 1u + std::uint64_t{plannerMisses_});
    planner_->setIterationLimit(
        counted ? static_cast<unsigned>(std::min<std::uint64_t>(iterations, 100000000)) : 0u);
    planner_->setConvergenceIterations(counted ? 0u : settings_.convergenceIterations);
    const ob::PlannerStatus status =
        planner_->solve(budgetCondition(out.budget, planner_->getInstanceCount()));
    out.plan = stage.seconds();
    plannerFailed_ =
        !(status == ob::PlannerStatus::EXACT_SOLUTION || status == ob::PlannerStatus::APPROXIMATE_SOLUTION) ||
        planner_->selectedIndex() < 0;
    if (plannerFailed_)
        out.why = std::string("MultiRRTstar: ") + status.asString() + " from " + fmt(r.planStart) +
                  " (clearance " + fmt(map_->distance(r.planStart) - checker_->radius()) + " m) to " +
                  fmt(r.target) + " (clearance " + fmt(map_->distance(r.target) - checker_->radius()) + " m)";
    return !plannerFailed_;
}

void GenPipeline::selectAndFit(const GenRequest& r, GenResult& out)
{
    const std::size_t candidates = planner_->candidates().size();
    for (std::size_t attempt = 0; attempt < candidates && !out.trajectory; ++attempt)
    {
        const ParallelPlan::Candidate& c = planner_->candidates()[planner_->selectedIndex()];
        if (c.rejected || c.clearance <= 0.0)
            break;
        // An approximate path (the target was not reached) must at least bring the vehicle closer to it.
        const double progress = (r.planStart - r.target).norm() - c.goalDistance;
        if (!c.exact && progress < settings_.minProgress)
        {
            plannerFailed_ = true; // the search found no way on: a retry may continue it
            out.why = "best path gets only " + fmt(progress) + " m closer to the target";
            break;
        }
        og::PathGeometric raw(*c.path);
        if (r.planStart != r.start)
        {
            ob::State* js = si_->allocState();
            setPosition(js, r.start);
            raw.prepend(js);
            si_->freeState(js);
        }
        out.endsAtGoal = r.towardsGoal && (checker_->position(raw.getStates().back()) - r.goal).norm() < 1e-3;
        if (raw.length() < 0.05 && !out.endsAtGoal)
        {
            out.why = "selected path is shorter than 5 cm";
            if (!planner_->rejectSelected() && planner_->selectedIndex() < 0)
                break;
            continue;
        }
        out.trajectory = smoothAndFit(raw, r, out);
        if (!out.trajectory)
        {
            const bool safe = planner_->rejectSelected();
            const int sel = planner_->selectedIndex();
            if (sel < 0 || planner_->candidates()[sel].rejected ||
                (!safe && planner_->candidates()[sel].clearance <= 0))
                break;
        }
    }
}

std::shared_ptr<const BSplineTrajectory> GenPipeline::smoothAndFit(const og::PathGeometric& raw,
                                                                   const GenRequest& r, GenResult& out)
{
    og::PathGeometric smoothed(raw);
    LatencyStopwatch stage(vehicle_.clock);
    bool changed = false;
    if (settings_.smoothingTime > 0.0 && smoothed.getStateCount() >= 3)
    {
        try
        {
            changed = smoother_->smooth(smoothed, budgetCondition(settings_.smoothingTime, 1));
        }
        catch (const std::exception& e)
        {
            OMPL_WARN("Replanner: smoothing failed (%s); using the unsmoothed path", e.what());
            changed = false;
        }
    }
    out.smooth += stage.seconds();
    stage.restart();
    // Cruise a little below vMax so that later joins (whose first knot interval is fixed by the start
    // state) stay within the limits; then retry at the full limit, unless the start speed could not be
    // braked for the path's first turns, which a higher limit does not change (no such retry succeeded in
    // 122 fits: docs/flight.md).
    std::shared_ptr<BSplineTrajectory> trajectory;
    for (int variant = changed ? 0 : 2; variant < 4 && !trajectory; ++variant)
    {
        BSplineTrajectoryOptions options = vehicle_.trajectory;
        if (variant % 2 == 0)
            options.vMax *= 0.95;
        try
        {
            trajectory =
                std::make_shared<BSplineTrajectory>(variant < 2 ? smoothed : raw, options, r.v0, r.a0);
            // The smoother may straighten a path that the slope limit made gentle into a steeper one beyond
            // the camera's view: then fit the raw path instead (kept if it is steep too).
            if (variant < 2 && vehicle_.maxSlope > 0.0 &&
                steepestChord(*trajectory) > vehicle_.maxTrajectorySlope)
            {
                trajectory.reset();
                variant = 1;
            }
        }
        catch (const TrajectoryStartInfeasible& e)
        {
            out.why = std::string("trajectory: ") + e.what();
            variant += variant % 2 == 0 ? 1 : 0;
        }
        catch (const std::exception& e)
        {
            out.why = std::string("trajectory: ") + e.what();
        }
    }
    out.fit += stage.seconds();
    return trajectory;
}

} // namespace ompl_mav
