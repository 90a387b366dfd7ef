#pragma once

#include <ompl/base/PlannerTerminationCondition.h>

#include <chrono>
#include <string>

namespace ompl_mav
{

/**
 * The clock that measures the Replanner's budgets (planning and smoothing time) and its planning latency.
 *
 * - ThreadCpu (the default): CPU time of the thread doing the work (CLOCK_THREAD_CPUTIME_ID). A planning
 *   budget is then so many CPU seconds of each planning thread, and the latency a simulated flight charges
 *   for a cycle is the CPU time the calling thread spent in it: the duration the cycle would take on a
 *   machine whose cores are free for the planner (MultiRRTstar's instances each on their own core). Other
 *   processes sharing the machine change neither, so flights are reproducible under load (up to the
 *   threads' interleaving) and their timing is what the planner's own work costs.
 * - Wall: std::chrono::steady_clock; budgets and latency include the time other processes hold the cores.
 * - Deterministic: no clock. Stopwatches read 0 and a budget's condition is only its wall cap (a guard);
 *   the Replanner bounds its planning by iterations instead (GenPipelineSettings::planningIterations) and
 *   charges every Gen cycle a modelled latency (ReplannerSettings::modelledCycleTime), so a simulated
 *   flight is the same bit for bit on any machine under any load.
 */
enum class LatencyClock
{
    ThreadCpu,
    Wall,
    Deterministic,
};
/** "thread_cpu", "wall" or "deterministic" (the names the JSON summary and the demos' --clock use). */
const char* toString(LatencyClock clock);
/** Parses "thread_cpu" / "cpu", "wall" or "deterministic"; throws std::invalid_argument naming the text
 *  otherwise. */
LatencyClock latencyClockFromString(const std::string& text);

/** CPU seconds the calling thread has used (CLOCK_THREAD_CPUTIME_ID). */
double threadCpuSeconds();

/** Measures elapsed seconds of one clock on the thread that created it (a ThreadCpu stopwatch must be
 *  read on the thread that started it). */
class LatencyStopwatch
{
public:
    explicit LatencyStopwatch(LatencyClock clock);
    void restart();
    /** Seconds since construction or the last restart(). */
    double seconds() const;
    LatencyClock clock() const { return clock_; }

private:
    LatencyClock clock_;
    double cpuStart_{0.0};
    std::chrono::steady_clock::time_point wallStart_;
};

/**
 * A termination condition for a budget of `budget` seconds of `clock`.
 *
 * ThreadCpu: each thread that evaluates it gets `budget` CPU seconds of its own, counted from its first
 * evaluation; a thread that has used them waits (asleep) in the condition until all `threads` threads have
 * used theirs, and then every evaluation is true. So each of MultiRRTstar's `threads` instances gets the
 * same CPU time however the machine's other load interleaves them (ParallelPlan stops every instance as
 * soon as one sees its condition true), as if each ran on a core of its own. A waiting thread also stops
 * waiting once all `threads` threads have evaluated it and those still within their budget have not
 * evaluated it for 50 ms (their search ended for another reason, such as ParallelPlan's
 * convergence_iterations). A thread costs one
 * clock read and one relaxed atomic increment per evaluation (about 0.3 us) before its budget is used and
 * allocates nothing.
 * Whatever the clock, the condition is true once `wallCap` seconds of wall time have passed since its
 * creation (a guard against a thread starved by other load, or one that stopped evaluating it; <= 0: no
 * cap). Wall: OMPL's timed condition of min(budget, wallCap). Deterministic: the timed condition of
 * wallCap alone (never true when wallCap <= 0).
 */
ompl::base::PlannerTerminationCondition latencyTerminationCondition(LatencyClock clock, double budget,
                                                                    double wallCap, unsigned threads = 1);

} // namespace ompl_mav
