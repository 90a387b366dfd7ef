// The Python module ompl_mav (pybind11): worlds, plan, smooth, Trajectory, fly and benchmark over the
// library's pipeline. Arguments are checked and converted here with the GIL held; the work itself
// (Pipeline.h) runs with the GIL released, on the main thread's behalf in a worker thread so that Ctrl-C
// can stop it. Units: metres, seconds.
#include "Pipeline.h"

#include <ompl_mav/benchmark/BenchmarkConfig.h>
#include <ompl_mav/replanning/LatencyClock.h>
#include <ompl_mav/replanning/Replanner.h>

#include <ompl/util/Console.h>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <thread>

namespace py = pybind11;
using namespace pybind11::literals;

namespace ompl_mav::python
{
namespace
{
[[noreturn]] void fail(const std::string& message)
{
    throw std::invalid_argument(message);
}

/** A float64 copy of `value` (any array-like of integers or floats), or ValueError naming `name`. */
py::array_t<double> numeric(py::handle value, const char* name)
{
    py::array array = py::array::ensure(value);
    if (!array)
        fail(std::string(name) + ": expected a numeric array, got " +
             std::string(py::str(py::type::of(value))));
    const char kind = array.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u')
        fail(std::string(name) + ": expected a numeric array (integers or floats), got dtype " +
             std::string(py::str(array.dtype())));
    return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
}

std::string shapeOf(const py::array& a)
{
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i)
        s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

void requireFinite(const double* data, py::ssize_t n, const char* name)
{
    for (py::ssize_t i = 0; i < n; ++i)
        if (!std::isfinite(data[i]))
            fail(std::string(name) + ": every coordinate must be finite (element " + std::to_string(i) +
                 " is " + std::to_string(data[i]) + ")");
}

/** A point (3,), finite. */
Eigen::Vector3d point(py::handle value, const char* name)
{
    const auto a = numeric(value, name);
    if (a.ndim() != 1 || a.shape(0) != 3)
        fail(std::string(name) + ": expected shape (3,), got " + shapeOf(a));
    requireFinite(a.data(), 3, name);
    return {a.data()[0], a.data()[1], a.data()[2]};
}

/** A polyline (N, 3), N >= 2, finite. */
std::vector<Eigen::Vector3d> polyline(py::handle value, const char* name)
{
    const auto a = numeric(value, name);
    if (a.ndim() != 2 || a.shape(1) != 3 || a.shape(0) < 2)
        fail(std::string(name) + ": expected shape (N, 3) with N >= 2, got " + shapeOf(a));
    requireFinite(a.data(), a.size(), name);
    std::vector<Eigen::Vector3d> points;
    for (py::ssize_t i = 0; i < a.shape(0); ++i)
        points.emplace_back(a.at(i, 0), a.at(i, 1), a.at(i, 2));
    return points;
}

double positive(double value, const char* name)
{
    if (!(value > 0.0) || !std::isfinite(value))
        fail(std::string(name) + " must be finite and > 0, got " + std::to_string(value));
    return value;
}

double nonNegative(double value, const char* name)
{
    if (!(value >= 0.0) || !std::isfinite(value))
        fail(std::string(name) + " must be finite and >= 0, got " + std::to_string(value));
    return value;
}

Vehicle vehicle(double radius, const std::string& checker)
{
    return {positive(radius, "radius"), parseCollisionBackend(checker)};
}

bool onMainThread()
{
    const py::module_ threading = py::module_::import("threading");
    return threading.attr("main_thread")().is(threading.attr("current_thread")());
}

/**
 * Runs `work(cancel)` with the GIL released. On the main thread it runs in a worker thread while this one
 * checks for signals every 50 ms (Python runs its handlers only on the main thread): a KeyboardInterrupt
 * (or any handler's exception) sets `cancel`, waits for the work to stop and is raised. Work exceptions
 * propagate (translated by pybind11 and the module's translator).
 */
template <class Work>
auto interruptible(Work work) -> decltype(work(std::declval<const std::atomic<bool>&>()))
{
    using Result = decltype(work(std::declval<const std::atomic<bool>&>()));
    std::atomic<bool> cancel{false};
    if (!onMainThread())
    {
        py::gil_scoped_release release;
        return work(cancel);
    }
    std::packaged_task<Result()> task([&] { return work(cancel); });
    std::future<Result> done = task.get_future();
    bool interrupted = false;
    {
        py::gil_scoped_release release;
        std::thread worker(std::move(task));
        while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready)
        {
            py::gil_scoped_acquire acquire;
            if (PyErr_CheckSignals() != 0)
            {
                interrupted = true;
                cancel = true;
                break;
            }
        }
        worker.join();
    }
    if (interrupted)
        throw py::error_already_set();
    return done.get();
}

std::vector<PlannerParameter> plannerParameters(const py::kwargs& params)
{
    std::vector<PlannerParameter> out;
    for (const auto& [key, value] : params)
    {
        PlannerParameter p;
        p.key = py::str(key);
        if (py::isinstance<py::bool_>(value))
            p.value = value.cast<bool>() ? "1" : "0";
        else
            p.value = py::str(value);
        out.push_back(std::move(p));
    }
    return out;
}

PlanResult planBinding(const std::shared_ptr<WorldHandle>& world, const py::object& start,
                       const py::object& goal, const std::string& planner, double time,
                       const std::string& checker, double radius, const std::string& objective, double safety,
                       double clearanceWeight, const std::optional<unsigned>& instances,
                       const std::optional<std::uint64_t>& iterations,
                       const std::optional<std::uint32_t>& seed, const py::kwargs& params)
{
    PlanRequest request;
    request.start = start.is_none() ? world->world().start : point(start, "start");
    request.goal = goal.is_none() ? world->world().goal : point(goal, "goal");
    if (!request.start.allFinite() || !request.goal.allFinite())
        fail("plan: the world has no start or goal; pass start= and goal=");
    request.planner = planner;
    request.time = positive(time, "time");
    request.iterations = iterations;
    request.vehicle = vehicle(radius, checker);
    request.objective = objective;
    request.safety = nonNegative(safety, "safety");
    request.clearanceWeight = nonNegative(clearanceWeight, "clearance_weight");
    request.instances = instances;
    if (seed && *seed == 0)
        fail("seed must be > 0 (OMPL does not accept 0), got 0");
    request.seed = seed;
    request.parameters = plannerParameters(params);
    return interruptible([&](const std::atomic<bool>& cancel) { return plan(*world, request, cancel); });
}

SmoothResult smoothBinding(const std::shared_ptr<WorldHandle>& world, const py::object& path, double safety,
                           double time, const std::string& checker, double radius)
{
    const std::vector<Eigen::Vector3d> points = polyline(path, "path");
    const Vehicle v = vehicle(radius, checker);
    nonNegative(safety, "safety");
    positive(time, "time");
    return interruptible([&](const std::atomic<bool>& cancel)
                         { return smooth(*world, points, v, safety, time, cancel); });
}

/** A fitted BSplineTrajectory (immutable). */
struct TrajectoryHandle
{
    std::shared_ptr<const BSplineTrajectory> trajectory;
};

TrajectoryHandle makeTrajectory(const py::object& path, double vMax, double aMax,
                                const std::optional<double>& jMax, unsigned degree,
                                const std::shared_ptr<WorldHandle>& world, double safety,
                                const std::string& checker, double radius)
{
    const std::vector<Eigen::Vector3d> points = polyline(path, "path");
    BSplineTrajectoryOptions options;
    options.vMax = positive(vMax, "v_max");
    options.aMax = positive(aMax, "a_max");
    options.limitJerk = jMax.has_value();
    if (jMax)
        options.jMax = positive(*jMax, "j_max");
    options.degree = degree;
    options.safetyClearance = nonNegative(safety, "safety");
    options.checkCollision = world != nullptr;
    const Vehicle v = vehicle(radius, checker);
    py::gil_scoped_release release;
    const ompl::base::SpaceInformationPtr si = world ? world->space(v.radius, v.backend) : nullptr;
    return {std::make_shared<const BSplineTrajectory>(points, si, options)};
}

py::tuple sampleTrajectory(const TrajectoryHandle& handle, double rate)
{
    const auto samples = handle.trajectory->sample(positive(rate, "rate"));
    const auto n = static_cast<py::ssize_t>(samples.size());
    py::array_t<double> t(n);
    py::array_t<double> p({n, py::ssize_t{3}}), v({n, py::ssize_t{3}}), a({n, py::ssize_t{3}});
    auto tw = t.mutable_unchecked<1>();
    auto pw = p.mutable_unchecked<2>(), vw = v.mutable_unchecked<2>(), aw = a.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < n; ++i)
    {
        const auto& s = samples[static_cast<std::size_t>(i)];
        tw(i) = s.t;
        for (py::ssize_t k = 0; k < 3; ++k)
        {
            pw(i, k) = s.position[k];
            vw(i, k) = s.velocity[k];
            aw(i, k) = s.acceleration[k];
        }
    }
    return py::make_tuple(t, p, v, a);
}

