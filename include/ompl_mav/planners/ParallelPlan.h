#pragma once

#include <ompl_mav/collision/PathClearance.h>

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/Planner.h>
#include <ompl/geometric/PathGeometric.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace boost
{
namespace asio
{
class thread_pool;
}
} // namespace boost

namespace ompl_mav
{

/**
 * The paper's multiple RRT* (Section III.C) for any planner: n instances made by a PlannerAllocator run at
 * once, instance 0 on the thread that calls solve() and instances 1..n-1 on a pool of n - 1 threads
 * created in setup() and reused by every solve() (no thread is made per solve); each gives one candidate
 * path, and the selected path is the lowest-cost candidate that keeps `safety_clearance` (m) from obstacles.
 *
 * Unlike ompl::tools::ParallelPlan this is an ompl::base::Planner (it runs in ompl::tools::Benchmark), it
 * creates no thread per solve, and one instance finishing does not stop the others: every instance runs
 * until the caller's termination condition, or, in `first` mode, until k instances have an exact solution.
 *
 * - Each instance has its own ProblemDefinition (a clone of the caller's) and its own RNG stream (OMPL
 *   planners seed their RNGs from ompl::RNG's global seed generator; the instances and their samplers are
 *   created one after another on the calling thread, so ompl::RNG::setSeed makes runs reproducible).
 *   The SpaceInformation, validity checker and motion validator are shared and must be thread-safe.
 * - Every instance evaluates the caller's termination condition (concurrently, as in OMPL's own parallel
 *   planners; OMPL's timed and function conditions allow that); the first to see it true stops all. As a
 *   single planner does, all stop once an instance's best cost satisfies the caller's optimization
 *   objective (a threshold of +inf: the first solution). A
 *   solve whose condition is already true returns TIMEOUT at once and changes nothing.
 * - Cost of a candidate is the paper's eq. (3): the path's cost under the problem's optimization objective
 *   (its length with OMPL's default; length plus a clearance penalty with ClearanceObjective) + distance
 *   (m) from its last waypoint to the goal. Candidates that reach the goal rank before approximate ones,
 *   then by cost, then by clearance. Clearance is the
 *   minimum over the path sampled at most every `clearance_step` m (default 0.05): computed with
 *   OctoMapValidityChecker's exact sphere clearance, skipping ahead by the clearance bound (clearance is
 *   1-Lipschitz along the path), and a sample below `safety_clearance` is confirmed with
 *   isValidInflated(state, safety_clearance). With another checker its clearance() is used.
 * - The selected path is the caller's ProblemDefinition's only solution (earlier solutions are
 *   cleared). If no candidate that reaches the goal is safe, the safest of them is returned as an
 *   approximate solution and selectionSafe() is false (a door narrower than the margin: approximately safe
 *   is better than none); only when none reaches the goal do the approximate candidates compete, safe
 *   ones first.
 *
 * Progress properties `best cost REAL` (best objective cost reported by any instance) and
 * `iterations INTEGER` (total over instances) are safe to read while solve() runs.
 */
class ParallelPlan : public ompl::base::Planner
{
public:
    /** One instance's path, as evaluated after a solve. */
    struct Candidate
    {
        unsigned instance{0};
        std::shared_ptr<ompl::geometric::PathGeometric> path;
        double length{0.0};       ///< path length (m)
        double pathCost{0.0};     ///< the path's cost under the problem's objective (its length by default)
        double goalDistance{0.0}; ///< distance (m) from the last waypoint to the goal
        double cost{0.0};         ///< eq. (3): pathCost + goalDistance
        bool exact{false};        ///< the instance reported an exact solution
        double clearance{0.0};    ///< minimum clearance (m) along the path, <= 0 when it touches an obstacle
        bool safe{false};         ///< clearance >= safety_clearance at every sample (always, when it is 0)
        /** Where the path is closer than safety_clearance: [from, to] in arc length (m) from its start,
         *  to within clearance_step (empty when safe). */
        std::vector<std::pair<double, double>> belowSafety;
        bool rejected{false};       ///< set by rejectSelected()
        double evaluationTime{0.0}; ///< seconds spent computing cost and clearance (on the instance's thread)
    };

    /** n instances made by `allocator`; n = 0 means std::thread::hardware_concurrency(). */
    ParallelPlan(const ompl::base::SpaceInformationPtr& si, ompl::base::PlannerAllocator allocator,
                 unsigned n = 0);
    ~ParallelPlan() override;

    ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
    void clear() override;
    void setup() override;
    void getPlannerData(ompl::base::PlannerData& data) const override;
    void setProblemDefinition(const ompl::base::ProblemDefinitionPtr& pdef) override;

