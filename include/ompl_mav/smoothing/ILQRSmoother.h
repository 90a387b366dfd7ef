#pragma once

#include <ompl_mav/environment/ObstacleDistance.h>
#include <ompl_mav/smoothing/ILQRSolver.h>
#include <ompl_mav/smoothing/QuadrotorModel.h>
#include <ompl_mav/smoothing/SmoothingCost.h>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>

#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace octomap
{
class OcTree;
}

namespace ompl_mav
{
class TiledInstanceMap;
class OctoMapValidityChecker;

/**
 * Kinodynamic smoothing of a geometric path by iLQR on the quadrotor (the paper's Section III.D), used
 * like ompl::geometric::PathSimplifier: `ILQRSmoother smoother(si); smoother.smooth(path, ptc);`.
 *
 * For every three consecutive waypoints P_{i-1}, P_i, P_{i+1} a window runs from the midpoint of the
 * first segment to the midpoint of the second (or from `maxWindowHalfLength` metres before the corner to
 * as far after it, when that is shorter; the parts of the path outside every window stay as they were).
 * The vehicle enters and leaves each window in steady flight at the cruise speed along the segment, so
 * position, velocity, attitude and body rates are continuous from one window to the next. Each window is
 * a finite-horizon iLQR problem over N = round(l / (cruise speed * dt)) RK4 steps of the QuadrotorModel,
 * l being the length of the cut corner (the quadratic Bezier from the window's start through the waypoint
 * to its end), whose cost (SmoothingCost) tracks the input polyline sampled in time over that horizon,
 * keeps the cruise speed, regulates the rotor forces to hover thrust, pins the window's end state and repels
 * obstacles with q * sum_i exp(-d_i) over the nearest obstacles (and, with a safety clearance, pushes the
 * vehicle out of the band within that clearance of them).
 *
 * Obstacle distances come from any ObstacleDistance set with setObstacleDistance(); by default the
 * smoother uses a TiledInstanceMap of the OcTree of the space's OctoMapValidityChecker (small InstanceMaps
 * built lazily per 1 m grid cell where the windows query them, afresh in every smooth() call), and its
 * shortcut pre-screen asks the checker's exact OcTree distance. It never calls FCL distance.
 *
 * A window's trajectory replaces the polyline only if every state is valid, every motion between
 * consecutive states is valid (si->checkMotion), every control lies within the rotor bounds and its
 * end is within `snapTolerance` of the window's end point (which replaces the last state, so windows
 * join exactly), and, with a safety clearance s > 0 (setSafetyClearance), the clearance along the whole
 * output (its states and the straight motions between them) is at least min(s, m) - 0.01 m, m the
 * minimum clearance of the window's input polyline (where the shortcut made it, at least that of the input
 * segments its two chords replace). Otherwise the window is retried with stiffer tracking
 * (position weight times 10), up to `maxAttempts` solves, and then keeps its input; windows() says which.
 *
 * By default (setShortcutFirst) waypoints that a valid straight motion can skip are dropped first, and the
 * windows are those of the remaining waypoints. With a safety clearance s a shortcut is also taken only
 * when its clearance is at least min(s, m) - 0.01 m, m the minimum clearance of the part of the path it
 * replaces. So the smoothed path's minimum clearance is at least min(s, the input's minimum clearance)
 * - 0.01 m.
 *
 * Clearance (m) is the distance from the vehicle's sphere to the nearest obstacle: the exact OcTree
 * distance of the space's OctoMapValidityChecker (FastSphereValidityChecker's when it is one) minus its
 * radius for sphere vehicles, else the distance of setObstacleDistance() minus getRobotRadius(); with
 * neither, the safety clearance only adds the band term to the cost.
 *
 * Works on RealVectorStateSpace(3) and SE3StateSpace paths; in SE3 the new states take the vehicle's
 * attitude as orientation, the waypoints kept from the input keep theirs. Units: metres, seconds.
 * Not thread-safe: one smoother per thread.
 */
class ILQRSmoother
{
public:
    /** What happened to one window (one interior waypoint). */
    struct WindowStatistics
    {
        std::size_t waypoint{0}; ///< index of the corner waypoint in the input path
        unsigned steps{0};       ///< N
        unsigned iterations{0};  ///< iLQR iterations over all attempts
        unsigned attempts{0};    ///< solves run (0: not attempted)
        double initialCost{0.0}; ///< of the first attempt's initial guess
        double finalCost{0.0};   ///< of the last attempt
        bool converged{false};   ///< last attempt met the relative tolerance
        bool accepted{false};    ///< its trajectory is in the output path
        std::string rejection;   ///< why the last attempt was rejected; empty when accepted
    };

    /** One window's trajectory (of the last attempt), readable after smooth(). */
    struct Window
    {
        WindowStatistics statistics;
        ILQRSolver::States states;     ///< N + 1 states, x_0 at the window's start
        ILQRSolver::Controls controls; ///< N rotor-force vectors (N)
    };

    explicit ILQRSmoother(const ompl::base::SpaceInformationPtr& si,
                          const QuadrotorModel& model = QuadrotorModel());
    ~ILQRSmoother();