void applyFaults(const py::dict& faults, FlightFaults& f)
{
    for (const auto& [key, value] : faults)
    {
        const std::string k = py::str(key);
        const double x = nonNegative(value.cast<double>(), ("faults['" + k + "']").c_str());
        if (k == "dropout_length")
            f.dropoutLength = x;
        else if (k == "dropout_period")
            f.dropoutPeriod = x;
        else if (k == "odometry_noise")
            f.odometryPositionNoise = x;
        else if (k == "odometry_velocity_noise")
            f.odometryVelocityNoise = x;
        else
            fail("faults: unknown key '" + k +
                 "' (known: dropout_length, dropout_period, odometry_noise, odometry_velocity_noise)");
    }
    if ((f.dropoutLength > 0.0) != (f.dropoutPeriod > 0.0))
        fail("faults: 'dropout_length' and 'dropout_period' must be given together");
}

/** The flight's samples as arrays, keyed by name. */
py::dict flightSamples(const FlightResult& r)
{
    const auto n = static_cast<py::ssize_t>(r.samples.size());
    py::array_t<double> t(n), clearance(n), desiredClearance(n), mapClearance(n), yaw(n);
    py::array_t<double> position({n, py::ssize_t{3}}), velocity({n, py::ssize_t{3}}),
        desired({n, py::ssize_t{3}});
    py::list state;
    for (py::ssize_t i = 0; i < n; ++i)
    {
        const FlightSample& s = r.samples[static_cast<std::size_t>(i)];
        t.mutable_at(i) = s.time;
        clearance.mutable_at(i) = s.clearance;
        desiredClearance.mutable_at(i) = s.desiredClearance;
        mapClearance.mutable_at(i) = s.mapClearance;
        yaw.mutable_at(i) = s.yaw;
        for (py::ssize_t k = 0; k < 3; ++k)
        {
            position.mutable_at(i, k) = s.position[k];
            velocity.mutable_at(i, k) = s.velocity[k];
            desired.mutable_at(i, k) = s.desired[k];
        }
        state.append(toString(s.state));
    }
    return py::dict("t"_a = t, "position"_a = position, "velocity"_a = velocity, "yaw"_a = yaw,
                    "desired"_a = desired, "clearance"_a = clearance,
                    "desired_clearance"_a = desiredClearance, "map_clearance"_a = mapClearance,
                    "state"_a = state);
}

