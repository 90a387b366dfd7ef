#include <ompl_mav/planners/DeclaredRange.h>
#include <ompl_mav/planners/ParallelPlan.h>

#include <ompl_mav/collision/PathCentring.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>

#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/util/Exception.h>
#include <ompl/util/String.h>
#include <ompl/util/Time.h>

// ThreadSanitizer does not model atomic_thread_fence; under it Asio's fenced blocks are left out, so Asio
// synchronises through its scheduler's mutex alone, which TSan does see.
#if defined(__SANITIZE_THREAD__) && !defined(BOOST_ASIO_DISABLE_FENCED_BLOCK)
#define BOOST_ASIO_DISABLE_FENCED_BLOCK
#endif
#include <boost/asio/post.hpp>
#include <boost/asio/thread_pool.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ompl_mav
{
namespace
{
unsigned resolveCount(unsigned n)
{
    if (n > 0)
        return n;
    const unsigned hw = std::thread::hardware_concurrency();
    return hw > 0 ? hw : 1;
}

bool isInputFailure(ob::PlannerStatus::StatusType t)
{
    return t == ob::PlannerStatus::INVALID_START || t == ob::PlannerStatus::INVALID_GOAL ||
           t == ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
}

void storeMin(std::atomic<double>& target, double value)
{
    double current = target.load(std::memory_order_relaxed);
    while (value < current && !target.compare_exchange_weak(current, value, std::memory_order_relaxed))
    {
    }
}

void applyParameter(ob::Planner& planner, const std::string& name, const std::string& value)
{
    if (!planner.params().hasParam(name))
        throw std::invalid_argument("ParallelPlan: instance planner " + planner.getName() +
                                    " has no parameter '" + name + "'");
    if (!planner.params().setParam(name, value))
        throw std::invalid_argument("ParallelPlan: instance planner " + planner.getName() + " rejected " +
                                    name + " = '" + value + "'");
}

// Termination-condition evaluations between two reads of an instance's own best cost.
constexpr std::uint64_t kCostPollPeriod = 16;
// convergence_iterations: once one instance has a path, the others get this many times k iterations to
// find theirs before the search may end without them.
constexpr std::uint64_t kConvergenceWait = 4;

double parseCost(const std::string& text)
{
    try
    {
        return std::stod(text);
    }
    catch (const std::exception&)
    {
        return std::numeric_limits<double>::infinity();
    }
}
} // namespace

ParallelPlan::ParallelPlan(const ob::SpaceInformationPtr& si, ob::PlannerAllocator allocator, unsigned n)
    : ob::Planner(si, "ParallelPlan"), allocator_(std::move(allocator)), n_(resolveCount(n)),
      bestCost_(std::numeric_limits<double>::infinity())
{
    if (!allocator_)
        throw std::invalid_argument("ParallelPlan: the planner allocator is empty");
    specs_.approximateSolutions = true;
    specs_.optimizingPaths = true;
    specs_.multithreaded = true;

    declareParam<unsigned>("n", this, &ParallelPlan::setInstanceCount, &ParallelPlan::getInstanceCount,
                           "1:64");
    declareParam<double>("safety_clearance", this, &ParallelPlan::setSafetyClearance,
                         &ParallelPlan::getSafetyClearance, "0.:0.05:5.");
    declareParam<double>("clearance_step", this, &ParallelPlan::setClearanceStep,
                         &ParallelPlan::getClearanceStep, "0.005:0.005:0.05");
    declareParam<unsigned>("first", this, &ParallelPlan::setFirstSolutions, &ParallelPlan::getFirstSolutions,
                           "0:64");
    declareParam<unsigned>("convergence_iterations", this, &ParallelPlan::setConvergenceIterations,
                           &ParallelPlan::getConvergenceIterations, "0:100:1000000");
    declareParam<double>("convergence_tolerance", this, &ParallelPlan::setConvergenceTolerance,
                         &ParallelPlan::getConvergenceTolerance, "0.001:0.001:0.5");
    declareParam<unsigned>("iteration_limit", this, &ParallelPlan::setIterationLimit,
                           &ParallelPlan::getIterationLimit, "0:100:100000000");
    declareParam<bool>("centre_paths", this, &ParallelPlan::setCentrePaths, &ParallelPlan::getCentrePaths,
                       "0,1");
    declareParam<bool>("share_cost_bound", this, &ParallelPlan::setShareCostBound,
                       &ParallelPlan::getShareCostBound, "0,1");

    guardParameters(params());
    addPlannerProgressProperty("best cost REAL", [this] { return bestCostProperty(); });
    addPlannerProgressProperty("iterations INTEGER", [this] { return iterationsProperty(); });
}

ParallelPlan::~ParallelPlan()
{
    destroyPool();
}

void ParallelPlan::setInstanceCount(unsigned n)
{
    requireDeclaredRange(*this, "n", n);
    if (n == 0)
        throw std::invalid_argument("ParallelPlan: the number of instances n must be at least 1, got 0");
    if (n == n_)
        return;
    n_ = n;
    destroyPool();
    instances_.clear();
    instancePdefs_.clear();
    clonedFrom_ = nullptr;
    setup_ = false;
}

void ParallelPlan::setConvergenceIterations(unsigned k)
{
    requireDeclaredRange(*this, "convergence_iterations", k);
    convergenceK_ = k;
}

void ParallelPlan::setConvergenceTolerance(double fraction)
{
    requireDeclaredRange(*this, "convergence_tolerance", fraction);
    convergenceTolerance_ = fraction;
}

void ParallelPlan::setIterationLimit(unsigned iterations)
{
    requireDeclaredRange(*this, "iteration_limit", iterations);
    iterationLimit_ = iterations;
}

void ParallelPlan::setFirstSolutions(unsigned k)
{
    requireDeclaredRange(*this, "first", k);
    firstK_ = k;
}

void ParallelPlan::setSafetyClearance(double metres)
{
    requireDeclaredRange(*this, "safety_clearance", metres);
    if (!std::isfinite(metres) || metres < 0.0)
        throw std::invalid_argument("ParallelPlan: safety_clearance must be a finite distance >= 0 m, got " +
                                    ompl::toString(metres));
    safetyClearance_ = metres;
}

void ParallelPlan::setClearanceStep(double metres)
{
    requireDeclaredRange(*this, "clearance_step", metres);
    if (!std::isfinite(metres) || metres <= 0.0 || metres > 0.05)
        throw std::invalid_argument("ParallelPlan: clearance_step must be in (0, 0.05] m, got " +
                                    ompl::toString(metres));
    clearanceStep_ = metres;
}

void ParallelPlan::setInstanceParameter(const std::string& name, const std::string& value)
{
    for (auto& planner : instances_)
        applyParameter(*planner, name, value);
    instanceParams_[name] = value;
}

void ParallelPlan::setProblemDefinition(const ob::ProblemDefinitionPtr& pdef)
{
    ob::Planner::setProblemDefinition(pdef);
    clonedFrom_ = nullptr;
}

void ParallelPlan::destroyPool()
{
    if (pool_)
    {
        pool_->join();
        pool_.reset();
    }
    workerIds_.clear();
}

void ParallelPlan::setup()
{
    ob::Planner::setup();
    if (pdef_ && !pdef_->hasOptimizationObjective())
        pdef_->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si_));

    if (instances_.size() != n_)
    {
        instances_.clear();
        for (unsigned i = 0; i < n_; ++i)
        {
            ob::PlannerPtr planner = allocator_(si_);
            if (!planner)
                throw std::invalid_argument(
                    "ParallelPlan: the planner allocator returned no planner for instance " +
                    std::to_string(i));
            for (const auto& [name, value] : instanceParams_)
                applyParameter(*planner, name, value);
            instances_.push_back(std::move(planner));
        }
        instancePdefs_.assign(n_, nullptr);
        statuses_.assign(n_, ob::PlannerStatus(ob::PlannerStatus::UNKNOWN));
        slots_.assign(n_, Candidate{});
        lastThreadIds_.assign(n_, std::thread::id());
        solved_ = std::make_unique<std::atomic<bool>[]>(n_);
        iterations_ = std::make_unique<Counter[]>(n_);
        clonedFrom_ = nullptr;
    }
    specs_.optimizingPaths = instances_.front()->getSpecs().optimizingPaths;
    if (pdef_)
        syncInstances();

    if (!pool_ && n_ > 1)
    {
        // n - 1 workers: instance 0 runs on the thread that calls solve()
        pool_ = std::make_unique<boost::asio::thread_pool>(n_ - 1);
        // Every worker records its id and waits for the others, so that the n ids are n distinct threads.
        struct Barrier
        {
            std::mutex mutex;
            std::condition_variable cv;
            unsigned arrived{0};
            std::vector<std::thread::id> ids;
        };
        auto barrier = std::make_shared<Barrier>();
        const unsigned n = n_ - 1;
        barrier->ids.resize(n);
        for (unsigned i = 0; i < n; ++i)
            boost::asio::post(*pool_,
                              [barrier, i, n]
                              {
                                  std::unique_lock<std::mutex> lock(barrier->mutex);
                                  barrier->ids[i] = std::this_thread::get_id();
                                  if (++barrier->arrived == n)
                                      barrier->cv.notify_all();
                                  barrier->cv.wait(lock, [&] { return barrier->arrived == n; });
                              });
        std::unique_lock<std::mutex> lock(barrier->mutex);
        barrier->cv.wait(lock, [&] { return barrier->arrived == n; });
        workerIds_ = barrier->ids;
    }
    fresh_ = true;
}

