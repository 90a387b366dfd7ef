#pragma once

#include <ompl/base/MotionValidator.h>
#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/datastructures/NearestNeighbors.h>
#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

namespace ompl_mav
{

/** Planning stages that the timing wrappers measure (the paper's Fig. 8). */
enum class Stage
{
    CollisionChecking,
    Sampling,
    NearestNeighbours,
    Count
};

/**
 * Process-wide wall-clock totals (ns) and call counts per stage, summed over all threads, filled by the
 * wrappers below. Measured with std::chrono::steady_clock around each call (about 40 ns of overhead per
 * call, below 1 % of a ~5 us FCL query). The benchmark resets them before each run and subtracts its own
 * checks of the solution path (which OMPL 1.5.2 runs on the planning thread) by replaying them.
 */
class StageTimers
{
public:
    static StageTimers& global();
    void reset();
    void add(Stage stage, std::uint64_t ns)
    {
        ns_[static_cast<int>(stage)].fetch_add(ns, std::memory_order_relaxed);
        calls_[static_cast<int>(stage)].fetch_add(1, std::memory_order_relaxed);
    }
    /** Seconds spent in `stage` since the last reset. */
    double seconds(Stage stage) const;
    std::uint64_t calls(Stage stage) const;

private:
    std::atomic<std::uint64_t> ns_[static_cast<int>(Stage::Count)]{};
    std::atomic<std::uint64_t> calls_[static_cast<int>(Stage::Count)]{};
};

/** Adds the lifetime of the object to a stage's total. */
class StageScope
{
public:
    explicit StageScope(Stage stage) : stage_(stage), start_(std::chrono::steady_clock::now()) {}
    ~StageScope()
    {
        const auto ns =
            std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start_);
        StageTimers::global().add(stage_, static_cast<std::uint64_t>(ns.count()));
    }
    StageScope(const StageScope&) = delete;
    StageScope& operator=(const StageScope&) = delete;

private:
    Stage stage_;
    std::chrono::steady_clock::time_point start_;
};

/** A StateValidityChecker that times the wrapped checker's isValid as collision checking. */
class TimedValidityChecker : public ompl::base::StateValidityChecker
{
public:
    TimedValidityChecker(const ompl::base::SpaceInformationPtr& si,
                         ompl::base::StateValidityCheckerPtr inner);
    bool isValid(const ompl::base::State* state) const override;
    bool isValid(const ompl::base::State* state, double& dist) const override;
    double clearance(const ompl::base::State* state) const override { return inner_->clearance(state); }
    const ompl::base::StateValidityCheckerPtr& inner() const { return inner_; }

private:
    ompl::base::StateValidityCheckerPtr inner_;
};

/** A MotionValidator that times the wrapped validator's checkMotion calls as collision checking. */
class TimedMotionValidator : public ompl::base::MotionValidator
{
public:
    TimedMotionValidator(const ompl::base::SpaceInformationPtr& si, ompl::base::MotionValidatorPtr inner);
    bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
    bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                     std::pair<ompl::base::State*, double>& lastValid) const override;

private:
    ompl::base::MotionValidatorPtr inner_;
};

/** A StateSampler that times the wrapped sampler as sampling. */
class TimedStateSampler : public ompl::base::StateSampler
{
public:
    TimedStateSampler(const ompl::base::StateSpace* space, ompl::base::StateSamplerPtr inner);
    void sampleUniform(ompl::base::State* state) override;
    void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near, double distance) override;
    void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double stdDev) override;

private:
    ompl::base::StateSamplerPtr inner_;
};

/** OMPL's GNAT (the default nearest-neighbour structure of RRT* in R^3), with every query and update
 *  timed as nearest neighbours. Install with RRTstar::setNearestNeighbors<TimedNearestNeighbors>(). */
template <typename T> class TimedNearestNeighbors : public ompl::NearestNeighbors<T>
{
public:
    TimedNearestNeighbors() : inner_(std::make_shared<ompl::NearestNeighborsGNATNoThreadSafety<T>>()) {}
    void setDistanceFunction(const typename ompl::NearestNeighbors<T>::DistanceFunction& distFun) override
    {
        ompl::NearestNeighbors<T>::setDistanceFunction(distFun);
        inner_->setDistanceFunction(distFun);
    }
    bool reportsSortedResults() const override { return inner_->reportsSortedResults(); }
    void clear() override { inner_->clear(); }
    void add(const T& data) override
    {
        StageScope scope(Stage::NearestNeighbours);
        inner_->add(data);
    }
    void add(const std::vector<T>& data) override
    {
        StageScope scope(Stage::NearestNeighbours);
        inner_->add(data);
    }
    bool remove(const T& data) override
    {
        StageScope scope(Stage::NearestNeighbours);
        return inner_->remove(data);
    }
    T nearest(const T& data) const override
    {
        StageScope scope(Stage::NearestNeighbours);
        return inner_->nearest(data);
    }
    void nearestK(const T& data, std::size_t k, std::vector<T>& nbh) const override
    {
        StageScope scope(Stage::NearestNeighbours);
        inner_->nearestK(data, k, nbh);
    }
    void nearestR(const T& data, double radius, std::vector<T>& nbh) const override
    {
        StageScope scope(Stage::NearestNeighbours);
        inner_->nearestR(data, radius, nbh);
    }
    std::size_t size() const override { return inner_->size(); }
    void list(std::vector<T>& data) const override { inner_->list(data); }

private:
    std::shared_ptr<ompl::NearestNeighbors<T>> inner_;
};

/** Wraps si's validity checker and motion validator in the timed versions and makes the space allocate
 *  timed samplers; calls si->setup(). Behind the wrappers OctoMapValidityChecker::of(si) finds no
 *  checker, so code that asks it takes its general path: this is opt-in (`stage_timing = true` in a problem
 *  file). */
void installStageTiming(const ompl::base::SpaceInformationPtr& si);

/** Gives OMPL's RRTstar (and InformedRRTstar) timed nearest neighbours; false for other planners. */
bool installTimedNearestNeighbors(ompl::base::Planner& planner);

/** Stage times (s) that a planner measured inside its own solve() (the wrappers above cannot reach a
 *  planner's own sampler and nearest-neighbour structure, nor tell rewiring from the rest). */
struct PlannerStageTimes
{
    double sampling{0.0};
    double nearestNeighbours{0.0};
    double collisionChecking{0.0};
    double rewiring{0.0};
    double other{0.0};
};

/** Turns on the planner's own stage timing where it has one (AdaptiveRRTstar::setStageTiming); false for
 *  planners without. */
bool enablePlannerStageTiming(ompl::base::Planner& planner);

/** The stage times the planner measured since its last clear(); false when it measures none (or its
 *  stage timing is off). */
bool plannerStageTimes(const ompl::base::Planner& planner, PlannerStageTimes& times);

} // namespace ompl_mav
