#include <ompl_mav/sampling/AdaptiveEllipsoidSampler.h>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/util/Console.h>

#include <stdexcept>
#include <string>

namespace ompl_mav
{

namespace ob = ompl::base;

namespace
{
const ob::RealVectorBounds& boundsOf(const ob::StateSpace* space)
{
    if (space->getType() == ob::STATE_SPACE_SE3)
        return space->as<ob::SE3StateSpace>()->getBounds();
    return space->as<ob::RealVectorStateSpace>()->getBounds();
}
} // namespace

bool AdaptiveEllipsoidSampler::supports(const ob::StateSpace* space)
{
    if (space == nullptr)
        return false;
    if (space->getType() == ob::STATE_SPACE_SE3)
        return true;
    return space->getType() == ob::STATE_SPACE_REAL_VECTOR && space->getDimension() == 3;
}

void AdaptiveEllipsoidSampler::positionBounds(const ob::StateSpace* space, Eigen::Vector3d& lower,
                                              Eigen::Vector3d& upper)
{
    const ob::RealVectorBounds& b = boundsOf(space);
    for (int i = 0; i < 3; ++i)
    {
        lower[i] = b.low[i];
        upper[i] = b.high[i];
    }
}

Eigen::Vector3d AdaptiveEllipsoidSampler::position(const ob::StateSpace* space, const ob::State* state)
{
    if (space->getType() == ob::STATE_SPACE_SE3)
    {
        const auto* s = state->as<ob::SE3StateSpace::StateType>();
        return Eigen::Vector3d(s->getX(), s->getY(), s->getZ());
    }
    const double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    return Eigen::Vector3d(v[0], v[1], v[2]);
}

void AdaptiveEllipsoidSampler::setPosition(const ob::StateSpace* space, ob::State* state,
                                           const Eigen::Vector3d& p)
{
    if (space->getType() == ob::STATE_SPACE_SE3)
    {
        state->as<ob::SE3StateSpace::StateType>()->setXYZ(p.x(), p.y(), p.z());
        return;
    }
    double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    v[0] = p.x();
    v[1] = p.y();
    v[2] = p.z();
}

AdaptiveEllipsoidSampler::AdaptiveEllipsoidSampler(const ob::StateSpace* space, EllipsoidLattice lattice,
                                                   unsigned fallbackThreshold)
    : ob::StateSampler(space), lattice_(std::move(lattice)), fallbackThreshold_(fallbackThreshold)
{
    if (!supports(space))
        throw std::invalid_argument("AdaptiveEllipsoidSampler: state space '" +
                                    (space ? space->getName() : std::string("null")) +
                                    "' is neither RealVectorStateSpace(3) nor SE3StateSpace");
    se3_ = space->getType() == ob::STATE_SPACE_SE3;
    default_ = space->allocDefaultStateSampler();
    positionBounds(space, lower_, upper_);
}

void AdaptiveEllipsoidSampler::setLattice(EllipsoidLattice lattice)
{
    lattice_ = std::move(lattice);
    consecutiveInvalid_ = 0;
}

void AdaptiveEllipsoidSampler::sampleLattice(ob::State* state)
{
    if (se3_)
        default_->sampleUniform(state); // the orientation; the position is overwritten below
    setPosition(space_, state, lattice_.jitteredPoint(rng_, lower_, upper_));
    ++latticeSamples_;
}

void AdaptiveEllipsoidSampler::sampleUniform(ob::State* state)
{
    if (lattice_.empty() || (fallbackThreshold_ > 0 && consecutiveInvalid_ >= fallbackThreshold_))
    {
        consecutiveInvalid_ = 0;
        default_->sampleUniform(state);
        ++fallbackSamples_;
        return;
    }
    if (!checker_)
    {
        sampleLattice(state);
        return;
    }
    // A threshold of 0 means "never fall back": one unchecked lattice pick.
    const unsigned attempts = fallbackThreshold_ == 0 ? 1 : fallbackThreshold_;
    for (unsigned attempt = 0; attempt < attempts; ++attempt)
    {
        sampleLattice(state);
        if (fallbackThreshold_ == 0 || checker_->isValid(state))
            return;
    }
    default_->sampleUniform(state);
    ++fallbackSamples_;
}

void AdaptiveEllipsoidSampler::sampleUniformNear(ob::State* state, const ob::State* near, double distance)
{
    default_->sampleUniformNear(state, near, distance);
}

void AdaptiveEllipsoidSampler::sampleGaussian(ob::State* state, const ob::State* mean, double stdDev)
{
    default_->sampleGaussian(state, mean, stdDev);
}

ob::StateSamplerAllocator AdaptiveEllipsoidSampler::allocator(const Eigen::Vector3d& start,
                                                              const Eigen::Vector3d& goal, double minRadius,
                                                              unsigned order, unsigned fallbackThreshold,
                                                              const ob::SpaceInformationPtr& si)
{
    // A weak pointer: the allocator is stored in the space, which si owns; a shared one would be a cycle.
    std::weak_ptr<ob::SpaceInformation> weak = si;
    const bool useChecker = static_cast<bool>(si);
    return [=](const ob::StateSpace* space) -> ob::StateSamplerPtr
    {
        if (!supports(space))
        {
            OMPL_WARN(
                "AdaptiveEllipsoidSampler: space '%s' is neither R^3 nor SE(3); using its default sampler",
                space->getName().c_str());
            return space->allocDefaultStateSampler();
        }
        Eigen::Vector3d lower, upper;
        positionBounds(space, lower, upper);
        auto sampler = std::make_shared<AdaptiveEllipsoidSampler>(
            space, EllipsoidLattice::between(start, goal, lower, upper, minRadius, order), fallbackThreshold);
        if (useChecker)
            if (auto s = weak.lock())
                sampler->setValidityChecker(s->getStateValidityChecker());
        return sampler;
    };
}

} // namespace ompl_mav
