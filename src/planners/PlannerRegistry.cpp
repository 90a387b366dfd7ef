#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/planners/DeclaredRange.h>
#include <ompl_mav/planners/GridAStar.h>
#include <ompl_mav/planners/MultiRRTstar.h>
#include <ompl_mav/planners/ParallelPlan.h>
#include <ompl_mav/planners/PlannerRegistry.h>

#include <ompl/geometric/planners/cforest/CForest.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include <ompl_mav/util/Arguments.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <memory>
#include <stdexcept>

namespace ompl_mav
{
namespace
{
namespace ob = ompl::base;
namespace og = ompl::geometric;

/** OMPL 1.5.2's BIT* reads its state unsafely when ompl::tools::Benchmark samples its progress properties
 *  from another thread, and crashes the benchmark now and then; without them the benchmark samples
 *  nothing, and its solutions still reach the intermediate-solution callback. */
class BITstarWithoutProgress : public og::BITstar
{
public:
    explicit BITstarWithoutProgress(const ob::SpaceInformationPtr& si) : og::BITstar(si, "kBITstar")
    {
        plannerProgressProperties_.clear();
    }
};

PlannerRegistry makeDefaults()
{
    PlannerRegistry registry;

    // ---- rrtstar: OMPL's RRT* (the paper's "original RRT*") ----
    registry.add({"rrtstar", "OMPL's RRTstar", [](const ob::SpaceInformationPtr& si) -> ob::PlannerPtr {
                      return std::make_shared<og::RRTstar>(si);
                  }});

    // ---- informedrrtstar: OMPL's Informed RRT* ----
    registry.add({"informedrrtstar", "OMPL's InformedRRTstar",
                  [](const ob::SpaceInformationPtr& si) -> ob::PlannerPtr
                  { return std::make_shared<og::InformedRRTstar>(si); }});

    // ---- bitstar: OMPL's BIT* (its default, k-nearest version, which OMPL names kBITstar) ----
    registry.add({"bitstar", "OMPL's BITstar (k-nearest), without progress properties",
                  [](const ob::SpaceInformationPtr& si) -> ob::PlannerPtr
                  { return std::make_shared<BITstarWithoutProgress>(si); }});

    // ---- cforest: OMPL's CForest (parallel RRT* sharing solutions) ----
    registry.add({"cforest", "OMPL's CForest", [](const ob::SpaceInformationPtr& si) -> ob::PlannerPtr {
                      return std::make_shared<og::CForest>(si);
                  }});

    // ---- astar: A* on the 26-connected voxel grid (the paper's A* column) ----
    registry.add({"astar", "GridAStar: A* on a 26-connected voxel grid",
                  [](const ob::SpaceInformationPtr& si) -> ob::PlannerPtr
                  { return std::make_shared<GridAStar>(si); }});

    // ---- adaptiverrtstar: the paper's improved RRT* with the adaptive ellipsoidal search space ----
    registry.add({"adaptiverrtstar",
                  "AdaptiveRRTstar: the paper's improved RRT* (adaptive ellipsoid lattice)",
                  [](const ob::SpaceInformationPtr& si) -> ob::PlannerPtr
                  { return std::make_shared<AdaptiveRRTstar>(si); }});

    // ---- multirrtstar: the paper's multiple RRT*, ParallelPlan over AdaptiveRRTstar (parameter n) ----
    registry.add({"multirrtstar", "MultiRRTstar: n AdaptiveRRTstar on a thread pool, cheapest safe path",
                  [](const ob::SpaceInformationPtr& si) -> ob::PlannerPtr
                  { return std::make_shared<MultiRRTstar>(si); }});

    // ---- parallelplan: ParallelPlan over OMPL's RRTstar (parameter n) ----
    registry.add({"parallelplan", "ParallelPlan: n OMPL RRTstar on a thread pool, cheapest safe path",
                  [](const ob::SpaceInformationPtr& si) -> ob::PlannerPtr
                  {
                      return std::make_shared<ParallelPlan>(
                          si,
                          [](const ob::SpaceInformationPtr& s) -> ob::PlannerPtr
                          { return std::make_shared<og::RRTstar>(s); });
                  }});

    return registry;
}

std::string joined(const std::vector<std::string>& names)
{
    std::string out;
    for (const std::string& n : names)
        out += (out.empty() ? "" : ", ") + n;
    return out;
}

/** Why `value` is not a value of a parameter declared with range `suggestion`, or empty: OMPL's own parsing
 *  reads "maybe" as a flag and "1.5" or "-1" as an unsigned integer, so the text is checked first. */
std::string textProblem(const std::string& suggestion, const std::string& value)
{
    if (suggestion == "0,1")
    {
        static const char* const words[] = {"0", "1", "true", "false"};
        return std::find(std::begin(words), std::end(words), value) != std::end(words)
                   ? std::string()
                   : "expected 0, 1, true or false";
    }
    const std::optional<DeclaredRange> range = parseDeclaredRange(suggestion);
    if (!range)
        return {};
    char* stop = nullptr;
    const double x = std::strtod(value.c_str(), &stop);
    if (value.empty() || stop != value.c_str() + value.size() || !std::isfinite(x))
        return "expected a finite number";
    const bool integral = suggestion.find('.') == std::string::npos;
    if (integral && (value.find_first_not_of("0123456789") != std::string::npos))
        return "expected a whole number";
    if (x < range->lo || x > range->hi)
        return "outside the declared range [" + args::text(range->lo) + ", " + args::text(range->hi) + "]";
    return {};
}

} // namespace

const PlannerRegistry& PlannerRegistry::defaults()
{
    static const PlannerRegistry registry = makeDefaults();
    return registry;
}

void PlannerRegistry::add(PlannerEntry entry)
{
    if (entry.name.empty())
        throw std::invalid_argument("PlannerRegistry: empty planner name");
    if (has(entry.name))
        throw std::invalid_argument("PlannerRegistry: planner '" + entry.name + "' is registered twice");
    if (!entry.allocate)
        throw std::invalid_argument("PlannerRegistry: planner '" + entry.name + "' has no allocator");
    entries_.push_back(std::move(entry));
}

bool PlannerRegistry::has(const std::string& name) const
{
    return std::any_of(entries_.begin(), entries_.end(),
                       [&](const PlannerEntry& e) { return e.name == name; });
}

const PlannerEntry& PlannerRegistry::get(const std::string& name) const
{
    for (const PlannerEntry& e : entries_)
        if (e.name == name)
            return e;
    throw std::invalid_argument("unknown planner '" + name + "' (known: " + joined(names()) + ")");
}

std::vector<std::string> PlannerRegistry::names() const
{
    std::vector<std::string> out;
    for (const PlannerEntry& e : entries_)
        out.push_back(e.name);
    return out;
}

ob::PlannerPtr PlannerRegistry::allocate(const std::string& name, const ob::SpaceInformationPtr& si) const
{
    ob::PlannerPtr planner = get(name).allocate(si);
    guardParameters(planner->params());
    return planner;
}

void PlannerRegistry::setParameters(ob::Planner& planner, const std::vector<PlannerParameter>& parameters)
{
    for (const PlannerParameter& p : parameters)
    {
        const std::string where =
            (p.file.empty() ? std::string() : p.file + ":" + std::to_string(p.line) + ": ");
        if (p.key == "name")
        {
            if (p.value.empty())
                throw std::invalid_argument(where + "key 'name': empty planner name");
            planner.setName(p.value);
            continue;
        }
        if (!planner.params().hasParam(p.key))
        {
            std::vector<std::string> declared;
            for (const auto& kv : planner.params().getParams())
                declared.push_back(kv.first);
            throw std::invalid_argument(where + "key '" + p.key + "': planner " + planner.getName() +
                                        " has no parameter '" + p.key +
                                        "' (it declares: " + joined(declared) + ", and 'name')");
        }
        const std::string problem =
            textProblem(planner.params().getParams().at(p.key)->getRangeSuggestion(), p.value);
        if (!problem.empty())
            throw std::invalid_argument(where + "key '" + p.key + "': value '" + p.value + "' rejected by " +
                                        planner.getName() + ": " + problem);
        bool accepted = false;
        try
        {
            accepted = planner.params().setParam(p.key, p.value);
        }
        catch (const std::exception& e)
        {
            throw std::invalid_argument(where + "key '" + p.key + "': value '" + p.value + "' rejected by " +
                                        planner.getName() + ": " + e.what());
        }
        if (!accepted)
            throw std::invalid_argument(where + "key '" + p.key + "': value '" + p.value + "' rejected by " +
                                        planner.getName());
    }
}

} // namespace ompl_mav