    /** Number of instances (the pool has n - 1 threads); changing it undoes setup(). Parameter `n`. */
    void setInstanceCount(unsigned n);
    unsigned getInstanceCount() const { return n_; }
    /** Minimum clearance (m) a selected path keeps from obstacles. Parameter `safety_clearance`, default 0.
     */
    void setSafetyClearance(double metres);
    double getSafetyClearance() const { return safetyClearance_; }
    /** Largest spacing (m) of the clearance samples along a path, in (0, 0.05]. Parameter `clearance_step`.
     */
    void setClearanceStep(double metres);
    double getClearanceStep() const { return clearanceStep_; }
    /** Stop all instances once k of them have an exact solution; 0 (default) = run to the caller's
     *  termination condition. Parameter `first`. */
    void setFirstSolutions(unsigned k);
    unsigned getFirstSolutions() const { return firstK_; }

    /** Stop all instances once the search has converged: every instance has an exact solution (or one
     *  has had one for 4 k iterations of all instances) and the best cost of all has fallen by less than
     *  convergence_tolerance (relative) over the last k iterations of all instances together. Parameter
     * `convergence_iterations`; 0 (default) = run to the caller's termination condition. A receding-horizon
     * planner uses it so that a cycle costs what its problem needs rather than its whole budget (the budget
     * stays the bound). Whether it triggers depends on the threads' interleaving: with a fixed
     * iteration_limit and no convergence a solve is reproducible. */
    void setConvergenceIterations(unsigned k);
    unsigned getConvergenceIterations() const { return convergenceK_; }
    /** Relative cost improvement that counts as progress for convergence_iterations, in (0, 1), default
     *  0.01. Parameter `convergence_tolerance`. */
    void setConvergenceTolerance(double fraction);
    double getConvergenceTolerance() const { return convergenceTolerance_; }
    /** Each instance stops after this many iterations of its own (termination-condition evaluations, one
     *  per iteration of OMPL's planners and of AdaptiveRRTstar), the others running on; 0 (default) = no
     *  limit. The caller's condition still ends the solve earlier. With instances that do not share a cost
     *  bound and one ompl::RNG::setSeed before setup(), a solve so limited gives the same candidates
     *  whatever the machine and its load. Parameter `iteration_limit`. */
    void setIterationLimit(unsigned iterations);
    unsigned getIterationLimit() const { return iterationLimit_; }

    /** Cooperating instances (as in OMPL's CForest), parameter `share_cost_bound`, default true: every
     *  AdaptiveRRTstar instance reads the lowest cost any instance has reported in this solve (the
     *  `best cost` progress property's value, published through the intermediate-solution callback) and
     *  rejects samples and states outside that cost's informed ellipsoid (AdaptiveRRTstar::
     *  setSharedCostBound). Instances of other planners, and a single instance (n = 1), are unaffected. */
    void setShareCostBound(bool share);
    bool getShareCostBound() const { return shareCostBound_; }

    /** Whether an exact candidate that comes closer than safety_clearance is first moved away from the
     *  obstacles where the space allows it (centrePath: a local climb of the exact clearance around the
     *  stretches below the margin), parameter `centre_paths`, default true. Its cost and clearance are then
     *  those of the centred path. */
    void setCentrePaths(bool centre) { centrePaths_ = centre; }
    bool getCentrePaths() const { return centrePaths_; }

    /** Whether the first solve() after setup() or clear() first runs every instance once, one after another
     * on the calling thread, with an already-true condition (default true): planners that allocate their
     *  samplers in solve() (OMPL's RRTstar) then draw their RNG seeds in a fixed order. Planners that
     *  allocate them in setup() (AdaptiveRRTstar) need no warm-up. */
    void setSerialWarmUp(bool warmUp) { serialWarmUp_ = warmUp; }
    bool getSerialWarmUp() const { return serialWarmUp_; }

    /** Sets declared parameter `name` of every instance, now and whenever instances are made; throws
     *  std::invalid_argument naming the parameter and value when an instance rejects it. */
    void setInstanceParameter(const std::string& name, const std::string& value);

