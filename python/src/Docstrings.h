#pragma once
// The docstrings of the Python module ompl_mav (what help() shows). Units: metres, seconds.

namespace ompl_mav::python::doc
{
constexpr const char* module = R"(Motion planning for multirotor aerial vehicles (the ompl_mav C++ library).

    world = ompl_mav.World.generate("paper-boxes", seed=0)
    result = ompl_mav.plan(world, planner="MultiRRTstar", time=0.5)
    smoothed = ompl_mav.smooth(world, result.path)
    trajectory = ompl_mav.Trajectory(smoothed.path, v_max=2.0, a_max=3.0, world=world)
    t, p, v, a = trajectory.sample(20.0)

Points are float64 NumPy arrays: one point (3,), a path (N, 3). Planning, smoothing, fitting and flying
release the GIL (Python threads run them in parallel); Ctrl-C stops plan(), smooth() and fly().
Bad arguments raise ValueError, a missing map FileNotFoundError, an unreadable map OSError, other
failures RuntimeError, each with the library's message.)";

constexpr const char* world =
    R"(A planning world: bounds, default start and goal, and the OcTree the planners see.

Make one with World.generate() or World.load(). The collision checker of each (radius, checker) pair
is built on first use and shared by later calls.)";

constexpr const char* generate = R"(generate(name, seed=0, resolution=0.1, radius=0.3) -> World

A benchmark world generated deterministically from `seed`: "paper-boxes", "forest", "office" or
"storeys". `resolution` is the voxel edge (m); no obstacle is generated within `radius` (m) of the
start and goal. ValueError for an unknown name or a bad value.)";

constexpr const char* load = R"(load(path) -> World

An OctoMap file (.bt or .ot); the bounds are the tree's extent, start and goal are NaN until set
(world.start = ..., or pass them to plan()). FileNotFoundError when it does not exist, OSError when it
is not a readable OctoMap.)";

constexpr const char* occupied = R"(occupied_voxels() -> ndarray (N, 3)

Centres (m) of the occupied voxels at the tree's finest resolution (each a cube of edge `resolution`).)";

constexpr const char* planResult = R"(What plan() returns: status, the path as an (N, 3) array, its cost,
length (m), least clearance (m, sampled every 5 cm), the solve time (s) and, for MultiRRTstar and
ParallelPlan, every instance's candidate path.)";

constexpr const char* plan = R"(plan(world, start=None, goal=None, *, planner="MultiRRTstar", time=1.0,
     checker="fcl", radius=0.3, objective="clearance", safety=0.1, clearance_weight=10.0,
     instances=None, iterations=None, seed=None, **params) -> PlanResult

Plans from `start` to `goal` (the world's own when None) for a sphere of `radius` (m).
- planner: any name of planners() ("MultiRRTstar", "AdaptiveRRTstar", "RRTstar", "BITstar", ...; case
  does not matter); **params sets its declared OMPL parameters (e.g. range=2.0, n=4).
- time: planning time (s); iterations: stop after that many termination checks instead (one per
  iteration for a single-threaded planner, so with `seed` the result is reproducible).
- checker: "fcl" or "distance-field".
- objective: "clearance" (length plus a penalty within `safety` m of obstacles, weight
  `clearance_weight`) or "length"; `safety` is also MultiRRTstar's safety clearance.
- instances: MultiRRTstar/ParallelPlan instance count (default one per hardware thread).
- seed: reseeds OMPL's global random generator first (> 0).
A start or goal outside the bounds or in collision raises ValueError; no path found is not an error
(result.solved is False). Ctrl-C stops the solve and raises KeyboardInterrupt.)";

constexpr const char* smoothResult = R"(What smooth() returns: the smoothed path (N, 3) and, per iLQR window
(one per interior waypoint left after the shortcut), its last trajectory: states (N + 1, 12) =
position (m), velocity (m/s), orientation as an axis-angle vector (rad) and body rates (rad/s);
controls (N, 4) = rotor forces (N); whether it was accepted and why not.)";

constexpr const char* smooth =
    R"(smooth(world, path, *, safety=0.1, time=1.0, checker="fcl", radius=0.3) -> SmoothResult

iLQR smoothing (ILQRSmoother) of `path` (N, 3) for the quadrotor: the result is dynamically feasible
and keeps `safety` (m) of clearance where the input had it. At most `time` s.)";

constexpr const char* trajectory = R"(A B-spline trajectory fitted to a path within velocity, acceleration
and (optionally) jerk limits. The limits hold everywhere: `bounds` are proved from the derivative
control points, not sampled.)";

constexpr const char* trajectoryInit =
    R"(Trajectory(path, v_max=2.0, a_max=3.0, j_max=None, *, degree=3, world=None,
           safety=0.0, checker="fcl", radius=0.3)

Fits the trajectory to `path` (N, 3): |v| <= v_max (m/s), |a| <= a_max (m/s^2), and |jerk| <= j_max
(m/s^3) when given. With `world` the curve is checked against its obstacles (for a sphere of
`radius`) and keeps `safety` (m) where the path had it. RuntimeError when no fit is found.)";

constexpr const char* sample = R"(sample(rate) -> (t, p, v, a)

Samples at t = 0, 1/rate, ... and at the end (rate in Hz): t (N,), positions, velocities and
accelerations (N, 3).)";

constexpr const char* fly =
    R"(fly(world, start=None, goal=None, *, v_max=1.5, a_max=2.0, horizon=6.0, plan_time=0.03,
    smooth_time=0.03, instances=2, max_time=120.0, map_resolution=0.2, clock="thread_cpu",
    radius=0.3, seed=None, faults={}, verbose=False) -> (summary, samples)

The closed-loop flight (FlightSimulation, as mav_fly): a depth camera builds an OctoMap that the
receding-horizon Replanner plans in. `faults` may set dropout_length and dropout_period (s, together),
odometry_noise (m) and odometry_velocity_noise (m/s). `seed` defaults to the world's. OMPL's messages
are silenced during the flight unless `verbose`. With clock="thread_cpu" the planning budgets and
latency are each thread's CPU time, so the flight does not depend on other load. Returns the JSON
summary as a dict (reached, collisions, min_clearance, flight_time, ...) and the recorded samples as a
dict of arrays: t, position, velocity, yaw, desired, clearance, desired_clearance, map_clearance
and state (list of str).)";

constexpr const char* benchmark = R"(benchmark(problem_file, progress=False) -> list[str]

Runs a problem file (as mav_benchmark) through ompl::tools::Benchmark; returns the paths of the OMPL
benchmark logs written, one per world. ValueError for a problem-file error (FILE:LINE: key ...).)";
} // namespace ompl_mav::python::doc