py::tuple flyBinding(const std::shared_ptr<WorldHandle>& world, const py::object& start,
                     const py::object& goal, double vMax, double aMax, double horizon, double planTime,
                     double smoothTime, unsigned instances, double maxTime, double mapResolution,
                     const std::string& clock, double radius, const std::optional<std::uint64_t>& seed,
                     const py::dict& faults, bool verbose)
{
    FlightSettings s = demoFlightSettings();
    s.start = start.is_none() ? world->world().start : point(start, "start");
    s.goal = goal.is_none() ? world->world().goal : point(goal, "goal");
    if (!s.start.allFinite() || !s.goal.allFinite())
        fail("fly: the world has no start or goal; pass start= and goal=");
    s.replanner.trajectory.vMax = positive(vMax, "v_max");
    s.replanner.trajectory.aMax = positive(aMax, "a_max");
    s.replanner.target.horizon = positive(horizon, "horizon");
    s.replanner.gen.planningTime = positive(planTime, "plan_time");
    s.replanner.gen.smoothingTime = nonNegative(smoothTime, "smooth_time");
    s.replanner.gen.instances = instances;
    s.maxFlightTime = positive(maxTime, "max_time");
    s.mapper.resolution = positive(mapResolution, "map_resolution");
    s.replanner.clock = latencyClockFromString(clock);
    s.robotRadius = positive(radius, "radius");
    applyFaults(faults, s.faults);
    const std::uint64_t flightSeed = seed.value_or(world->seed());
    s.seed = static_cast<std::uint32_t>(flightSeed);
    // As mav_fly: the planners' per-cycle warnings only with verbose (OMPL's log level is global).
    struct RestoreLogLevel
    {
        ompl::msg::LogLevel level = ompl::msg::getLogLevel();
        ~RestoreLogLevel() { ompl::msg::setLogLevel(level); }
    } restore;
    ompl::msg::setLogLevel(verbose ? ompl::msg::LOG_INFO : ompl::msg::LOG_NONE);
    const FlightRun run =
        interruptible([&](const std::atomic<bool>& cancel) { return fly(*world, s, flightSeed, cancel); });
    const py::object summary = py::module_::import("json").attr("loads")(run.summaryJson);
    return py::make_tuple(summary, flightSamples(run.result));
}

