#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/planners/GridAStar.h>
#include <ompl_mav/planners/MultiRRTstar.h>
#include <ompl_mav/planners/ParallelPlan.h>
#include <ompl_mav/planners/PlannerRegistry.h>

#include <ompl/geometric/planners/cforest/CForest.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include <algorithm>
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
    return get(name).allocate(si);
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
