#pragma once
// The C++ side of the Python module ompl_mav: plain C++ types and functions that call the library
// (no Python objects), so the module can run them with the GIL released. Module.cpp binds them.
// Units: metres, seconds.

#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/World.h>
#include <ompl_mav/planners/PlannerRegistry.h>
#include <ompl_mav/replanning/FlightSimulation.h>
#include <ompl_mav/trajectory/BSplineTrajectory.h>

#include <ompl/base/PlannerTerminationCondition.h>

#include <Eigen/Core>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ompl_mav::python
{

/** N x 3 points (m), one per row: what the module returns as an (N, 3) float64 array. */
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

/** A map file that does not exist (FileNotFoundError in Python). */
struct MissingFile : std::runtime_error
{
    using std::runtime_error::runtime_error;
};
/** A map file that exists but cannot be read as an OctoMap (OSError in Python). */
struct UnreadableMap : std::runtime_error
{
    using std::runtime_error::runtime_error;
};

/**
 * A World with the SpaceInformation of each (vehicle radius, collision backend) it has been planned in,
 * built once and shared by later calls (the validity checkers are thread-safe). `seed` and `resolution`
 * (m) are those it was generated with (0 and the map's resolution for a loaded map).
 */
class WorldHandle
{
public:
    WorldHandle(World world, std::uint64_t seed, double resolution);

    /** makeWorld(name, seed, resolution, robotRadius). */
    static std::shared_ptr<WorldHandle> generate(const std::string& name, std::uint64_t seed,
                                                 double resolution, double robotRadius);
    /** The OctoMap file `path` (.bt or .ot); its bounds are the tree's metric extent; start and goal are
     *  NaN until set. Throws MissingFile or UnreadableMap naming the path. */
    static std::shared_ptr<WorldHandle> load(const std::string& path);

    const World& world() const { return world_; }
    std::uint64_t seed() const { return seed_; }
    double resolution() const { return resolution_; }
    void setStart(const Eigen::Vector3d& p) { world_.start = p; }
    void setGoal(const Eigen::Vector3d& p) { world_.goal = p; }

    /** The planning space for a sphere of `radius` (m) with `backend` (built on first use; thread-safe). */
    ompl::base::SpaceInformationPtr space(double radius, CollisionBackend backend) const;
    /** Centres of the occupied voxels at the tree's finest resolution (m). */
    Points occupiedVoxels() const;

private:
    World world_;
    std::uint64_t seed_;
    double resolution_;
    mutable std::mutex mutex_;
    mutable std::map<std::pair<double, CollisionBackend>, ompl::base::SpaceInformationPtr> spaces_;
};

/** The vehicle and checker a call plans or checks with. */
struct Vehicle
{
    double radius{0.3};
    CollisionBackend backend{CollisionBackend::Fcl};
};

/** What plan() is asked. */
struct PlanRequest
{
    Eigen::Vector3d start;
    Eigen::Vector3d goal;
    std::string planner{"multirrtstar"};
    double time{1.0};                        ///< s of planning (wall clock)
    std::optional<std::uint64_t> iterations; ///< stop after this many termination checks instead
    Vehicle vehicle;
    std::string objective{"clearance"}; ///< "clearance" or "length" (makeObjective)
    double safety{0.1};                 ///< m, ParallelPlan's safety_clearance and the objective's
    double clearanceWeight{10.0};
    std::optional<unsigned> instances;        ///< ParallelPlan instances (default: the planner's)
    std::optional<std::uint32_t> seed;        ///< ompl::RNG::setSeed before the planner is made
    std::vector<PlannerParameter> parameters; ///< the planner's declared parameters
};

/** One of MultiRRTstar's (ParallelPlan's) candidate paths. */
struct PlanCandidate
{
    unsigned instance{0};
    Points path;
    double cost{0.0};
    double length{0.0};
    double clearance{0.0};
    bool exact{false};
    bool safe{false};
    bool selected{false};
};

/** What plan() returns. */
struct PlanResult
{
    std::string planner;
    std::string status;    ///< ompl::base::PlannerStatus::asString()
    bool solved{false};    ///< a path was found (exact or approximate)
    bool exact{false};     ///< it reaches the goal
    Points path;           ///< empty (0 x 3) when none
    double cost{0.0};      ///< eq. (3) for ParallelPlan, else the path's cost under the objective
    double length{0.0};    ///< m
    double clearance{0.0}; ///< m, least over the path sampled every 5 cm (<= 0: touching)
    double time{0.0};      ///< s of solve()
    std::vector<PlanCandidate> candidates;
};

/** Throws std::invalid_argument unless `p` is inside the world's bounds and valid for the vehicle. */
void requirePlannable(const char* what, const Eigen::Vector3d& p, const World& world,
                      const ompl::base::SpaceInformation& si, double radius);

/** Plans once; `cancel` (polled by the termination condition) stops the solve early. */
PlanResult plan(const WorldHandle& world, const PlanRequest& request, const std::atomic<bool>& cancel);

/** What smooth() returns: the smoothed path and each iLQR window's last trajectory. */
struct SmoothResult
{
    Points path;
    std::vector<Eigen::MatrixXd> states;   ///< per window, (N + 1) x 12 (QuadrotorModel::State)
    std::vector<Eigen::MatrixXd> controls; ///< per window, N x 4 rotor forces (N)
    std::vector<bool> accepted;
    std::vector<std::string> rejections;
    unsigned iterations{0};
    bool changed{false};
};

/** ILQRSmoother on `path` with `safety` (m) for at most `time` s; `cancel` stops it early. */
SmoothResult smooth(const WorldHandle& world, const std::vector<Eigen::Vector3d>& path,
                    const Vehicle& vehicle, double safety, double time, const std::atomic<bool>& cancel);

/** The flight's outcome: the JSON summary (flightSummaryJson) and the samples. */
struct FlightRun
{
    std::string summaryJson;
    FlightResult result;
};

/** FlightSimulation::run; `cancel` aborts it (throws Cancelled) at the next status report. */
FlightRun fly(const WorldHandle& world, const FlightSettings& settings, std::uint64_t seed,
              const std::atomic<bool>& cancel);

/** Thrown by work that saw its cancel flag (the caller discards it). */
struct Cancelled : std::exception
{
    const char* what() const noexcept override { return "cancelled"; }
};

/** parseBenchmarkConfig + runBenchmark, seeded as mav_benchmark seeds it; the log paths. */
std::vector<std::string> benchmark(const std::string& problemFile, bool progress);

/** Positions of a path of RealVectorStateSpace(3) states on `si`, and back. */
std::vector<Eigen::Vector3d> toVector(const Points& points);
Points toPoints(const std::vector<Eigen::Vector3d>& points);

} // namespace ompl_mav::python
