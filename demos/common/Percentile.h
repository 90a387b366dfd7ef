#pragma once

// The summary statistics of the benchmark programs in demos/.

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace ompl_mav::cli
{

/** The q-quantile (0 <= q <= 1) of `values`, interpolated linearly between the two nearest order
 *  statistics (q = 0.5 of an even count is the mean of the middle two); NaN for no values. */
inline double percentile(std::vector<double> values, double q)
{
    if (values.empty())
        return std::numeric_limits<double>::quiet_NaN();
    std::sort(values.begin(), values.end());
    const double position = q * static_cast<double>(values.size() - 1);
    const auto i = static_cast<std::size_t>(position);
    const double f = position - static_cast<double>(i);
    return i + 1 < values.size() ? values[i] * (1.0 - f) + values[i + 1] * f : values[i];
}

/** percentile(values, 0.5). */
inline double median(std::vector<double> values)
{
    return percentile(std::move(values), 0.5);
}

} // namespace ompl_mav::cli