void ParallelPlan::setShareCostBound(bool share)
{
    shareCostBound_ = share;
    for (unsigned i = 0; i < instances_.size(); ++i)
        connectCostBound(i);
}

void ParallelPlan::connectCostBound(unsigned i)
{
    // bestCost_ is the lowest cost any instance has reported in this solve (noteCost): the shared bound.
    // A single instance has no one to cooperate with and stays the plain planner (n = 1 behaves like it).
    if (auto* adaptive = dynamic_cast<AdaptiveRRTstar*>(instances_[i].get()))
        adaptive->setSharedCostBound(shareCostBound_ && n_ > 1 ? &bestCost_ : nullptr);
}

void ParallelPlan::syncInstances()
{
    const bool current = clonedFrom_ == pdef_.get() && clonedGoal_ == pdef_->getGoal().get() &&
                         clonedStarts_ == pdef_->getStartStateCount();
    if (current)
        return;
    callerCallback_ = pdef_->getIntermediateSolutionCallback();
    for (unsigned i = 0; i < n_; ++i)
    {
        ob::ProblemDefinitionPtr clone = pdef_->clone();
        if (pdef_->hasOptimizationObjective())
            clone->setOptimizationObjective(pdef_->getOptimizationObjective());
        clone->setIntermediateSolutionCallback(
            [this, i](const ob::Planner* planner, const std::vector<const ob::State*>& states,
                      const ob::Cost cost) { onIntermediateSolution(i, planner, states, cost); });
        instancePdefs_[i] = clone;
        instances_[i]->setProblemDefinition(clone);
        connectCostBound(i);
        if (!instances_[i]->isSetup())
            instances_[i]->setup();
    }
    clonedFrom_ = pdef_.get();
    clonedGoal_ = pdef_->getGoal().get();
    clonedStarts_ = pdef_->getStartStateCount();
    fresh_ = true;
}

