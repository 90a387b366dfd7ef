#include <ompl_mav/collision/ConservativeMotionValidator.h>
#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>

namespace ompl_mav
{

ompl::base::SpaceInformationPtr makeSpaceInformation(const World& world, double robotRadius, double motionStep)
{
    auto space = std::make_shared<ompl::base::RealVectorStateSpace>(3);
    ompl::base::RealVectorBounds bounds(3);
    for (int a = 0; a < 3; ++a)
    {
        bounds.setLow(a, world.lower[a]);
        bounds.setHigh(a, world.upper[a]);
    }
    space->setBounds(bounds);
    auto si = std::make_shared<ompl::base::SpaceInformation>(space);
    auto checker = std::make_shared<OctoMapValidityChecker>(si, world.tree, robotRadius);
    si->setStateValidityChecker(checker);
    si->setMotionValidator(std::make_shared<ConservativeMotionValidator>(si, checker, motionStep));
    si->setup();
    return si;
}

}  // namespace ompl_mav