std::vector<std::string> benchmarkBinding(const std::string& problemFile, bool progress)
{
    if (!std::filesystem::exists(problemFile))
        throw MissingFile("benchmark: no such problem file: '" + problemFile + "'");
    py::gil_scoped_release release;
    return benchmark(problemFile, progress);
}

void translateExceptions()
{
    py::register_exception_translator(
        [](std::exception_ptr p)
        {
            try
            {
                if (p)
                    std::rethrow_exception(p);
            }
            catch (const MissingFile& e)
            {
                PyErr_SetString(PyExc_FileNotFoundError, e.what());
            }
            catch (const UnreadableMap& e)
            {
                PyErr_SetString(PyExc_OSError, e.what());
            }
            catch (const ConfigError& e)
            {
                PyErr_SetString(PyExc_ValueError, e.what());
            }
        });
}

/** The world's boxes as an (N, 2, 3) array of (min, max) corners (m). */
py::array_t<double> boxesOf(const WorldHandle& w)
{
    const auto& boxes = w.world().boxes;
    py::array_t<double> out({static_cast<py::ssize_t>(boxes.size()), py::ssize_t{2}, py::ssize_t{3}});
    for (std::size_t i = 0; i < boxes.size(); ++i)
        for (py::ssize_t k = 0; k < 3; ++k)
        {
            out.mutable_at(static_cast<py::ssize_t>(i), 0, k) = boxes[i].min[k];
            out.mutable_at(static_cast<py::ssize_t>(i), 1, k) = boxes[i].max[k];
        }
    return out;
}

/** The world's cylinders as an (N, 5) array: centre x, y, radius, z min, z max (m). */
py::array_t<double> cylindersOf(const WorldHandle& w)
{
    const auto& cylinders = w.world().cylinders;
    py::array_t<double> out({static_cast<py::ssize_t>(cylinders.size()), py::ssize_t{5}});
    for (std::size_t i = 0; i < cylinders.size(); ++i)
    {
        const Cylinder& c = cylinders[i];
        const double row[5] = {c.centre.x(), c.centre.y(), c.radius, c.zMin, c.zMax};
        for (py::ssize_t k = 0; k < 5; ++k)
            out.mutable_at(static_cast<py::ssize_t>(i), k) = row[k];
    }
    return out;
}

py::tuple boundsOf(const WorldHandle& w)
{
    return py::make_tuple(Eigen::Vector3d(w.world().lower), Eigen::Vector3d(w.world().upper));
}

void bindWorld(py::module_& m);
void bindPlanning(py::module_& m);
void bindTrajectory(py::module_& m);
void bindFlight(py::module_& m);
} // namespace
} // namespace ompl_mav::python

#include "Docstrings.h"

