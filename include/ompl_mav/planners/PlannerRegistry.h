#pragma once

#include <ompl/base/Planner.h>

#include <string>
#include <utility>
#include <vector>

namespace ompl_mav
{

/** One planner that a benchmark problem file can name: its key in the `[planner]` section (lower case,
 *  e.g. "rrtstar"), a one-line description, and the allocator that makes an instance on a SpaceInformation.
 */
struct PlannerEntry
{
    std::string name;
    std::string description;
    ompl::base::PlannerAllocator allocate;
};

/** A planner parameter from a problem file: `key = value` and where it came from (for error messages). */
struct PlannerParameter
{
    std::string key;
    std::string value;
    std::string file;
    int line{0};
};

/**
 * Maps planner names to allocators, so the benchmark program, the demos and the tests make planners by
 * name and configure them through their declared parameters (ompl::base::Planner::params()), in the
 * manner of OMPL.app's `ompl_benchmark`. defaults() holds every planner of the project and the OMPL
 * baselines; each one is one delimited entry in PlannerRegistry.cpp.
 */
class PlannerRegistry
{
public:
    /** The registry with every planner of the project and the OMPL baselines. */
    static const PlannerRegistry& defaults();

    /** Adds an entry; throws std::invalid_argument naming it when the name is empty or already taken. */
    void add(PlannerEntry entry);

    bool has(const std::string& name) const;
    /** Throws std::invalid_argument naming `name` and listing the known names when it is unknown. */
    const PlannerEntry& get(const std::string& name) const;
    /** Known names, in registration order. */
    std::vector<std::string> names() const;

    /** A new, not yet set-up instance of planner `name` on `si`; throws like get(). */
    ompl::base::PlannerPtr allocate(const std::string& name, const ompl::base::SpaceInformationPtr& si) const;

    /**
     * Sets each parameter through planner.params(); the key `name` renames the planner (as in OMPL.app).
     * Throws std::invalid_argument naming the file, line and key when the planner declares no such
     * parameter (listing those it declares) or rejects the value.
     */
    static void setParameters(ompl::base::Planner& planner, const std::vector<PlannerParameter>& parameters);

private:
    std::vector<PlannerEntry> entries_;
};

} // namespace ompl_mav
