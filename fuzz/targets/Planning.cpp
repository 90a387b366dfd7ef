// The planning target: the bytes give the bounds, start, goal, vehicle radius, motion step, collision
// backend and planner parameters (ByteReader: NaN and infinities included) of a problem in a tiny world
// (4 x 4 x 2 m, one pillar); AdaptiveRRTstar or MultiRRTstar solves it within a budget of iterations and
// milliseconds, then ILQRSmoother and BSplineTrajectory work on the path found. std::invalid_argument (a
// bad value named) and std::runtime_error (OMPL's exceptions, a fit that cannot be made) are expected
// answers; anything else is a finding.
#include "../common/ByteReader.h"
#include "../common/Targets.h"

#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/World.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/planners/MultiRRTstar.h>
#include <ompl_mav/smoothing/ILQRSmoother.h>
#include <ompl_mav/trajectory/BSplineTrajectory.h>

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>

#include <atomic>
#include <memory>
#include <stdexcept>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ompl_mav::fuzz
{
namespace
{
const World& tinyWorld()
{
    static const World world = []
    {
        World w;
        w.name = "tiny";
        w.lower = Eigen::Vector3d(0.0, 0.0, 0.0);
        w.upper = Eigen::Vector3d(4.0, 4.0, 2.0);
        w.start = Eigen::Vector3d(0.5, 2.0, 1.0);
        w.goal = Eigen::Vector3d(3.5, 2.0, 1.0);
        w.cylinders.push_back({Eigen::Vector2d(2.0, 2.0), 0.4, 0.0, 2.0});
        w.tree = voxelise(w, 0.2);
        return w;
    }();
    return world;
}

Eigen::Vector3d point(ByteReader& in, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                      const Eigen::Vector3d& otherwise)
{
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i)
        p[i] = in.number(lo[i], hi[i], otherwise[i]);
    return p;
}

/** A budget of `iterations` evaluations or `seconds`, whichever ends first. */
ob::PlannerTerminationCondition budget(unsigned iterations, double seconds)
{
    auto count = std::make_shared<std::atomic<unsigned>>(0);
    return ob::plannerOrTerminationCondition(
        ob::PlannerTerminationCondition([count, iterations] { return ++*count > iterations; }),
        ob::timedPlannerTerminationCondition(seconds));
}

/** Sets a few of the planner's declared parameters to values from the bytes. */
void setParameters(ByteReader& in, ob::Planner& planner)
{
    const auto& params = planner.params().getParams();
    const unsigned count = in.integer(0, 4, 0);
    for (unsigned i = 0; i < count && !params.empty(); ++i)
    {
        auto it = params.begin();
        std::advance(it, in.integer(0, static_cast<unsigned>(params.size() - 1), 0));
        if (it->first == "n")
            continue; // the instance count is the constructor's (below)
        planner.params().setParam(it->first, in.text(-2.0, 10.0));
    }
}

void smoothAndFit(ByteReader& in, const ob::SpaceInformationPtr& si, og::PathGeometric path)
{
    if (in.flag(true))
    {
        ILQRSmoother smoother(si);
        if (in.flag())
            smoother.setCruiseSpeed(in.number(0.0, 5.0, 1.0));
        if (in.flag())
            smoother.setTimeStep(in.number(0.0, 0.5, 0.1));
        if (in.flag())
            smoother.setMaxWindowHalfLength(in.number(0.0, 5.0, 1.0));
        smoother.setMaxAttempts(in.integer(1, 3, 1));
        smoother.smooth(path, budget(50, 0.01));
    }
    BSplineTrajectoryOptions options;
    options.vMax = in.number(0.0, 5.0, options.vMax);
    options.aMax = in.number(0.0, 5.0, options.aMax);
    options.degree = in.flag() ? 5 : 3;
    options.knotInterval = in.number(0.0, 1.0, options.knotInterval);
    options.checkStep = in.number(0.01, 0.5, 0.1);
    options.maxRefinements = in.integer(0, 8, 8);
    const BSplineTrajectory trajectory(path, options);
    if (trajectory.duration() < 100.0)
        (void)trajectory.sample(10.0);
}

void plan(ByteReader& in)
{
    const World& tiny = tinyWorld();
    World world = tiny;
    world.lower = point(in, Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1), tiny.lower);
    world.upper = point(in, Eigen::Vector3d(3, 3, 1), Eigen::Vector3d(5, 5, 3), tiny.upper);
    const Eigen::Vector3d start = point(in, world.lower, world.upper, tiny.start);
    const Eigen::Vector3d goal = point(in, world.lower, world.upper, tiny.goal);
    const double radius = in.number(0.0, 1.0, 0.2);
    const double step = in.number(0.0, 0.3, 0.1);
    const auto backend = in.flag() ? CollisionBackend::DistanceField : CollisionBackend::Fcl;
    const ob::SpaceInformationPtr si = makeSpaceInformation(world, radius, step, backend);

    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<ob::RealVectorStateSpace> s(si->getStateSpace()), g(si->getStateSpace());
    for (unsigned i = 0; i < 3; ++i)
    {
        s[i] = start[static_cast<int>(i)];
        g[i] = goal[static_cast<int>(i)];
    }
    pdef->setStartAndGoalStates(s, g, in.number(0.0, 1.0, 0.1));
    ob::PlannerPtr planner;
    if (in.flag())
        planner = std::make_shared<MultiRRTstar>(si, in.integer(1, 3, 2));
    else
        planner = std::make_shared<AdaptiveRRTstar>(si);
    setParameters(in, *planner);
    planner->setProblemDefinition(pdef);
    planner->setup();
    const ob::PlannerStatus status = planner->solve(budget(in.integer(1, 300, 200), 0.05));
    if (!status || !pdef->getSolutionPath())
        return;
    const auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
    smoothAndFit(in, si, *path);
}
} // namespace

int planning(const std::uint8_t* data, std::size_t size)
{
    ByteReader in(data, size);
    try
    {
        plan(in);
    }
    catch (const std::invalid_argument&)
    {
    }
    catch (const std::runtime_error&)
    {
    }
    return 0;
}

} // namespace ompl_mav::fuzz
