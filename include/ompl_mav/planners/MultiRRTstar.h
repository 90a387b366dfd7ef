#pragma once

#include <ompl_mav/planners/ParallelPlan.h>

#include <memory>

namespace ompl_mav
{

class AdaptiveRRTstar;

/**
 * The paper's multiple RRT* (Section III.C): a ParallelPlan over n AdaptiveRRTstar instances, each on its
 * own pool thread with its own RNG stream, selecting the lowest eq. (3) cost path that keeps
 * `safety_clearance` (m) from obstacles. n = 0 means one instance per hardware thread (the paper's advice).
 *
 * Parameters: ParallelPlan's (`n`, `safety_clearance`, `clearance_step`, `first`, ...) and every parameter
 * of AdaptiveRRTstar, with its name, range suggestion, default and units. They are not listed here a second
 * time: the constructor iterates the ParamSet of an AdaptiveRRTstar::parameterPrototype and declares each
 * of its parameters. Setting one parses and checks the value with the prototype's parameter (an invalid
 * value makes setParam return false, as on AdaptiveRRTstar) and forwards it to every instance, those that
 * exist and those made later (ParallelPlan::setInstanceParameter). Until a value is set, a parameter
 * reports the first instance's value once instances exist, else the prototype's default.
 */
class MultiRRTstar : public ParallelPlan
{
public:
    explicit MultiRRTstar(const ompl::base::SpaceInformationPtr& si, unsigned n = 0);

private:
    std::shared_ptr<AdaptiveRRTstar> prototype_;
};

} // namespace ompl_mav