    /** The candidates of the last solve(), sorted: exact before approximate, then by eq. (3) cost, then by
     *  clearance (highest first). With
     *  safety_clearance 0 their clearances are computed by the first call after the solve (the selection
     *  needs none: every valid path is safe), so a solve does not spend 0.5-1 ms a path on them. Not
     *  thread-safe against a concurrent solve(). */
    const std::vector<Candidate>& candidates() const;
    /** Index into candidates() of the selected path, -1 when there is none. */
    int selectedIndex() const { return selected_; }
    /** Whether the selected path keeps the safety clearance (false when the safest unsafe one was taken). */
    bool selectionSafe() const { return selectedSafe_; }
    /** Marks the selected candidate rejected and selects the next by the same rule (the lowest-cost safe
     *  candidate not rejected, else the safest one not rejected; those that reach the goal first). Updates
     * the caller's ProblemDefinition. Returns whether a safe candidate is now selected. The next solve()
     * starts again from the lowest cost. */
    bool rejectSelected();

    /** The planner instances (valid after setup()). */
    const std::vector<ompl::base::PlannerPtr>& instances() const { return instances_; }
    /** The pool's n - 1 worker threads (instance 0 runs on the caller's), recorded when setup() made the
     *  pool. */
    const std::vector<std::thread::id>& workerThreadIds() const { return workerIds_; }
    /** The thread each instance ran on in the last solve(). */
    const std::vector<std::thread::id>& lastSolveThreadIds() const { return lastThreadIds_; }

private:
    struct alignas(64) Counter
    {
        std::atomic<std::uint64_t> value{0};
    };

    void syncInstances();
    // The steps of solve(), in order.
    void warmUpInstances();
    void resetSolve(const ompl::base::PlannerTerminationCondition& ptc);
    void runInstances();
    void collectIterations();
    void collectCandidates();
    ompl::base::PlannerStatus selectionStatus() const;
    void connectCostBound(unsigned i);
    void runInstance(unsigned i);
    void evaluate(unsigned i, Candidate& candidate) const;
    static void setClearance(Candidate& candidate, PathClearance&& profile);
    PathClearance centreCandidate(ompl::geometric::PathGeometric& path, PathClearance profile,
                                  Candidate& candidate) const;
    void select(int from);
    void publishSelection();
    void destroyPool();
    void noteCost(unsigned i, double cost, bool solved = false);
    std::uint64_t totalIterations() const;
    bool converged() const;
    void onIntermediateSolution(unsigned i, const ompl::base::Planner* planner,
                                const std::vector<const ompl::base::State*>& states, ompl::base::Cost cost);
    std::string bestCostProperty() const;
    std::string iterationsProperty() const;

    ompl::base::PlannerAllocator allocator_;
    unsigned n_;
    double safetyClearance_{0.0};
    double clearanceStep_{0.05};
    unsigned firstK_{0};
    unsigned convergenceK_{0};
    double convergenceTolerance_{0.01};
    unsigned iterationLimit_{0};
    bool shareCostBound_{true};
    bool centrePaths_{true};

    std::map<std::string, std::string> instanceParams_;
    std::vector<ompl::base::PlannerPtr> instances_;
    std::vector<ompl::base::ProblemDefinitionPtr> instancePdefs_;
    std::vector<ompl::base::PlannerStatus> statuses_;
    std::vector<Candidate> slots_;
    std::vector<bool> slotFilled_;
    const ompl::base::ProblemDefinition* clonedFrom_{nullptr};
    const ompl::base::Goal* clonedGoal_{nullptr};
    unsigned clonedStarts_{0};
    bool fresh_{true};
    bool serialWarmUp_{true};

    std::unique_ptr<boost::asio::thread_pool> pool_;
    std::vector<std::thread::id> workerIds_;
    std::vector<std::thread::id> lastThreadIds_;
    std::mutex doneMutex_;
    std::condition_variable doneCv_;
    unsigned done_{0};

    const ompl::base::PlannerTerminationCondition* callerPtc_{nullptr};
    const ompl::base::OptimizationObjective* objective_{nullptr};
    std::atomic<bool> stop_{false};
    std::atomic<unsigned> solvedCount_{0};
    std::unique_ptr<std::atomic<bool>[]> solved_;
    std::unique_ptr<Counter[]> iterations_;
    std::atomic<std::uint64_t> iterationBase_{0};
    std::atomic<double> bestCost_;
    std::mutex improvementMutex_;
    double improvedCost_{0.0};                    ///< best cost at the last improvement beyond the tolerance
    std::atomic<std::uint64_t> improvedAt_{0};    ///< totalIterations() then
    std::atomic<std::uint64_t> firstSolvedAt_{0}; ///< totalIterations() at the first instance's path
    std::mutex callbackMutex_;
    ompl::base::ReportIntermediateSolutionFn callerCallback_;

    mutable std::vector<Candidate> candidates_;
    mutable bool clearancePending_{false};
    int selected_{-1};
    bool selectedSafe_{false};
};

} // namespace ompl_mav