void ParallelPlan::clear()
{
    ob::Planner::clear();
    for (auto& planner : instances_)
        planner->clear();
    for (auto& pd : instancePdefs_)
        if (pd)
            pd->clearSolutionPaths();
    candidates_.clear();
    clearancePending_ = false;
    selected_ = -1;
    selectedSafe_ = false;
    bestCost_.store(std::numeric_limits<double>::infinity());
    iterationBase_.store(0);
    for (unsigned i = 0; i < instances_.size(); ++i)
        iterations_[i].value.store(0);
    fresh_ = true;
}

void ParallelPlan::noteCost(unsigned i, double cost, bool solved)
{
    if (std::isfinite(cost))
    {
        storeMin(bestCost_, cost);
        solved = true;
        // as a single planner stops when the objective is satisfied (a threshold of +inf: the first solution)
        if (objective_ != nullptr && objective_->isSatisfied(ob::Cost(cost)))
            stop_.store(true);
        if (convergenceK_ > 0)
        {
            std::lock_guard<std::mutex> lock(improvementMutex_);
            if (cost < improvedCost_ * (1.0 - convergenceTolerance_))
            {
                improvedCost_ = cost;
                improvedAt_.store(totalIterations(), std::memory_order_relaxed);
            }
        }
    }
    if (solved && !solved_[i].exchange(true))
    {
        const unsigned count = solvedCount_.fetch_add(1) + 1;
        if (count == 1)
            firstSolvedAt_.store(totalIterations(), std::memory_order_relaxed);
        if (firstK_ > 0 && count >= firstK_)
            stop_.store(true);
    }
}

