#include <ompl_mav/collision/ClearanceMotionValidator.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/planners/ClearanceObjective.h>
#include <ompl_mav/planners/DeclaredRange.h>

#include <ompl_mav/sampling/GuidePath.h>

#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/tools/config/SelfConfig.h>
#include <ompl/util/String.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <typeinfo>

namespace ompl_mav
{

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace
{
// Before a solution exists, choose-parent and rewiring look at the k nearest only within this fraction of
// `range`: it cuts the collision checks to a first solution by 3x in forest (docs/adaptive-rrtstar.md).
constexpr double kPreSolutionRadiusFactor = 0.5;
// Share of samples drawn uniformly from the bounds even while the lattice is in use. The fallback after
// consecutive invalid picks handles a blocked ellipsoid; this handles a path that leaves the ellipsoid
// through free space (then extensions keep succeeding inside it and the fallback never triggers), and so
// keeps the planner probabilistically complete.
constexpr double kUniformFraction = 0.05;
// Before the first solution (pre_solution_range_factor > 1), a blocked extension keeps its free part backed
// off by this fraction of `range` from the obstacle, when at least kBlockedMinKeep * range is left: a vertex
// right at a surface only starts more blocked extensions (without the back-off a first solution takes
// longer).
constexpr double kBlockedBackOff = 0.5;
constexpr double kBlockedMinKeep = 0.25;
// With a cost bound (informed sampling, setSharedCostBound), a sample outside its informed ellipsoid is
// redrawn at most this many times (then the last draw is used and the steered state is judged again).
constexpr unsigned kBoundRedraws = 16;
// The free-path measurement (measureFreePath): this many straight motions of kFreePathProbeRanges * range,
// each from a valid uniform state (at most kFreePathStartTries draws) towards a uniform state.
constexpr unsigned kFreePathProbes = 64;
constexpr double kFreePathProbeRanges = 4.0;
constexpr unsigned kFreePathStartTries = 10;
// Guide (see the class comment): the search's budget of validity checks per attempt; the share of guide
// samples drawn around the frontier before the first solution, and how many pieces past the frontier that
// window reaches; the grid offset is drawn in [0, resolution) per axis.
constexpr std::size_t kGuideMaxChecks = 400000;
constexpr double kGuideFrontierShare = 0.5;
constexpr std::size_t kGuideFrontierAhead = 2;
constexpr double kGuideProgressFraction = 0.25;
// Iterations without the frontier advancing before it steps back one piece (tickGuide). Iterations, not
// new vertices: a tree stuck at an obstacle adds few vertices, and it is then that the guide must give way.
constexpr std::uint64_t kGuideFrontierPatience = 1000;
// Back-offs of the frontier before the guide is searched again with the space's own checks (buildGuide),
// and before the guide is given up for the start-goal ellipsoid (tickGuide).
constexpr unsigned kGuideBackoffsBeforeStrict = 2;
constexpr unsigned kGuideBackoffsBeforeDrop = 4;
// The fixed RNG seed of a parameter prototype (it never plans; any value would do).
constexpr std::uint_fast32_t kPrototypeSeed = 1;
// Default range as a fraction of the space's maximum extent (1.7 m in paper-boxes, 2.3 m in forest).
constexpr double kDefaultRangeFraction = 0.05;
} // namespace

AdaptiveRRTstar::AdaptiveRRTstar(const ob::SpaceInformationPtr& si) : ob::Planner(si, "AdaptiveRRTstar")
{
    declareParameters();
    guardParameters(params());
}

AdaptiveRRTstar::AdaptiveRRTstar(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed)
    : ob::Planner(si, "AdaptiveRRTstar"), rng_(seed)
{
    declareParameters();
    guardParameters(params());
}

std::shared_ptr<AdaptiveRRTstar> AdaptiveRRTstar::parameterPrototype(const ob::SpaceInformationPtr& si)
{
    return std::shared_ptr<AdaptiveRRTstar>(new AdaptiveRRTstar(si, kPrototypeSeed));
}

void AdaptiveRRTstar::declareParameters()
{
    specs_.approximateSolutions = true;
    specs_.optimizingPaths = true;
    specs_.canReportIntermediateSolutions = true;

    declareParam<double>("range", this, &AdaptiveRRTstar::setRange, &AdaptiveRRTstar::getRange,
                         "0.:0.1:10000.");
    declareParam<double>("neighbour_radius_factor", this, &AdaptiveRRTstar::setNeighbourRadiusFactor,
                         &AdaptiveRRTstar::getNeighbourRadiusFactor, "0.:0.5:100.");
    declareParam<double>("pre_solution_range_factor", this, &AdaptiveRRTstar::setPreSolutionRangeFactor,
                         &AdaptiveRRTstar::getPreSolutionRangeFactor, "1.:0.5:20.");
    declareParam<double>("goal_bias", this, &AdaptiveRRTstar::setGoalBias, &AdaptiveRRTstar::getGoalBias,
                         "0.:.05:1.");
    declareParam<double>("rewire_factor", this, &AdaptiveRRTstar::setRewireFactor,
                         &AdaptiveRRTstar::getRewireFactor, "1.0:0.01:4.0");
    declareParam<bool>("delay_collision_checking", this, &AdaptiveRRTstar::setDelayCollisionChecking,
                       &AdaptiveRRTstar::getDelayCollisionChecking, "0,1");
    declareParam<double>("horizon", this, &AdaptiveRRTstar::setHorizon, &AdaptiveRRTstar::getHorizon,
                         "0.:0.5:10000.");
    declareParam<double>("horizon_tie_tolerance", this, &AdaptiveRRTstar::setHorizonTieTolerance,
                         &AdaptiveRRTstar::getHorizonTieTolerance, "0.:0.01:10.");
    declareParam<double>("min_radius", this, &AdaptiveRRTstar::setMinRadius, &AdaptiveRRTstar::getMinRadius,
                         "0.1:0.1:1000.");
    declareParam<unsigned>("lattice_order", this, &AdaptiveRRTstar::setLatticeOrder,
                           &AdaptiveRRTstar::getLatticeOrder, "1:1:64");
    declareParam<bool>("use_lattice", this, &AdaptiveRRTstar::setUseLattice, &AdaptiveRRTstar::getUseLattice,
                       "0,1");
    declareParam<unsigned>("fallback_threshold", this, &AdaptiveRRTstar::setFallbackThreshold,
                           &AdaptiveRRTstar::getFallbackThreshold, "0:1:1000");
    declareParam<bool>("informed_sampling", this, &AdaptiveRRTstar::setInformedSampling,
                       &AdaptiveRRTstar::getInformedSampling, "0,1");
    declareParam<bool>("ompl_k_constant", this, &AdaptiveRRTstar::setOmplKConstant,
                       &AdaptiveRRTstar::getOmplKConstant, "0,1");
    declareParam<double>("band_rejection", this, &AdaptiveRRTstar::setBandRejection,
                         &AdaptiveRRTstar::getBandRejection, "0.:0.05:1.");

    declareParam<bool>("guide", this, &AdaptiveRRTstar::setGuide, &AdaptiveRRTstar::getGuide, "0,1");
    declareParam<double>("guide_resolution", this, &AdaptiveRRTstar::setGuideResolution,
                         &AdaptiveRRTstar::getGuideResolution, "0.05:0.05:10.");
    declareParam<double>("guide_radius", this, &AdaptiveRRTstar::setGuideRadius,
                         &AdaptiveRRTstar::getGuideRadius, "0.1:0.1:100.");
    declareParam<unsigned>("guide_stall_iterations", this, &AdaptiveRRTstar::setGuideStallIterations,
                           &AdaptiveRRTstar::getGuideStallIterations, "0:1:100000");

    addPlannerProgressProperty("iterations INTEGER", [this] { return std::to_string(iterations()); });
    addPlannerProgressProperty("best cost REAL", [this] { return ompl::toString(bestCostValue()); });
}

AdaptiveRRTstar::~AdaptiveRRTstar()
{
    freeMemory();
    if (rstate_)
        si_->freeState(rstate_);
    if (xstate_)
        si_->freeState(xstate_);
    if (lvstate_)
        si_->freeState(lvstate_);
}

void AdaptiveRRTstar::setRange(double range)
{
    requireDeclaredRange(*this, "range", range);
    range_ = range;
}

void AdaptiveRRTstar::setGoalBias(double bias)
{
    requireDeclaredRange(*this, "goal_bias", bias);
    goalBias_ = bias;
}

void AdaptiveRRTstar::setGuideStallIterations(unsigned iterations)
{
    requireDeclaredRange(*this, "guide_stall_iterations", iterations);
    guideStallIterations_ = iterations;
}

void AdaptiveRRTstar::setRewireFactor(double factor)
{
    requireDeclaredRange(*this, "rewire_factor", factor);
    if (!(factor > 0.0))
        throw std::invalid_argument(getName() + ": rewire_factor must be positive, got " +
                                    std::to_string(factor));
    rewireFactor_ = factor;
}

void AdaptiveRRTstar::setHorizon(double horizon)
{
    requireDeclaredRange(*this, "horizon", horizon);
    if (!(horizon >= 0.0))
        throw std::invalid_argument(getName() + ": horizon must be >= 0 (0 = off), got " +
                                    std::to_string(horizon));
    horizon_ = horizon;
    latticeDirty_ = true;
}

void AdaptiveRRTstar::setPreSolutionRangeFactor(double factor)
{
    requireDeclaredRange(*this, "pre_solution_range_factor", factor);
    if (!(factor >= 1.0) || !std::isfinite(factor))
        throw std::invalid_argument(getName() + ": pre_solution_range_factor must be >= 1 and finite, got " +
                                    std::to_string(factor));
    preSolutionRangeFactor_ = factor;
}

void AdaptiveRRTstar::setHorizonTieTolerance(double tolerance)
{
    requireDeclaredRange(*this, "horizon_tie_tolerance", tolerance);
    if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
        throw std::invalid_argument(getName() + ": horizon_tie_tolerance must be >= 0 and finite, got " +
                                    std::to_string(tolerance));
    horizonTieTolerance_ = tolerance;
}

void AdaptiveRRTstar::setMinRadius(double radius)
{
    requireDeclaredRange(*this, "min_radius", radius);
    if (!(radius > 0.0) || !std::isfinite(radius))
        throw std::invalid_argument(getName() + ": min_radius must be positive and finite, got " +
                                    std::to_string(radius));
    minRadius_ = radius;
    latticeDirty_ = true;
}

void AdaptiveRRTstar::setLatticeOrder(unsigned order)
{
    requireDeclaredRange(*this, "lattice_order", order);
    if (order == 0)
        throw std::invalid_argument(getName() + ": lattice_order must be at least 1");
    order_ = order;
    latticeDirty_ = true;
}

void AdaptiveRRTstar::setUseLattice(bool use)
{
    useLattice_ = use;
    latticeDirty_ = true;
}

void AdaptiveRRTstar::setBandRejection(double probability)
{
    requireDeclaredRange(*this, "band_rejection", probability);
    if (!(probability >= 0.0 && probability <= 1.0))
        throw std::invalid_argument("AdaptiveRRTstar: band_rejection must be in [0, 1], got " +
                                    std::to_string(probability));
    bandRejection_ = probability;
}

void AdaptiveRRTstar::setNeighbourRadiusFactor(double factor)
{
    requireDeclaredRange(*this, "neighbour_radius_factor", factor);
    if (!(factor >= 0.0) || !std::isfinite(factor))
        throw std::invalid_argument("AdaptiveRRTstar: neighbour_radius_factor must be finite and >= 0, got " +
                                    std::to_string(factor));
    neighbourRadiusFactor_ = factor;
}

void AdaptiveRRTstar::setGuideResolution(double resolution)
{
    requireDeclaredRange(*this, "guide_resolution", resolution);
    if (!(resolution > 0.0) || !std::isfinite(resolution))
        throw std::invalid_argument(getName() + ": guide_resolution must be positive and finite, got " +
                                    std::to_string(resolution));
    guideResolution_ = resolution;
}

void AdaptiveRRTstar::setGuideRadius(double radius)
{
    requireDeclaredRange(*this, "guide_radius", radius);
    if (!(radius > 0.0) || !std::isfinite(radius))
        throw std::invalid_argument(getName() + ": guide_radius must be positive and finite, got " +
                                    std::to_string(radius));
    guideRadius_ = radius;
}

void AdaptiveRRTstar::resetGuide()
{
    guidePath_.clear();
    guideLattices_.clear();
    guideTried_ = false;
    guideFrontier_ = 0;
    guideSinceAdvance_ = 0;
    guideBackoffs_ = 0;
    guideStrict_ = false;
    guideRebuild_ = false;
    guideStall_ = 0;
    guideProgress_ = std::numeric_limits<double>::infinity();
}

void AdaptiveRRTstar::setGuidePath(std::vector<Eigen::Vector3d> waypoints)
{
    for (const Eigen::Vector3d& p : waypoints)
        if (!p.allFinite())
            throw std::invalid_argument(getName() + ": setGuidePath: a waypoint is not finite");
    givenGuide_ = std::move(waypoints);
}

void AdaptiveRRTstar::buildGuide(const ob::PlannerTerminationCondition& ptc)
{
    guideTried_ = true;
    if (!givenGuide_.empty() && !guideStrict_)
    {
        std::vector<Eigen::Vector3d> path{startPos_};
        path.insert(path.end(), givenGuide_.begin(), givenGuide_.end());
        path.push_back(goalPos_);
        layGuide(std::move(path));
        return;
    }
    // The guide's search is charged to collision checking: its time is mostly the cells' and edges' checks
    // (which the benchmark's checker wrappers count as collision checking too).
    const Stage left = enterStage(Stage::CollisionChecking);
    const auto stop = [&ptc] { return ptc(); };
    double res = guideResolution_;
    bool found = false;
    std::vector<Eigen::Vector3d> path;
    for (int attempt = 0; attempt < 2 && !found && !ptc(); ++attempt, res *= 0.5)
    {
        const Eigen::Vector3d offset(rng_.uniformReal(0.0, res), rng_.uniformReal(0.0, res),
                                     rng_.uniformReal(0.0, res));
        GuidePath::Stats stats;
        if (guideStrict_)
            found = GuidePath::search(*si_, roots_.front()->state, startPos_, goalPos_, res, offset,
                                      kGuideMaxChecks, path, &stats, stop);
        else
        {
            // Cells from the OcTree up front, edges by the relaxed sphere (see GuidePath) when the checker
            // allows.
            const GuidePath::Occupancy occupancy = GuidePath::relaxedOccupancy(*si_, res);
            found = GuidePath::search(*si_, roots_.front()->state, startPos_, goalPos_, res, offset,
                                      kGuideMaxChecks, path, &stats, stop,
                                      GuidePath::relaxedSphereTest(*si_, res), &occupancy);
        }
        guideChecks_ += stats.checked;
    }
    // (a strict search that finds nothing keeps the guide there was)
    if (found)
        layGuide(std::move(path));
    OMPL_DEBUG("%s: guide %s, %zu waypoints, %zu ellipsoids, %llu checks", getName().c_str(),
               found ? "found" : "not found", guidePath_.size(), guideLattices_.size(),
               static_cast<unsigned long long>(guideChecks_));
    enterStage(left);
}

void AdaptiveRRTstar::layGuide(std::vector<Eigen::Vector3d> path)
{
    guidePath_ = std::move(path);
    guideLattices_.clear();
    guideFrontier_ = 0;
    guideSinceAdvance_ = 0;
    Eigen::Vector3d lower, upper;
    AdaptiveEllipsoidSampler::positionBounds(si_->getStateSpace().get(), lower, upper);
    const std::vector<Eigen::Vector3d> pieces = GuidePath::subdivide(guidePath_, 2.0 * guideRadius_);
    try
    {
        for (std::size_t i = 1; i < pieces.size(); ++i)
        {
            guideLattices_.push_back(
                EllipsoidLattice::between(pieces[i - 1], pieces[i], lower, upper, guideRadius_, order_));
            if (guideLattices_.back().empty())
                guideLattices_.pop_back();
        }
    }
    catch (const std::exception& e)
    {
        OMPL_WARN("%s: no guide lattice (%s)", getName().c_str(), e.what());
        guideLattices_.clear();
    }
}

void AdaptiveRRTstar::noteGuideProgress(const Motion* m)
{
    // The frontier: the furthest piece (within a few past the current one) whose ellipsoid holds a vertex.
    const Eigen::Vector3d p = position(m->state);
    const std::size_t last = std::min(guideLattices_.size() - 1, guideFrontier_ + 1 + kGuideFrontierAhead);
    for (std::size_t j = last; j > guideFrontier_; --j)
        if (guideLattices_[j].insideEllipsoid(p))
        {
            guideFrontier_ = j;
            guideSinceAdvance_ = 0;
            return;
        }
}

void AdaptiveRRTstar::tickGuide()
{
    // The frontier can run ahead of the tree: an ellipsoid reaches through a thin wall, so a vertex behind
    // the wall counts as reached. Without an advance for a while it steps back one piece.
    if (++guideSinceAdvance_ < kGuideFrontierPatience)
        return;
    guideSinceAdvance_ = 0;
    if (guideFrontier_ > 0)
        --guideFrontier_;
    ++guideBackoffs_;
    // Stuck for long: the relaxed sphere may have led through a gap the vehicle cannot pass (a hole in a
    // scanned wall); search once more with the space's own checks. Stuck after that too (the guide leads
    // into a pocket the tree cannot leave towards the goal): sample the start-goal ellipsoid again.
    if (guideBackoffs_ >= kGuideBackoffsBeforeStrict && !guideStrict_)
        guideRebuild_ = true;
    else if (guideBackoffs_ >= kGuideBackoffsBeforeStrict + kGuideBackoffsBeforeDrop)
    {
        OMPL_DEBUG("%s: the tree does not follow the guide; back to the start-goal ellipsoid",
                   getName().c_str());
        guideLattices_.clear();
    }
}

void AdaptiveRRTstar::sampleGuide(ob::State* s)
{
    const std::size_t count = guideLattices_.size();
    std::size_t seg;
    if (!bestGoal_ && rng_.uniform01() < kGuideFrontierShare)
    {
        const std::size_t lo = guideFrontier_ > 0 ? guideFrontier_ - 1 : 0;
        const std::size_t hi = std::min(count - 1, guideFrontier_ + kGuideFrontierAhead);
        seg = lo + static_cast<std::size_t>(rng_.uniformInt(0, static_cast<int>(hi - lo)));
    }
    else
        seg = static_cast<std::size_t>(rng_.uniformInt(0, static_cast<int>(count) - 1));
    const EllipsoidLattice& lattice = guideLattices_[seg];
    const ob::StateSpace* space = si_->getStateSpace().get();
    if (space->getType() == ob::STATE_SPACE_SE3)
        uniform_->sampleUniform(s); // the orientation; the position is overwritten below
    AdaptiveEllipsoidSampler::setPosition(space, s,
                                          lattice.jitteredPoint(rng_, lattice.lower(), lattice.upper()));
    ++guideSamples_;
}

void AdaptiveRRTstar::measureFreePath(const ob::PlannerTerminationCondition& ptc)
{
    const double length = kFreePathProbeRanges * range_;
    double free = 0.0;
    unsigned blocked = 0;
    // one long motion check can take long (up to motionSegments' cap of checks): the budget is looked at
    // before each probe, and a measurement it interrupts is made again in the next solve()
    for (unsigned probe = 0; probe < kFreePathProbes; ++probe)
    {
        if (ptc())
            return;
        bool valid = false;
        for (unsigned tries = 0; tries < kFreePathStartTries && !valid; ++tries)
        {
            uniform_->sampleUniform(rstate_);
            valid = checkState(rstate_);
        }
        if (!valid)
            continue;
        uniform_->sampleUniform(lvstate_);
        const double d = si_->distance(rstate_, lvstate_);
        if (!(d > 0.0))
            continue;
        if (d > length)
            si_->getStateSpace()->interpolate(rstate_, lvstate_, length / d, xstate_);
        else
            si_->copyState(xstate_, lvstate_);
        const double l = std::min(d, length);
        std::pair<ob::State*, double> lastValid(lvstate_, 0.0);
        if (checkMotion(rstate_, xstate_, lastValid))
            free += l;
        else
        {
            free += std::clamp(lastValid.second, 0.0, 1.0) * l;
            ++blocked;
        }
    }
    freePathMeasured_ = true;
    freePath_ = blocked > 0 ? free / blocked : std::numeric_limits<double>::infinity();
}

double AdaptiveRRTstar::neighbourRadius() const
{
    if (neighbourRadiusFactor_ <= 0.0)
        return std::numeric_limits<double>::infinity();
    return std::max(range_, neighbourRadiusFactor_ * freePath_);
}

void AdaptiveRRTstar::setFallbackThreshold(unsigned threshold)
{
    requireDeclaredRange(*this, "fallback_threshold", threshold);
    fallbackThreshold_ = threshold;
    if (adaptive_)
        adaptive_->setFallbackThreshold(threshold);
}

const EllipsoidLattice* AdaptiveRRTstar::lattice() const
{
    if (!adaptive_ || !useLattice_ || adaptive_->lattice().empty())
        return nullptr;
    return &adaptive_->lattice();
}

void AdaptiveRRTstar::setup()
{
    ob::Planner::setup();
    if (range_ <= 0.0)
    {
        // See docs/adaptive-rrtstar.md: the range that minimises the time to a first solution in paper-boxes
        // and forest.
        range_ = kDefaultRangeFraction * si_->getMaximumExtent();
    }
    if (!nn_)
        nn_.reset(ompl::tools::SelfConfig::getDefaultNearestNeighbors<Motion*>(this));
    const auto* traced = dynamic_cast<const ClearanceMotionValidator*>(si_->getMotionValidator().get());
    recheckKeptMotion_ = !traced || !traced->sphereTraced();
    const ob::StateSpace* distanceSpace = si_->getStateSpace().get();
    if (typeid(*distanceSpace) == typeid(ob::RealVectorStateSpace) && distanceSpace->getDimension() == 3)
    {
        // Plain R^3: the Euclidean distance of RealVectorStateSpace::distance, same operations in the same
        // order, without its virtual call and loop (the nearest-neighbour structure calls this most).
        nn_->setDistanceFunction(
            [](const Motion* a, const Motion* b)
            {
                const double* p = a->state->as<ob::RealVectorStateSpace::StateType>()->values;
                const double* q = b->state->as<ob::RealVectorStateSpace::StateType>()->values;
                const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
                return std::sqrt(dx * dx + dy * dy + dz * dz);
            });
    }
    else
        nn_->setDistanceFunction([this](const Motion* a, const Motion* b)
                                 { return si_->distance(a->state, b->state); });

    if (pdef_ && pdef_->hasOptimizationObjective())
        opt_ = pdef_->getOptimizationObjective();
    else
    {
        opt_ = std::make_shared<ob::PathLengthOptimizationObjective>(si_);
        if (pdef_)
            pdef_->setOptimizationObjective(opt_);
    }

    const ob::StateSpace* space = si_->getStateSpace().get();
    positional_ = AdaptiveEllipsoidSampler::supports(space);
    if (!uniform_)
        uniform_ = si_->allocStateSampler();
    if (positional_ && !adaptive_)
        adaptive_ = std::make_shared<AdaptiveEllipsoidSampler>(space, EllipsoidLattice(), fallbackThreshold_);
    if (!positional_ && !warnedSampler_)
    {
        OMPL_WARN("%s: space '%s' is neither R^3 nor SE(3); sampling with its default sampler, no ellipsoid",
                  getName().c_str(), space->getName().c_str());
        warnedSampler_ = true;
    }
    if (!rstate_)
        rstate_ = si_->allocState();
    if (!xstate_)
        xstate_ = si_->allocState();
    if (!lvstate_)
        lvstate_ = si_->allocState();
    latticeDirty_ = true;
}

void AdaptiveRRTstar::freeMemory()
{
    for (auto& m : motions_)
        if (m.state)
            si_->freeState(m.state);
    motions_.clear();
    for (auto* s : goalStates_)
        si_->freeState(s);
    goalStates_.clear();
    if (horizonState_)
        si_->freeState(horizonState_);
    horizonState_ = nullptr;
}

void AdaptiveRRTstar::clear()
{
    ob::Planner::clear();
    freeMemory();
    if (nn_)
        nn_->clear();
    roots_.clear();
    goalMotions_.clear();
    bestGoal_ = nullptr;
    approx_ = nullptr;
    approxValue_ = std::numeric_limits<double>::infinity();
    approxToGoal_ = std::numeric_limits<double>::infinity();
    goalNode_ = nullptr;
    // The lattice stays: it depends only on start, target, bounds and the lattice parameters, and each of
    // those marks it dirty when it changes (setup() for the bounds). Rebuilding it cost ~10 % of a
    // first-solution run with the fast checker.
    iterations_ = 0;
    bestCost_ = std::numeric_limits<double>::infinity();
    reportedCost_ = std::numeric_limits<double>::infinity();
    motionChecks_ = 0;
    freePath_ = std::numeric_limits<double>::infinity();
    freePathMeasured_ = false;
    radiusHoldsK_ = false;
    boundRejections_ = 0;
    resetGuide();
    guideChecks_ = 0;
    guideSamples_ = 0;
    stageNs_.fill(0);
}

Eigen::Vector3d AdaptiveRRTstar::position(const ob::State* s) const
{
    return AdaptiveEllipsoidSampler::position(si_->getStateSpace().get(), s);
}

double AdaptiveRRTstar::boundEstimate(const ob::State* s) const
{
    const Eigen::Vector3d p = position(s);
    return (p - startPos_).norm() + std::max(0.0, (p - goalPos_).norm() - goalSlack_);
}

bool AdaptiveRRTstar::checkMotion(const ob::State* a, const ob::State* b)
{
    ++motionChecks_;
    const Stage left = enterStage(Stage::CollisionChecking);
    const bool valid = si_->checkMotion(a, b);
    enterStage(left);
    return valid;
}

bool AdaptiveRRTstar::checkMotion(const ob::State* a, const ob::State* b,
                                  std::pair<ob::State*, double>& lastValid)
{
    ++motionChecks_;
    const Stage left = enterStage(Stage::CollisionChecking);
    const bool valid = si_->checkMotion(a, b, lastValid);
    enterStage(left);
    return valid;
}

bool AdaptiveRRTstar::checkState(const ob::State* s)
{
    const Stage left = enterStage(Stage::CollisionChecking);
    const bool valid = si_->isValid(s);
    enterStage(left);
    return valid;
}

AdaptiveRRTstar::Motion* AdaptiveRRTstar::addMotion(const ob::State* state, Motion* parent, ob::Cost incCost)
{
    motions_.emplace_back();
    Motion* m = &motions_.back();
    m->state = si_->cloneState(state);
    if (parent)
        setParent(m, parent, incCost);
    else
        m->cost = opt_->identityCost();
    const Stage left = enterStage(Stage::NearestNeighbours);
    nn_->add(m);
    enterStage(left);
    noteGoal(m);
    noteCostChanged(m);
    return m;
}

void AdaptiveRRTstar::setParent(Motion* m, Motion* parent, ob::Cost incCost)
{
    if (m->parent)
    {
        if (m->prevSibling)
            m->prevSibling->nextSibling = m->nextSibling;
        else
            m->parent->firstChild = m->nextSibling;
        if (m->nextSibling)
            m->nextSibling->prevSibling = m->prevSibling;
    }
    m->parent = parent;
    m->prevSibling = nullptr;
    m->nextSibling = parent->firstChild;
    if (parent->firstChild)
        parent->firstChild->prevSibling = m;
    parent->firstChild = m;
    m->incCost = incCost;
    m->cost = opt_->combineCosts(parent->cost, incCost);
}

void AdaptiveRRTstar::propagateCosts(Motion* m)
{
    stack_.clear();
    for (Motion* c = m->firstChild; c; c = c->nextSibling)
        stack_.push_back(c);
    while (!stack_.empty())
    {
        Motion* c = stack_.back();
        stack_.pop_back();
        c->cost = opt_->combineCosts(c->parent->cost, c->incCost);
        noteCostChanged(c);
        for (Motion* g = c->firstChild; g; g = g->nextSibling)
            stack_.push_back(g);
    }
}

void AdaptiveRRTstar::noteGoal(Motion* m)
{
    if (horizonMode_)
        return;
    double distance = std::numeric_limits<double>::infinity();
    const bool sat = pdef_->getGoal()->isSatisfied(m->state, &distance);
    if (sat)
    {
        m->inGoal = true;
        goalMotions_.push_back(m);
    }
    else if (distance < approxValue_)
    {
        approxValue_ = distance;
        approx_ = m;
    }
}

void AdaptiveRRTstar::noteCostChanged(Motion* m)
{
    // Costs only decrease, so the lowest eq. (3) cost (approxValue_) is tracked exactly by looking at every
    // change. The end point (approx_) follows the tie rule incrementally, for the stopping test in solve();
    // finish() applies the rule exactly (selectHorizonEnd).
    if (!horizonMode_ || !m->parent)
        return;
    const double toGoal = (position(m->state) - goalPos_).norm();
    const double eq3 = m->cost.value() + toGoal;
    const double tie = horizonTie(std::min(eq3, approxValue_));
    if (!approx_ || eq3 < approxValue_ - tie || (eq3 <= approxValue_ + tie && toGoal < approxToGoal_))
    {
        approx_ = m;
        approxToGoal_ = toGoal;
    }
    approxValue_ = std::min(approxValue_, eq3);
}

double AdaptiveRRTstar::horizonTie(double eq3) const
{
    // The tolerance, plus a relative 1e-12 so that points on one straight line tie despite rounding.
    return horizonTieTolerance_ + 1e-12 * std::abs(eq3);
}

void AdaptiveRRTstar::selectHorizonEnd()
{
    // Eq. (3) ranks every point on the straight line from the start towards the goal the same (length +
    // distance to the goal = |goal - start|), and nearly so along any nearly straight path. Among the
    // vertices whose eq. (3) cost is within horizonTie of the lowest, the one nearest the goal wins (the
    // farthest along); equal distances go to the lower eq. (3) cost, then to the older vertex.
    double best = std::numeric_limits<double>::infinity();
    for (const auto& m : motions_)
        if (m.parent)
            best = std::min(best, m.cost.value() + (position(m.state) - goalPos_).norm());
    if (!std::isfinite(best))
        return;
    const double limit = best + horizonTie(best);
    Motion* end = nullptr;
    double endToGoal = std::numeric_limits<double>::infinity(), endEq3 = endToGoal;
    for (auto& m : motions_)
    {
        if (!m.parent)
            continue;
        const double toGoal = (position(m.state) - goalPos_).norm();
        const double eq3 = m.cost.value() + toGoal;
        if (eq3 <= limit && (toGoal < endToGoal || (toGoal == endToGoal && eq3 < endEq3)))
        {
            end = &m;
            endToGoal = toGoal;
            endEq3 = eq3;
        }
    }
    approx_ = end;
    approxToGoal_ = endToGoal;
    approxValue_ = best;
}

void AdaptiveRRTstar::updateBestGoal()
{
    for (Motion* g : goalMotions_)
        if (!bestGoal_ || opt_->isCostBetterThan(g->cost, bestGoal_->cost))
            bestGoal_ = g;
    if (!bestGoal_)
        return;
    const double cost = bestGoal_->cost.value();
    bestCost_.store(cost, std::memory_order_relaxed);
    if (cost < reportedCost_)
    {
        reportedCost_ = cost;
        if (const auto& callback = pdef_->getIntermediateSolutionCallback())
        {
            reportStates_.clear();
            for (const Motion* m = bestGoal_; m; m = m->parent)
                reportStates_.push_back(m->state);
            std::reverse(reportStates_.begin(), reportStates_.end());
            callback(this, reportStates_, bestGoal_->cost);
        }
    }
}

void AdaptiveRRTstar::sample(ob::State* s)
{
    if (!guideLattices_.empty())
    {
        if (rng_.uniform01() >= kUniformFraction)
            sampleGuide(s);
        else
            uniform_->sampleUniform(s);
        return;
    }
    if (adaptive_ && useLattice_ && rng_.uniform01() >= kUniformFraction)
        adaptive_->sampleUniform(s);
    else
        uniform_->sampleUniform(s);
}

void AdaptiveRRTstar::reportSampleOutcome(bool valid)
{
    if (!adaptive_ || !useLattice_)
        return;
    if (valid)
        adaptive_->reportValid();
    else
        adaptive_->reportInvalid();
}

void AdaptiveRRTstar::prepareSampler()
{
    if (!adaptive_)
        return;
    const Eigen::Vector3d target = horizonMode_ ? position(horizonState_) : goalPos_;
    const bool haveTarget = !goalStates_.empty();
    if (!latticeDirty_ && haveTarget && latticeStart_.isApprox(startPos_, 0.0) &&
        latticeTarget_.isApprox(target, 0.0))
        return;
    latticeDirty_ = false;
    resetGuide(); // a new start or target: the guide is searched again when needed
    latticeStart_ = startPos_;
    latticeTarget_ = target;
    if (!useLattice_ || !haveTarget)
    {
        adaptive_->setLattice(EllipsoidLattice());
        return;
    }
    Eigen::Vector3d lower, upper;
    AdaptiveEllipsoidSampler::positionBounds(si_->getStateSpace().get(), lower, upper);
    const Stage left = enterStage(Stage::Sampling);
    try
    {
        adaptive_->setLattice(EllipsoidLattice::between(startPos_, target, lower, upper, minRadius_, order_));
    }
    catch (const std::exception& e)
    {
        OMPL_WARN("%s: no lattice (%s); sampling uniformly", getName().c_str(), e.what());
        adaptive_->setLattice(EllipsoidLattice());
    }
    enterStage(left);
}

bool AdaptiveRRTstar::validStarts(std::vector<const ob::State*>& starts, ob::PlannerStatus& status)
{
    for (unsigned i = 0; i < pdef_->getStartStateCount(); ++i)
    {
        const ob::State* s = pdef_->getStartState(i);
        if (si_->satisfiesBounds(s) && checkState(s))
            starts.push_back(s);
        else
            OMPL_WARN("%s: start state %u is invalid", getName().c_str(), i);
    }
    if (starts.empty())
    {
        OMPL_ERROR("%s: no valid start state", getName().c_str());
        status = ob::PlannerStatus::INVALID_START;
        return false;
    }
    return true;
}

bool AdaptiveRRTstar::validGoalStates(const ob::Goal& goal, std::vector<ob::State*>& goals,
                                      ob::PlannerStatus& status)
{
    auto invalidGoal = [&]
    {
        for (auto* g : goals)
            si_->freeState(g);
        goals.clear();
        OMPL_ERROR("%s: the goal is invalid (in collision or out of bounds)", getName().c_str());
        status = ob::PlannerStatus::INVALID_GOAL;
        return false;
    };
    if (goal.hasType(ob::GOAL_STATE))
    {
        const ob::State* g = goal.as<ob::GoalState>()->getState();
        if (!g || !si_->satisfiesBounds(g) || !checkState(g))
            return invalidGoal();
        goals.push_back(si_->cloneState(g));
    }
    else if (goal.hasType(ob::GOAL_SAMPLEABLE_REGION))
    {
        const auto* gsr = goal.as<ob::GoalSampleableRegion>();
        if (gsr->canSample())
        {
            const unsigned tries = std::min(50u, gsr->maxSampleCount());
            ob::State* g = si_->allocState();
            for (unsigned i = 0; i < tries; ++i)
            {
                gsr->sampleGoal(g);
                if (si_->satisfiesBounds(g) && checkState(g))
                {
                    goals.push_back(si_->cloneState(g));
                    break;
                }
            }
            si_->freeState(g);
            if (goals.empty())
                return invalidGoal();
        }
    }
    return true;
}

void AdaptiveRRTstar::resetGoalBookkeeping()
{
    goalMotions_.clear();
    bestGoal_ = nullptr;
    approx_ = nullptr;
    approxValue_ = std::numeric_limits<double>::infinity();
    approxToGoal_ = std::numeric_limits<double>::infinity();
    goalNode_ = nullptr;
    bestCost_ = std::numeric_limits<double>::infinity();
    reportedCost_ = std::numeric_limits<double>::infinity();
}

void AdaptiveRRTstar::resetTree()
{
    for (auto& m : motions_)
        si_->freeState(m.state);
    motions_.clear();
    nn_->clear();
    roots_.clear();
    resetGoalBookkeeping();
    freePath_ = std::numeric_limits<double>::infinity();
    freePathMeasured_ = false;
}

void AdaptiveRRTstar::renoteGoals()
{
    resetGoalBookkeeping();
    for (auto& m : motions_)
    {
        m.inGoal = false;
        noteGoal(&m);
        noteCostChanged(&m);
        if (!goalStates_.empty() && si_->equalStates(m.state, goalStates_.front()))
            goalNode_ = &m;
    }
    updateBestGoal();
}

void AdaptiveRRTstar::setPositions(const ob::State* start)
{
    startPos_ = positional_ ? position(start) : Eigen::Vector3d::Zero();
    goalPos_ = positional_ && !goalStates_.empty() ? position(goalStates_.front()) : startPos_;
    horizonMode_ =
        positional_ && horizon_ > 0.0 && !goalStates_.empty() && (goalPos_ - startPos_).norm() > horizon_;
    if (horizonMode_)
    {
        if (!horizonState_)
            horizonState_ = si_->allocState();
        si_->copyState(horizonState_, goalStates_.front());
        AdaptiveEllipsoidSampler::setPosition(si_->getStateSpace().get(), horizonState_,
                                              startPos_ + horizon_ * (goalPos_ - startPos_).normalized());
    }
}

bool AdaptiveRRTstar::prepareProblem(ob::PlannerStatus& status)
{
    if (!pdef_)
    {
        OMPL_ERROR("%s: no problem definition", getName().c_str());
        status = ob::PlannerStatus::ABORT;
        return false;
    }
    if (!setup_)
        setup();
    if (pdef_->hasOptimizationObjective())
        opt_ = pdef_->getOptimizationObjective();

    // Starts: the valid ones. A different set of starts than the tree's roots is a new problem.
    std::vector<const ob::State*> starts;
    if (!validStarts(starts, status))
        return false;
    const ob::GoalPtr& goal = pdef_->getGoal();
    if (!goal)
    {
        OMPL_ERROR("%s: no goal", getName().c_str());
        status = ob::PlannerStatus::INVALID_GOAL;
        return false;
    }
    // Goal states: for goal bias, the lattice, the direct connection and the horizon.
    std::vector<ob::State*> goals;
    if (!validGoalStates(*goal, goals, status))
        return false;

    bool sameRoots = roots_.size() == starts.size();
    for (std::size_t i = 0; sameRoots && i < starts.size(); ++i)
        sameRoots = si_->equalStates(roots_[i]->state, starts[i]);
    bool sameGoal = goals.size() == goalStates_.size();
    for (std::size_t i = 0; sameGoal && i < goals.size(); ++i)
        sameGoal = si_->equalStates(goals[i], goalStates_[i]);

    // A new start: the old tree grew from somewhere else; start afresh (keeping the statistics' meaning).
    if (!sameRoots)
        resetTree();
    if (!sameGoal || !sameRoots)
    {
        for (auto* g : goalStates_)
            si_->freeState(g);
        goalStates_ = goals;
        goals.clear();
    }
    for (auto* g : goals)
        si_->freeState(g);

    const bool wasHorizon = horizonMode_;
    setPositions(starts.front());
    // The tree stays (it is still a tree of paths from the start); goal bookkeeping starts again.
    if (!sameGoal || wasHorizon != horizonMode_)
        renoteGoals();
    if (roots_.empty())
        for (const ob::State* s : starts)
            roots_.push_back(addMotion(s, nullptr, opt_->identityCost()));
    updateBestGoal();
    prepareSampler();
    return true;
}

AdaptiveRRTstar::IterationContext AdaptiveRRTstar::iterationContext()
{
    IterationContext ctx;
    const ob::GoalPtr& goal = pdef_->getGoal();
    // After the first solution, the k-nearest RRT* constant as OMPL's RRTstar computes it, k_RRT =
    // 2^(d+1) e (1 + 1/d) (times rewire_factor), unless ompl_k_constant is off. Karaman and Frazzoli's
    // e (1 + 1/d), 16x fewer neighbours in R^3, converges much more slowly per second with the distance
    // field (docs/adaptive-rrtstar.md); it still bounds the neighbours before the first solution, where cost
    // does not matter yet and each one may cost a collision check.
    const double dd = static_cast<double>(si_->getStateDimension());
    ctx.kPreSolution = rewireFactor_ * std::exp(1.0) * (1.0 + 1.0 / dd);
    ctx.kRRT = omplKConstant_ ? std::pow(2.0, dd + 1.0) * ctx.kPreSolution : ctx.kPreSolution;
    ctx.symmetric = opt_->isSymmetric();
    ctx.biasTarget = horizonMode_ ? horizonState_ : (goalStates_.empty() ? nullptr : goalStates_[0]);
    ctx.horizon2 = horizon_ * horizon_;
    ctx.informed = (sharedBound_ != nullptr || informedSampling_) && positional_ && !horizonMode_ &&
                   goalStates_.size() == 1 && roots_.size() == 1 &&
                   dynamic_cast<const ob::PathLengthOptimizationObjective*>(opt_.get()) != nullptr;
    // With a clearance objective, steered states inside its band are mostly dropped (setBandRejection).
    ctx.band =
        positional_ && bandRejection_ > 0.0 ? dynamic_cast<const ClearanceObjective*>(opt_.get()) : nullptr;
    ctx.bandWidth = ctx.band ? ctx.band->band() : 0.0;
    // A path ends anywhere within the goal region's threshold of the goal state.
    goalSlack_ = 0.0;
    if (ctx.informed && goal->hasType(ob::GOAL_REGION))
        goalSlack_ = std::max(0.0, goal->as<ob::GoalRegion>()->getThreshold());
    // The guide (see the class comment): only before the first solution, towards a goal state.
    ctx.guideable =
        guide_ && useLattice_ && positional_ && !horizonMode_ && !goalStates_.empty() && !roots_.empty();
    return ctx;
}

void AdaptiveRRTstar::stepGuide(const ob::PlannerTerminationCondition& ptc, bool guideable)
{
    if (guideable && !guideTried_ && !bestGoal_)
    {
        // approxValue_: the distance from the goal of the vertex nearest it (no horizon mode).
        if (guideStallIterations_ == 0 || !givenGuide_.empty())
            buildGuide(ptc);
        else if (approxValue_ < guideProgress_ - kGuideProgressFraction * range_)
        {
            guideProgress_ = approxValue_;
            guideStall_ = 0;
        }
        else if (++guideStall_ >= guideStallIterations_)
            buildGuide(ptc);
    }
    if (!guideLattices_.empty() && !bestGoal_)
        tickGuide();
    if (guideRebuild_ && !bestGoal_)
    {
        guideRebuild_ = false;
        guideStrict_ = true;
        buildGuide(ptc);
    }
}

double AdaptiveRRTstar::costBound(const IterationContext& ctx) const
{
    // The cooperating instances' cost bound (see setSharedCostBound): c = min(shared, own best).
    double bound = std::numeric_limits<double>::infinity();
    if (ctx.informed)
    {
        if (sharedBound_)
            bound = sharedBound_->load(std::memory_order_relaxed);
        if (bestGoal_)
            bound = std::min(bound, bestGoal_->cost.value());
    }
    return bound;
}

void AdaptiveRRTstar::drawSample(const IterationContext& ctx, double bound)
{
    if (ctx.biasTarget && rng_.uniform01() < goalBias_)
    {
        si_->copyState(rstate_, ctx.biasTarget);
        return;
    }
    sample(rstate_);
    // Redraw samples outside the informed ellipsoid of the bound (a bounded number of times; only when
    // informed: boundEstimate reads x, y, z, which a space of fewer dimensions does not have).
    for (unsigned tries = 0; ctx.informed && tries < kBoundRedraws && boundEstimate(rstate_) >= bound;
         ++tries)
    {
        boundRejections_.fetch_add(1, std::memory_order_relaxed);
        sample(rstate_);
    }
}

ob::State* AdaptiveRRTstar::steer(const IterationContext& ctx, const Motion* from, double bound)
{
    // Before the first solution extensions are longer (see the class comment), after it `range`.
    const double step = bestGoal_ ? range_ : preSolutionRangeFactor_ * range_;
    const double d = si_->distance(from->state, rstate_);
    ob::State* dstate = rstate_;
    if (d > step)
    {
        si_->getStateSpace()->interpolate(from->state, rstate_, step / d, xstate_);
        dstate = xstate_;
    }
    si_->enforceBounds(dstate);
    if (horizonMode_ && (position(dstate) - startPos_).squaredNorm() > ctx.horizon2)
        return nullptr;
    if (si_->equalStates(from->state, dstate))
        return nullptr;
    if (ctx.informed && boundEstimate(dstate) >= bound)
    {
        // No path through it can improve on the bound; not worth a collision check or a vertex.
        boundRejections_.fetch_add(1, std::memory_order_relaxed);
        return nullptr;
    }
    if (ctx.band && ctx.band->clearanceUpTo(position(dstate), ctx.bandWidth) < ctx.bandWidth &&
        rng_.uniform01() < bandRejection_)
        return nullptr;
    return dstate;
}

ob::State* AdaptiveRRTstar::extend(const Motion* from, ob::State* dstate)
{
    if (!bestGoal_ && preSolutionRangeFactor_ > 1.0)
    {
        // A blocked long extension keeps its free part, backed off from the obstacle, if enough is left.
        std::pair<ob::State*, double> lastValid(lvstate_, 0.0);
        if (!checkMotion(from->state, dstate, lastValid))
        {
            const double length = si_->distance(from->state, dstate);
            const double keep = lastValid.second * length - kBlockedBackOff * range_;
            if (!(keep >= kBlockedMinKeep * range_))
            {
                reportSampleOutcome(false);
                return nullptr;
            }
            si_->getStateSpace()->interpolate(from->state, dstate, keep / length, lvstate_);
            // The kept part lay within the checked free part, but a motion checked on its own is cut into
            // other intervals, and an interval-based validator (ConservativeMotionValidator, a user's) can
            // reject it: every edge of the tree passes si->checkMotion, so the kept motion is checked as the
            // edge it becomes. ClearanceMotionValidator's sphere tracing visits the same points on the kept
            // part as on the whole motion, so its answer is already known (setup(): sphereTraced()).
            if (recheckKeptMotion_ && !checkMotion(from->state, lvstate_))
            {
                reportSampleOutcome(false);
                return nullptr;
            }
            si_->copyState(xstate_, lvstate_);
            dstate = xstate_;
        }
    }
    else if (!checkMotion(from->state, dstate))
    {
        reportSampleOutcome(false);
        return nullptr;
    }
    reportSampleOutcome(true);
    return dstate;
}

void AdaptiveRRTstar::gatherNeighbours(const IterationContext& ctx, const Motion* nmotion, ob::State* dstate)
{
    query_.state = dstate;
    enterStage(Stage::NearestNeighbours);
    const std::size_t k = static_cast<std::size_t>(std::ceil((bestGoal_ ? ctx.kRRT : ctx.kPreSolution) *
                                                             std::log(static_cast<double>(nn_->size() + 1))));
    // Neighbours: the k nearest within a radius. Before the first solution range/2 (see the class comment: a
    // long edge costs many collision checks and is rarely free, and cost does not matter yet); after it
    // neighbourRadius() (infinite: the plain k nearest).
    const double radius = bestGoal_ ? neighbourRadius() : kPreSolutionRadiusFactor * range_;
    const bool bounded = std::isfinite(radius);
    const bool sorted = nn_->reportsSortedResults();
    if (bounded && sorted && !radiusHoldsK_)
    {
        // The k nearest within the radius are the first k of the (sorted) neighbours within it.
        nn_->nearestR(&query_, radius, nbh_);
        radiusHoldsK_ = nbh_.size() > k;
        if (nbh_.size() > k)
            nbh_.resize(k);
        return;
    }
    // Where the radius holds more than k vertices the k-nearest query is the cheaper one (a radius query
    // gathers and sorts them all); the same set, after dropping those beyond the radius.
    nn_->nearestK(&query_, k, nbh_);
    if (bounded)
    {
        const std::size_t found = nbh_.size();
        nbh_.erase(std::remove_if(nbh_.begin(), nbh_.end(),
                                  [&](const Motion* m)
                                  { return m != nmotion && si_->distance(m->state, dstate) > radius; }),
                   nbh_.end());
        radiusHoldsK_ = sorted && found == k && nbh_.size() == k;
    }
}

std::size_t AdaptiveRRTstar::chooseParent(Motion* nmotion, const ob::State* dstate)
{
    if (std::find(nbh_.begin(), nbh_.end(), nmotion) == nbh_.end())
        nbh_.push_back(nmotion);
    const std::size_t n = nbh_.size();
    nbhCost_.resize(n);
    nbhInc_.resize(n);
    nbhValid_.assign(n, 0);
    orderIdx_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
    {
        nbhInc_[i] = opt_->motionCost(nbh_[i]->state, dstate);
        nbhCost_[i] = opt_->combineCosts(nbh_[i]->cost, nbhInc_[i]);
        if (nbh_[i] == nmotion)
            nbhValid_[i] = 1;
    }
    std::iota(orderIdx_.begin(), orderIdx_.end(), std::size_t{0});
    std::sort(orderIdx_.begin(), orderIdx_.end(),
              [this](std::size_t a, std::size_t b)
              { return opt_->isCostBetterThan(nbhCost_[a], nbhCost_[b]); });
    std::size_t best = n;
    for (std::size_t idx : orderIdx_)
    {
        if (nbhValid_[idx] == 0)
            nbhValid_[idx] = checkMotion(nbh_[idx]->state, dstate) ? 1 : -1;
        if (nbhValid_[idx] == 1)
        {
            if (best == n || opt_->isCostBetterThan(nbhCost_[idx], nbhCost_[best]))
                best = idx;
            if (delayCC_)
                break;
        }
    }
    return best;
}

void AdaptiveRRTstar::rewire(const IterationContext& ctx, Motion* motion, std::size_t parentIndex)
{
    for (std::size_t i = 0; i < nbh_.size(); ++i)
    {
        Motion* nb = nbh_[i];
        if (i == parentIndex || !nb->parent)
            continue;
        const ob::Cost inc = ctx.symmetric ? nbhInc_[i] : opt_->motionCost(motion->state, nb->state);
        const ob::Cost c = opt_->combineCosts(motion->cost, inc);
        if (!opt_->isCostBetterThan(c, nb->cost))
            continue;
        const bool valid =
            (ctx.symmetric && nbhValid_[i] != 0) ? nbhValid_[i] == 1 : checkMotion(motion->state, nb->state);
        if (!valid)
            continue;
        setParent(nb, motion, inc);
        noteCostChanged(nb);
        propagateCosts(nb);
    }
}

void AdaptiveRRTstar::connectGoal(Motion* motion)
{
    if (!horizonMode_ && !goalStates_.empty() && !motion->inGoal && motion != goalNode_)
    {
        const ob::State* g = goalStates_.front();
        if (si_->distance(motion->state, g) <= range_)
        {
            const ob::Cost inc = opt_->motionCost(motion->state, g);
            const ob::Cost c = opt_->combineCosts(motion->cost, inc);
            const Motion* current = goalNode_ ? goalNode_ : bestGoal_;
            if ((!current || opt_->isCostBetterThan(c, current->cost)) && checkMotion(motion->state, g))
            {
                if (goalNode_)
                {
                    setParent(goalNode_, motion, inc);
                    noteCostChanged(goalNode_);
                    propagateCosts(goalNode_);
                }
                else
                    goalNode_ = addMotion(g, motion, inc);
            }
        }
    }
    if (!goalNode_ && motion->inGoal && !goalStates_.empty() &&
        si_->equalStates(motion->state, goalStates_[0]))
        goalNode_ = motion;
}

bool AdaptiveRRTstar::objectiveSatisfied() const
{
    if (bestGoal_ && opt_->isSatisfied(bestGoal_->cost))
        return true;
    return horizonMode_ && approx_ && opt_->isSatisfied(approx_->cost) &&
           (position(approx_->state) - startPos_).norm() >= 0.9 * horizon_;
}

ob::PlannerStatus AdaptiveRRTstar::solve(const ob::PlannerTerminationCondition& ptc)
{
    if (stageTiming_)
    {
        stage_ = Stage::Other;
        lap_ = std::chrono::steady_clock::now();
    }
    ob::PlannerStatus status;
    if (!prepareProblem(status))
    {
        enterStage(Stage::Other);
        return status;
    }
    const IterationContext ctx = iterationContext();
    while (!ptc())
    {
        iterations_.fetch_add(1, std::memory_order_relaxed);
        if (bestGoal_ && !freePathMeasured_ && neighbourRadiusFactor_ > 0.0)
            measureFreePath(ptc);
        stepGuide(ptc, ctx.guideable);

        // Sample (goal bias towards the goal or the horizon point), steer, check the motion.
        enterStage(Stage::Sampling);
        const double bound = costBound(ctx);
        drawSample(ctx, bound);
        query_.state = rstate_;
        enterStage(Stage::NearestNeighbours);
        Motion* nmotion = nn_->nearest(&query_);
        enterStage(Stage::Other);
        ob::State* dstate = steer(ctx, nmotion, bound);
        if (dstate)
            dstate = extend(nmotion, dstate);
        if (!dstate)
            continue;

        // Choose the parent among the k nearest (and the vertex steered from), add the vertex, rewire.
        gatherNeighbours(ctx, nmotion, dstate);
        enterStage(Stage::Rewiring);
        const std::size_t best = chooseParent(nmotion, dstate);
        if (best == nbh_.size())
            continue; // cannot happen (nmotion is valid); kept for safety against asymmetric validators
        enterStage(Stage::Other);
        Motion* motion = addMotion(dstate, nbh_[best], nbhInc_[best]);
        if (!guideLattices_.empty() && !bestGoal_)
            noteGuideProgress(motion);
        enterStage(Stage::Rewiring);
        rewire(ctx, motion, best);

        // The straight connection to the goal when it is in range and would improve the best cost.
        enterStage(Stage::Other);
        connectGoal(motion);
        updateBestGoal();
        if (objectiveSatisfied())
            break;
    }
    const ob::PlannerStatus result = finish();
    enterStage(Stage::Other);
    return result;
}

ob::PlannerStatus AdaptiveRRTstar::finish()
{
    Motion* end = bestGoal_;
    bool approximate = false;
    double difference = 0.0;
    if (!end && horizonMode_)
        selectHorizonEnd();
    if (!end && approx_)
    {
        end = approx_;
        approximate = true;
        difference = approxValue_;
        if (horizonMode_)
            pdef_->getGoal()->isSatisfied(end->state, &difference);
    }
    if (!end || (approximate && !end->parent))
        return ob::PlannerStatus::TIMEOUT; // nothing beyond the start is not a solution

    stack_.clear();
    for (Motion* m = end; m; m = m->parent)
        stack_.push_back(m);
    auto path = std::make_shared<og::PathGeometric>(si_);
    path->getStates().reserve(stack_.size());
    for (auto it = stack_.rbegin(); it != stack_.rend(); ++it)
        path->append((*it)->state);

    ob::PlannerSolution solution(path);
    solution.setPlannerName(getName());
    if (approximate)
        solution.setApproximate(difference);
    solution.setOptimized(opt_, end->cost, !approximate && opt_->isSatisfied(end->cost));
    pdef_->addSolutionPath(solution);
    OMPL_DEBUG("%s: %zu vertices, %llu iterations, cost %.3f%s", getName().c_str(), motions_.size(),
               static_cast<unsigned long long>(iterations()), end->cost.value(),
               approximate ? " (approximate)" : "");
    return {true, approximate};
}

void AdaptiveRRTstar::getPlannerData(ob::PlannerData& data) const
{
    ob::Planner::getPlannerData(data);
    for (const auto& m : motions_)
    {
        if (!m.parent)
            data.addStartVertex(ob::PlannerDataVertex(m.state));
        else
            data.addEdge(ob::PlannerDataVertex(m.parent->state), ob::PlannerDataVertex(m.state));
        if (m.inGoal)
            data.addGoalVertex(ob::PlannerDataVertex(m.state));
    }
    if (bestGoal_)
        data.properties["best cost REAL"] = ompl::toString(bestGoal_->cost.value());
    data.properties["iterations INTEGER"] = std::to_string(iterations());
}

} // namespace ompl_mav
