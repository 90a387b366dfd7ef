#pragma once
// Private to the world generators (src/environment): the seeded, portable uniform reals they draw from.

#include <cstdint>
#include <random>

namespace ompl_mav::detail
{

/** Uniform reals from std::mt19937_64. std::uniform_real_distribution's output is implementation-defined;
 *  this mapping of the engine's 64-bit output is not, so worlds are identical on every standard library. */
class PortableUniform
{
public:
    explicit PortableUniform(std::uint64_t seed) : engine_(seed) {}
    /** A real in [lo, hi). */
    double operator()(double lo, double hi)
    {
        const double unit = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
        return lo + (hi - lo) * unit;
    }
    /** True with probability p. */
    bool chance(double p) { return (*this)(0.0, 1.0) < p; }
    /** An integer in [lo, hi], uniform. */
    int integer(int lo, int hi)
    {
        const int n = lo + static_cast<int>((*this)(0.0, 1.0) * (hi - lo + 1));
        return n > hi ? hi : n;
    }

private:
    std::mt19937_64 engine_;
};

} // namespace ompl_mav::detail
