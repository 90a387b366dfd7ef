// The main demo. Until the project's own planner lands it plans on the paper-boxes world (seed 0) with
// OMPL's RRTstar through ompl_mav's validity checker and motion validator, and prints what it found.
#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/RandomNumbers.h>

#include <octomap/OcTree.h>

#include <iostream>

namespace ob = ompl::base;
namespace og = ompl::geometric;

int main()
{
    ompl::RNG::setSeed(1);
    const ompl_mav::World world = ompl_mav::makePaperBoxes(0);
    auto si = ompl_mav::makeSpaceInformation(world, 0.3);
    og::SimpleSetup setup(si);
    ob::ScopedState<ob::RealVectorStateSpace> start(si->getStateSpace()), goal(si->getStateSpace());
    for (int a = 0; a < 3; ++a)
    {
        start[a] = world.start[a];
        goal[a] = world.goal[a];
    }
    setup.setStartAndGoalStates(start, goal);
    setup.setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
    setup.setPlanner(std::make_shared<og::RRTstar>(si));
    const ob::PlannerStatus status = setup.solve(1.0);
    std::cout << "world " << world.name << " (seed 0): " << world.boxes.size() << " boxes, "
              << world.tree->getNumLeafNodes() << " OcTree leaves at " << world.tree->getResolution() << " m\n";
    std::cout << "planner RRTstar: " << status.asString() << '\n';
    if (!setup.haveSolutionPath())
        return 1;
    const og::PathGeometric& path = setup.getSolutionPath();
    const auto checker = std::static_pointer_cast<ompl_mav::OctoMapValidityChecker>(si->getStateValidityChecker());
    double minClearance = 1e9;
    og::PathGeometric dense(path);
    dense.interpolate(static_cast<unsigned>(path.length() / 0.05) + 2);
    for (const ob::State* s : dense.getStates())
        minClearance = std::min(minClearance, checker->clearance(s));
    std::cout << "path: " << path.getStateCount() << " waypoints, length " << path.length()
              << " m (straight line " << (world.goal - world.start).norm() << " m), min clearance " << minClearance
              << " m, valid " << (path.check() ? "yes" : "no") << '\n';
    return status == ob::PlannerStatus::EXACT_SOLUTION ? 0 : 1;
}
