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
    return clock == LatencyClock::ThreadCpu ? "thread_cpu" : "wall";
}

LatencyClock latencyClockFromString(const std::string& text)
{
    if (text == "thread_cpu" || text == "cpu")
        return LatencyClock::ThreadCpu;
    if (text == "wall")
        return LatencyClock::Wall;
    throw std::invalid_argument("unknown clock '" + text + "' (expected thread_cpu, cpu or wall)");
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

    struct Shared
    {
        std::uint64_t id{0};
        double budget{0.0};
        unsigned threads{1};
        Steady::time_point wallEnd;
        std::mutex mutex;
        std::condition_variable done;
        unsigned finished{0}; ///< threads that have used their budget (guarded by mutex)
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
                slot = Slot{shared->id, now, false};
            if (slot.finished)
                return true;
            const bool capped = Steady::now() >= shared->wallEnd;
            if (!capped && now - slot.start < shared->budget)
                return false;
            slot.finished = true;
            // Wait (sleeping, no CPU) until every thread has used its budget: each then got `budget` CPU
            // seconds however the machine interleaved them, as on a core of its own.
            std::unique_lock<std::mutex> lock(shared->mutex);
            ++shared->finished;
            shared->done.notify_all();
            shared->done.wait_until(lock, shared->wallEnd,
                                    [&shared] { return shared->finished >= shared->threads; });
            return true;
        });
}

} // namespace ompl_mav
