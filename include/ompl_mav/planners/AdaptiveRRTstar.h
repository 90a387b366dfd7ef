#pragma once

#include <ompl_mav/sampling/AdaptiveEllipsoidSampler.h>

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/Planner.h>
#include <ompl/datastructures/NearestNeighbors.h>

#include <Eigen/Core>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <vector>

namespace ompl_mav
{

/**
 * The paper's improved RRT* (Section III.B) as an OMPL planner: asymptotically optimal RRT* with
 * k-nearest choose-parent and rewiring (k = rewire_factor * e (1 + 1/d) log n), sampling from the
 * adaptive ellipsoidal search space (AdaptiveEllipsoidSampler over an EllipsoidLattice between start and
 * goal, rebuilt whenever either changes), goal bias, and the paper's steering: a straight line of at most
 * `range` (m in R^3) towards the sample, clamped to the bounds.
 *
 * Steering extras, for consistent consecutive plans and a fast first solution:
 *  - a sample within `range` is reached exactly, never overshot or snapped;
 *  - every new vertex within `range` of the goal tries the straight connection to the goal itself
 *    (when that improves the best cost), so the final approach of every plan is the straight line, the
 *    same from plan to plan, instead of whichever random vertex happened to land near the goal.
 * With delay_collision_checking (default on), candidate parents are checked in order of cost and only
 * until the first valid one, and rewiring checks only the edges that would lower a cost. Until the first
 * solution exists, choose-parent and rewiring consider only those of the k nearest within range/2: long
 * edges cost the most collision checks and are the least often free, and cost does not matter before a
 * solution exists (this alone cut the checks to a first solution about 3x in forest). Afterwards the
 * plain k nearest are used, so asymptotically this is k-nearest RRT*. The default range is 5 % of the
 * space's maximum extent (1.7 m in paper-boxes, 2.3 m in forest; the paper's code used 1.0 m).
 *
 * Sampling: 5 % of the samples are uniform over the bounds even with the lattice, so that a path leaving
 * the ellipsoid through free space is still found (the sampler's fallback after consecutive invalid
 * picks only covers a blocked ellipsoid); setters throw std::invalid_argument for out-of-range values,
 * which params().setParam reports as false.
 *
 * Planning horizon (`horizon`, m; 0 = off): when the goal is farther from the start than the horizon,
 * the tree is kept within the horizon ball, the lattice and the goal bias aim at the horizon point towards
 * the goal, and the result is an approximate solution to the vertex with the lowest cost of the paper's
 * eq. (3), path cost + |last waypoint - goal|. Within the horizon it plans to the goal itself.
 *
 * Works in any space (sampling falls back to the space's sampler outside R^3 and SE(3), with one
 * OMPL_WARN); the ellipsoid and the horizon use the position part of R^3 / SE(3) states.
 * Progress properties "iterations INTEGER" and "best cost REAL" are atomics, safe to read while solve()
 * runs. solve() never throws for bad input: it returns INVALID_START, INVALID_GOAL or a timeout.
 */
class AdaptiveRRTstar : public ompl::base::Planner
{
public:
    explicit AdaptiveRRTstar(const ompl::base::SpaceInformationPtr& si);
    ~AdaptiveRRTstar() override;

    ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
    void clear() override;
    void setup() override;
    void getPlannerData(ompl::base::PlannerData& data) const override;

    /** Longest extension (state-space distance, m in R^3). 0 before setup() picks the default. */
    void setRange(double range) { range_ = range; }
    double getRange() const { return range_; }
    /** Probability of sampling the goal (or, with a horizon, the horizon point). */
    void setGoalBias(double bias) { goalBias_ = bias; }
    double getGoalBias() const { return goalBias_; }
    /** Multiplier of the k_RRT* constant e (1 + 1/d); >= 1 keeps asymptotic optimality. */
    void setRewireFactor(double factor);
    double getRewireFactor() const { return rewireFactor_; }
    void setDelayCollisionChecking(bool delay) { delayCC_ = delay; }
    bool getDelayCollisionChecking() const { return delayCC_; }
    /** Planning horizon (m); 0 turns it off. */
    void setHorizon(double horizon);
    double getHorizon() const { return horizon_; }
    /** Smallest semi-axis of the ellipsoid (m). */
    void setMinRadius(double radius);
    double getMinRadius() const { return minRadius_; }
    /** Lattice order n: 2n+1 points along the smallest semi-axis. */
    void setLatticeOrder(unsigned order);
    unsigned getLatticeOrder() const { return order_; }
    /** false: plain uniform sampling of the bounds (the ablation of the adaptive search space). */
    void setUseLattice(bool use);
    bool getUseLattice() const { return useLattice_; }
    /** Consecutive invalid lattice picks before one uniform sample of the bounds (0 = never). */
    void setFallbackThreshold(unsigned threshold);
    unsigned getFallbackThreshold() const { return fallbackThreshold_; }

    /** Iterations since clear(); safe to call while solve() runs. */
    std::uint64_t iterations() const { return iterations_.load(std::memory_order_relaxed); }
    /** Cost of the best exact solution (infinite when none); safe to call while solve() runs. */
    double bestCostValue() const { return bestCost_.load(std::memory_order_relaxed); }
    /** Vertices in the tree. */
    std::size_t numVertices() const { return motions_.size(); }
    /** Motion checks (si->checkMotion calls) since clear(). */
    std::uint64_t motionChecks() const { return motionChecks_; }
    /** The current lattice, or nullptr when sampling is uniform. */
    const EllipsoidLattice* lattice() const;

