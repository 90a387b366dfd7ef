#pragma once

#include <ompl_mav/sampling/AdaptiveEllipsoidSampler.h>
#include <ompl_mav/sampling/EllipsoidLattice.h>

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

class ClearanceObjective;

/**
 * The paper's improved RRT* (Section III.B) as an OMPL planner: asymptotically optimal RRT* with
 * k-nearest choose-parent and rewiring (k = rewire_factor * 2^(d+1) e (1 + 1/d) log n, OMPL's RRTstar
 * constant, or e (1 + 1/d) without ompl_k_constant; before the first solution rewire_factor * e (1 + 1/d)
 * log n), sampling from the adaptive ellipsoidal search space (AdaptiveEllipsoidSampler over an
 * EllipsoidLattice between start and goal, rebuilt whenever either changes), goal bias, and the paper's
 * steering: a straight line of at most `range` (m in R^3) towards the sample, clamped to the bounds.
 *
 * Steering extras, for consistent consecutive plans and a fast first solution:
 *  - a sample within `range` is reached exactly, never overshot or snapped;
 *  - every new vertex within `range` of the goal tries the straight connection to the goal itself
 *    (when that improves the best cost), so the final approach of every plan is the straight line, the
 *    same from plan to plan, instead of whichever random vertex happened to land near the goal.
 * Before the first solution the extension is up to `pre_solution_range_factor` * range (default 4x): the
 * cost of the tree does not matter yet, and in sparse space a long free step saves iterations (the
 * distance-field motion validator traces free space in few steps). A blocked long extension keeps its free
 * part, backed off range/2 from the obstacle, when at least range/4 remains (checkMotion's lastValid), so
 * dense space (forest) still makes progress (docs/adaptive-rrtstar.md has the times to a first solution
 * with and without it).
 * With delay_collision_checking (default on), candidate parents are checked in order of cost and only
 * until the first valid one, and rewiring checks only the edges that would lower a cost. Until the first
 * solution exists, choose-parent and rewiring consider only those of the k nearest within range/2: long
 * edges cost the most collision checks and are the least often free, and cost does not matter before a
 * solution exists (in forest this cuts the checks to a first solution about 3x). Afterwards the
 * k nearest within max(range, neighbour_radius_factor * the measured mean free length of straight
 * motions): as k-nearest RRT* with Karaman and Frazzoli's bound of the neighbourhood by the steering
 * distance (see setNeighbourRadiusFactor). The default range is 5 % of the
 * space's maximum extent (1.7 m in paper-boxes, 2.3 m in forest; the paper's code used 1.0 m).
 *
 * Sampling: 5 % of the samples are uniform over the bounds even with the lattice, so that a path leaving
 * the ellipsoid through free space is still found (the sampler's fallback after consecutive invalid
 * picks only covers a blocked ellipsoid); every setter of a declared parameter throws std::invalid_argument
 * for a value outside the parameter's declared range (requireDeclaredRange), which params().setParam
 * reports as false.
 *
 * Planning horizon (`horizon`, m; 0 = off): when the goal is farther from the start than the horizon,
 * the tree is kept within the horizon ball, the lattice and the goal bias aim at the horizon point towards
 * the goal, and the result is an approximate solution to the vertex with the lowest cost of the paper's
 * eq. (3), path cost + |last waypoint - goal|. Eq. (3) ties along any straight line from the start towards
 * the goal (every point on it costs |goal - start|), so the end point is chosen among the vertices whose
 * eq. (3) cost is within `horizon_tie_tolerance` (m, default 0.05) of the lowest: the one nearest the goal,
 * i.e. the farthest along. Within the horizon it plans to the goal itself.
 *
 * Guide (indoors; `guide`, default on): the ellipsoid between start and goal is the wrong place to sample
 * when walls stand between them and the way round is a door behind the vehicle. Before the first solution,
 * when `guide_stall_iterations` iterations in a row have not brought the tree range/4 closer to the goal
 * (0: at the first iteration), the planner builds once a coarse guide path (GuidePath: weighted A* on a
 * grid of `guide_resolution` m over the bounds; with an OctoMapValidityChecker and a sphere vehicle the
 * cells are judged for a sphere smaller by half a cell, so that doors narrower than a cell are found (FCL:
 * up front from the OcTree; distance field: lazily), otherwise by the space's validity checker; the grid
 * offset is drawn from the planner's RNG so that instances and runs differ; when it finds nothing, once more
 * at half the resolution), splits it into pieces of at most 2 * `guide_radius` and samples a chain of lattice
 * ellipsoids, EllipsoidLattice::between each piece's ends with smallest semi-axis `guide_radius` and the
 * lattice order. From then on the non-uniform samples come from the chain instead of the start-goal
 * ellipsoid: before the first solution half of them from the pieces around the furthest piece the tree has
 * reached (the frontier, so the tree is pulled along the guide; it steps back one piece after 1000
 * iterations without an advance, since an ellipsoid can reach through a thin wall; after two back-offs
 * the guide is searched once more with the space's own validity checks and motion validator, which a
 * relaxed sphere may have led through a hole in a scanned wall; a strict search that finds nothing keeps
 * the old guide; after four more the guide is given up and the samples come from the start-goal
 * ellipsoid again), the rest from a piece drawn uniformly. The
 * 5 % uniform samples stay, so the planner stays probabilistically complete whatever the guide (a guide
 * through a wall only wastes samples). On open worlds (paper-boxes, forest) the tree keeps approaching the
 * goal, the guide is almost never built and the draws are the same as without it. Not in horizon mode, not
 * without a goal state, not with use_lattice off.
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

    /** A planner for reading the parameter set (names, ranges, defaults, checks), not for planning: its RNG
     *  has a fixed seed instead of one drawn from OMPL's seed generator, so making it leaves the seeds of
     *  the planners made after it unchanged (MultiRRTstar declares its instances' parameters from one). */
    static std::shared_ptr<AdaptiveRRTstar> parameterPrototype(const ompl::base::SpaceInformationPtr& si);

    ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
    void clear() override;
    void setup() override;
    void getPlannerData(ompl::base::PlannerData& data) const override;

    /** Longest extension (state-space distance, m in R^3). 0 before setup() picks the default. */
    void setRange(double range);
    double getRange() const { return range_; }
    /** Longest extension before the first solution, as a multiple of `range` (>= 1; default 4). With a
     *  factor above 1, a blocked extension before the first solution keeps its free part (see the class
     *  comment); 1 gives the plain extension (always `range`, a blocked extension is dropped). */
    void setPreSolutionRangeFactor(double factor);
    double getPreSolutionRangeFactor() const { return preSolutionRangeFactor_; }
    /** After the first solution, choose-parent and rewiring consider the k nearest within
     *  neighbourRadius() = max(range, factor * freePathLength()) (default 0.5: a straight motion of that
     *  length is free with probability e^-0.5 = 0.61; 0 = no radius, OMPL's plain k nearest). Karaman and
     *  Frazzoli's RRT* bounds its neighbourhood by the steering distance in the same spirit (radius
     *  min(gamma (log n / n)^(1/d), eta)), which keeps asymptotic optimality. Long rewiring edges pay off
     *  where straight lines stay free (paper-boxes, mean free length about 13 m) and are the most expensive,
     *  least often free checks where they do not (forest, about 3.6 m: without the radius 3,000 iterations
     *  cost 170,000 motion checks, with the radius `range` 6,000; docs/adaptive-rrtstar.md). */
    void setNeighbourRadiusFactor(double factor);
    double getNeighbourRadiusFactor() const { return neighbourRadiusFactor_; }
    /** Probability of sampling the goal (or, with a horizon, the horizon point). */
    void setGoalBias(double bias);
    double getGoalBias() const { return goalBias_; }
    /** Multiplier of the k-nearest constant (see the class comment); >= 1 keeps asymptotic optimality. */
    void setRewireFactor(double factor);
    double getRewireFactor() const { return rewireFactor_; }
    void setDelayCollisionChecking(bool delay) { delayCC_ = delay; }
    bool getDelayCollisionChecking() const { return delayCC_; }
    /** Planning horizon (m); 0 turns it off. */
    void setHorizon(double horizon);
    double getHorizon() const { return horizon_; }
    /** Horizon end point: eq. (3) costs within this much (m) of the lowest are a tie, won by the vertex
     *  nearest the goal (see the class comment). Default 0.05 m, the motion-check step. */
    void setHorizonTieTolerance(double tolerance);
    double getHorizonTieTolerance() const { return horizonTieTolerance_; }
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

    /** Guide path (see the class comment; default on). */
    void setGuide(bool on) { guide_ = on; }
    bool getGuide() const { return guide_; }
    /** Grid spacing (m) of the guide search (default 0.3; > 0). */
    void setGuideResolution(double resolution);
    double getGuideResolution() const { return guideResolution_; }
    /** Smallest semi-axis (m) of the guide's lattice ellipsoids (default 1.0; > 0); pieces are at most twice
     *  as long. */
    void setGuideRadius(double radius);
    double getGuideRadius() const { return guideRadius_; }
    /** Iterations without approaching the goal by range/4 before the guide is built (default 1024; 0 = at
     *  the first iteration). */
    void setGuideStallIterations(unsigned iterations);
    unsigned getGuideStallIterations() const { return guideStallIterations_; }
    /** A guide the caller already has (m; waypoints between start and goal, e.g. the Replanner's route
     *  across the map): used instead of the guide search, from the first iteration of every solve() while
     *  the guide is on (start and goal are joined to its ends), until set empty again. When the tree does
     *  not follow it, the strict search replaces it as it replaces a searched guide. Kept by clear(). */
    void setGuidePath(std::vector<Eigen::Vector3d> waypoints);
    const std::vector<Eigen::Vector3d>& givenGuidePath() const { return givenGuide_; }
    /** The guide's waypoints (m; start, grid path, goal; empty when no guide was built since clear()). */
    const std::vector<Eigen::Vector3d>& guidePath() const { return guidePath_; }
    /** The chain of lattice ellipsoids along the guide (empty when the guide is not in use). */
    const std::vector<EllipsoidLattice>& guideLattices() const { return guideLattices_; }
    /** Validity checks the guide search made since clear() (not counted in motionChecks()). */
    std::uint64_t guideChecks() const { return guideChecks_; }
    /** Whether the guide search ran since clear() (found a path or not). */
    bool guideTried() const { return guideTried_; }
    /** Draws one sample of the search space as solve() does after its goal bias (guide chain, lattice or
     *  uniform; cost-bound redraws aside), for inspecting the distribution. After setup(); the guide and
     *  lattice are those of the last solve(). */
    void sampleSearchSpace(ompl::base::State* s) { sample(s); }
    /** Samples drawn from the guide's chain since clear(). */
    std::uint64_t guideSamples() const { return guideSamples_; }

    /** Informed sampling (default on): once a solution of cost c exists (m), samples and steered states
     *  x whose admissible estimate |x - start| + |x - goal| is >= c are redrawn or dropped, as in
     *  InformedRRT* by rejection (the lattice's ellipsoid is already narrow; the redraws are bounded).
     *  Same conditions as the shared bound below: one goal state, no horizon, R^3 / SE(3), path length. */
    void setInformedSampling(bool on) { informedSampling_ = on; }
    bool getInformedSampling() const { return informedSampling_; }
    /** k-nearest constant after the first solution (default on): OMPL's RRTstar's 2^(d+1) e (1 + 1/d);
     *  off, Karaman and Frazzoli's e (1 + 1/d), 16x fewer neighbours in R^3. Off suits short budgets with
     *  an expensive checker, where one iteration's rewiring checks would take a large share of the budget
     *  (the Replanner turns it off: docs/flight.md). */
    void setOmplKConstant(bool on) { omplKConstant_ = on; }
    bool getOmplKConstant() const { return omplKConstant_; }

    /** With a ClearanceObjective (and positions: R^3 / SE(3)), a steered state whose clearance is below the
     *  objective's band (ClearanceObjective::band()) is dropped with this probability (default 0.9), before
     *  any collision check: the tree grows mostly outside the band the objective penalises, so even early
     *  solutions keep the clearance where the space allows it, while a vertex in the band is still kept now
     *  and then (a door narrower than the band stays passable, and every region keeps a positive sampling
     *  density). One O(1) distance-field read a steered state in open space (docs/parallel-plan.md has the
     *  figures, and those of stopping extensions where they would enter the band instead).
     *  Parameter `band_rejection`, in [0, 1]. */
    void setBandRejection(double probability);
    double getBandRejection() const { return bandRejection_; }

    /** Cooperation (ParallelPlan's `share_cost_bound`, as in OMPL's CForest): while solve() runs, the planner
     *  reads `bound` (the best solution cost, m, any cooperating instance has found; +inf when none) and,
     *  with c = min(bound, its own best cost), redraws samples and drops steered states x whose admissible
     *  estimate |x - start| + |x - goal| (positions, m) is >= c: outside the informed ellipsoid of c, where
     *  no path can improve on c. Only for a single goal state, without horizon mode, in R^3 / SE(3) (the
     *  estimate bounds the path length there). Vertices are not pruned by cost-to-come + estimate: an
     *  instance that has not beaten the bound still finds its own path, so ParallelPlan keeps n candidates
     *  for its safety selection. The pointer must outlive every solve(); nullptr (default)
     *  turns it off. The bound is read with relaxed atomic loads; publishing costs is the caller's part
     *  (ParallelPlan takes them from the intermediate-solution callback). */
    void setSharedCostBound(const std::atomic<double>* bound) { sharedBound_ = bound; }
    const std::atomic<double>* getSharedCostBound() const { return sharedBound_; }
    /** Samples redrawn and steered states dropped because of the cost bound since clear(). */
    std::uint64_t boundRejections() const { return boundRejections_.load(std::memory_order_relaxed); }

    /** Iterations since clear(); safe to call while solve() runs. */
    std::uint64_t iterations() const { return iterations_.load(std::memory_order_relaxed); }
    /** Cost of the best exact solution (infinite when none); safe to call while solve() runs. */
    double bestCostValue() const { return bestCost_.load(std::memory_order_relaxed); }
    /** Mean free length (m, state-space distance) of straight motions in this problem's space, measured
     *  once per problem when the first solution is found (with neighbour_radius_factor > 0): 64 motions of
     *  4 * range from valid uniform states towards uniform states; the free length travelled (whole valid
     *  motions, the valid part of blocked ones) over the number blocked, the maximum-likelihood estimate
     *  when obstacles along a line come as a Poisson process. Infinite before that, or when none is
     *  blocked. The measurement's checks count in motionChecks(). */
    double freePathLength() const { return freePath_; }
    /** The neighbourhood radius after the first solution (m; infinite = plain k nearest). */
    double neighbourRadius() const;
    /** Vertices in the tree. */
    std::size_t numVertices() const { return motions_.size(); }
    /** Motion checks (si->checkMotion calls) since clear(). */
    std::uint64_t motionChecks() const { return motionChecks_; }
    /** The current lattice, or nullptr when sampling is uniform. */
    const EllipsoidLattice* lattice() const;

    /** The stages of solve() that stage timing measures (the paper's Fig. 8). Sampling: drawing the sample
     *  (goal bias, lattice, uniform) and building the lattice; NearestNeighbours: every query and insertion
     *  of the nearest-neighbour structure; CollisionChecking: the planner's state and motion checks, and the
     * guide's search; Rewiring: choose-parent and rewiring without their collision checks (costs, ordering,
     * re-parenting, cost propagation); Other: the rest (steering, goal bookkeeping, solution reports, the
     * path). */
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
    AdaptiveRRTstar(const ompl::base::SpaceInformationPtr& si, std::uint_fast32_t seed);
    void declareParameters();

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

    /** What stays fixed during one solve(): the k-nearest constants, the goal-bias target, the cost-bound
     *  and band-rejection conditions, whether the guide may be used. */
    struct IterationContext
    {
        double kPreSolution{0.0};
        double kRRT{0.0};
        bool symmetric{true};
        const ompl::base::State* biasTarget{nullptr};
        double horizon2{0.0};
        bool informed{false};
        const ClearanceObjective* band{nullptr};
        double bandWidth{0.0};
        bool guideable{false};
    };

    // The steps of one solve() iteration, in order.
    IterationContext iterationContext();
    void stepGuide(const ompl::base::PlannerTerminationCondition& ptc, bool guideable);
    /** Makes `path` (start ... goal, m) the guide: its chain of lattice ellipsoids, the frontier at 0. */
    void layGuide(std::vector<Eigen::Vector3d> path);
    double costBound(const IterationContext& ctx) const;
    /** Draws the sample into rstate_ (goal bias, then the search space with cost-bound redraws). */
    void drawSample(const IterationContext& ctx, double bound);
    /** Steers from `from` towards rstate_; the steered state (rstate_ or xstate_), or nullptr when it is
     *  outside the horizon, equal to `from`, beyond the cost bound or rejected in the band. */
    ompl::base::State* steer(const IterationContext& ctx, const Motion* from, double bound);
    /** Checks the motion to `dstate`; the state to add (the free part of a blocked long extension) or
     *  nullptr. */
    ompl::base::State* extend(const Motion* from, ompl::base::State* dstate);
    /** Fills nbh_ with the k nearest of `dstate` within the neighbourhood radius. */
    void gatherNeighbours(const IterationContext& ctx, const Motion* nmotion, ompl::base::State* dstate);
    /** Adds `nmotion` to nbh_ and returns the index of the cheapest valid parent (nbh_.size() if none). */
    std::size_t chooseParent(Motion* nmotion, const ompl::base::State* dstate);
    void rewire(const IterationContext& ctx, Motion* motion, std::size_t parentIndex);
    /** The straight connection of `motion` to the goal state, when in range and cheaper. */
    void connectGoal(Motion* motion);
    bool objectiveSatisfied() const;

    void freeMemory();
    Motion* addMotion(const ompl::base::State* state, Motion* parent, ompl::base::Cost incCost);
    void setParent(Motion* m, Motion* parent, ompl::base::Cost incCost);
    void propagateCosts(Motion* m);
    void noteCostChanged(Motion* m);
    void noteGoal(Motion* m);
    void updateBestGoal();
    double horizonTie(double eq3) const;
    void selectHorizonEnd();
    bool checkMotion(const ompl::base::State* a, const ompl::base::State* b);
    bool checkMotion(const ompl::base::State* a, const ompl::base::State* b,
                     std::pair<ompl::base::State*, double>& lastValid);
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
    void sampleGuide(ompl::base::State* s);
    void buildGuide(const ompl::base::PlannerTerminationCondition& ptc);
    void resetGuide();
    void noteGuideProgress(const Motion* m);
    void tickGuide();
    void measureFreePath(const ompl::base::PlannerTerminationCondition& ptc);
    void reportSampleOutcome(bool valid);
    Eigen::Vector3d position(const ompl::base::State* s) const;
    bool prepareProblem(ompl::base::PlannerStatus& status);
    bool validStarts(std::vector<const ompl::base::State*>& starts, ompl::base::PlannerStatus& status);
    /** Copies of the goal's valid states (one state, or one sample of a sampleable region). */
    bool validGoalStates(const ompl::base::Goal& goal, std::vector<ompl::base::State*>& goals,
                         ompl::base::PlannerStatus& status);
    void resetGoalBookkeeping();
    /** Drops the tree (a new start). */
    void resetTree();
    /** Goal bookkeeping from scratch over the kept tree (a new goal, or horizon mode switched). */
    void renoteGoals();
    /** startPos_, goalPos_, horizon mode and the horizon point. */
    void setPositions(const ompl::base::State* start);
    void prepareSampler();
    ompl::base::PlannerStatus finish();

    // Parameters.
    double range_{0.0};
    double preSolutionRangeFactor_{4.0};
    double neighbourRadiusFactor_{0.5};
    double goalBias_{0.1};
    double rewireFactor_{1.1};
    bool delayCC_{true};
    double horizon_{0.0};
    double horizonTieTolerance_{0.05};
    double minRadius_{4.0};
    unsigned order_{4};
    bool useLattice_{true};
    unsigned fallbackThreshold_{10};
    bool informedSampling_{true};
    bool omplKConstant_{true};
    double bandRejection_{0.9};
    bool guide_{true};
    double guideResolution_{0.3};
    double guideRadius_{1.0};
    unsigned guideStallIterations_{1024};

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
    double approxValue_{std::numeric_limits<double>::infinity()};  // lowest eq. (3) cost in horizon mode
    double approxToGoal_{std::numeric_limits<double>::infinity()}; // approx_'s distance to the goal
    Motion* goalNode_{nullptr}; // the vertex at goalStates_[0], once connected

    // Sampling.
    std::shared_ptr<AdaptiveEllipsoidSampler> adaptive_;
    ompl::base::StateSamplerPtr uniform_;
    ompl::RNG rng_;

    // Scratch, reused across iterations so the loop allocates nothing but new vertices.
    ompl::base::State* rstate_{nullptr};
    ompl::base::State* xstate_{nullptr};
    ompl::base::State* lvstate_{nullptr};
    /** Whether a blocked extension's kept part is motion-checked again (setup(): not for a sphere-traced
     *  ClearanceMotionValidator, whose tracing has answered it). */
    bool recheckKeptMotion_{true};
    Motion query_;
    std::vector<Motion*> nbh_;
    std::vector<ompl::base::Cost> nbhCost_;
    std::vector<ompl::base::Cost> nbhInc_;
    std::vector<std::size_t> orderIdx_;
    std::vector<signed char> nbhValid_;
    std::vector<Motion*> stack_;
    std::vector<const ompl::base::State*> reportStates_; // for the intermediate-solution callback
    double reportedCost_{std::numeric_limits<double>::infinity()};

    // Guide (see the class comment).
    std::vector<Eigen::Vector3d> guidePath_;
    std::vector<Eigen::Vector3d> givenGuide_; ///< setGuidePath()'s waypoints
    std::vector<EllipsoidLattice> guideLattices_;
    bool guideTried_{false};
    std::size_t guideFrontier_{0};
    std::uint64_t guideSinceAdvance_{0}; // iterations since the frontier last advanced
    unsigned guideBackoffs_{0};          // frontier back-offs since the guide was built
    bool guideStrict_{false};            // the guide was searched with the space's own checks
    bool guideRebuild_{false};           // search the guide again (strict) at the next iteration
    unsigned guideStall_{0};
    double guideProgress_{std::numeric_limits<double>::infinity()};
    std::uint64_t guideChecks_{0};
    std::uint64_t guideSamples_{0};

    // Cooperation (see setSharedCostBound).
    const std::atomic<double>* sharedBound_{nullptr};
    std::atomic<std::uint64_t> boundRejections_{0};
    double goalSlack_{0.0}; // the goal region's threshold (m), subtracted from the estimate
    double boundEstimate(const ompl::base::State* s) const;

    // Progress.
    std::atomic<std::uint64_t> iterations_{0};
    std::atomic<double> bestCost_{std::numeric_limits<double>::infinity()};
    std::uint64_t motionChecks_{0};
    double freePath_{std::numeric_limits<double>::infinity()}; // measureFreePath's estimate (m)
    bool freePathMeasured_{false};
    bool radiusHoldsK_{false}; // the last neighbour query's radius held more than k vertices (solve())

    // Stage timing (see setStageTiming).
    bool stageTiming_{false};
    Stage stage_{Stage::Other};
    std::chrono::steady_clock::time_point lap_{};
    std::array<std::uint64_t, static_cast<std::size_t>(Stage::Count)> stageNs_{};
};

} // namespace ompl_mav
