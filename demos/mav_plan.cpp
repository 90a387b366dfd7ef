// The main demo: the paper's planning pipeline once, on the embedded default world (paper-boxes, seed 0)
// or on an OctoMap file. MultiRRTstar (N AdaptiveRRTstar on a thread pool) plans, the safest cheapest
// candidate is selected, ILQRSmoother makes it dynamically feasible for the quadrotor and a B-spline
// trajectory within velocity and acceleration limits is fitted to it; both keep the safety clearance
// where the path had it. Prints a summary of every stage.
//
//   mav_plan [--world paper-boxes|forest|office|storeys] [--seed N]
//   mav_plan --map file.bt --start x y z --goal x y z
//   options: --plan-time s  --instances N  --safety m  --objective clearance|length  --clearance-weight w
//            --radius m  --checker fcl|distance-field  --svg file   (docs/command-line.md; --help)
#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/OctoMapIO.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/ClearanceObjective.h>
#include <ompl_mav/planners/MultiRRTstar.h>
#include <ompl_mav/smoothing/ILQRSmoother.h>
#include <ompl_mav/trajectory/BSplineTrajectory.h>
#include <ompl_mav/visualization/SvgWriter.h>

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <octomap/OcTree.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>

#include "common/CommandLine.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace
{
struct Options
{
    ompl_mav::cli::WorldOptions world;
    // One planning cycle of the flight (within the depth camera's 6 Hz period, as in the paper). Given
    // 1 s, both instances converge onto the same obstacle-hugging path (clearance ~0.03 m on paper-boxes
    // seed 0), the 0.1 m safety clearance rejects both and the demo ends with the safest as an
    // approximate solution (5 of 5 runs). After 0.1 s the candidates usually still differ and one of them
    // is safe (18 of 19 runs).
    double planTime = 0.1;
    unsigned instances = 0; // 0: one per hardware thread
    double safety = 0.1;
    std::string objective = "clearance";
    double clearanceWeight = 10.0;
    std::string svg = "mav_plan.svg";
};

/** Reads the command line into `o`; an exit status when the program must stop (--help, a bad value). */
std::optional<int> parse(int argc, char** argv, Options& o)
{
    namespace cli = ompl_mav::cli;
    cli::CommandLine commandLine("mav_plan",
                                 "usage: mav_plan [options]\n"
                                 "Plans, smooths and fits a trajectory once; prints every stage.\n");
    o.world.world = "paper-boxes";
    cli::addWorldOptions(commandLine, o.world, cli::worldKinds(), true);
    cli::OptionGroup& g = commandLine.group("Planning");
    cli::addPlanTime(g, o.planTime, cli::kMaxBudget, "planning time (s, default 0.1: one planning cycle)");
    cli::addInstances(g, o.instances, "RRT* instances (default: one per hardware thread)");
    g.number(
        "safety", o.safety, cli::Range::nonNegative(10.0),
        "safety clearance of the selected path, kept by the smoother and the trajectory (m, default 0.1)");
    g.choice("objective", o.objective, {"clearance", "length"},
             "what the instances optimise: clearance (default: length + a penalty near obstacles) or length");
    g.number("clearance-weight", o.clearanceWeight, cli::Range::nonNegative(1e6),
             "extra cost per metre flown in contact with the clearance objective (default 10)");
    commandLine.group("Output").text("svg", o.svg, "picture to write (default mav_plan.svg; empty for none)");
    commandLine.check(
        [&o]
        {
            if (o.objective == "clearance" && !(o.safety > 0.0))
                throw cli::UsageError("option '--objective clearance' needs '--safety' > 0");
        });
    return commandLine.parseOrExit(argc, argv);
}

// Why a start or goal cannot be planned for, or empty.
std::string refusal(const char* what, const Eigen::Vector3d& p, const ompl_mav::World& w,
                    const ompl_mav::OctoMapValidityChecker& checker, const ob::SpaceInformationPtr& si)
{
    char where[128];
    std::snprintf(where, sizeof where, "(%.2f, %.2f, %.2f)", p.x(), p.y(), p.z());
    if ((p.array() < w.lower.array()).any() || (p.array() > w.upper.array()).any())
        return std::string(what) + " " + where + " is outside the map";
    ob::ScopedState<ob::RealVectorStateSpace> s(si->getStateSpace());
    for (int a = 0; a < 3; ++a)
        s[a] = p[a];
    if (!checker.isValid(s.get()))
        return std::string(what) + " " + where +
               " is inside an obstacle (or within the vehicle radius of one)";
    return "";
}

double seconds(std::chrono::steady_clock::time_point since)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::vector<Eigen::Vector3d> pointsOf(const og::PathGeometric& path,
                                      const ompl_mav::OctoMapValidityChecker& checker)
{
    std::vector<Eigen::Vector3d> points;
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
        points.push_back(checker.position(path.getState(i)));
    return points;
}

double minClearance(const og::PathGeometric& path, const ompl_mav::OctoMapValidityChecker& checker)
{
    og::PathGeometric dense(path);
    dense.interpolate(static_cast<unsigned>(path.length() / 0.05) + 2);
    double c = std::numeric_limits<double>::infinity();
    for (const ob::State* s : dense.getStates())
        c = std::min(c, checker.clearance(s));
    return c;
}

/** Least clearance (m) of the trajectory's samples at `rate` Hz. */
double minClearance(const ompl_mav::BSplineTrajectory& trajectory,
                    const ompl_mav::OctoMapValidityChecker& checker, const ob::SpaceInformationPtr& si,
                    double rate)
{
    ob::ScopedState<ob::RealVectorStateSpace> s(si->getStateSpace());
    double c = std::numeric_limits<double>::infinity();
    for (const auto& sample : trajectory.sample(rate))
    {
        for (int a = 0; a < 3; ++a)
            s[a] = sample.position[a];
        c = std::min(c, checker.clearance(s.get()));
    }
    return c;
}

/** The world and its SpaceInformation (with the validity checker of --checker), and their set-up time. */
struct Scene
{
    ompl_mav::World world;
    ob::SpaceInformationPtr si;
    double setupTime{0.0};

    const ompl_mav::OctoMapValidityChecker& checker() const
    {
        return static_cast<const ompl_mav::OctoMapValidityChecker&>(*si->getStateValidityChecker());
    }
};

Scene setUp(const Options& o)
{
    const auto t0 = std::chrono::steady_clock::now();
    Scene scene;
    scene.world = ompl_mav::cli::loadWorld(o.world, 0.1);
    scene.si = ompl_mav::makeSpaceInformation(scene.world, o.world.radius, 0.05,
                                              ompl_mav::parseCollisionBackend(o.world.checker));
    scene.setupTime = seconds(t0);
    return scene;
}

/** Why the start or the goal cannot be planned for, or empty. */
std::string refusal(const Scene& scene)
{
    for (const auto& [what, p] : {std::pair{"start", scene.world.start}, std::pair{"goal", scene.world.goal}})
    {
        const std::string why = refusal(what, p, scene.world, scene.checker(), scene.si);
        if (!why.empty())
            return why;
    }
    return "";
}

void printWorld(const Scene& scene, const Options& o)
{
    const ompl_mav::World& world = scene.world;
    std::printf("world %s: bounds (%.1f, %.1f, %.1f)-(%.1f, %.1f, %.1f) m, %zu OcTree leaves at %.2f m, "
                "checker %s (set-up %.3f s)\n",
                world.name.c_str(), world.lower.x(), world.lower.y(), world.lower.z(), world.upper.x(),
                world.upper.y(), world.upper.z(), world.tree->getNumLeafNodes(), world.tree->getResolution(),
                o.world.checker.c_str(), scene.setupTime);
}

/** MultiRRTstar on the scene for --plan-time; prints the outcome and every candidate. */
std::shared_ptr<ompl_mav::MultiRRTstar> plan(const Scene& scene, const Options& o, ob::PlannerStatus& status,
                                             double& planTime)
{
    const auto& si = scene.si;
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<ob::RealVectorStateSpace> start(si->getStateSpace()), goal(si->getStateSpace());
    for (int a = 0; a < 3; ++a)
    {
        start[a] = scene.world.start[a];
        goal[a] = scene.world.goal[a];
    }
    pdef->setStartAndGoalStates(start, goal);
    pdef->setOptimizationObjective(ompl_mav::makeObjective(o.objective, si, o.safety, o.clearanceWeight));
    auto planner = std::make_shared<ompl_mav::MultiRRTstar>(si, o.instances);
    planner->setSafetyClearance(o.safety);
    planner->setProblemDefinition(pdef);
    planner->setup();

    const auto t0 = std::chrono::steady_clock::now();
    status = planner->solve(ob::timedPlannerTerminationCondition(o.planTime));
    planTime = seconds(t0);
    std::printf("plan: MultiRRTstar, %u instances, %s objective, %.3f s: %s\n", planner->getInstanceCount(),
                o.objective.c_str(), planTime, status.asString().c_str());
    const auto& candidates = planner->candidates();
    for (std::size_t i = 0; i < candidates.size(); ++i)
    {
        const auto& c = candidates[i];
        std::printf("  candidate %zu (instance %u): cost %.3f, length %.3f m, %s, clearance %.3f m%s%s\n", i,
                    c.instance, c.cost, c.length, c.exact ? "reaches the goal" : "approximate", c.clearance,
                    c.safe ? ", safe" : ", too close",
                    static_cast<int>(i) == planner->selectedIndex() ? "  <- selected" : "");
        for (const auto& [from, to] : c.belowSafety)
            std::printf("    closer than %.3f m from %.2f m to %.2f m along the path\n", o.safety, from, to);
    }
    return planner;
}

/** The picture of the candidates and the selected path. */
ompl_mav::SvgWriter candidatesPicture(const Scene& scene, const ompl_mav::MultiRRTstar& planner,
                                      const og::PathGeometric& selected)
{
    const auto& candidates = planner.candidates();
    const auto& checker = scene.checker();
    ompl_mav::SvgWriter svg(scene.world);
    svg.setTitle("mav_plan: " + scene.world.name + ", " + std::to_string(candidates.size()) + " candidates");
    if (scene.world.boxes.empty() && scene.world.cylinders.empty())
        svg.addVoxels(*scene.world.tree);
    const char* blues[] = {"#4c72b0", "#1f3a93", "#2ca02c", "#17becf"};
    for (std::size_t i = 0; i < candidates.size(); ++i)
        if (static_cast<int>(i) != planner.selectedIndex() && candidates[i].path)
            svg.addPolyline(pointsOf(*candidates[i].path, checker), blues[i % 4], 1.0,
                            "candidate " + std::to_string(i), 0.7);
    svg.addPolyline(pointsOf(selected, checker), "#ff7f0e", 2.0, "selected");
    return svg;
}

/** iLQR smoothing of `path` in place (1 s budget); prints the outcome; returns its time (s). */
double smooth(const Scene& scene, const Options& o, og::PathGeometric& path)
{
    const auto t0 = std::chrono::steady_clock::now();
    ompl_mav::ILQRSmoother smoother(scene.si);
    smoother.setSafetyClearance(o.safety);
    const bool changed = smoother.smooth(path, ob::timedPlannerTerminationCondition(1.0));
    const double smoothTime = seconds(t0);
    std::printf(
        "smooth: iLQR, %.3f s, %zu of %zu windows accepted, %u iterations; %zu states, length %.3f m, "
        "min clearance %.3f m%s\n",
        smoothTime, smoother.acceptedWindows(), smoother.windows().size(), smoother.totalIterations(),
        path.getStateCount(), path.length(), minClearance(path, scene.checker()),
        changed ? "" : " (unchanged)");
    return smoothTime;
}

/** The B-spline trajectory fitted to `path`; prints it and adds it to the picture; returns its time (s). */
double fitTrajectory(const Scene& scene, const Options& o, const og::PathGeometric& path,
                     ompl_mav::SvgWriter& svg)
{
    const auto t0 = std::chrono::steady_clock::now();
    ompl_mav::BSplineTrajectoryOptions trajectoryOptions;
    trajectoryOptions.safetyClearance = o.safety;
    const ompl_mav::BSplineTrajectory trajectory(path, trajectoryOptions);
    const double trajectoryTime = seconds(t0);
    const auto bounds = trajectory.derivativeBounds();
    const auto& checker = scene.checker();
    std::printf("trajectory: B-spline, %.3f s to fit, duration %.2f s, |v| <= %.2f m/s, |a| <= %.2f m/s^2, "
                "min clearance %.3f m (100 Hz samples; smoothed path %.3f m)\n",
                trajectoryTime, trajectory.duration(), bounds.velocity, bounds.acceleration,
                minClearance(trajectory, checker, scene.si, 100.0), minClearance(path, checker));
    std::vector<Eigen::Vector3d> flown;
    for (const auto& sample : trajectory.sample(20.0))
        flown.push_back(sample.position);
    svg.addPolyline(pointsOf(path, checker), "#2ca02c", 2.0, "iLQR smoothed");
    svg.addPolyline(flown, "#d62728", 1.2, "B-spline trajectory", 1.0, true);
    return trajectoryTime;
}

/** The pipeline on the parsed options; the exit status. */
int run(const Options& o)
{
    const Scene scene = setUp(o);
    if (const std::string why = refusal(scene); !why.empty())
    {
        std::cerr << "mav_plan: " << why << '\n';
        return 2;
    }
    printWorld(scene, o);
    ob::PlannerStatus status;
    double planTime = 0.0;
    const auto planner = plan(scene, o, status, planTime);
    if (planner->selectedIndex() < 0 || !planner->getProblemDefinition()->hasSolution())
    {
        std::cerr << "mav_plan: no path found\n";
        return 1;
    }
    og::PathGeometric path(*planner->candidates()[planner->selectedIndex()].path);
    ompl_mav::SvgWriter svg = candidatesPicture(scene, *planner, path);
    std::printf("selected: %zu waypoints, length %.3f m (straight line %.3f m), min clearance %.3f m\n",
                path.getStateCount(), path.length(), (scene.world.goal - scene.world.start).norm(),
                minClearance(path, scene.checker()));
    const double smoothTime = smooth(scene, o, path);
    const double trajectoryTime = fitTrajectory(scene, o, path, svg);
    svg.addPoint(scene.world.start, "#000000", 4.0, "start");
    svg.addPoint(scene.world.goal, "#d62728", 5.0, "goal");
    if (!o.svg.empty())
    {
        svg.write(o.svg);
        std::printf("picture: %s\n", o.svg.c_str());
    }
    std::printf("stage times: set-up %.3f s, plan %.3f s, smooth %.3f s, trajectory %.3f s\n",
                scene.setupTime, planTime, smoothTime, trajectoryTime);
    return status == ob::PlannerStatus::EXACT_SOLUTION ? 0 : 1;
}
} // namespace

int main(int argc, char** argv)
{
    Options o;
    if (const auto exit = parse(argc, argv, o))
        return *exit;
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(1);
    try
    {
        return run(o);
    }
    catch (const std::exception& e)
    {
        std::cerr << "mav_plan: " << e.what() << '\n';
        return 1;
    }
}
