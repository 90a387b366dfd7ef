#pragma once

#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>

#include <Eigen/Core>

#include <cstddef>
#include <stdexcept>
#include <vector>

namespace ompl_mav
{

/** Dynamic limits (m/s, m/s^2, m/s^3) and fitting settings of a BSplineTrajectory. */
struct BSplineTrajectoryOptions
{
    double vMax{2.0};         ///< m/s
    double aMax{3.0};         ///< m/s^2
    double jMax{4.0};         ///< m/s^3, enforced only when limitJerk
    bool limitJerk{false};    ///< also bound the jerk (slower: the acceleration ramps must be gentle)
    unsigned degree{3};       ///< 3 or 5
    double knotInterval{0.0}; ///< s; 0 picks 0.1 s, or 0.4 s when limitJerk
    double checkStep{0.05};   ///< m between collision-checked samples of the curve (at most 2^22 samples)
    bool checkCollision{true};
    unsigned maxRefinements{64}; ///< corner refinements before giving up
    /** Before the fit, the waypoints are reduced (Douglas-Peucker) to those needed to stay within this
     *  distance (m) of the path, each chord of the reduced polyline a valid motion when checkCollision is
     *  set: a dense polyline (the iLQR-smoothed path: states 5 cm apart with small turns between them)
     *  becomes a few corners that the fit rounds at speed, instead of hundreds that each slow the time
     *  allocation. 0 keeps every waypoint. */
    double simplifyTolerance{0.05};
    /** Safety clearance (m, finite, >= 0) beyond the vehicle radius that the trajectory keeps where the
     *  path had it: with s > 0, checkCollision and a space whose validity checker is an
     *  OctoMapValidityChecker of a sphere vehicle, a point of the curve whose clearance (the checker's exact
     *  distance minus its radius) is below min(s, m) - 0.01 m, m the path's minimum clearance, counts as a
     *  collision for the refinement, and the waypoint reduction keeps only chords that clear that bound.
     *  0 (or another checker): collisions only. */
    double safetyClearance{0.0};
};

/** Thrown by BSplineTrajectory when the path turns too sharply (or ends too soon) for the start speed to
 *  be braked within aMax, at every knot interval tried: a higher vMax does not help (the Replanner's fits
 *  skip that retry), another path from the same start state or a lower start speed may. */
struct TrajectoryStartInfeasible : std::runtime_error
{
    using std::runtime_error::runtime_error;
};

/**
 * The time-parameterised trajectory the vehicle flies: a uniform B-spline (degree 3 by default, or 5)
 * fitted to a geometric path, with time allocated so that |v(t)| <= vMax, |a(t)| <= aMax and, when
 * `limitJerk` is set, |jerk(t)| <= jMax for every t (Euclidean norms; m, s, m/s, m/s^2, m/s^3).
 *
 * The bounds are proved, not sampled: the k-th derivative of a uniform B-spline is a B-spline whose
 * control points are the k-th differences of the control points divided by knotInterval^k, and every
 * point of a B-spline is a convex combination of its control points, so the largest norm of a derivative
 * control point bounds that derivative everywhere. derivativeBounds() returns those maxima; the
 * constructor never returns a trajectory whose bounds exceed the limits.
 *
 * How the control points are placed (docs/trajectory.md gives the argument in full): the path's corners
 * are rounded by circular arcs; a time-optimal speed profile along the rounded curve respects
 * vMax and aMax (lateral acceleration on the arcs included); the control points are samples of that
 * profile at uniform times (dense: one every knotInterval seconds, 0.1 s by default, i.e. at most
 * 0.2 m apart at 2 m/s, like EGO-Planner's). The differences of samples of a curve are averages of its
 * derivatives, so the control points inherit the profile's bounds.
 *
 * The curve is checked densely (validity checker at most `checkStep` m apart, motion validator between
 * consecutive checks). Where it collides, the arc of the nearest corner is shrunk (the control points
 * crowd towards the corner, the vehicle slows down there) and the fit is rebuilt, until it is free; a
 * corner already sharp is then pinned (p equal control points at its waypoint: the curve follows both
 * legs exactly and stops there), and as the last resort every corner is, so the curve is the reduced
 * polyline, whose chords are valid motions. Only if that still collides (the start's own motion, or an
 * invalid path) does the constructor throw std::runtime_error saying where it collides.
 *
 * With a safety clearance (BSplineTrajectoryOptions::safetyClearance) the same refinement also removes
 * every point of the curve whose clearance is below min(safety, the path's minimum clearance) - 0.01 m
 * (checked along the chords between the checked points, which the curve leaves by at most aMax dt^2 / 8);
 * the reduced polyline's chords clear that bound, so the pinned last resort does too, apart from the
 * start's own motion. If even that keeps a point below the bound, but nothing collides, the trajectory
 * is returned as it is (OMPL_WARN says so), as without the option.
 *
 * Boundary conditions: the trajectory ends at rest at the last waypoint. It starts at the first waypoint
 * at rest, or with a given velocity and acceleration, in which case position, velocity and acceleration
 * at t = 0 equal the given ones exactly (C^2 join with the trajectory being flown), for every degree and
 * option. The profile merges onto the path at the first waypoint it can follow from the start speed;
 * where the plain start fails, the start segment keeps turning and brakes (a jerk, still exact at t = 0).
 * When the start's control points would leave the limits, or the profile cannot take over from the
 * start's motion, the knot interval is halved (up to 4 times; for the profile, while the handover is
 * longer than 0.025 s), so knotInterval() may then be smaller than the option's; a join can still be
 * refused (TrajectoryStartInfeasible "cannot follow the path from start speed", or std::runtime_error "no
 * fit within the limits"), mostly by the jerk-limited quintic, whose start flies 0.8 s before the profile
 * takes over (docs/trajectory.md). With `limitJerk` the profile's acceleration is lowered only
 * where the proved jerk exceeds jMax (0.5 m bins of arc length), else along the whole path.
 *
 * Queries take t in seconds from the start and clamp it to [0, duration()]. Immutable after
 * construction, so concurrent queries are safe.
 */
class BSplineTrajectory
{
public:
    using Options = BSplineTrajectoryOptions;

