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

/**
 * Makes every parameter in `params` refuse a value it cannot convert instead of throwing: OMPL 1.5's
 * SpecificParam::setValue catches std::invalid_argument but not std::out_of_range, so setParam("n",
 * "99999999999999999999") on any OMPL planner escapes as an exception (and ends a program that does not
 * catch it). Each parameter is wrapped once (a wrapped one is left alone); the wrapper keeps the name, the
 * range suggestion and the value, and setValue() returns false with a warning naming the parameter for a
 * value out of its type's range. Our planners call it at the end of their constructors, and
 * PlannerRegistry::allocate() for every planner it makes.
 */
void guardParameters(ompl::base::ParamSet& params);

} // namespace ompl_mav