namespace ompl_mav::python
{
namespace
{
void bindWorld(py::module_& m)
{
    py::class_<WorldHandle, std::shared_ptr<WorldHandle>>(m, "World", doc::world)
        .def_static("generate", &WorldHandle::generate, "name"_a, "seed"_a = 0, "resolution"_a = 0.1,
                    "radius"_a = 0.3, doc::generate)
        .def_static("load", &WorldHandle::load, "path"_a, doc::load)
        .def_property_readonly("name", [](const WorldHandle& w) { return w.world().name; })
        .def_property_readonly("seed", &WorldHandle::seed)
        .def_property_readonly("resolution", &WorldHandle::resolution, "Voxel edge (m) of the OcTree.")
        .def_property_readonly("bounds", &boundsOf,
                               "(lower, upper) corners of the state space (m), arrays (3,).")
        .def_property(
            "start", [](const WorldHandle& w) { return Eigen::Vector3d(w.world().start); },
            [](WorldHandle& w, const py::object& p) { w.setStart(point(p, "start")); },
            "Default start (m), array (3,); NaN for a loaded map until set.")
        .def_property(
            "goal", [](const WorldHandle& w) { return Eigen::Vector3d(w.world().goal); },
            [](WorldHandle& w, const py::object& p) { w.setGoal(point(p, "goal")); },
            "Default goal (m), array (3,); NaN for a loaded map until set.")
        .def_property_readonly("boxes", &boxesOf,
                               "The true box obstacles, (N, 2, 3): min and max corners (m); empty for a map.")
        .def_property_readonly(
            "cylinders", &cylindersOf,
            "The true pillars, (N, 5): centre x, y, radius, z min, z max (m); empty for a map.")
        .def("occupied_voxels", &WorldHandle::occupiedVoxels, doc::occupied)
        .def("__repr__", [](const WorldHandle& w)
             { return "<ompl_mav.World '" + w.world().name + "' seed " + std::to_string(w.seed()) + ">"; });
}

void bindPlanning(py::module_& m)
{
    py::class_<PlanCandidate>(m, "Candidate", "One MultiRRTstar (ParallelPlan) instance's path.")
        .def_readonly("instance", &PlanCandidate::instance)
        .def_readonly("path", &PlanCandidate::path, "(N, 3) waypoints (m).")
        .def_readonly("cost", &PlanCandidate::cost, "eq. (3): path cost + distance to the goal.")
        .def_readonly("length", &PlanCandidate::length, "m")
        .def_readonly("clearance", &PlanCandidate::clearance, "least clearance (m)")
        .def_readonly("exact", &PlanCandidate::exact, "reaches the goal")
        .def_readonly("safe", &PlanCandidate::safe, "keeps the safety clearance")
        .def_readonly("selected", &PlanCandidate::selected);
    py::class_<PlanResult>(m, "PlanResult", doc::planResult)
        .def_readonly("planner", &PlanResult::planner)
        .def_readonly("status", &PlanResult::status, "OMPL's PlannerStatus as text")
        .def_readonly("solved", &PlanResult::solved)
        .def_readonly("exact", &PlanResult::exact)
        .def_readonly("path", &PlanResult::path, "(N, 3) waypoints (m); (0, 3) when not solved.")
        .def_readonly("cost", &PlanResult::cost)
        .def_readonly("length", &PlanResult::length, "m")
        .def_readonly("clearance", &PlanResult::clearance, "least clearance (m) every 5 cm")
        .def_readonly("time", &PlanResult::time, "s of solve()")
        .def_readonly("candidates", &PlanResult::candidates)
        .def("__repr__",
             [](const PlanResult& r)
             {
                 return "<ompl_mav.PlanResult " + r.planner + ": " + r.status + ", " +
                        std::to_string(r.path.rows()) + " waypoints>";
             });
    m.def("plan", &planBinding, "world"_a, "start"_a = py::none(), "goal"_a = py::none(), py::kw_only(),
          "planner"_a = "MultiRRTstar", "time"_a = 1.0, "checker"_a = "fcl", "radius"_a = 0.3,
          "objective"_a = "clearance", "safety"_a = 0.1, "clearance_weight"_a = 10.0,
          "instances"_a = py::none(), "iterations"_a = py::none(), "seed"_a = py::none(), doc::plan);
    m.def(
        "planners", [] { return PlannerRegistry::defaults().names(); },
        "The planner names plan() and problem files accept (case does not matter in plan()).");

    py::class_<SmoothResult>(m, "SmoothResult", doc::smoothResult)
        .def_readonly("path", &SmoothResult::path, "(N, 3) smoothed path (m).")
        .def_readonly("states", &SmoothResult::states, "Per window, (N + 1, 12) quadrotor states.")
        .def_readonly("controls", &SmoothResult::controls, "Per window, (N, 4) rotor forces (N).")
        .def_readonly("accepted", &SmoothResult::accepted)
        .def_readonly("rejections", &SmoothResult::rejections)
        .def_readonly("iterations", &SmoothResult::iterations)
        .def_readonly("changed", &SmoothResult::changed);
    m.def("smooth", &smoothBinding, "world"_a, "path"_a, py::kw_only(), "safety"_a = 0.1, "time"_a = 1.0,
          "checker"_a = "fcl", "radius"_a = 0.3, doc::smooth);
}

void bindTrajectory(py::module_& m)
{
    py::class_<TrajectoryHandle>(m, "Trajectory", doc::trajectory)
        .def(py::init(&makeTrajectory), "path"_a, "v_max"_a = 2.0, "a_max"_a = 3.0, "j_max"_a = py::none(),
             py::kw_only(), "degree"_a = 3, "world"_a = nullptr, "safety"_a = 0.0, "checker"_a = "fcl",
             "radius"_a = 0.3, doc::trajectoryInit)
        .def_property_readonly(
            "duration", [](const TrajectoryHandle& h) { return h.trajectory->duration(); },
            "s from the first waypoint to rest at the last")
        .def_property_readonly(
            "bounds",
            [](const TrajectoryHandle& h)
            {
                const auto& b = h.trajectory->derivativeBounds();
                return py::dict("velocity"_a = b.velocity, "acceleration"_a = b.acceleration,
                                "jerk"_a = b.jerk);
            },
            "Proved bounds of |v| (m/s), |a| (m/s^2), |jerk| (m/s^3) over the whole trajectory.")
        .def_property_readonly("degree", [](const TrajectoryHandle& h) { return h.trajectory->degree(); })
        .def_property_readonly("knot_interval",
                               [](const TrajectoryHandle& h) { return h.trajectory->knotInterval(); })
        .def_property_readonly("control_points", [](const TrajectoryHandle& h)
                               { return toPoints(h.trajectory->controlPoints()); })
        .def(
            "position",
            [](const TrajectoryHandle& h, double t) { return Eigen::Vector3d(h.trajectory->position(t)); },
            "t"_a)
        .def(
            "velocity",
            [](const TrajectoryHandle& h, double t) { return Eigen::Vector3d(h.trajectory->velocity(t)); },
            "t"_a)
        .def(
            "acceleration",
            [](const TrajectoryHandle& h, double t)
            { return Eigen::Vector3d(h.trajectory->acceleration(t)); },
            "t"_a)
        .def("sample", &sampleTrajectory, "rate"_a, doc::sample);
}

void bindFlight(py::module_& m)
{
    m.def("fly", &flyBinding, "world"_a, "start"_a = py::none(), "goal"_a = py::none(), py::kw_only(),
          "v_max"_a = 1.5, "a_max"_a = 2.0, "horizon"_a = 6.0, "plan_time"_a = 0.03, "smooth_time"_a = 0.03,
          "instances"_a = 2, "max_time"_a = 120.0, "map_resolution"_a = 0.2, "clock"_a = "thread_cpu",
          "radius"_a = 0.3, "seed"_a = py::none(), "faults"_a = py::dict(), "verbose"_a = false, doc::fly);
    m.def("benchmark", &benchmarkBinding, "problem_file"_a, "progress"_a = false, doc::benchmark);
}
} // namespace
} // namespace ompl_mav::python

PYBIND11_MODULE(ompl_mav, m)
{
    using namespace ompl_mav::python;
    m.doc() = doc::module;
    m.attr("__version__") = OMPL_MAV_VERSION;
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    translateExceptions();
    bindWorld(m);
    bindPlanning(m);
    bindTrajectory(m);
    bindFlight(m);
}
