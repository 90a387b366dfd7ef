#include <ompl_mav/benchmark/StageTiming.h>

#include <ompl_mav/planners/AdaptiveRRTstar.h>

#include <ompl/geometric/planners/rrt/RRTstar.h>

namespace ompl_mav
{

StageTimers& StageTimers::global()
{
    static StageTimers timers;
    return timers;
}

void StageTimers::reset()
{
    for (int i = 0; i < static_cast<int>(Stage::Count); ++i)
    {
        ns_[i].store(0, std::memory_order_relaxed);
        calls_[i].store(0, std::memory_order_relaxed);
    }
}

double StageTimers::seconds(Stage stage) const
{
    return 1e-9 * static_cast<double>(ns_[static_cast<int>(stage)].load(std::memory_order_relaxed));
}

std::uint64_t StageTimers::calls(Stage stage) const
{
    return calls_[static_cast<int>(stage)].load(std::memory_order_relaxed);
}

TimedValidityChecker::TimedValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                           ompl::base::StateValidityCheckerPtr inner)
    : ompl::base::StateValidityChecker(si), inner_(std::move(inner))
{
    specs_ = inner_->getSpecs();
}

bool TimedValidityChecker::isValid(const ompl::base::State* state) const
{
    StageScope scope(Stage::CollisionChecking);
    return inner_->isValid(state);
}

bool TimedValidityChecker::isValid(const ompl::base::State* state, double& dist) const
{
    StageScope scope(Stage::CollisionChecking);
    return inner_->isValid(state, dist);
}

TimedMotionValidator::TimedMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                           ompl::base::MotionValidatorPtr inner)
    : ompl::base::MotionValidator(si), inner_(std::move(inner))
{
}

bool TimedMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const
{
    bool valid;
    {
        StageScope scope(Stage::CollisionChecking);
        valid = inner_->checkMotion(s1, s2);
    }
    ++(valid ? valid_ : invalid_);
    return valid;
}

bool TimedMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                                       std::pair<ompl::base::State*, double>& lastValid) const
{
    bool valid;
    {
        StageScope scope(Stage::CollisionChecking);
        valid = inner_->checkMotion(s1, s2, lastValid);
    }
    ++(valid ? valid_ : invalid_);
    return valid;
}

TimedStateSampler::TimedStateSampler(const ompl::base::StateSpace* space, ompl::base::StateSamplerPtr inner)
    : ompl::base::StateSampler(space), inner_(std::move(inner))
{
}

void TimedStateSampler::sampleUniform(ompl::base::State* state)
{
    StageScope scope(Stage::Sampling);
    inner_->sampleUniform(state);
}

void TimedStateSampler::sampleUniformNear(ompl::base::State* state, const ompl::base::State* near,
                                          double distance)
{
    StageScope scope(Stage::Sampling);
    inner_->sampleUniformNear(state, near, distance);
}

void TimedStateSampler::sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double stdDev)
{
    StageScope scope(Stage::Sampling);
    inner_->sampleGaussian(state, mean, stdDev);
}

void installStageTiming(const ompl::base::SpaceInformationPtr& si)
{
    if (!std::dynamic_pointer_cast<TimedValidityChecker>(si->getStateValidityChecker()))
        si->setStateValidityChecker(
            std::make_shared<TimedValidityChecker>(si, si->getStateValidityChecker()));
    if (!std::dynamic_pointer_cast<TimedMotionValidator>(si->getMotionValidator()))
        si->setMotionValidator(std::make_shared<TimedMotionValidator>(si, si->getMotionValidator()));
    si->getStateSpace()->setStateSamplerAllocator(
        [](const ompl::base::StateSpace* space)
        { return std::make_shared<TimedStateSampler>(space, space->allocDefaultStateSampler()); });
    si->setup();
}

bool installTimedNearestNeighbors(ompl::base::Planner& planner)
{
    if (auto* rrtstar = dynamic_cast<ompl::geometric::RRTstar*>(&planner))
    {
        rrtstar->setNearestNeighbors<TimedNearestNeighbors>();
        return true;
    }
    return false;
}

bool enablePlannerStageTiming(ompl::base::Planner& planner)
{
    if (auto* adaptive = dynamic_cast<AdaptiveRRTstar*>(&planner))
    {
        adaptive->setStageTiming(true);
        return true;
    }
    return false;
}

bool plannerStageTimes(const ompl::base::Planner& planner, PlannerStageTimes& times)
{
    const auto* adaptive = dynamic_cast<const AdaptiveRRTstar*>(&planner);
    if (!adaptive || !adaptive->getStageTiming())
        return false;
    using S = AdaptiveRRTstar::Stage;
    times.sampling = adaptive->stageSeconds(S::Sampling);
    times.nearestNeighbours = adaptive->stageSeconds(S::NearestNeighbours);
    times.collisionChecking = adaptive->stageSeconds(S::CollisionChecking);
    times.rewiring = adaptive->stageSeconds(S::Rewiring);
    times.other = adaptive->stageSeconds(S::Other);
    return true;
}

} // namespace ompl_mav
