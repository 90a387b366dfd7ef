#pragma once

#include <ompl/base/Planner.h>

#include <optional>
#include <string>

namespace ompl_mav
{

/** The closed numeric range [lo, hi] of an OMPL parameter's range suggestion ("lo:hi" or "lo:step:hi",
 *  OMPL's convention for numbers; the unit is the parameter's). */
struct DeclaredRange
{
    double lo;
    double hi;
};

/** The range in `suggestion` ("lo:hi" or "lo:step:hi"), or nothing for another form ("0,1", names). */
std::optional<DeclaredRange> parseDeclaredRange(const std::string& suggestion);

/**
 * The check every setter of a declared planner parameter makes, so that the setter and the declared range
 * agree by construction: throws std::invalid_argument "PLANNER: NAME must be in [lo, hi], got VALUE" when
 * `value` is not finite or lies outside the range `planner` declared for `name`. Does nothing while the
 * parameter is not declared (during construction) or its range is not numeric.
 */
void requireDeclaredRange(const ompl::base::Planner& planner, const std::string& name, double value);

} // namespace ompl_mav
