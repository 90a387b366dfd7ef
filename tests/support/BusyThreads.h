#pragma once

#include <atomic>
#include <thread>
#include <vector>

namespace ompl_mav::test
{
/** Other load on the machine for a test's scope: `count` threads that spin until destruction. */
class BusyThreads
{
public:
    explicit BusyThreads(int count)
    {
        for (int k = 0; k < count; ++k)
            threads_.emplace_back(
                [this]
                {
                    volatile double x = 0.0;
                    while (!stop_.load())
                        x = x + 1.0;
                });
    }
    ~BusyThreads()
    {
        stop_.store(true);
        for (auto& t : threads_)
            t.join();
    }
    BusyThreads(const BusyThreads&) = delete;
    BusyThreads& operator=(const BusyThreads&) = delete;

private:
    std::atomic<bool> stop_{false};
    std::vector<std::thread> threads_;
};
} // namespace ompl_mav::test