std::uint64_t ParallelPlan::totalIterations() const
{
    std::uint64_t total = 0;
    for (unsigned i = 0; i < n_; ++i)
        total += iterations_[i].value.load(std::memory_order_relaxed);
    return total;
}

bool ParallelPlan::converged() const
{
    const unsigned solved = solvedCount_.load(std::memory_order_relaxed);
    if (solved == 0)
        return false;
    const std::uint64_t total = totalIterations();
    // every instance has a path, or one has had one for kConvergenceWait * k iterations (the others are
    // not going to add a candidate soon)
    const bool enough = solved >= n_ || total >= firstSolvedAt_.load(std::memory_order_relaxed) +
                                                     kConvergenceWait * std::uint64_t{convergenceK_};
    return enough && total >= improvedAt_.load(std::memory_order_relaxed) + convergenceK_;
}

void ParallelPlan::onIntermediateSolution(unsigned i, const ob::Planner* planner,
                                          const std::vector<const ob::State*>& states, ob::Cost cost)
{
    noteCost(i, cost.value(), true);
    if (callerCallback_)
    {
        std::lock_guard<std::mutex> lock(callbackMutex_);
        callerCallback_(planner, states, cost);
    }
}

void ParallelPlan::warmUpInstances()
{
    // Instances allocate their samplers (and so draw their RNG seeds) in their first solve: doing that here,
    // one after another, keeps the seeds independent of thread scheduling.
    for (unsigned i = 0; i < n_; ++i)
    {
        instances_[i]->solve(ob::plannerAlwaysTerminatingCondition());
        instancePdefs_[i]->clearSolutionPaths();
    }
}

void ParallelPlan::resetSolve(const ob::PlannerTerminationCondition& ptc)
{
    candidates_.clear();
    clearancePending_ = false;
    selected_ = -1;
    selectedSafe_ = false;
    stop_.store(false);
    solvedCount_.store(0);
    bestCost_.store(std::numeric_limits<double>::infinity());
    improvedCost_ = std::numeric_limits<double>::infinity();
    improvedAt_.store(0);
    firstSolvedAt_.store(0);
    for (unsigned i = 0; i < n_; ++i)
    {
        solved_[i].store(false);
        slots_[i] = Candidate{};
        statuses_[i] = ob::PlannerStatus(ob::PlannerStatus::UNKNOWN);
    }
    {
        std::lock_guard<std::mutex> lock(doneMutex_);
        done_ = 0;
    }
    callerPtc_ = &ptc;
    objective_ = pdef_->hasOptimizationObjective() ? pdef_->getOptimizationObjective().get() : nullptr;
}

void ParallelPlan::runInstances()
{
    // Instances 1..n-1 go to the pool; instance 0 runs here, on the calling thread, which is running
    // already: waking a pool thread for it too cost 3-4 ms to a first solution on a loaded two-core
    // machine (the woken workers were queued behind the caller's core; docs/parallel-plan.md).
    for (unsigned i = 1; i < n_; ++i)
        boost::asio::post(*pool_, [this, i] { runInstance(i); });
    runInstance(0);
    {
        std::unique_lock<std::mutex> lock(doneMutex_);
        doneCv_.wait(lock, [this] { return done_ == n_; });
    }
    callerPtc_ = nullptr;
}

