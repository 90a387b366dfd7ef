#pragma once

#include <ompl_mav/planners/ParallelPlan.h>

namespace ompl_mav
{

/**
 * The paper's multiple RRT* (Section III.C): a ParallelPlan over n AdaptiveRRTstar instances, each on its
 * own pool thread with its own RNG stream, selecting the lowest eq. (3) cost path that keeps
 * `safety_clearance` (m) from obstacles. n = 0 means one instance per hardware thread (the paper's advice).
 *
 * Besides ParallelPlan's parameters (`n`, `safety_clearance`, `clearance_step`, `first`) it declares
 * AdaptiveRRTstar's (`range`, `goal_bias`, `rewire_factor`, `delay_collision_checking`, `horizon`,
 * `min_radius`, `lattice_order`, `use_lattice`, `fallback_threshold`, `informed_sampling`,
 * `ompl_k_constant`, `guide`, `guide_resolution`, `guide_radius`, `guide_stall_iterations`, same units and
 * defaults), which
 * are forwarded to every instance.
 */
class MultiRRTstar : public ParallelPlan
{
public:
    explicit MultiRRTstar(const ompl::base::SpaceInformationPtr& si, unsigned n = 0);
};

} // namespace ompl_mav
