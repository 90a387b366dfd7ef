#include <ompl_mav/collision/ClearanceMotionValidator.h>
#include <ompl_mav/collision/ConservativeMotionValidator.h>
#include <ompl_mav/collision/FastSphereValidityChecker.h>
#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>

#include <ompl_mav/util/Arguments.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <sstream>
#include <stdexcept>

namespace ompl_mav
{

const char* toString(CollisionBackend backend)
{
    return backend == CollisionBackend::Fcl ? "fcl" : "distance-field";
}

CollisionBackend parseCollisionBackend(const std::string& name)
{
    if (name == "fcl")
        return CollisionBackend::Fcl;
    if (name == "distance-field")
        return CollisionBackend::DistanceField;
    throw std::invalid_argument("unknown collision backend '" + name + "' (known: fcl, distance-field)");
}

ompl::base::SpaceInformationPtr makeSpaceInformation(const World& world, double robotRadius,
                                                     double motionStep, CollisionBackend backend)
{
    args::requireInRange("makeSpaceInformation", "motionStep", motionStep, kMinMotionStep, 1e3);
    // OMPL's sampler asserts lower <= upper, which a NaN bound fails: check the box before OMPL sees it.
    // A box of 1e57 m passes that test but makes every motion a million sphere checks: bound its sides.
    if (!world.lower.allFinite() || !world.upper.allFinite() ||
        !(world.lower.array() < world.upper.array()).all() ||
        !((world.upper - world.lower).array() <= kMaxWorldExtent).all())
    {
        std::ostringstream text;
        text << "makeSpaceInformation: the world's bounds must be finite with lower < upper and sides of at "
                "most "
             << kMaxWorldExtent << " m, got lower (" << world.lower.transpose() << "), upper ("
             << world.upper.transpose() << ")";
        throw std::invalid_argument(text.str());
    }
    auto space = std::make_shared<ompl::base::RealVectorStateSpace>(3);
    ompl::base::RealVectorBounds bounds(3);
    for (int a = 0; a < 3; ++a)
    {
        bounds.setLow(a, world.lower[a]);
        bounds.setHigh(a, world.upper[a]);
    }
    space->setBounds(bounds);
    auto si = std::make_shared<ompl::base::SpaceInformation>(space);
    if (backend == CollisionBackend::Fcl)
    {
        auto checker = std::make_shared<OctoMapValidityChecker>(si, world.tree, robotRadius);
        si->setStateValidityChecker(checker);
        si->setMotionValidator(std::make_shared<ConservativeMotionValidator>(si, checker, motionStep));
    }
    else
    {
        auto checker = std::make_shared<FastSphereValidityChecker>(si, world.tree, robotRadius);
        si->setStateValidityChecker(checker);
        si->setMotionValidator(std::make_shared<ClearanceMotionValidator>(si, checker, 0.5 * motionStep));
    }
    si->setup();
    return si;
}

} // namespace ompl_mav