    /** One sample of the trajectory (s, m, m/s, m/s^2, m/s^3, rad). */
    struct Sample
    {
        double t;
        Eigen::Vector3d position;
        Eigen::Vector3d velocity;
        Eigen::Vector3d acceleration;
        Eigen::Vector3d jerk;
        double yaw;
    };

    /** Maxima over the derivative control points: upper bounds of |v|, |a|, |jerk| over the whole trajectory.
     */
    struct Bounds
    {
        double velocity;
        double acceleration;
        double jerk;
    };

    /**
     * Fits the trajectory to `path` (RealVectorStateSpace(3), or SE3StateSpace whose positions are used),
     * checked against the path's SpaceInformation. startVelocity/startAcceleration (m/s, m/s^2) give the
     * state at t = 0; zero means a start at rest.
     * Throws std::invalid_argument for bad input (naming it), TrajectoryStartInfeasible (a
     * std::runtime_error) when the start speed cannot be braked for the path's first turns, and
     * std::runtime_error when no other collision-free fit within the limits is found.
     */
    explicit BSplineTrajectory(const ompl::geometric::PathGeometric& path, const Options& options = Options(),
                               const Eigen::Vector3d& startVelocity = Eigen::Vector3d::Zero(),
                               const Eigen::Vector3d& startAcceleration = Eigen::Vector3d::Zero());

    /** The same from waypoints (m); `si` may be null, and then no collision check is made. */
    BSplineTrajectory(const std::vector<Eigen::Vector3d>& waypoints,
                      const ompl::base::SpaceInformationPtr& si, const Options& options = Options(),
                      const Eigen::Vector3d& startVelocity = Eigen::Vector3d::Zero(),
                      const Eigen::Vector3d& startAcceleration = Eigen::Vector3d::Zero());

    /** Total time (s) from the first waypoint to rest at the last. */
    double duration() const { return duration_; }

    Eigen::Vector3d position(double t) const;
    Eigen::Vector3d velocity(double t) const;
    Eigen::Vector3d acceleration(double t) const;
    /** Piecewise constant for degree 3 (discontinuous at knots), continuous for degree 5. */
    Eigen::Vector3d jerk(double t) const;

    /** Heading (rad, in (-pi, pi]) facing the horizontal direction of travel; where the horizontal speed
     *  is below 1 mm/s the last meaningful heading is held (before any, the first one ahead). */
    double yaw(double t) const;

    /** Samples at t = 0, 1/rate, 2/rate, ... and at duration() (rate in Hz, > 0). */
    std::vector<Sample> sample(double rate) const;

    /** Bounds proved from the derivative control points. */
    const Bounds& derivativeBounds() const { return bounds_; }

    unsigned degree() const { return degree_; }
    /** Time (s) between consecutive knots. */
    double knotInterval() const { return dt_; }
    /** Times (s) of the knots inside [0, duration()], the first 0 and the last duration(). */
    std::vector<double> knotTimes() const;
    const std::vector<Eigen::Vector3d>& controlPoints() const { return control_; }
    /** How many corner refinements the collision check needed. */
    unsigned refinements() const { return refinements_; }

    /** Lower bound (s) on any rest-to-rest trajectory along a path of `length` m with these limits:
     *  accelerate at aMax to vMax, cruise, decelerate (or a triangle profile when too short). */
    static double restToRestLowerBound(double length, double vMax, double aMax);

    /** Longest path (m, along the waypoints) a trajectory is fitted to: the speed profile's grid has a
     *  point every 2 cm, and a longer path is refused with std::invalid_argument before it is built. */
    static constexpr double kMaxPathLength = 20000.0;

private:
    /** The state of one build() call (BSplineTrajectory.cpp). */
    struct Fit;

    void buildJoining(const std::vector<Eigen::Vector3d>& waypoints,
                      const ompl::base::SpaceInformationPtr& si, const Options& options,
                      const Eigen::Vector3d& v0, const Eigen::Vector3d& a0);
    /** localJerk: lower the profile's acceleration only where the proved jerk exceeds jMax (else everywhere);
     *  startJerk: give the start segment a jerk (keep turning, brake) instead of the plain quadratic. */
    void build(std::vector<Eigen::Vector3d> waypoints, const ompl::base::SpaceInformationPtr& si,
               const Options& options, const Eigen::Vector3d& v0, const Eigen::Vector3d& a0, bool localJerk,
               bool startJerk);
    Eigen::Vector3d evaluate(const std::vector<Eigen::Vector3d>& points, unsigned order, double t) const;
    void computeDerivativePoints();
    void computeYawTable();

    unsigned degree_{3};
    double dt_{0.1};
    double duration_{0.0};
    std::vector<Eigen::Vector3d> control_;
    /** derivative_[k] holds the control points of the (k+1)-th derivative, k = 0, 1, 2. */
    std::vector<Eigen::Vector3d> derivative_[3];
    Bounds bounds_{0.0, 0.0, 0.0};
    unsigned refinements_{0};
    /** The held yaw's table: a sample every kYawStep (s), at most kMaxYawSamples + 1 of them (the step
     *  grows for longer trajectories). */
    static constexpr double kYawStep = 0.005;
    static constexpr std::size_t kMaxYawSamples = std::size_t{1} << 18;
    double yawStep_{kYawStep};
    std::vector<double> heldYaw_;
};

} // namespace ompl_mav
