#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/planners/MultiRRTstar.h>

#include <ompl/util/String.h>

#include <memory>
#include <sstream>
#include <string>
#include <type_traits>

namespace ob = ompl::base;

namespace ompl_mav
{
namespace
{
// Declares on `owner` a parameter that is forwarded to every instance. The value is kept here as text so
// that no AdaptiveRRTstar has to be made (which would draw an RNG seed) just to read a default.
template <typename T>
void forward(MultiRRTstar& owner, const std::string& name, T initial, const std::string& range)
{
    auto value = std::make_shared<T>(initial);
    auto set = std::make_shared<bool>(false);
    owner.params().declareParam<T>(
        name,
        [&owner, name, value, set](T v)
        {
            if constexpr (std::is_same_v<T, bool>)
                owner.setInstanceParameter(name, v ? "1" : "0");
            else if constexpr (std::is_floating_point_v<T>)
                owner.setInstanceParameter(name, ompl::toString(v));
            else
                owner.setInstanceParameter(name, std::to_string(v));
            *value = v;
            *set = true;
        },
        [&owner, name, value, set]
        {
            // once instances exist, report what they use
            std::string text;
            if (!*set && !owner.instances().empty() &&
                owner.instances().front()->params().getParam(name, text))
            {
                std::istringstream in(text);
                T v{};
                if (in >> v)
                    return v;
            }
            return *value;
        });
    owner.params()[name].setRangeSuggestion(range);
}
} // namespace

MultiRRTstar::MultiRRTstar(const ob::SpaceInformationPtr& si, unsigned n)
    : ParallelPlan(
          si,
          [](const ob::SpaceInformationPtr& s) -> ob::PlannerPtr
          { return std::make_shared<AdaptiveRRTstar>(s); },
          n)
{
    setName("MultiRRTstar");
    // AdaptiveRRTstar allocates its samplers (and draws its seeds) in setup(), which runs in order.
    setSerialWarmUp(false);
    // AdaptiveRRTstar's defaults, reported until instances exist (a test checks they match).
    forward<double>(*this, "range", 0.0, "0.:0.1:10000.");
    forward<double>(*this, "pre_solution_range_factor", 4.0, "1.:0.5:20.");
    forward<double>(*this, "neighbour_radius_factor", 0.5, "0.:0.5:100.");
    forward<double>(*this, "goal_bias", 0.1, "0.:.05:1.");
    forward<double>(*this, "rewire_factor", 1.1, "1.0:0.01:4.0");
    forward<bool>(*this, "delay_collision_checking", true, "0,1");
    forward<double>(*this, "horizon", 0.0, "0.:0.5:10000.");
    forward<double>(*this, "horizon_tie_tolerance", 0.05, "0.:0.01:10.");
    forward<double>(*this, "min_radius", 4.0, "0.1:0.1:1000.");
    forward<unsigned>(*this, "lattice_order", 4u, "1:1:64");
    forward<bool>(*this, "use_lattice", true, "0,1");
    forward<unsigned>(*this, "fallback_threshold", 10u, "0:1:1000");
    forward<bool>(*this, "informed_sampling", true, "0,1");
    forward<bool>(*this, "ompl_k_constant", true, "0,1");
    forward<double>(*this, "band_rejection", 0.9, "0.:0.05:1.");
    // The guide (each instance draws its own grid offset from its own RNG, so their guides differ).
    forward<bool>(*this, "guide", true, "0,1");
    forward<double>(*this, "guide_resolution", 0.3, "0.05:0.05:10.");
    forward<double>(*this, "guide_radius", 1.0, "0.1:0.1:100.");
    forward<unsigned>(*this, "guide_stall_iterations", 1024u, "0:1:100000");
}

} // namespace ompl_mav