    /** The stages of solve() that stage timing measures (the paper's Fig. 8). Sampling: drawing the sample
     *  (goal bias, lattice, uniform) and building the lattice; NearestNeighbours: every query and insertion
     *  of the nearest-neighbour structure; CollisionChecking: the planner's state and motion checks;
     *  Rewiring: choose-parent and rewiring without their collision checks (costs, ordering, re-parenting,
     *  cost propagation); Other: the rest (steering, goal bookkeeping, solution reports, the path). */
    enum class Stage
    {
        Sampling,
        NearestNeighbours,
        CollisionChecking,
        Rewiring,
        Other,
        Count
    };
    /** Turns stage timing on or off (off by default). When on, solve() reads std::chrono::steady_clock at
     *  every change of stage (about ten reads per iteration, ~25 ns each; nothing is allocated) and charges
     *  the time since the previous read to the stage it leaves, so the stages add up to solve()'s time. */
    void setStageTiming(bool on) { stageTiming_ = on; }
    bool getStageTiming() const { return stageTiming_; }
    /** Seconds spent in `stage` by solve() since clear() (all zero while stage timing is off). Read it
     *  between solves, not while solve() runs. */
    double stageSeconds(Stage stage) const
    {
        return 1e-9 * static_cast<double>(stageNs_[static_cast<std::size_t>(stage)]);
    }

private:
    struct Motion
    {
        ompl::base::State* state{nullptr};
        Motion* parent{nullptr};
        Motion* firstChild{nullptr};
        Motion* nextSibling{nullptr};
        Motion* prevSibling{nullptr};
        ompl::base::Cost cost;
        ompl::base::Cost incCost;
        bool inGoal{false};
    };

    void freeMemory();
    Motion* addMotion(const ompl::base::State* state, Motion* parent, ompl::base::Cost incCost);
    void setParent(Motion* m, Motion* parent, ompl::base::Cost incCost);
    void propagateCosts(Motion* m);
    void noteCostChanged(Motion* m);
    void noteGoal(Motion* m);
    void updateBestGoal();
    bool checkMotion(const ompl::base::State* a, const ompl::base::State* b);
    bool checkState(const ompl::base::State* s);
    /** Charges the time since the last change to the current stage and makes `stage` current; returns the
     *  stage it left. Does nothing (returns Other) while stage timing is off. */
    Stage enterStage(Stage stage)
    {
        if (!stageTiming_)
            return Stage::Other;
        const auto now = std::chrono::steady_clock::now();
        stageNs_[static_cast<std::size_t>(stage_)] += static_cast<std::uint64_t>(
            std::chrono::duration_cast<std::chrono::nanoseconds>(now - lap_).count());
        lap_ = now;
        const Stage left = stage_;
        stage_ = stage;
        return left;
    }
    void sample(ompl::base::State* s);
    void reportSampleOutcome(bool valid);
    Eigen::Vector3d position(const ompl::base::State* s) const;
    bool prepareProblem(ompl::base::PlannerStatus& status);
    void prepareSampler();
    ompl::base::PlannerStatus finish();

    // Parameters.
    double range_{0.0};
    double goalBias_{0.1};
    double rewireFactor_{1.1};
    bool delayCC_{true};
    double horizon_{0.0};
    double minRadius_{4.0};
    unsigned order_{4};
    bool useLattice_{true};
    unsigned fallbackThreshold_{10};

    // Problem.
    ompl::base::OptimizationObjectivePtr opt_;
    std::vector<ompl::base::State*> goalStates_; // copies of valid goal states, for goal bias and connection
    ompl::base::State* horizonState_{nullptr};   // the horizon point towards the goal (horizon mode)
    bool horizonMode_{false};
    bool positional_{false}; // R^3 or SE(3): positions are defined
    Eigen::Vector3d startPos_{Eigen::Vector3d::Zero()};
    Eigen::Vector3d goalPos_{Eigen::Vector3d::Zero()};
    Eigen::Vector3d latticeStart_{Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())};
    Eigen::Vector3d latticeTarget_{Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())};
    bool latticeDirty_{true};
    bool warnedSampler_{false};

    // Tree.
    std::shared_ptr<ompl::NearestNeighbors<Motion*>> nn_;
    std::deque<Motion> motions_;
    std::vector<Motion*> roots_;
    std::vector<Motion*> goalMotions_;
    Motion* bestGoal_{nullptr};
    Motion* approx_{nullptr}; // closest to the goal (no horizon) or lowest eq. (3) cost (horizon)
    double approxValue_{std::numeric_limits<double>::infinity()};
    Motion* goalNode_{nullptr}; // the vertex at goalStates_[0], once connected

    // Sampling.
    std::shared_ptr<AdaptiveEllipsoidSampler> adaptive_;
    ompl::base::StateSamplerPtr uniform_;
    ompl::RNG rng_;

    // Scratch, reused across iterations so the loop allocates nothing but new vertices.
    ompl::base::State* rstate_{nullptr};
    ompl::base::State* xstate_{nullptr};
    Motion query_;
    std::vector<Motion*> nbh_;
    std::vector<ompl::base::Cost> nbhCost_;
    std::vector<ompl::base::Cost> nbhInc_;
    std::vector<std::size_t> orderIdx_;
    std::vector<signed char> nbhValid_;
    std::vector<Motion*> stack_;
    std::vector<const ompl::base::State*> reportStates_; // for the intermediate-solution callback
    double reportedCost_{std::numeric_limits<double>::infinity()};

    // Progress.
    std::atomic<std::uint64_t> iterations_{0};
    std::atomic<double> bestCost_{std::numeric_limits<double>::infinity()};
    std::uint64_t motionChecks_{0};

    // Stage timing (see setStageTiming).
    bool stageTiming_{false};
    Stage stage_{Stage::Other};
    std::chrono::steady_clock::time_point lap_{};
    std::array<std::uint64_t, static_cast<std::size_t>(Stage::Count)> stageNs_{};
};

} // namespace ompl_mav
