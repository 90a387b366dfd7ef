#include <ompl_mav/replanning/LatencyClock.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <ctime>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace ompl_mav
{

const char* toString(LatencyClock clock)
{
    switch (clock)
    {
    case LatencyClock::ThreadCpu:
        return "thread_cpu";
    case LatencyClock::Wall:
        return "wall";
    case LatencyClock::Deterministic:
        return "deterministic";
    }
    return "?";
}

namespace
{
constexpr std::chrono::milliseconds kIdlePoll{1};
constexpr std::chrono::milliseconds kIdleRelease{50};
} // namespace

LatencyClock latencyClockFromString(const std::string& text)
{
    if (text == "thread_cpu" || text == "cpu")
        return LatencyClock::ThreadCpu;
    if (text == "wall")
        return LatencyClock::Wall;
    if (text == "deterministic")
        return LatencyClock::Deterministic;
    throw std::invalid_argument("unknown clock '" + text +
                                "' (expected thread_cpu, cpu, wall or deterministic)");
}

double threadCpuSeconds()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

LatencyStopwatch::LatencyStopwatch(LatencyClock clock) : clock_(clock)
{
    restart();
}

void LatencyStopwatch::restart()
{
    if (clock_ == LatencyClock::ThreadCpu)
        cpuStart_ = threadCpuSeconds();
    else
        wallStart_ = std::chrono::steady_clock::now();
}

double LatencyStopwatch::seconds() const
{
    if (clock_ == LatencyClock::Deterministic)
        return 0.0;
    if (clock_ == LatencyClock::ThreadCpu)
        return threadCpuSeconds() - cpuStart_;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart_).count();
}

ompl::base::PlannerTerminationCondition latencyTerminationCondition(LatencyClock clock, double budget,
                                                                    double wallCap, unsigned threads)
{
    using Steady = std::chrono::steady_clock;
    const double cap = wallCap > 0.0 ? wallCap : std::numeric_limits<double>::infinity();
    if (clock == LatencyClock::Wall)
        return ompl::base::timedPlannerTerminationCondition(std::min(budget, cap));
    if (clock == LatencyClock::Deterministic)
        return std::isfinite(cap) ? ompl::base::timedPlannerTerminationCondition(cap)
                                  : ompl::base::plannerNonTerminatingCondition();

    struct Shared
    {
        std::uint64_t id{0};
        double budget{0.0};
        unsigned threads{1};
        Steady::time_point wallEnd;
        std::mutex mutex;
        std::condition_variable done;
        unsigned finished{0}; ///< threads that have used their budget (guarded by mutex)
        /** Evaluations by threads still within their budget: a waiting thread stops waiting when it stops
         *  changing (the other threads ended their search for another reason and stopped evaluating). */
        std::atomic<std::uint64_t> activity{0};
        std::atomic<unsigned> started{0}; ///< threads that have evaluated it
    };
    static std::atomic<std::uint64_t> ids{0};
    auto shared = std::make_shared<Shared>();
    shared->id = ids.fetch_add(1, std::memory_order_relaxed) + 1;
    shared->budget = budget;
    shared->threads = std::max(1u, threads);
    shared->wallEnd =
        std::isfinite(cap)
            ? Steady::now() + std::chrono::duration_cast<Steady::duration>(std::chrono::duration<double>(cap))
            : Steady::time_point::max();
    return ompl::base::PlannerTerminationCondition(
        [shared]
        {
            // Each thread remembers, per condition, the CPU time at which it first evaluated it, in a few
            // thread-local slots (so that conditions evaluated in turn on one thread, one wrapping another,
            // keep their starts): nothing shared is touched until the thread's budget is used up.
            struct Slot
            {
                std::uint64_t id{0};
                double start{0.0};
                bool finished{false};
            };
            thread_local Slot slots[4];
            Slot& slot = slots[shared->id % 4];
            const double now = threadCpuSeconds();
            if (slot.id != shared->id)
            {
                slot = Slot{shared->id, now, false};
                shared->started.fetch_add(1, std::memory_order_relaxed);
            }
            if (slot.finished)
                return true;
            const bool capped = Steady::now() >= shared->wallEnd;
            if (!capped && now - slot.start < shared->budget)
            {
                shared->activity.fetch_add(1, std::memory_order_relaxed);
                return false;
            }
            slot.finished = true;
            // Wait (sleeping, no CPU) until every thread has used its budget: each then got `budget` CPU
            // seconds however the machine interleaved them, as on a core of its own.
            // A thread that stopped evaluating without using its budget (its search ended otherwise: a
            // converged or satisfied ParallelPlan) would keep the others waiting until the wall cap; so the
            // wait also ends once every thread has started and no evaluation came for kIdleRelease (a thread
            // that has not started yet, such as a pool thread woken late, is waited for).
            std::unique_lock<std::mutex> lock(shared->mutex);
            ++shared->finished;
            shared->done.notify_all();
            std::uint64_t seen = shared->activity.load(std::memory_order_relaxed);
            Steady::time_point lastChange = Steady::now();
            while (shared->finished < shared->threads)
            {
                const Steady::time_point wake = std::min(shared->wallEnd, Steady::now() + kIdlePoll);
                shared->done.wait_until(lock, wake);
                const Steady::time_point t = Steady::now();
                if (t >= shared->wallEnd)
                    break;
                const std::uint64_t a = shared->activity.load(std::memory_order_relaxed);
                if (a != seen)
                {
                    seen = a;
                    lastChange = t;
                }
                else if (t - lastChange >= kIdleRelease &&
                         shared->started.load(std::memory_order_relaxed) >= shared->threads)
                    break;
            }
            return true;
        });
}

} // namespace ompl_mav
