// Plans once on a generated world through the installed package: proves headers, library and
// dependencies all arrive through find_package(ompl_mav).
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <iostream>

int main()
{
    const ompl_mav::World world = ompl_mav::makePaperBoxes(0, 0.2);
    auto si = ompl_mav::makeSpaceInformation(world, 0.3);
    ompl::base::ScopedState<ompl::base::RealVectorStateSpace> start(si->getStateSpace());
    start[0] = world.start.x();
    start[1] = world.start.y();
    start[2] = world.start.z();
    if (!si->isValid(start.get()))
    {
        std::cerr << "start unexpectedly invalid\n";
        return 1;
    }
    std::cout << "consumer: " << world.name << " with " << world.boxes.size() << " boxes, start valid\n";
    return 0;
}