void ParallelPlan::collectIterations()
{
    // Progress: the instances' own iteration counts when they report them, else the count of
    // termination-condition evaluations (one per iteration in OMPL's planners).
    std::uint64_t total = iterationBase_.load();
    std::uint64_t reported = 0;
    bool allReport = true;
    for (unsigned i = 0; i < n_; ++i)
    {
        total += iterations_[i].value.load();
        const auto& props = instances_[i]->getPlannerProgressProperties();
        auto it = props.find("iterations INTEGER");
        if (it == props.end())
        {
            allReport = false;
            continue;
        }
        try
        {
            reported += std::stoull(it->second());
        }
        catch (const std::exception&)
        {
            allReport = false;
        }
    }
    for (unsigned i = 0; i < n_; ++i)
        iterations_[i].value.store(0);
    iterationBase_.store(allReport ? reported : total);
}

void ParallelPlan::collectCandidates()
{
    for (unsigned i = 0; i < n_; ++i)
        if (slots_[i].path)
            candidates_.push_back(std::move(slots_[i]));
    std::stable_sort(candidates_.begin(), candidates_.end(),
                     [](const Candidate& a, const Candidate& b)
                     {
                         if (a.exact != b.exact)
                             return a.exact;
                         if (a.cost != b.cost)
                             return a.cost < b.cost;
                         return a.clearance > b.clearance;
                     });
    clearancePending_ = safetyClearance_ <= 0.0 && !candidates_.empty();
}

ob::PlannerStatus ParallelPlan::selectionStatus() const
{
    if (selected_ < 0)
    {
        bool allFailed = true;
        for (unsigned i = 0; i < n_; ++i)
            allFailed = allFailed && isInputFailure(static_cast<ob::PlannerStatus::StatusType>(statuses_[i]));
        if (allFailed)
            return statuses_.front();
        return ob::PlannerStatus::TIMEOUT;
    }
    const Candidate& chosen = candidates_[selected_];
    if (!selectedSafe_)
    {
        OMPL_WARN("%s: none of the %zu candidates keeps the safety clearance of %.3f m; returning the safest "
                  "(clearance %.3f m) as an approximate solution",
                  getName().c_str(), candidates_.size(), safetyClearance_, chosen.clearance);
        return ob::PlannerStatus::APPROXIMATE_SOLUTION;
    }
    return chosen.exact ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::APPROXIMATE_SOLUTION;
}

ob::PlannerStatus ParallelPlan::solve(const ob::PlannerTerminationCondition& ptc)
{
    try
    {
        checkValidity();
    }
    catch (const ompl::Exception& e)
    {
        OMPL_ERROR("%s: %s", getName().c_str(), e.what());
        return ob::PlannerStatus::INVALID_START;
    }
    if (ptc())
        return ob::PlannerStatus::TIMEOUT;

    syncInstances();
    if (fresh_ && serialWarmUp_)
        warmUpInstances();
    fresh_ = false;
    resetSolve(ptc);
    runInstances();
    collectIterations();
    collectCandidates();
    select(0);
    publishSelection();
    return selectionStatus();
}

void ParallelPlan::runInstance(unsigned i)
{
    lastThreadIds_[i] = std::this_thread::get_id();
    Counter& counter = iterations_[i];
    const ob::PlannerTerminationCondition& callerPtc = *callerPtc_;
    // The instance's own "best cost" property is read on the instance's own thread, so this works for
    // planners whose properties are not safe to read from another thread (OMPL's RRTstar).
    const auto& props = instances_[i]->getPlannerProgressProperties();
    const auto costProp = props.find("best cost REAL");
    const ob::Planner::PlannerProgressProperty* ownCost =
        costProp == props.end() ? nullptr : &costProp->second;
    const ob::PlannerTerminationCondition instancePtc(
        [this, i, &counter, &callerPtc, ownCost]
        {
            const std::uint64_t k = counter.value.fetch_add(1, std::memory_order_relaxed);
            if (iterationLimit_ > 0 && k >= iterationLimit_)
                return true; // this instance's own limit; the others run on
            if (k % kCostPollPeriod == 0)
            {
                if (ownCost != nullptr)
                    noteCost(i, parseCost((*ownCost)()));
                if (convergenceK_ > 0 && converged())
                    stop_.store(true, std::memory_order_relaxed);
            }
            if (stop_.load(std::memory_order_relaxed))
                return true;
            if (!callerPtc())
                return false;
            stop_.store(true, std::memory_order_relaxed);
            return true;
        });
    ob::PlannerStatus status(ob::PlannerStatus::UNKNOWN);
    try
    {
        status = instances_[i]->solve(instancePtc);
        if (status == ob::PlannerStatus::EXACT_SOLUTION)
            noteCost(i,
                     ownCost != nullptr ? parseCost((*ownCost)()) : std::numeric_limits<double>::infinity(),
                     true);
        evaluate(i, slots_[i]);
    }
    catch (const std::exception& e)
    {
        OMPL_ERROR("%s: instance %u failed: %s", getName().c_str(), i, e.what());
        status = ob::PlannerStatus(ob::PlannerStatus::CRASH);
        slots_[i] = Candidate{};
    }
    statuses_[i] = status;
    std::lock_guard<std::mutex> lock(doneMutex_);
    ++done_;
    doneCv_.notify_one();
}

