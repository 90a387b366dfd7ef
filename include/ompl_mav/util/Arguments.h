#pragma once

// The project's one convention for bad arguments, used by every stage (docs/architecture.md, "Errors"):
// a value outside what a function or setting accepts throws std::invalid_argument whose message names the
// owner (class or function), the parameter and the value given, for example
//   "Replanner: setting vmax must be finite and > 0, got -1".
// Files that cannot be read or parsed throw std::runtime_error naming the file (and the line where there is
// one). A planner never throws for a bad start or goal: it returns an ompl::base::PlannerStatus.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ompl_mav
{

/** pi, for the few places that need it (radians). */
constexpr double kPi = 3.14159265358979323846;

namespace args
{

/** The value as text with enough digits to tell values apart in an error message. */
inline std::string text(double value)
{
    std::ostringstream out;
    out.precision(17);
    out << value;
    return out.str();
}

/** Throws std::invalid_argument "`owner`: `name` must be `what`, got `value`". */
[[noreturn]] inline void fail(const std::string& owner, const std::string& name, const std::string& what,
                              double value)
{
    throw std::invalid_argument(owner + ": " + name + " must be " + what + ", got " + text(value));
}

/** value finite; returns it. */
inline double requireFinite(const std::string& owner, const std::string& name, double value)
{
    if (!std::isfinite(value))
        fail(owner, name, "finite", value);
    return value;
}

/** value finite and > 0; returns it. */
inline double requirePositive(const std::string& owner, const std::string& name, double value)
{
    if (!std::isfinite(value) || !(value > 0.0))
        fail(owner, name, "finite and > 0", value);
    return value;
}

/** value finite and >= 0; returns it. */
inline double requireNonNegative(const std::string& owner, const std::string& name, double value)
{
    if (!std::isfinite(value) || !(value >= 0.0))
        fail(owner, name, "finite and >= 0", value);
    return value;
}

/** lo <= value <= hi (value finite); returns it. */
inline double requireInRange(const std::string& owner, const std::string& name, double value, double lo,
                             double hi)
{
    if (!std::isfinite(value) || value < lo || value > hi)
        fail(owner, name, "in [" + text(lo) + ", " + text(hi) + "]", value);
    return value;
}

} // namespace args
} // namespace ompl_mav