    /**
     * Smooths `path` in place. Returns whether it changed (some window accepted). A path with fewer
     * than 3 states is left as it was (returns false). Throws std::invalid_argument when the path's space is
     * neither RealVectorStateSpace(3) nor SE3StateSpace, or naming the index of the first non-finite
     * state. Windows not yet started when `ptc` fires keep their input; a solve stopped
     * by ptc is used if it passes the checks.
     */
    bool smooth(ompl::geometric::PathGeometric& path, const ompl::base::PlannerTerminationCondition& ptc);
    /** smooth() without a time limit. */
    bool smooth(ompl::geometric::PathGeometric& path);

    /** Cruise speed (m/s, > 0) at the window ends and along the reference. Default 1. */
    void setCruiseSpeed(double speed);
    double getCruiseSpeed() const { return cruiseSpeed_; }
    /** RK4 / control time step (s, > 0) of the iLQR problems. Default 0.1 (the authors' is 0.05; the
     *  output keeps a state every 0.05 s through setOutputSubsteps). */
    void setTimeStep(double dt);
    double getTimeStep() const { return dt_; }
    /** States written to the output path per control step (>= 1): the solver's state at the step's start
     *  and the model's states (RK4 under the step's control) at j dt / substeps, j = 1 .. substeps - 1.
     *  Every one of them is checked. windows() holds the solver's states only. Default 2: a state every
     *  0.05 s (5 cm at 1 m/s) with the default dt, as dense as the authors' dt 0.05 at half the solve. */
    void setOutputSubsteps(unsigned substeps);
    unsigned getOutputSubsteps() const { return outputSubsteps_; }
    /** Longest part (m, > 0) of a segment a window covers on each side of its corner. Default 1.5: after
     *  the shortcut the segments are long, and a window midpoint to midpoint (the paper's, +inf here) spends
     *  most of its horizon in straight flight that the polyline already is; capped, the straight parts
     *  stay straight and the solve is 2-3x cheaper for nearly the same smoothness (docs/smoothing.md). */
    void setMaxWindowHalfLength(double length);
    double getMaxWindowHalfLength() const { return maxHalfLength_; }
    /** Largest distance (m) between a window's last state and its end point that is snapped. Default 0.02. */
    void setSnapTolerance(double tolerance);
    double getSnapTolerance() const { return snapTolerance_; }
    /** Solves per window, each with position tracking 10 times stiffer than the last. Default 3. */
    void setMaxAttempts(unsigned attempts);
    unsigned getMaxAttempts() const { return maxAttempts_; }

    /** Before the windows, drop every waypoint the path can skip by a valid straight motion (greedy, from
     *  the start: each waypoint connects to the farthest of the following ones before the first invalid
     *  straight line). Fewer, longer segments give the windows room to turn: planner paths have many
     *  short segments, and midpoint-to-midpoint windows on them must turn hard. Default true; false puts
     *  the paper's windows on every waypoint of the path as given. */
    void setShortcutFirst(bool shortcut) { shortcutFirst_ = shortcut; }
    bool getShortcutFirst() const { return shortcutFirst_; }
    /** How often the path is subdivided (OMPL's subdivide(): midpoints inserted) before the shortcut, so
     *  shortcuts may start and end part-way along a segment. Default 1. */
    void setShortcutSubdivisions(unsigned count) { shortcutSubdivisions_ = count; }
    unsigned getShortcutSubdivisions() const { return shortcutSubdivisions_; }

    /** Where two windows meet at a segment's midpoint, the vehicle passes it with the mean of the two cut
     *  corners' curvatures (lateral acceleration v^2 kappa, at most g/2), so consecutive turns the same way
     *  flow through the join. False: every window starts and ends in straight flight (zero curvature).
     *  Default true. */
    void setCurvedJoins(bool curved) { curvedJoins_ = curved; }
    bool getCurvedJoins() const { return curvedJoins_; }

    /** Initial guess of each window's controls: true (default) a closed-loop rollout that tracks the cut
     *  corner (quadratic Bezier through the window at constant speed) with a cascaded position/attitude
     *  controller; false the trim forces of straight flight along each segment. */
    void setTrackingGuess(bool tracking) { trackingGuess_ = tracking; }
    bool getTrackingGuess() const { return trackingGuess_; }

    void setWeights(const SmoothingCost::Weights& weights) { weights_ = weights; }
    const SmoothingCost::Weights& getWeights() const { return weights_; }
    void setSolverOptions(const ILQRSolver::Options& options) { solver_.setOptions(options); }
    const ILQRSolver::Options& getSolverOptions() const { return solver_.options(); }

    /** Distances for the obstacle term and the shortcut's pre-screen; null (the default) means a
     *  TiledInstanceMap of the checker's tree (and the checker's exact OcTree distance for the
     *  pre-screen). */
    void setObstacleDistance(std::shared_ptr<const ObstacleDistance> distance)
    {
        distance_ = std::move(distance);
    }
    /** Safety clearance (m, finite, >= 0) beyond the vehicle radius that smoothing keeps where the input
     *  had it: the cost's safety band term (SmoothingCost::Weights::safetyBand) pushes the windows out of
     *  it, and windows and shortcuts that bring the clearance below min(safety, the clearance of the part
     *  of the input they replace) - 0.01 m are rejected (rejection "clearance ... below ..."). Default 0:
     *  no band term, no clearance check. Throws std::invalid_argument otherwise. */
    void setSafetyClearance(double clearance);
    double getSafetyClearance() const { return safety_; }

