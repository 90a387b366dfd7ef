// The C++ reference of the Python module's tests: plans (a seeded AdaptiveRRTstar for a fixed number of
// iterations), then fits a B-spline trajectory to the path, with the library's API directly, and prints
// the path, its cost and the trajectory's samples (%.17g) for python/tests/test_reference.py to compare.
//   python_reference WORLD SEED RESOLUTION ITERATIONS RNG_SEED RATE
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/ClearanceObjective.h>
#include <ompl_mav/planners/PlannerRegistry.h>
#include <ompl_mav/trajectory/BSplineTrajectory.h>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cstdio>
#include <string>

namespace ob = ompl::base;
namespace og = ompl::geometric;

int main(int argc, char** argv)
{
    if (argc != 7)
    {
        std::fprintf(stderr, "usage: python_reference WORLD SEED RESOLUTION ITERATIONS RNG_SEED RATE\n");
        return 2;
    }
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    const ompl_mav::World world = ompl_mav::makeWorld(argv[1], std::stoull(argv[2]), std::stod(argv[3]), 0.3);
    const auto si = ompl_mav::makeSpaceInformation(world, 0.3, 0.05, ompl_mav::CollisionBackend::Fcl);
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(std::stoul(argv[5])));
    const ob::PlannerPtr planner = ompl_mav::PlannerRegistry::defaults().allocate("adaptiverrtstar", si);
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<ob::RealVectorStateSpace> start(si->getStateSpace()), goal(si->getStateSpace());
    for (int a = 0; a < 3; ++a)
    {
        start[a] = world.start[a];
        goal[a] = world.goal[a];
    }
    pdef->setStartAndGoalStates(start, goal);
    pdef->setOptimizationObjective(ompl_mav::makeObjective("clearance", si, 0.1, 10.0));
    planner->setProblemDefinition(pdef);
    planner->setup();
    planner->solve(ob::IterationTerminationCondition(std::stoul(argv[4])));
    const auto& path = static_cast<const og::PathGeometric&>(*pdef->getSolutionPath());
    std::printf("cost %.17g\n", path.cost(pdef->getOptimizationObjective()).value());
    std::vector<Eigen::Vector3d> waypoints;
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
    {
        const auto* r = path.getState(i)->as<ob::RealVectorStateSpace::StateType>();
        waypoints.emplace_back(r->values[0], r->values[1], r->values[2]);
        std::printf("waypoint %.17g %.17g %.17g\n", r->values[0], r->values[1], r->values[2]);
    }
    const ompl_mav::BSplineTrajectory trajectory(waypoints, si);
    for (const auto& s : trajectory.sample(std::stod(argv[6])))
        std::printf("sample %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", s.t, s.position.x(), s.position.y(),
                    s.position.z(), s.velocity.x(), s.velocity.y(), s.velocity.z());
    return 0;
}
