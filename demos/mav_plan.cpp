// The main demo: the paper's planning pipeline once, on the embedded default world (paper-boxes, seed 0)
// or on an OctoMap file. MultiRRTstar (N AdaptiveRRTstar on a thread pool) plans, the safest cheapest
// candidate is selected, ILQRSmoother makes it dynamically feasible for the quadrotor and a B-spline
// trajectory within velocity and acceleration limits is fitted to it; both keep the safety clearance
// where the path had it. Prints a summary of every stage.
//
//   mav_plan [--world paper-boxes|forest|office|storeys] [--seed N]
//   mav_plan --map file.bt --start x y z --goal x y z
//   options: --time s  --instances N  --safety m  --objective clearance|length  --clearance-weight w
//            --radius m  --checker fcl|distance-field  --svg file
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

#include <boost/program_options.hpp>
#include <octomap/OcTree.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>

namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace po = boost::program_options;

namespace
{
struct Options
{
    std::string world = "paper-boxes";
    std::uint64_t seed = 0;
    std::string map;
    std::optional<Eigen::Vector3d> start, goal;
    // One planning cycle of the flight (within the depth camera's 6 Hz period, as in the paper). Given
    // 1 s, both instances converge onto the same obstacle-hugging path (clearance ~0.03 m on paper-boxes
    // seed 0), the 0.1 m safety clearance rejects both and the demo ends with the safest as an
    // approximate solution (5 of 5 runs). After 0.1 s the candidates usually still differ and one of them
    // is safe (18 of 19 runs, session 5).
    double time = 0.1;
    unsigned instances = 0;
    double safety = 0.1;
    std::string objective = "clearance";
    double clearanceWeight = 10.0;
    double radius = 0.3;
    std::string checker = "distance-field";
    std::string svg = "mav_plan.svg";
};

std::optional<Eigen::Vector3d> vectorOption(const po::variables_map& vm, const char* name)
{
    if (!vm.count(name))
        return std::nullopt;
    const auto& v = vm[name].as<std::vector<double>>();
    if (v.size() != 3)
        throw po::error(std::string("option '--") + name + "' needs three numbers x y z, got " +
                        std::to_string(v.size()));
    return Eigen::Vector3d(v[0], v[1], v[2]);
}

Options parse(int argc, char** argv)
{
    Options o;
    po::options_description desc("mav_plan options");
    // clang-format off
    desc.add_options()("help,h", "this help")
        ("world", po::value(&o.world), "generated world: paper-boxes (default), forest, office or storeys")
        ("seed", po::value(&o.seed), "world seed (default 0)")
        ("map", po::value(&o.map), "OctoMap file (.bt/.ot) instead of a generated world")
        ("start", po::value<std::vector<double>>()->multitoken(), "start x y z (m)")
        ("goal", po::value<std::vector<double>>()->multitoken(), "goal x y z (m)")
        ("time", po::value(&o.time), "planning time (s, default 0.1: one planning cycle)")
        ("instances", po::value(&o.instances), "RRT* instances (default: hardware threads)")
        ("safety", po::value(&o.safety),
         "safety clearance of the selected path, kept by the smoother and the trajectory (m, default 0.1)")
        ("objective", po::value(&o.objective),
         "what the instances optimise: clearance (default: length + a penalty near obstacles) or length")
        ("clearance-weight", po::value(&o.clearanceWeight),
         "extra cost per metre flown in contact with the clearance objective (default 10)")
        ("radius", po::value(&o.radius), "vehicle radius (m, default 0.3)")
        ("checker", po::value(&o.checker), "collision checking: distance-field (default) or fcl")
        ("svg", po::value(&o.svg), "picture to write (default mav_plan.svg; empty for none)");
    // clang-format on
    po::variables_map vm;
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
    if (vm.count("help"))
    {
        std::cout << desc << '\n';
        std::exit(0);
    }
    o.start = vectorOption(vm, "start");
    o.goal = vectorOption(vm, "goal");
    if (!o.map.empty() && (!o.start || !o.goal))
        throw po::error("option '--map' needs '--start x y z' and '--goal x y z'");
    if (!(o.time > 0.0))
        throw po::error("option '--time' must be positive");
    if (!(o.radius > 0.0))
        throw po::error("option '--radius' must be positive");
    if (!(o.safety >= 0.0) || !std::isfinite(o.safety))
        throw po::error("option '--safety' must be finite and not negative");
    if (o.objective != "clearance" && o.objective != "length")
        throw po::error("option '--objective' must be clearance or length, got '" + o.objective + "'");
    if (o.objective == "clearance" && !(o.safety > 0.0))
        throw po::error("option '--objective clearance' needs '--safety' > 0");
    if (!(o.clearanceWeight >= 0.0) || !std::isfinite(o.clearanceWeight))
        throw po::error("option '--clearance-weight' must be finite and not negative");
    return o;
}

ompl_mav::World loadWorld(const Options& o)
{
    if (o.map.empty())
    {
        ompl_mav::World w = ompl_mav::makeWorld(o.world, o.seed, 0.1, o.radius);
        if (o.start)
            w.start = *o.start;
        if (o.goal)
            w.goal = *o.goal;
        return w;
    }
    ompl_mav::World w;
    w.name = o.map;
    w.tree = ompl_mav::loadOctoMap(o.map);
    double x0, y0, z0, x1, y1, z1;
    w.tree->getMetricMin(x0, y0, z0);
    w.tree->getMetricMax(x1, y1, z1);
    w.lower = Eigen::Vector3d(x0, y0, z0);
    w.upper = Eigen::Vector3d(x1, y1, z1);
    w.start = *o.start;
    w.goal = *o.goal;
    return w;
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
} // namespace

int main(int argc, char** argv)
{
    Options o;
    try
    {
        o = parse(argc, argv);
    }
    catch (const std::exception& e)
    {
        std::cerr << "mav_plan: " << e.what() << " (see --help)\n";
        return 2;
    }
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(1);
    try
    {
        auto t0 = std::chrono::steady_clock::now();
        const ompl_mav::World world = loadWorld(o);
        const auto si =
            ompl_mav::makeSpaceInformation(world, o.radius, 0.05, ompl_mav::parseCollisionBackend(o.checker));
        const double setupTime = seconds(t0);
        const auto& checker =
            static_cast<const ompl_mav::OctoMapValidityChecker&>(*si->getStateValidityChecker());
        for (const auto& [what, p] : {std::pair{"start", world.start}, std::pair{"goal", world.goal}})
        {
            const std::string why = refusal(what, p, world, checker, si);
            if (!why.empty())
            {
                std::cerr << "mav_plan: " << why << '\n';
                return 2;
            }
        }
        std::printf("world %s: bounds (%.1f, %.1f, %.1f)-(%.1f, %.1f, %.1f) m, %zu OcTree leaves at %.2f m, "
                    "checker %s (set-up %.3f s)\n",
                    world.name.c_str(), world.lower.x(), world.lower.y(), world.lower.z(), world.upper.x(),
                    world.upper.y(), world.upper.z(), world.tree->getNumLeafNodes(),
                    world.tree->getResolution(), o.checker.c_str(), setupTime);

        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        ob::ScopedState<ob::RealVectorStateSpace> start(si->getStateSpace()), goal(si->getStateSpace());
        for (int a = 0; a < 3; ++a)
        {
            start[a] = world.start[a];
            goal[a] = world.goal[a];
        }
        pdef->setStartAndGoalStates(start, goal);
        pdef->setOptimizationObjective(ompl_mav::makeObjective(o.objective, si, o.safety, o.clearanceWeight));
        auto planner = std::make_shared<ompl_mav::MultiRRTstar>(si, o.instances);
        planner->setSafetyClearance(o.safety);
        planner->setProblemDefinition(pdef);
        planner->setup();

        t0 = std::chrono::steady_clock::now();
        const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(o.time));
        const double planTime = seconds(t0);
        std::printf("plan: MultiRRTstar, %u instances, %s objective, %.3f s: %s\n",
                    planner->getInstanceCount(), o.objective.c_str(), planTime, status.asString().c_str());
        const auto& candidates = planner->candidates();
        for (std::size_t i = 0; i < candidates.size(); ++i)
        {
            const auto& c = candidates[i];
            std::printf("  candidate %zu (instance %u): cost %.3f, length %.3f m, %s, clearance %.3f m%s%s\n",
                        i, c.instance, c.cost, c.length, c.exact ? "reaches the goal" : "approximate",
                        c.clearance, c.safe ? ", safe" : ", too close",
                        static_cast<int>(i) == planner->selectedIndex() ? "  <- selected" : "");
            for (const auto& [from, to] : c.belowSafety)
                std::printf("    closer than %.3f m from %.2f m to %.2f m along the path\n", o.safety, from,
                            to);
        }
        if (planner->selectedIndex() < 0 || !pdef->hasSolution())
        {
            std::cerr << "mav_plan: no path found\n";
            return 1;
        }
        og::PathGeometric path(*candidates[planner->selectedIndex()].path);
        ompl_mav::SvgWriter svg(world);
        svg.setTitle("mav_plan: " + world.name + ", " + std::to_string(candidates.size()) + " candidates");
        if (world.boxes.empty() && world.cylinders.empty())
            svg.addVoxels(*world.tree);
        const char* blues[] = {"#4c72b0", "#1f3a93", "#2ca02c", "#17becf"};
        for (std::size_t i = 0; i < candidates.size(); ++i)
            if (static_cast<int>(i) != planner->selectedIndex() && candidates[i].path)
                svg.addPolyline(pointsOf(*candidates[i].path, checker), blues[i % 4], 1.0,
                                "candidate " + std::to_string(i), 0.7);
        svg.addPolyline(pointsOf(path, checker), "#ff7f0e", 2.0, "selected");
        std::printf("selected: %zu waypoints, length %.3f m (straight line %.3f m), min clearance %.3f m\n",
                    path.getStateCount(), path.length(), (world.goal - world.start).norm(),
                    minClearance(path, checker));

        t0 = std::chrono::steady_clock::now();
        ompl_mav::ILQRSmoother smoother(si);
        smoother.setSafetyClearance(o.safety);
        const bool changed = smoother.smooth(path, ob::timedPlannerTerminationCondition(1.0));
        const double smoothTime = seconds(t0);
        std::printf(
            "smooth: iLQR, %.3f s, %zu of %zu windows accepted, %u iterations; %zu states, length %.3f m, "
            "min clearance %.3f m%s\n",
            smoothTime, smoother.acceptedWindows(), smoother.windows().size(), smoother.totalIterations(),
            path.getStateCount(), path.length(), minClearance(path, checker), changed ? "" : " (unchanged)");

        t0 = std::chrono::steady_clock::now();
        ompl_mav::BSplineTrajectoryOptions trajectoryOptions;
        trajectoryOptions.safetyClearance = o.safety;
        const ompl_mav::BSplineTrajectory trajectory(path, trajectoryOptions);
        const double trajectoryTime = seconds(t0);
        const auto bounds = trajectory.derivativeBounds();
        std::printf(
            "trajectory: B-spline, %.3f s to fit, duration %.2f s, |v| <= %.2f m/s, |a| <= %.2f m/s^2, "
            "min clearance %.3f m (100 Hz samples; smoothed path %.3f m)\n",
            trajectoryTime, trajectory.duration(), bounds.velocity, bounds.acceleration,
            minClearance(trajectory, checker, si, 100.0), minClearance(path, checker));
        std::vector<Eigen::Vector3d> flown;
        for (const auto& sample : trajectory.sample(20.0))
            flown.push_back(sample.position);
        svg.addPolyline(pointsOf(path, checker), "#2ca02c", 2.0, "iLQR smoothed");
        svg.addPolyline(flown, "#d62728", 1.2, "B-spline trajectory", 1.0, true);
        svg.addPoint(world.start, "#000000", 4.0, "start");
        svg.addPoint(world.goal, "#d62728", 5.0, "goal");
        if (!o.svg.empty())
        {
            svg.write(o.svg);
            std::printf("picture: %s\n", o.svg.c_str());
        }
        std::printf("stage times: set-up %.3f s, plan %.3f s, smooth %.3f s, trajectory %.3f s\n", setupTime,
                    planTime, smoothTime, trajectoryTime);
        return status == ob::PlannerStatus::EXACT_SOLUTION ? 0 : 1;
    }
    catch (const std::exception& e)
    {
        std::cerr << "mav_plan: " << e.what() << '\n';
        return 1;
    }
}