    /** Vehicle radius (m) for the obstacle term; by default the OctoMapValidityChecker's, else 0. */
    void setRobotRadius(double radius);
    double getRobotRadius() const;

    const QuadrotorModel& model() const { return solver_.model(); }
    /** Windows of the last smooth(), in path order. */
    const std::vector<Window>& windows() const { return windows_; }
    /** Number of windows of the last smooth() that were accepted. */
    std::size_t acceptedWindows() const;
    /** Total iLQR iterations of the last smooth(). */
    unsigned totalIterations() const;
    /** The obstacle distance the last smooth() used (null when none was available). */
    const ObstacleDistance* obstacleDistance() const { return activeDistance_; }

private:
    /** The state of one smooth() call (ILQRSmoother.cpp). */
    struct Pass;
    using State = QuadrotorModel::State;

    const ObstacleDistance* prepareDistance();
    /** The path's positions; throws std::invalid_argument naming the first non-finite state. */
    std::vector<Eigen::Vector3d> waypoints(const ompl::geometric::PathGeometric& path) const;
    /** Chooses the clearance source of the safety checks (none without a safety clearance). */
    void selectClearanceSource();
    /** The clearance (m, at most the safety clearance) of each segment of the polyline. */
    std::vector<double> segmentClearances(const std::vector<Eigen::Vector3d>& points) const;
    /** The greedy shortcut: sets pass.kept (and pass.chordInputClearance with a safety clearance). */
    void shortcut(Pass& pass) const;
    /** The windows on pass.points; writes the result to path when it changed. */
    bool smoothWindows(Pass& pass, ompl::geometric::PathGeometric& path,
                       const ompl::base::PlannerTerminationCondition& ptc);
    /** Window i (at pass.points[i]): solves it and appends its states, or its input, to pass.out. Returns
     *  whether it was accepted. */
    bool smoothWindow(Pass& pass, std::size_t i, const ompl::base::PlannerTerminationCondition& ptc);
    /** pass.ends for window i. */
    void windowEnds(Pass& pass, std::size_t i) const;
    /** pass.reference and pass.guess for window i; returns its steps N. */
    unsigned windowProblem(Pass& pass, std::size_t i) const;
    /** The clearance (m) window i's output must keep (with a safety clearance). */
    double windowClearanceBound(const Pass& pass, std::size_t i) const;
    /** The attempts of window i, until one is acceptable. */
    void solveWindow(Pass& pass, std::size_t i, unsigned steps,
                     const ompl::base::PlannerTerminationCondition& ptc);
    /** Whether the window's last solve passes the checks (else sets its rejection); fills pass.trial. */
    bool acceptable(Pass& pass, Window& window, std::size_t i, unsigned steps, double clearanceBound) const;
    /** Writes the window's output states to pass.trial; false when one is not finite. */
    bool writeTrial(Pass& pass, const Window& window, unsigned steps) const;
    void appendPoint(Pass& pass, const Eigen::Vector3d& p, const Eigen::Vector3d& attitude) const;
    void appendInput(Pass& pass, std::size_t i) const;
    /** Appends window i's input: its ends and its waypoint. */
    void keepInput(Pass& pass, std::size_t i) const;
    Eigen::Vector3d position(const ompl::base::State* state) const;
    /** Clearance (m) of the vehicle at p from the clearance source chosen by smooth() (see the class). */
    double clearanceAt(const Eigen::Vector3d& p) const;
    void writeState(const Eigen::Vector3d& p, const Eigen::Vector3d& attitude,
                    ompl::base::State* state) const;

    ompl::base::SpaceInformationPtr si_;
    ILQRSolver solver_;
    SmoothingCost cost_;
    SmoothingCost::Weights weights_;
    double cruiseSpeed_{1.0};
    double dt_{0.1};
    unsigned outputSubsteps_{2};
    double maxHalfLength_{1.5};
    double snapTolerance_{0.02};
    unsigned maxAttempts_{3};
    double robotRadius_{-1.0};
    double safety_{0.0};
    bool isSE3_{false};
    bool shortcutFirst_{true};
    unsigned shortcutSubdivisions_{1};
    bool curvedJoins_{true};
    bool trackingGuess_{true};

    std::shared_ptr<const ObstacleDistance> distance_;
    std::unique_ptr<TiledInstanceMap> defaultMap_;
    const ObstacleDistance* activeDistance_{nullptr};
    // The clearance source of the current smooth() call (null: none), and the radius subtracted.
    const OctoMapValidityChecker* clearanceChecker_{nullptr};
    const ObstacleDistance* clearanceDistance_{nullptr};
    double clearanceRadius_{0.0};

    std::vector<Window> windows_;
};

} // namespace ompl_mav