void ParallelPlan::evaluate(unsigned i, Candidate& candidate) const
{
    const ompl::time::point started = ompl::time::now();
    candidate = Candidate{};
    const ob::ProblemDefinitionPtr& pd = instancePdefs_[i];
    if (!pd->hasSolution())
        return;
    auto solution = std::dynamic_pointer_cast<og::PathGeometric>(pd->getSolutionPath());
    if (!solution || solution->getStateCount() == 0)
        return;
    auto path = std::make_shared<og::PathGeometric>(*solution);
    candidate.instance = i;
    candidate.exact = !pd->hasApproximateSolution();
    candidate.length = path->length();
    const ob::State* last = path->getState(path->getStateCount() - 1);
    double goalDistance = 0.0;
    if (const auto* region = dynamic_cast<const ob::GoalRegion*>(pd->getGoal().get()))
        goalDistance = region->distanceGoal(last);
    else
        pd->getGoal()->isSatisfied(last, &goalDistance);
    candidate.goalDistance = std::max(0.0, goalDistance);
    const ob::OptimizationObjectivePtr& objective = pd->getOptimizationObjective();
    candidate.pathCost = objective ? path->cost(objective).value() : candidate.length;
    candidate.cost = candidate.pathCost + candidate.goalDistance;
    if (safetyClearance_ > 0.0)
    {
        PathClearance profile = pathClearance(*path, safetyClearance_, clearanceStep_);
        if (!profile.safe() && candidate.exact && centrePaths_)
            profile = centreCandidate(*path, std::move(profile), candidate);
        setClearance(candidate, std::move(profile));
    }
    else
    {
        // No margin beyond the vehicle: every candidate is safe (its path passed the space's motion
        // validator), the selection needs costs only, and candidates() computes the clearances when first
        // asked, off the solve's critical path (0.5-1 ms a path; docs/parallel-plan.md).
        candidate.clearance = std::numeric_limits<double>::quiet_NaN();
        candidate.safe = true;
    }
    candidate.evaluationTime = ompl::time::seconds(ompl::time::now() - started);
    candidate.path = std::move(path);
}

const std::vector<ParallelPlan::Candidate>& ParallelPlan::candidates() const
{
    if (clearancePending_)
    {
        clearancePending_ = false;
        for (Candidate& c : candidates_)
        {
            const ompl::time::point started = ompl::time::now();
            setClearance(c, pathClearance(*c.path, 0.0, clearanceStep_));
            c.safe = true; // no margin: every valid path is safe
            c.evaluationTime += ompl::time::seconds(ompl::time::now() - started);
        }
    }
    return candidates_;
}

PathClearance ParallelPlan::centreCandidate(og::PathGeometric& path, PathClearance profile,
                                            Candidate& candidate) const
{
    CentringSettings settings;
    settings.clearanceStep = clearanceStep_;
    const ompl::time::point started = ompl::time::now();
    profile = centrePath(path, std::move(profile), safetyClearance_, settings);
    OMPL_DEBUG("%s: centred the path of instance %u to clearance %.4f m in %.2f ms", getName().c_str(),
               candidate.instance, profile.minimum, 1e3 * ompl::time::seconds(ompl::time::now() - started));
    candidate.length = path.length();
    const ob::OptimizationObjectivePtr& objective =
        instancePdefs_[candidate.instance]->getOptimizationObjective();
    candidate.pathCost = objective ? path.cost(objective).value() : candidate.length;
    candidate.cost = candidate.pathCost + candidate.goalDistance;
    return profile;
}

void ParallelPlan::setClearance(Candidate& candidate, PathClearance&& profile)
{
    candidate.clearance = profile.minimum;
    candidate.safe = profile.safe();
    candidate.belowSafety = std::move(profile.below);
}

void ParallelPlan::select(int from)
{
    // In order: the cheapest safe path to the goal; else the safest path to the goal (a door narrower than
    // the margin: approximately safe is better than none); else the cheapest safe and then the safest of
    // the paths that stop short of it.
    selected_ = -1;
    selectedSafe_ = false;
    const int count = static_cast<int>(candidates_.size());
    for (const bool exact : {true, false})
    {
        for (int k = std::max(0, from); k < count; ++k)
            if (!candidates_[k].rejected && candidates_[k].exact == exact && candidates_[k].safe)
            {
                selected_ = k;
                selectedSafe_ = true;
                return;
            }
        for (int k = 0; k < count; ++k)
            if (!candidates_[k].rejected && candidates_[k].exact == exact &&
                (selected_ < 0 || candidates_[k].clearance > candidates_[selected_].clearance))
                selected_ = k;
        if (selected_ >= 0)
            return;
    }
}

void ParallelPlan::publishSelection()
{
    pdef_->clearSolutionPaths();
    if (selected_ < 0)
        return;
    const Candidate& chosen = candidates_[selected_];
    const bool approximate = !chosen.exact || !selectedSafe_;
    double difference = 0.0;
    if (!chosen.exact)
        difference = chosen.goalDistance;
    else if (!selectedSafe_)
        difference = safetyClearance_ - chosen.clearance;
    ob::PlannerSolution solution(std::make_shared<og::PathGeometric>(*chosen.path));
    if (approximate)
        solution.setApproximate(difference);
    solution.setPlannerName(getName());
    if (pdef_->hasOptimizationObjective())
        solution.setOptimized(pdef_->getOptimizationObjective(),
                              chosen.path->cost(pdef_->getOptimizationObjective()),
                              chosen.exact && selectedSafe_);
    pdef_->addSolutionPath(solution);
    if (pdef_->hasOptimizationObjective())
        bestCost_.store(chosen.path->cost(pdef_->getOptimizationObjective()).value());
}

bool ParallelPlan::rejectSelected()
{
    if (selected_ < 0)
        return false;
    candidates_[selected_].rejected = true;
    select(0);
    publishSelection();
    return selectedSafe_;
}

void ParallelPlan::getPlannerData(ob::PlannerData& data) const
{
    ob::Planner::getPlannerData(data);
    for (unsigned i = 0; i < instances_.size(); ++i)
    {
        ob::PlannerData sub(si_);
        instances_[i]->getPlannerData(sub);
        std::vector<unsigned> index(sub.numVertices());
        for (unsigned v = 0; v < sub.numVertices(); ++v)
        {
            const ob::PlannerDataVertex& vertex = sub.getVertex(v);
            if (sub.isStartVertex(v))
                index[v] = data.addStartVertex(vertex);
            else if (sub.isGoalVertex(v))
                index[v] = data.addGoalVertex(vertex);
            else
                index[v] = data.addVertex(vertex);
            data.getVertex(index[v]).setTag(static_cast<int>(i));
        }
        std::vector<unsigned> targets;
        for (unsigned v = 0; v < sub.numVertices(); ++v)
        {
            sub.getEdges(v, targets);
            for (unsigned w : targets)
            {
                ob::Cost weight;
                sub.getEdgeWeight(v, w, &weight);
                data.addEdge(index[v], index[w], sub.getEdge(v, w), weight);
            }
        }
    }
}

std::string ParallelPlan::bestCostProperty() const
{
    return ompl::toString(bestCost_.load(std::memory_order_relaxed));
}

std::string ParallelPlan::iterationsProperty() const
{
    std::uint64_t total = iterationBase_.load(std::memory_order_relaxed);
    for (unsigned i = 0; i < n_ && iterations_; ++i)
        total += iterations_[i].value.load(std::memory_order_relaxed);
    return std::to_string(total);
}

} // namespace ompl_mav
