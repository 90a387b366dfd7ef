#include <ompl_mav/trajectory/BSplineTrajectory.h>

#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/collision/SphereTracing.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

// Why not Eigen's unsupported Splines module: Eigen::Spline evaluates general (non-uniform) knot vectors
// through dynamically sized basis matrices, allocating on every derivatives() call, and its fitting
// routines interpolate the data points with a dense global solve, which gives no handle on the derivative
// control points. Our proof of the limits needs exactly those control points, and the uniform knots make
// de Boor's recursion a few fixed-size lines. The tests use Eigen::Spline as the independent reference
// for evaluation and derivatives of the same control points.

namespace ompl_mav
{
namespace
{

using Vec3 = Eigen::Vector3d;

std::string str(const Vec3& v)
{
    std::ostringstream o;
    o << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
    return o.str();
}

/** Share of the acceleration limit given to the lateral (centripetal) part on arcs; the tangential part
 *  gets sqrt(1 - alpha^2), so their Euclidean sum never exceeds the limit. */
constexpr double kLateralShare = 0.8;
/** Margin under the limits for the profile, so rounding never makes a proved bound exceed a limit. */
constexpr double kMargin = 0.995;
/** Most dense collision checks along one trajectory (checkCollisions). */
constexpr std::size_t kMaxCheckSamples = std::size_t{1} << 22;
/** Arc-length step (m) of the speed profile's grid. */
constexpr double kGridStep = 0.02;
/** Bin length (m of arc length) of the jerk limit's local lowering of the profile's acceleration. */
constexpr double kScaleBin = 0.5;
/** Attempts of the local lowering before the whole profile's acceleration is lowered instead. */
constexpr int kLocalAttempts = 20;
/** Corners whose arc is shorter than this (m) are treated as sharp: the vehicle stops there. */
constexpr double kSharpArc = 1e-3;
/** How far (m) the curve's clearance may fall below min(safety clearance, the path's). */
constexpr double kClearanceTolerance = 0.01;
/** Smallest step (m) of the walks that bound the clearance along a segment (SphereTracing.h). */
constexpr double kClearanceStep = 0.002;

/** A line or a circular arc of the corner-rounded path. */
struct Piece
{
    bool arc{false};
    double s0{0.0};     ///< arc length at its start (m)
    double length{0.0}; ///< m
    Vec3 start{Vec3::Zero()};
    Vec3 dir{Vec3::Zero()};    ///< line direction, or the arc's start tangent
    Vec3 normal{Vec3::Zero()}; ///< arc: unit vector from the start towards the centre
    double radius{0.0};
    bool sharpEnd{false}; ///< the piece ends at a sharp corner (speed 0 there)

    Vec3 at(double s) const
    {
        const double u = std::clamp(s - s0, 0.0, length);
        if (!arc)
            return start + dir * u;
        const double phi = u / radius;
        return start + radius * ((1.0 - std::cos(phi)) * normal + std::sin(phi) * dir);
    }
};

/** The waypoint polyline with corner i rounded by an arc of tangent length ell[i] (0: sharp corner). */
struct RoundedPath
{
    std::vector<Piece> pieces;
    double length{0.0};
    /** Arc length (m) of each sharp corner's waypoint (NaN for rounded or collinear corners and the ends). */
    std::vector<double> cornerS;

    RoundedPath(const std::vector<Vec3>& w, const std::vector<double>& ell)
    {
        const std::size_t n = w.size();
        cornerS.assign(n, std::numeric_limits<double>::quiet_NaN());
        Vec3 cursor = w[0];
        for (std::size_t i = 1; i + 1 < n; ++i)
        {
            const Vec3 a = (w[i] - w[i - 1]).normalized();
            const Vec3 b = (w[i + 1] - w[i]).normalized();
            const double theta = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
            if (theta < 1e-9)
                continue; // collinear: the line simply continues
            const bool sharp = ell[i] < kSharpArc;
            const Vec3 arcStart = sharp ? w[i] : Vec3(w[i] - a * ell[i]);
            addLine(cursor, arcStart, sharp);
            if (!sharp)
            {
                Piece p;
                p.arc = true;
                p.s0 = length;
                p.start = arcStart;
                p.dir = a;
                p.normal = (b - a.dot(b) * a).normalized();
                p.radius = ell[i] / std::tan(0.5 * theta);
                p.length = p.radius * theta;
                pieces.push_back(p);
                length += p.length;
                cursor = w[i] + b * ell[i];
            }
            else
            {
                cursor = w[i];
                cornerS[i] = length;
            }
        }
        addLine(cursor, w[n - 1], false);
    }

    void addLine(const Vec3& from, const Vec3& to, bool sharpEnd)
    {
        const double len = (to - from).norm();
        if (len < 1e-12)
        {
            if (sharpEnd && !pieces.empty())
                pieces.back().sharpEnd = true;
            return;
        }
        Piece p;
        p.s0 = length;
        p.length = len;
        p.start = from;
        p.dir = (to - from) / len;
        p.sharpEnd = sharpEnd;
        pieces.push_back(p);
        length += len;
    }
};

/** Time-optimal speed along a RoundedPath under a speed limit and an acceleration limit split into
 *  tangential and lateral parts (forward and backward passes over an arc-length grid, v^2 linear in s
 *  between grid points, so the tangential acceleration is constant on each grid interval). */
struct SpeedProfile
{
    std::vector<double> s, v, t;
    std::vector<std::size_t> piece; // piece of each grid interval
    double duration{0.0};

    /** `scale` (may be null) lowers the acceleration limit along the path: aMax * scale[s / binWidth] at
     *  arc length s (1 beyond its end). */
    SpeedProfile(const RoundedPath& path, double vMax, double aMax, double startSpeed, bool& feasible,
                 const std::vector<double>* scale = nullptr, double binWidth = 1.0)
    {
        const auto local = [&](double at)
        {
            if (scale == nullptr)
                return 1.0;
            const auto b = static_cast<std::size_t>(std::max(0.0, at / binWidth));
            return b < scale->size() ? (*scale)[b] : 1.0;
        };
        std::vector<double> vlim;
        std::vector<double> aTan;
        s.push_back(0.0);
        vlim.push_back(startSpeed > 0.0 ? vMax : 0.0);
        for (std::size_t k = 0; k < path.pieces.size(); ++k)
        {
            const Piece& p = path.pieces[k];
            // At least two grid intervals per piece: a piece between two stops (sharp corners, or the start
            // at rest and a sharp corner) that is a single interval would have zero speed at both of its
            // grid points, and v^2 linear in s then never leaves them (infinite time: an 8 mm segment
            // between two reversals would get a 1.6e10 s profile). With a midpoint the vehicle accelerates to
            // it and brakes after it, the exact bang-bang time 2 sqrt(length / a).
            const auto steps = static_cast<std::size_t>(std::max(2.0, std::ceil(p.length / kGridStep)));
            const auto vPiece = [&](double at)
            { return std::min(vMax, p.arc ? std::sqrt(kLateralShare * aMax * local(at) * p.radius) : vMax); };
            vlim.back() = std::min(vlim.back(), vPiece(p.s0));
            for (std::size_t j = 1; j <= steps; ++j)
            {
                const double sj = p.s0 + p.length * static_cast<double>(j) / static_cast<double>(steps);
                const double mid = 0.5 * (s.back() + sj);
                s.push_back(sj);
                // v^2 is linear in s on an interval, so the lateral limit of both intervals next to a grid
                // point applies at it (the local scale is constant over bins much longer than 2 cm).
                vlim.push_back(std::min({vPiece(sj), vPiece(mid), vPiece(sj + (sj - mid))}));
                piece.push_back(k);
                aTan.push_back((p.arc ? aMax * std::sqrt(1.0 - kLateralShare * kLateralShare) : aMax) *
                               local(mid));
            }
            if (p.sharpEnd)
                vlim.back() = 0.0;
        }
        vlim.back() = 0.0;
        const std::size_t m = s.size();
        v.assign(m, 0.0);
        v[0] = startSpeed;
        for (std::size_t k = 0; k + 1 < m; ++k)
            v[k + 1] = std::min(vlim[k + 1], std::sqrt(v[k] * v[k] + 2.0 * aTan[k] * (s[k + 1] - s[k])));
        for (std::size_t k = m - 1; k-- > 0;)
            v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2.0 * aTan[k] * (s[k + 1] - s[k])));
        feasible = v[0] >= startSpeed * (1.0 - 1e-9) && startSpeed <= vlim[0] * (1.0 + 1e-9);
        t.assign(m, 0.0);
        for (std::size_t k = 0; k + 1 < m; ++k)
            t[k + 1] = t[k] + 2.0 * (s[k + 1] - s[k]) / std::max(v[k] + v[k + 1], 1e-12);
        duration = t.back();
    }
};

/** Evaluates position along the profile at increasing times, walking the grid once. */
class ProfileCursor
{
public:
    ProfileCursor(const RoundedPath& path, const SpeedProfile& profile) : path_(path), prof_(profile) {}

    Vec3 at(double time)
    {
        if (time <= 0.0)
            return path_.pieces.front().at(0.0);
        if (time >= prof_.duration)
            return path_.pieces.back().at(path_.length);
        while (k_ + 2 < prof_.t.size() && prof_.t[k_ + 1] <= time)
            ++k_;
        const double h = prof_.s[k_ + 1] - prof_.s[k_];
        const double v0 = prof_.v[k_];
        const double v1 = prof_.v[k_ + 1];
        const double acc = (v1 * v1 - v0 * v0) / (2.0 * h);
        const double tau = time - prof_.t[k_];
        const double s = std::min(prof_.s[k_] + v0 * tau + 0.5 * acc * tau * tau, prof_.s[k_ + 1]);
        return path_.pieces[prof_.piece[k_]].at(s);
    }

private:
    const RoundedPath& path_;
    const SpeedProfile& prof_;
    std::size_t k_{0};
};

double maxNorm(const std::vector<Vec3>& points)
{
    double m = 0.0;
    for (const Vec3& p : points)
        m = std::max(m, p.norm());
    return m;
}

/** Throws std::invalid_argument "BSplineTrajectory: `what` is not finite: (x, y, z)". */
void requireFinitePoint(const Vec3& v, const std::string& what)
{
    if (!v.allFinite())
        throw std::invalid_argument("BSplineTrajectory: " + what + " is not finite: " + str(v));
}

std::vector<Vec3> positionsOf(const ompl::geometric::PathGeometric& path)
{
    const auto& space = path.getSpaceInformation()->getStateSpace();
    const auto* rv = dynamic_cast<const ompl::base::RealVectorStateSpace*>(space.get());
    const auto* se3 = dynamic_cast<const ompl::base::SE3StateSpace*>(space.get());
    if ((rv == nullptr || rv->getDimension() != 3) && se3 == nullptr)
        throw std::invalid_argument(
            "BSplineTrajectory: the path's state space must be RealVectorStateSpace(3) "
            "or SE3StateSpace, got " +
            space->getName());
    std::vector<Vec3> out;
    out.reserve(path.getStateCount());
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
    {
        const ompl::base::State* s = path.getState(i);
        if (rv != nullptr)
        {
            const double* x = s->as<ompl::base::RealVectorStateSpace::StateType>()->values;
            out.emplace_back(x[0], x[1], x[2]);
        }
        else
        {
            const auto* q = s->as<ompl::base::SE3StateSpace::StateType>();
            out.emplace_back(q->getX(), q->getY(), q->getZ());
        }
    }
    return out;
}

/** Sets a state of `si`'s space (R^3 or SE3) to a position and a heading. */
void setState(const ompl::base::SpaceInformation& si, ompl::base::State* state, const Vec3& p, double yaw)
{
    const auto* space = si.getStateSpace().get();
    if (dynamic_cast<const ompl::base::SE3StateSpace*>(space) != nullptr)
    {
        auto* q = state->as<ompl::base::SE3StateSpace::StateType>();
        q->setXYZ(p.x(), p.y(), p.z());
        q->rotation().setAxisAngle(0.0, 0.0, 1.0, yaw);
        return;
    }
    double* x = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
    x[0] = p.x();
    x[1] = p.y();
    x[2] = p.z();
}

/** Douglas-Peucker reduction of `w` to the waypoints needed to stay within `tolerance` (m) of it; with
 *  `si`, a chord is also kept only when it is a valid motion and `clear` (if set) accepts it (else it is
 *  split at its farthest waypoint, down to the input's own segments). The first and last waypoints are
 *  always kept. */
std::vector<Vec3> simplifyPolyline(const std::vector<Vec3>& w, double tolerance,
                                   const ompl::base::SpaceInformationPtr& si,
                                   const std::function<bool(const Vec3&, const Vec3&)>& clear)
{
    const std::size_t n = w.size();
    if (n < 3 || !(tolerance > 0.0))
        return w;
    std::vector<bool> keep(n, false);
    keep.front() = keep.back() = true;
    ompl::base::State* sa = si ? si->allocState() : nullptr;
    ompl::base::State* sb = si ? si->allocState() : nullptr;
    std::vector<std::pair<std::size_t, std::size_t>> stack{{0, n - 1}};
    while (!stack.empty())
    {
        const auto [i, j] = stack.back();
        stack.pop_back();
        if (j <= i + 1)
            continue;
        const Vec3 d = w[j] - w[i];
        const double len2 = d.squaredNorm();
        double worst = -1.0;
        std::size_t split = i + 1;
        for (std::size_t k = i + 1; k < j; ++k)
        {
            const double t = len2 > 0.0 ? std::clamp((w[k] - w[i]).dot(d) / len2, 0.0, 1.0) : 0.0;
            const double dist = (w[k] - (w[i] + t * d)).norm();
            if (dist > worst)
            {
                worst = dist;
                split = k;
            }
        }
        bool ok = worst <= tolerance;
        if (ok && si)
        {
            setState(*si, sa, w[i], 0.0);
            setState(*si, sb, w[j], 0.0);
            ok = si->checkMotion(sa, sb) && (!clear || clear(w[i], w[j]));
        }
        if (ok)
            continue;
        keep[split] = true;
        stack.emplace_back(i, split);
        stack.emplace_back(split, j);
    }
    if (si)
    {
        si->freeState(sa);
        si->freeState(sb);
    }
    std::vector<Vec3> out;
    for (std::size_t k = 0; k < n; ++k)
        if (keep[k])
            out.push_back(w[k]);
    return out;
}

/** The start state's control points leave the limits at this knot interval (a smaller one may do). */
struct StartOutOfLimits : std::invalid_argument
{
    using std::invalid_argument::invalid_argument;
};
/** The profile cannot take over from the start's motion at this knot interval: the path turns or ends
 *  too soon after the point where the start's quadratic hands over (a smaller interval hands over sooner). */
struct StartInfeasible : std::runtime_error
{
    using std::runtime_error::runtime_error;
};

} // namespace

namespace
{
/** The shortest handover (s) from the start's quadratic to the profile that the knot halvings try after
 *  the profile could not take over. */
constexpr double kShortestHandover = 0.025;
} // namespace

void BSplineTrajectory::buildJoining(const std::vector<Eigen::Vector3d>& w,
                                     const ompl::base::SpaceInformationPtr& si, const Options& opt,
                                     const Eigen::Vector3d& v0, const Eigen::Vector3d& a0)
{
    // The first p control points are fixed by the start state, and their derivative points spread its
    // velocity and acceleration over (p - 1) knot intervals around t = 0 (v0 -/+ a0 dt / 2 for the cubic,
    // further for the quintic): near vMax, or while braking, some leave the limits. They tend to v0 and a0
    // as the knot interval shrinks, so it is halved (up to 4 times) until the start fits. The same when the
    // profile cannot take over where the start's quadratic ends, (p - 1) / 2 knot intervals after t = 0
    // (0.8 s for the jerk-limited quintic): a shorter interval hands over sooner, before the path turns,
    // down to a handover of kShortestHandover (the cubic's 0.025 s, 7 cm at 2.8 m/s: of 281 such ladders
    // at 3 m/s in the forest the halvings rescued 5, one of them below it).
    if (!std::isfinite(opt.knotInterval) || opt.knotInterval < 0.0)
    {
        build(w, si, opt, v0, a0, false, false); // throws, naming the knot interval
        return;
    }
    const double nominal = opt.knotInterval > 0.0 ? opt.knotInterval : (opt.limitJerk ? 0.4 : 0.1);
    const auto ladder = [&](bool localJerk, bool startJerk)
    {
        Options o = opt;
        o.knotInterval = nominal;
        for (int halvings = 0;; ++halvings)
        {
            try
            {
                build(w, si, o, v0, a0, localJerk, startJerk);
                return;
            }
            catch (const StartOutOfLimits& e)
            {
                if (halvings >= 4)
                    throw std::invalid_argument(std::string(e.what()) + " (tried knot intervals " +
                                                std::to_string(nominal) + " s down to " +
                                                std::to_string(o.knotInterval) + " s)");
                o.knotInterval *= 0.5;
            }
            catch (const StartInfeasible& e)
            {
                // (halving helps only while the handover, (p - 1) / 2 intervals, is long enough for the
                // path to turn in it)
                if (halvings >= 4 ||
                    0.5 * (static_cast<double>(opt.degree) - 1.0) * o.knotInterval <= kShortestHandover)
                    throw TrajectoryStartInfeasible(std::string(e.what()) + " (tried knot intervals " +
                                                    std::to_string(nominal) + " s down to " +
                                                    std::to_string(o.knotInterval) + " s)");
                o.knotInterval *= 0.5;
            }
        }
    };
    // With the jerk limit the profile's acceleration is first lowered only where the jerk exceeds the limit;
    // where that does not converge (a start whose acceleration jump to the profile's grows as the profile's
    // acceleration next to it is lowered), the whole profile's acceleration is lowered.
    // Only when the plain start fails is the start segment given a jerk (turning, braking; build()). The
    // error reported is the first configuration's.
    std::vector<std::pair<bool, bool>> configurations{{opt.limitJerk, false}};
    if (opt.limitJerk)
        configurations.emplace_back(false, false);
    if (v0.squaredNorm() > 0.0)
    {
        configurations.emplace_back(opt.limitJerk, true);
        if (opt.limitJerk)
            configurations.emplace_back(false, true);
    }
    std::exception_ptr first;
    for (const auto& [localJerk, startJerk] : configurations)
    {
        try
        {
            ladder(localJerk, startJerk);
            return;
        }
        catch (const std::exception&)
        {
            if (!first)
                first = std::current_exception();
        }
    }
    std::rethrow_exception(first);
}

BSplineTrajectory::BSplineTrajectory(const ompl::geometric::PathGeometric& path, const Options& options,
                                     const Eigen::Vector3d& startVelocity,
                                     const Eigen::Vector3d& startAcceleration)
{
    buildJoining(positionsOf(path), path.getSpaceInformation(), options, startVelocity, startAcceleration);
}

BSplineTrajectory::BSplineTrajectory(const std::vector<Eigen::Vector3d>& waypoints,
                                     const ompl::base::SpaceInformationPtr& si, const Options& options,
                                     const Eigen::Vector3d& startVelocity,
                                     const Eigen::Vector3d& startAcceleration)
{
    buildJoining(waypoints, si, options, startVelocity, startAcceleration);
}

double BSplineTrajectory::restToRestLowerBound(double length, double vMax, double aMax)
{
    if (length <= vMax * vMax / aMax)
        return 2.0 * std::sqrt(length / aMax);
    return length / vMax + vMax / aMax;
}

namespace
{
/** Throws std::invalid_argument for options, a start state or waypoints build() cannot fit. */
void validateInput(const std::vector<Vec3>& w, const BSplineTrajectoryOptions& opt, const Vec3& v0,
                   const Vec3& a0)
{
    args::requirePositive("BSplineTrajectory", "vMax", opt.vMax);
    args::requirePositive("BSplineTrajectory", "aMax", opt.aMax);
    args::requirePositive("BSplineTrajectory", "jMax", opt.jMax);
    args::requirePositive("BSplineTrajectory", "checkStep", opt.checkStep);
    if (!std::isfinite(opt.knotInterval) || opt.knotInterval < 0.0)
        args::fail("BSplineTrajectory", "knotInterval", "finite and >= 0 (0: automatic)", opt.knotInterval);
    if (opt.degree != 3 && opt.degree != 5)
        args::fail("BSplineTrajectory", "degree", "3 or 5", opt.degree);
    requireFinitePoint(v0, "start velocity");
    requireFinitePoint(a0, "start acceleration");
    if (w.size() < 2)
        throw std::invalid_argument("BSplineTrajectory: need at least 2 waypoints (a start and a different "
                                    "goal; a path of one state has nothing to fly), got " +
                                    std::to_string(w.size()));
    for (std::size_t i = 0; i < w.size(); ++i)
    {
        requireFinitePoint(w[i], "waypoint " + std::to_string(i));
        if (i > 0 && (w[i] - w[i - 1]).norm() <= 1e-9)
            throw std::invalid_argument("BSplineTrajectory: waypoint " + std::to_string(i) +
                                        " repeats waypoint " + std::to_string(i - 1) + " " + str(w[i]));
    }
    double length = 0.0;
    for (std::size_t i = 1; i < w.size(); ++i)
        length += (w[i] - w[i - 1]).norm();
    if (!(length <= BSplineTrajectory::kMaxPathLength))
        throw std::invalid_argument("BSplineTrajectory: the path is " + std::to_string(length) +
                                    " m long; at most " + std::to_string(BSplineTrajectory::kMaxPathLength) +
                                    " m can be fitted");
    if (v0.norm() > opt.vMax)
        throw std::invalid_argument("BSplineTrajectory: start velocity " + str(v0) + " exceeds vMax");
    if (a0.norm() > opt.aMax)
        throw std::invalid_argument("BSplineTrajectory: start acceleration " + str(a0) + " exceeds aMax");
    args::requireNonNegative("BSplineTrajectory", "simplifyTolerance", opt.simplifyTolerance);
    args::requireNonNegative("BSplineTrajectory", "safetyClearance", opt.safetyClearance);
}
} // namespace

/**
 * The state one build() call shares between its steps: the limits and the start, the clearance to keep,
 * the reduced path, the start's motion and where the profile merges onto the path, the corners'
 * refinement, and the profile's shares of the limits.
 */
struct BSplineTrajectory::Fit
{
    /** What the dense collision check found. */
    struct Collisions
    {
        std::vector<bool> refine; ///< corners nearest to a colliding sample
        bool needFinerKnots{false};
        bool collided{false};
        double collisionTime{-1.0}; ///< first colliding sample (s); < 0: none
        double lowestClearance{std::numeric_limits<double>::infinity()};
    };

    Fit(BSplineTrajectory& trajectory, const ompl::base::SpaceInformationPtr& space, const Options& options,
        const Vec3& startVelocity, const Vec3& startAcceleration, bool lowerLocally, bool brake)
        : traj(trajectory), si(space), opt(options), v0(startVelocity), a0(startAcceleration),
          localJerk(lowerLocally), startJerk(brake), checking(options.checkCollision && space),
          p(static_cast<int>(options.degree)), dt_(trajectory.dt_), control_(trajectory.control_),
          refinements_(trajectory.refinements_), bounds_(trajectory.bounds_)
    {
    }
    ~Fit()
    {
        if (sa)
            si->freeState(sa);
        if (sb)
            si->freeState(sb);
    }
    Fit(const Fit&) = delete;
    Fit& operator=(const Fit&) = delete;

    /** Sets the clearance bound from the path `w` (with a safety clearance and a sphere checker). */
    void keepClearanceOf(const std::vector<Vec3>& w);
    /** The waypoint reduction's clearance test (empty without a clearance bound). */
    std::function<bool(const Vec3&, const Vec3&)> clearanceTest() const;
    /** Starts the fit on the reduced waypoints (the knot interval already set). */
    void start(std::vector<Vec3> reduced);
    void fitWithinLimits();
    Collisions checkCollisions();
    /** Refines the corners (or the knot interval) after collisions; false: keep the curve as it is. */
    bool refine(const Collisions& c);

    double clearance(const Vec3& q) const
    {
        return clearanceChecker->exactCentreDistance(q) - clearanceChecker->robotRadius();
    }
    bool keepsClearance(const Vec3& a, const Vec3& b) const;
    Vec3 smoothing(double g) const { return Vec3(-(a0 + js * g) * (p + 1) * dt_ * dt_ / 24.0); }
    void spliceOf(double dt, Vec3& q, Vec3& u) const;
    std::vector<Vec3> geometry(double& startSpeed, double acceleration, std::size_t first, double speedCap);
    bool validChord(const Vec3& a, const Vec3& b);
    std::vector<double> cornerTangents(const std::vector<Vec3>& g, const std::vector<double>& scale,
                                       double vP, double aP) const;
    bool startFits() const;
    std::size_t chooseFirst(double fv, double fa);
    bool mergeFurther(double& startSpeed, double aP);
    std::vector<std::pair<double, Vec3>> pauses(const RoundedPath& rounded,
                                                const SpeedProfile& profile) const;
    void sampleControlPoints(const RoundedPath& rounded, const SpeedProfile& profile);
    void requireStartWithinLimits() const;
    void lowerLimits(int attempt, const RoundedPath& rounded, const SpeedProfile& profile);
    void lowerJerkLocally(const RoundedPath& rounded, const SpeedProfile& profile);
    std::size_t nearestCorner(const Vec3& x) const;

    BSplineTrajectory& traj;
    const ompl::base::SpaceInformationPtr& si;
    const Options& opt;
    const Vec3& v0;
    const Vec3& a0;
    const bool localJerk; ///< lower the profile's acceleration only where the jerk exceeds jMax
    const bool startJerk; ///< give the start segment a jerk (keep turning, brake)
    const bool checking;
    const int p;
    double& dt_;
    std::vector<Vec3>& control_;
    unsigned& refinements_;
    const Bounds& bounds_;

    const OctoMapValidityChecker* clearanceChecker{nullptr};
    double clearanceBound{-std::numeric_limits<double>::infinity()};

    /** The reduced waypoints. */
    std::vector<Vec3> input;
    /** The start segment's jerk, and the point and velocity where the profile takes over. */
    Vec3 js{Vec3::Zero()}, qs{Vec3::Zero()}, us{Vec3::Zero()};
    std::size_t firstKept{1};
    bool lead{false};
    ompl::base::State* sa{nullptr};
    ompl::base::State* sb{nullptr};
    /** The jerk limit lowers the profile's acceleration where the proved jerk exceeds it, in bins of
     *  kScaleBin m of arc length (localScale, times fa), not along the whole path: lowering it everywhere
     *  for one tight corner far ahead leaves a join at 2 m/s unable to brake for the first turn. */
    std::vector<double> localScale;
    std::vector<double> sampleTau; ///< profile time of each control point (0 for the start's)

    /** The profile's shares of vMax and aMax. */
    double fv{kMargin}, fa{kMargin};
    /** The fitted waypoints (start, lead-in, path), each corner's refinement scale and arc tangent. */
    std::vector<Vec3> w;
    std::size_t n{0};
    std::vector<double> cornerScale;
    std::vector<double> ell;
    /** Pinned corners: the last resort of the collision refinement. A sharp corner whose rounded curve
     *  still cuts into collision gets p equal control points at its waypoint: no window of p + 1
     *  consecutive control points then holds points of both legs, so the curve follows the two legs exactly
     *  (each span's control points are collinear on one leg), and the vehicle stops at the corner. */
    std::vector<bool> pinned;
    bool allPinned{false};
};

void BSplineTrajectory::build(std::vector<Eigen::Vector3d> w, const ompl::base::SpaceInformationPtr& si,
                              const Options& opt, const Eigen::Vector3d& v0, const Eigen::Vector3d& a0,
                              bool localJerk, bool startJerk)
{
    validateInput(w, opt, v0, a0);
    Fit fit(*this, si, opt, v0, a0, localJerk, startJerk);
    fit.keepClearanceOf(w);
    w = simplifyPolyline(w, opt.simplifyTolerance, opt.checkCollision ? si : nullptr, fit.clearanceTest());
    degree_ = opt.degree;
    dt_ = opt.knotInterval > 0.0 ? opt.knotInterval : (opt.limitJerk ? 0.4 : 0.1);
    fit.start(std::move(w));
    for (;;)
    {
        fit.fitWithinLimits();
        if (!fit.checking)
            break;
        const Fit::Collisions collisions = fit.checkCollisions();
        if (collisions.collisionTime < 0.0 || !fit.refine(collisions))
            break;
    }
    computeYawTable();
}

void BSplineTrajectory::Fit::keepClearanceOf(const std::vector<Vec3>& w)
{
    // The clearance to keep (safety clearance): the checker's exact sphere clearance, at least
    // min(safety, the path's least clearance) - kClearanceTolerance everywhere on the curve.
    if (opt.checkCollision && si && opt.safetyClearance > 0.0)
    {
        const auto* checker = OctoMapValidityChecker::of(*si);
        if (checker && checker->isSphere())
            clearanceChecker = checker;
    }
    if (!clearanceChecker)
        return;
    const auto clear = [this](const Vec3& q) { return clearance(q); };
    double least = opt.safetyClearance;
    for (std::size_t i = 0; i + 1 < w.size(); ++i)
        least = segmentClearanceMinimum(w[i], w[i + 1], least, kClearanceStep, clear);
    clearanceBound = least - kClearanceTolerance;
}

bool BSplineTrajectory::Fit::keepsClearance(const Vec3& a, const Vec3& b) const
{
    const auto clear = [this](const Vec3& q) { return clearance(q); };
    double unused = 0.0;
    return segmentKeepsClearance(a, b, clearanceBound, kClearanceStep, clear, unused);
}

std::function<bool(const Vec3&, const Vec3&)> BSplineTrajectory::Fit::clearanceTest() const
{
    if (!clearanceChecker)
        return {};
    return [this](const Vec3& a, const Vec3& b) { return keepsClearance(a, b); };
}

void BSplineTrajectory::Fit::start(std::vector<Vec3> reduced)
{
    // The first p control points are fixed by the start state (sampleControlPoints()); the profile takes
    // over from the point and velocity of the start's quadratic p0 + v0 t + a0 t^2 / 2 at ts, the Greville
    // time of the last of them, so that the control points are samples of one C^1 curve. When that velocity
    // does not point along the path, a short lead-in segment in its direction is inserted, its far end a
    // corner like the others, so the curve leaves tangent to the motion.
    // Where the quadratic ends (qs) can be past the first waypoints of the new path (the pipeline's paths
    // have states 5 cm apart, and a join's first leg is from the flown position, off the polyline, to the
    // next of them); a lead-in there would be centimetres long, with a sharp turn back to a waypoint already
    // passed and corners of millimetre radius that no start speed can take. So the profile merges onto the
    // path at the first waypoint `firstKept` (1 unless that is infeasible) from which the profile can follow
    // the rest from the start speed, the skipped waypoints replaced by the lead-in and a chord that are both
    // checked as valid motions.
    input = std::move(reduced);
    sa = si ? si->allocState() : nullptr;
    sb = si ? si->allocState() : nullptr;
    refinements_ = 0;
    fv = kMargin;
    fa = kMargin * (opt.limitJerk ? std::min(1.0, opt.jMax * dt_ / (0.75 * opt.aMax)) : 1.0);
    firstKept = chooseFirst(fv, fa);
    {
        double s = 0.0;
        w = geometry(s, fa * opt.aMax, firstKept, fv);
    }
    n = w.size();
    cornerScale.assign(n, 1.0);
    pinned.assign(n, false);
    allPinned = false;
    ell.assign(n, 0.0);
}

void BSplineTrajectory::Fit::spliceOf(double dt, Vec3& q, Vec3& u) const
{
    // The start segment may also brake: c_s(t) = p0 + v0 t + a0 t^2 / 2 + js t^3 / 6 with a jerk js against
    // the start velocity, chosen (0, then 1 and 2 m/s^3 scaled by jMax / 4) only where the plain quadratic
    // hands over too fast to follow the path. Samples of a cubic offset by the B-spline's smoothing
    // -(p + 1) dt^2 / 24 c_s''(g) reproduce it exactly for degrees 3 and 5 (Marsden's identity: the blossom
    // of a cubic over the symmetric knots of g), so position, velocity and acceleration at t = 0 are still
    // exactly p0, v0, a0 (and the jerk there js).
    const double ts = 0.5 * (p - 1) * dt;
    q = input[0] + v0 * ts + 0.5 * a0 * ts * ts + js * (ts * ts * ts / 6.0);
    u = v0 + a0 * ts + 0.5 * js * ts * ts;
}

std::vector<Vec3> BSplineTrajectory::Fit::geometry(double& startSpeed, double acceleration, std::size_t first,
                                                   double speedCap)
{
    spliceOf(dt_, qs, us);
    startSpeed = us.norm();
    // Still accelerating near vMax: the profile starts at the speed limit instead, which keeps the
    // acceleration control point between the start's and the profile's velocity points small. The cap
    // is the profile's (lowered when the fading start offset pushes a velocity point over vMax).
    if (startSpeed > speedCap * opt.vMax)
    {
        us *= speedCap * opt.vMax / startSpeed;
        startSpeed = speedCap * opt.vMax;
    }
    std::vector<Vec3> g{qs};
    g.insert(g.end(), input.begin() + static_cast<std::ptrdiff_t>(first), input.end());
    if ((g[1] - qs).norm() < 1e-6)
        throw std::runtime_error("BSplineTrajectory: the start's motion reaches waypoint 1 within the first "
                                 "knot interval; the path is too short for the start velocity");
    lead = us.norm() > 1e-9 &&
           std::acos(std::clamp(us.normalized().dot((g[1] - qs).normalized()), -1.0, 1.0)) > 1e-3;
    if (lead)
    {
        const Vec3 d = startSpeed > 1e-9 ? Vec3(us / startSpeed) : Vec3(v0.normalized());
        const Vec3 seg = g[1] - qs;
        const double theta = std::acos(std::clamp(d.dot(seg.normalized()), -1.0, 1.0));
        const double radius = 1.5 * startSpeed * startSpeed / (kLateralShare * acceleration);
        const double length =
            std::clamp(radius * std::tan(0.5 * std::min(theta, 2.5)), 0.02, 0.5 * seg.norm());
        g.insert(g.begin() + 1, qs + d * length);
    }
    return g;
}

bool BSplineTrajectory::Fit::validChord(const Vec3& a, const Vec3& b)
{
    if (!checking)
        return true;
    setState(*si, sa, a, 0.0);
    setState(*si, sb, b, 0.0);
    return si->isValid(sa) && si->isValid(sb) && si->checkMotion(sa, sb) &&
           (!clearanceChecker || keepsClearance(a, b));
}

std::vector<double> BSplineTrajectory::Fit::cornerTangents(const std::vector<Vec3>& g,
                                                           const std::vector<double>& scale, double vP,
                                                           double aP) const
{
    // Tangent length of each corner's arc: the radius that lets the corner be taken at vP with aP,
    // limited by the adjacent segments (shared with the neighbouring corners), times the refinement.
    const std::size_t m = g.size();
    std::vector<double> out(m, 0.0);
    const double fullRadius = vP * vP / (kLateralShare * aP);
    for (std::size_t i = 1; i + 1 < m; ++i)
    {
        const double inLen = (g[i] - g[i - 1]).norm();
        const double outLen = (g[i + 1] - g[i]).norm();
        const Vec3 a = (g[i] - g[i - 1]) / inLen;
        const Vec3 b = (g[i + 1] - g[i]) / outLen;
        const double theta = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
        if (theta > kPi - 1e-3)
            continue; // a reversal: stop and turn back
        const double shareIn = (i == 1) ? 1.0 : 0.5;
        const double shareOut = (i + 2 == m) ? 1.0 : 0.5;
        out[i] =
            scale[i] * std::min({fullRadius * std::tan(0.5 * theta), shareIn * inLen, shareOut * outLen});
    }
    return out;
}

bool BSplineTrajectory::Fit::startFits() const
{
    // The start's own derivative control points (fixed by the start state) within the limits.
    std::array<Vec3, 6> c;
    for (int k = 0; k < p; ++k)
    {
        const double g = (k - 0.5 * (p - 1)) * dt_;
        c[static_cast<std::size_t>(k)] =
            input[0] + v0 * g + 0.5 * a0 * g * g + js * (g * g * g / 6.0) + smoothing(g);
    }
    for (int k = 0; k + 1 < p; ++k)
        if ((c[static_cast<std::size_t>(k + 1)] - c[static_cast<std::size_t>(k)]).norm() > opt.vMax * dt_)
            return false;
    for (int k = 0; k + 2 < p; ++k)
        if ((c[static_cast<std::size_t>(k + 2)] - 2.0 * c[static_cast<std::size_t>(k + 1)] +
             c[static_cast<std::size_t>(k)])
                .norm() > opt.aMax * dt_ * dt_)
            return false;
    return true;
}

std::size_t BSplineTrajectory::Fit::chooseFirst(double fv, double fa)
{
    // The first waypoint from which the profile can follow the path from the start speed with the
    // profile's limits fv, fa (1 when the start is at rest, when the path's own first waypoint works, or
    // when none does: the fit then reports the start as infeasible), merging only along chords that are
    // valid motions (the reduced polyline has few waypoints; the first feasible one ends the search).
    js.setZero();
    spliceOf(dt_, qs, us);
    if (us.norm() <= 1e-9 || input.size() <= 2)
        return std::size_t{1};
    // The plain quadratic first; then a start that keeps turning at the start's lateral acceleration
    // (the jerk of a circle, -|a_lat|^2 / |v|^2 v: a constant acceleration vector held for (p - 1) / 2
    // knot intervals instead inflates the speed, and with it the start's velocity points, beyond vMax);
    // then that and braking.
    const double speed0 = v0.norm();
    const Vec3 lateral = speed0 > 1e-9 ? Vec3(a0 - a0.dot(v0) / (speed0 * speed0) * v0) : Vec3::Zero();
    const Vec3 circle = speed0 > 1e-9 ? Vec3(-lateral.squaredNorm() / (speed0 * speed0) * v0) : Vec3::Zero();
    const Vec3 back = speed0 > 1e-9 ? Vec3(-v0 / speed0) : Vec3::Zero();
    for (int level = startJerk ? 1 : 0; level < (startJerk ? 4 : 1); ++level)
    {
        js = level == 0 ? Vec3::Zero() : Vec3(circle + (level - 1) * 0.25 * opt.jMax * back);
        spliceOf(dt_, qs, us);
        if (level > 0 && us.dot(v0) <= 0.1 * speed0 * speed0)
            break; // braking would stop (or turn back) before the handover
        if (startJerk && !startFits())
            continue;
        for (std::size_t m = 1; m < input.size(); ++m)
        {
            double startSpeed = 0.0;
            std::vector<Vec3> g;
            try
            {
                g = geometry(startSpeed, fa * opt.aMax, m, fv);
            }
            catch (const std::runtime_error&)
            {
                continue;
            }
            const double aP = fa * opt.aMax;
            if (m > 1 && !(validChord(qs, g[1]) && (!lead || validChord(g[1], g[2]))))
                continue;
            const double vP = std::max(fv * opt.vMax, startSpeed);
            const RoundedPath rounded(g, cornerTangents(g, std::vector<double>(g.size(), 1.0), vP, aP));
            bool feasible = false;
            const SpeedProfile profile(rounded, vP, aP, startSpeed, feasible, &localScale, kScaleBin);
            if (feasible)
                return m;
        }
    }
    js.setZero();
    spliceOf(dt_, qs, us);
    return std::size_t{1};
}

bool BSplineTrajectory::Fit::mergeFurther(double& startSpeed, double aP)
{
    // The acceleration was lowered (jerk): merge onto the path further ahead if that works.
    const Vec3 jsBefore = js;
    const std::size_t again = chooseFirst(fv, fa);
    if (again == firstKept && js == jsBefore)
        return false;
    firstKept = again;
    w = geometry(startSpeed, aP, firstKept, fv);
    n = w.size();
    cornerScale.assign(n, 1.0);
    pinned.assign(n, false);
    return true;
}

void BSplineTrajectory::Fit::fitWithinLimits()
{
    // The fit within the limits for the current corners and knot interval.
    double startSpeed = 0.0;
    bool withinLimits = false;
    for (int attempt = 0; attempt < 60 && !withinLimits; ++attempt)
    {
        // The lead-in's corner is sized for the profile's current acceleration (lowered for the jerk).
        w = geometry(startSpeed, fa * opt.aMax, firstKept, fv);
        const double vP = std::max(fv * opt.vMax, startSpeed);
        const double aP = fa * opt.aMax;
        ell = cornerTangents(w, cornerScale, vP, aP);
        const RoundedPath rounded(w, ell);
        bool feasible = false;
        const SpeedProfile profile(rounded, vP, aP, startSpeed, feasible, &localScale, kScaleBin);
        if (!feasible && refinements_ == 0 && mergeFurther(startSpeed, aP))
        {
            --attempt;
            continue;
        }
        if (!feasible)
            throw StartInfeasible("BSplineTrajectory: cannot follow the path from start speed " +
                                  std::to_string(startSpeed) +
                                  " m/s within the limits (too short or too sharp to slow down)");
        sampleControlPoints(rounded, profile);
        withinLimits = bounds_.velocity <= opt.vMax && bounds_.acceleration <= opt.aMax &&
                       (!opt.limitJerk || bounds_.jerk <= opt.jMax);
        if (withinLimits)
            break;
        requireStartWithinLimits();
        lowerLimits(attempt, rounded, profile);
        const double minScale =
            localScale.empty() ? 1.0 : *std::min_element(localScale.begin(), localScale.end());
        if (fv < 0.05 || fa * minScale < 0.05)
            break;
    }
    if (!withinLimits)
        throw std::runtime_error("BSplineTrajectory: no fit within the limits (proved bounds v " +
                                 std::to_string(bounds_.velocity) + " m/s, a " +
                                 std::to_string(bounds_.acceleration) + " m/s^2, jerk " +
                                 std::to_string(bounds_.jerk) + " m/s^3)");
}

std::vector<std::pair<double, Vec3>> BSplineTrajectory::Fit::pauses(const RoundedPath& rounded,
                                                                    const SpeedProfile& profile) const
{
    // Pinned corners: the profile stops there (sharp corner) at time tc; the sampled curve holds the corner
    // from the first sample at or after tc for p samples, then resumes the profile at tc + dt (a pause in the
    // profile's time, so the samples are still those of a C^1 curve whose velocity is zero at the corner: the
    // difference argument for the bounds is unchanged).
    std::vector<std::pair<double, Vec3>> out;
    for (std::size_t c = 1; c + 1 < n; ++c)
        if (pinned[c] && std::isfinite(rounded.cornerS[c]))
        {
            const auto it = std::lower_bound(profile.s.begin(), profile.s.end(), rounded.cornerS[c] - 1e-9);
            const auto k = static_cast<std::size_t>(std::min<std::ptrdiff_t>(
                it - profile.s.begin(), static_cast<std::ptrdiff_t>(profile.s.size()) - 1));
            out.emplace_back(profile.t[k], w[c]);
        }
    std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    return out;
}

void BSplineTrajectory::Fit::sampleControlPoints(const RoundedPath& rounded, const SpeedProfile& profile)
{
    // Control point k sits at the Greville time g_k = (k - (p - 1) / 2) dt of the spline, so samples of a
    // curve there reproduce it. The first p points sample the start's quadratic, offset by the B-spline's
    // smoothing of a quadratic, -a0 (p + 1) dt^2 / 24, which makes position, velocity and acceleration at
    // t = 0 exactly p0, v0, a0 (all equal p0 for a start at rest: zero velocity and acceleration); the
    // offset fades out over the next points. The rest sample the profile, which starts at ts = g_{p-1} where
    // the quadratic ends.
    // A profile that is not finite, or that would need millions of control points, is a bug upstream;
    // refuse it rather than fill memory.
    if (!std::isfinite(profile.duration) || !(dt_ > 0.0) || profile.duration > 1e5 * dt_)
        throw std::runtime_error("BSplineTrajectory: time allocation failed (profile of " +
                                 std::to_string(profile.duration) + " s at knot interval " +
                                 std::to_string(dt_) + " s)");
    const std::vector<std::pair<double, Vec3>> stops = pauses(rounded, profile);
    ProfileCursor cursor(rounded, profile);
    const double ts = 0.5 * (p - 1) * dt_;
    const Vec3 offset = smoothing(ts);
    constexpr int fade = 10;
    control_.clear();
    const Vec3 end = w.back();
    std::size_t nextPause = 0;
    double shift = 0.0; // total pause so far (s of sample time)
    int hold = 0;
    sampleTau.clear();
    for (int k = 0;; ++k)
    {
        const double g = (k - 0.5 * (p - 1)) * dt_;
        if (k < p)
        {
            control_.push_back(input[0] + v0 * g + 0.5 * a0 * g * g + js * (g * g * g / 6.0) + smoothing(g));
            sampleTau.push_back(0.0);
            continue;
        }
        if (hold > 0)
        {
            control_.push_back(control_.back());
            sampleTau.push_back(sampleTau.back());
            --hold;
            continue;
        }
        const double tau = g - ts - shift;
        if (tau >= profile.duration)
            break;
        if (nextPause < stops.size() && tau >= stops[nextPause].first)
        {
            const double tc = stops[nextPause].first;
            control_.push_back(stops[nextPause].second);
            sampleTau.push_back(tc);
            hold = p - 1;
            // Sample k + p is the profile at tc + dt.
            shift += tau + static_cast<double>(p) * dt_ - (tc + dt_);
            ++nextPause;
            continue;
        }
        control_.push_back(cursor.at(tau) +
                           offset * std::max(0.0, 1.0 - static_cast<double>(k - p + 1) / fade));
        sampleTau.push_back(tau);
    }
    for (int c = 0; c < p; ++c)
    {
        control_.push_back(end);
        sampleTau.push_back(profile.duration);
    }
    traj.duration_ = static_cast<double>(static_cast<int>(control_.size()) - p) * dt_;
    traj.computeDerivativePoints();
}

void BSplineTrajectory::Fit::requireStartWithinLimits() const
{
    if (!(v0.norm() > 0.0 || a0.norm() > 0.0))
        return;
    // The first derivative control points are fixed by the start state; no time scaling helps them.
    double v = 0.0, a = 0.0;
    for (int i = 0; i + 1 < p; ++i)
        v = std::max(v, traj.derivative_[0][static_cast<std::size_t>(i)].norm());
    for (int i = 0; i + 2 < p; ++i)
        a = std::max(a, traj.derivative_[1][static_cast<std::size_t>(i)].norm());
    if (v > opt.vMax || a > opt.aMax)
        throw StartOutOfLimits(
            "BSplineTrajectory: start velocity " + str(v0) + " and acceleration " + str(a0) +
            " put the first derivative control points beyond the limits at knot interval " +
            std::to_string(dt_) + " s");
}

void BSplineTrajectory::Fit::lowerLimits(int attempt, const RoundedPath& rounded, const SpeedProfile& profile)
{
    if (bounds_.velocity > opt.vMax)
        fv *= 0.99 * opt.vMax / bounds_.velocity;
    if (bounds_.acceleration > opt.aMax)
        fa *= 0.99 * opt.aMax / bounds_.acceleration;
    if (opt.limitJerk && bounds_.jerk > opt.jMax)
    {
        if (!localJerk || attempt >= kLocalAttempts)
            fa *= 0.97 * opt.jMax / bounds_.jerk; // the local lowering did not converge
        else
            lowerJerkLocally(rounded, profile);
    }
}

void BSplineTrajectory::Fit::lowerJerkLocally(const RoundedPath& rounded, const SpeedProfile& profile)
{
    // Jerk control point i is the third difference of control points i..i+3: lower the bins that the
    // profile crosses between their sample times (one bin of margin).
    const auto arcAt = [&](double tau)
    {
        const auto it = std::upper_bound(profile.t.begin(), profile.t.end(), tau);
        const auto k = static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(
            it - profile.t.begin(), 1, static_cast<std::ptrdiff_t>(profile.t.size()) - 1));
        const double t0 = profile.t[k - 1], t1 = profile.t[k];
        const double u = t1 > t0 ? std::clamp((tau - t0) / (t1 - t0), 0.0, 1.0) : 0.0;
        return profile.s[k - 1] + u * (profile.s[k] - profile.s[k - 1]);
    };
    std::vector<double> lower(static_cast<std::size_t>(rounded.length / kScaleBin) + 2, 1.0);
    const std::vector<Vec3>& jerk = traj.derivative_[2];
    for (std::size_t i = 0; i < jerk.size(); ++i)
    {
        const double j = jerk[i].norm();
        if (j <= opt.jMax)
            continue;
        const double lo = arcAt(sampleTau[i]) - kScaleBin;
        const double hi = arcAt(sampleTau[std::min(i + 3, sampleTau.size() - 1)]) + kScaleBin;
        for (auto b = static_cast<std::size_t>(std::max(0.0, lo / kScaleBin));
             b < lower.size() && static_cast<double>(b) * kScaleBin <= hi; ++b)
            lower[b] = std::min(lower[b], 0.97 * opt.jMax / j);
    }
    if (localScale.size() < lower.size())
        localScale.resize(lower.size(), 1.0);
    for (std::size_t b = 0; b < lower.size(); ++b)
        localScale[b] *= lower[b];
}

std::size_t BSplineTrajectory::Fit::nearestCorner(const Vec3& x) const
{
    // The unpinned corner nearest to x, within its arc's tangent length + 1 m (0: none).
    std::size_t corner = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t c = 1; c + 1 < n; ++c)
    {
        const double d = (w[c] - x).norm();
        if (!pinned[c] && d < best && d <= ell[c] + 1.0)
        {
            best = d;
            corner = c;
        }
    }
    return corner;
}

BSplineTrajectory::Fit::Collisions BSplineTrajectory::Fit::checkCollisions()
{
    // Dense collision check: consecutive checked points are at most checkStep apart (the speed is at most
    // bounds_.velocity); the curve leaves the chord between them by at most aMax dt^2 / 8. Every colliding
    // sample is mapped to the corner nearest to it, so one pass refines all of them. With a safety
    // clearance, a chord between consecutive checked points that comes closer than the clearance bound
    // counts as a collision too.
    const double step = opt.checkStep / std::max(bounds_.velocity, 1e-6);
    const double count = std::ceil(traj.duration_ / step);
    if (!(count <= static_cast<double>(kMaxCheckSamples)))
        throw std::invalid_argument("BSplineTrajectory: checkStep " + std::to_string(opt.checkStep) +
                                    " m needs " + std::to_string(count) + " collision checks along the " +
                                    std::to_string(traj.duration_) + " s trajectory; at most " +
                                    std::to_string(kMaxCheckSamples) + " (raise checkStep)");
    const auto samples = static_cast<std::size_t>(count);
    const auto clear = [this](const Vec3& q) { return clearance(q); };
    Collisions c;
    c.refine.assign(n, false);
    Vec3 previous = Vec3::Zero();
    for (std::size_t i = 0; i <= samples; ++i)
    {
        const double t = std::min(traj.duration_, static_cast<double>(i) * step);
        const Vec3 v = traj.velocity(t);
        const Vec3 x = traj.position(t);
        setState(*si, sb, x, std::atan2(v.y(), v.x()));
        const bool collides = !si->isValid(sb) || (i > 0 && !si->checkMotion(sa, sb));
        const bool tooClose =
            !collides && clearanceChecker && i > 0 &&
            !segmentKeepsClearance(previous, x, clearanceBound, kClearanceStep, clear, c.lowestClearance);
        previous = x;
        c.collided = c.collided || collides;
        if (collides || tooClose)
        {
            if (c.collisionTime < 0.0)
                c.collisionTime = t;
            const std::size_t corner = nearestCorner(x);
            if (corner != 0)
                c.refine[corner] = true;
            else
                c.needFinerKnots = true;
        }
        std::swap(sa, sb);
    }
    return c;
}

bool BSplineTrajectory::Fit::refine(const Collisions& c)
{
    // Refine the corners nearest to the collisions (shrink the arc; a sharp one is pinned), else pin every
    // corner once (the curve is then the polyline, whose chords are valid motions, apart from the start's
    // motion), else the knot interval.
    const bool exhausted = refinements_ >= opt.maxRefinements || (c.needFinerKnots && dt_ < 0.02);
    if (exhausted && allPinned && !c.collided)
    {
        OMPL_WARN("BSplineTrajectory: the curve keeps a clearance of %.3f m, below the bound %.3f m, near "
                  "t = %.3f s after %u refinements",
                  c.lowestClearance, clearanceBound, c.collisionTime, refinements_);
        return false;
    }
    if (exhausted && allPinned)
        throw std::runtime_error(
            "BSplineTrajectory: the fitted curve collides at t = " + std::to_string(c.collisionTime) +
            " s, position " + str(traj.position(c.collisionTime)) + " after " + std::to_string(refinements_) +
            " refinements (is the path itself valid, with clearance?)");
    ++refinements_;
    const std::size_t leadCorner = lead ? 1 : 0;
    if ((c.needFinerKnots || exhausted) && !allPinned)
    {
        for (std::size_t k = 1; k + 1 < n; ++k)
            if (k != leadCorner)
            {
                cornerScale[k] = 0.0;
                pinned[k] = true;
            }
        allPinned = true;
        OMPL_DEBUG("BSplineTrajectory: collision at t = %.3f s, pinning every corner", c.collisionTime);
        return true;
    }
    for (std::size_t k = 1; k + 1 < n; ++k)
        if (c.refine[k])
        {
            if (cornerScale[k] == 0.0 && k != leadCorner)
                pinned[k] = true;
            cornerScale[k] *= 0.25;
            if (cornerScale[k] < 0.01)
                cornerScale[k] = 0.0;
        }
    if (c.needFinerKnots)
        dt_ *= 0.5;
    OMPL_DEBUG("BSplineTrajectory: collision at t = %.3f s, refining %zu corners%s", c.collisionTime,
               static_cast<std::size_t>(std::count(c.refine.begin(), c.refine.end(), true)),
               c.needFinerKnots ? " and the knot interval" : "");
    return true;
}

void BSplineTrajectory::computeDerivativePoints()
{
    const std::vector<Vec3>* prev = &control_;
    double* maxima[3] = {&bounds_.velocity, &bounds_.acceleration, &bounds_.jerk};
    for (auto& d : derivative_)
    {
        const std::size_t k = static_cast<std::size_t>(&d - derivative_);
        d.resize(prev->size() - 1);
        for (std::size_t i = 0; i + 1 < prev->size(); ++i)
            d[i] = ((*prev)[i + 1] - (*prev)[i]) / dt_;
        *maxima[k] = maxNorm(d);
        prev = &d;
    }
}

Eigen::Vector3d BSplineTrajectory::evaluate(const std::vector<Eigen::Vector3d>& points, unsigned order,
                                            double t) const
{
    // De Boor's recursion on the uniform knots u_i = order + i of the order-th derivative spline (degree
    // q = p - order); the curve's domain is u in [p, n + 1], t = (u - p) dt.
    const int q = static_cast<int>(degree_) - static_cast<int>(order);
    const int m = static_cast<int>(points.size()) - 1;
    const double u = static_cast<double>(degree_) + std::clamp(t, 0.0, duration_) / dt_;
    const double x = u - static_cast<double>(order);
    const int k = std::clamp(static_cast<int>(std::floor(x)), q, m);
    std::array<Vec3, 6> d;
    for (int j = 0; j <= q; ++j)
        d[static_cast<std::size_t>(j)] = points[static_cast<std::size_t>(j + k - q)];
    for (int r = 1; r <= q; ++r)
        for (int j = q; j >= r; --j)
        {
            const double alpha = (x - static_cast<double>(j + k - q)) / static_cast<double>(q + 1 - r);
            d[static_cast<std::size_t>(j)] =
                (1.0 - alpha) * d[static_cast<std::size_t>(j - 1)] + alpha * d[static_cast<std::size_t>(j)];
        }
    return d[static_cast<std::size_t>(q)];
}

Eigen::Vector3d BSplineTrajectory::position(double t) const
{
    return evaluate(control_, 0, t);
}

Eigen::Vector3d BSplineTrajectory::velocity(double t) const
{
    return evaluate(derivative_[0], 1, t);
}

Eigen::Vector3d BSplineTrajectory::acceleration(double t) const
{
    return evaluate(derivative_[1], 2, t);
}

Eigen::Vector3d BSplineTrajectory::jerk(double t) const
{
    return evaluate(derivative_[2], 3, t);
}

void BSplineTrajectory::computeYawTable()
{
    // every 5 ms, or for a trajectory over 22 minutes (a crawl along a long path) kMaxYawSamples in all
    yawStep_ = std::max(kYawStep, duration_ / static_cast<double>(kMaxYawSamples));
    const auto count =
        std::min(kMaxYawSamples, static_cast<std::size_t>(std::floor(duration_ / yawStep_))) + 1;
    heldYaw_.assign(count, std::numeric_limits<double>::quiet_NaN());
    double last = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 0; i < count; ++i)
    {
        const Vec3 v = velocity(static_cast<double>(i) * yawStep_);
        if (std::hypot(v.x(), v.y()) > 1e-3)
            last = std::atan2(v.y(), v.x());
        heldYaw_[i] = last;
    }
    double ahead = 0.0;
    for (std::size_t i = count; i-- > 0;)
    {
        if (std::isnan(heldYaw_[i]))
            heldYaw_[i] = ahead;
        else
            ahead = heldYaw_[i];
    }
}

double BSplineTrajectory::yaw(double t) const
{
    const double tc = std::clamp(t, 0.0, duration_);
    const Vec3 v = velocity(tc);
    if (std::hypot(v.x(), v.y()) > 1e-3)
        return std::atan2(v.y(), v.x());
    const auto i = std::min(heldYaw_.size() - 1, static_cast<std::size_t>(tc / yawStep_));
    return heldYaw_[i];
}

std::vector<BSplineTrajectory::Sample> BSplineTrajectory::sample(double rate) const
{
    args::requirePositive("BSplineTrajectory::sample", "sample rate", rate);
    std::vector<Sample> out;
    const auto count = static_cast<std::size_t>(std::floor(duration_ * rate));
    out.reserve(count + 2);
    for (std::size_t i = 0; i <= count + 1; ++i)
    {
        const double t = std::min(duration_, static_cast<double>(i) / rate);
        if (!out.empty() && t <= out.back().t)
            break;
        out.push_back({t, position(t), velocity(t), acceleration(t), jerk(t), yaw(t)});
    }
    return out;
}

std::vector<double> BSplineTrajectory::knotTimes() const
{
    std::vector<double> times;
    const auto spans = static_cast<std::size_t>(std::lround(duration_ / dt_));
    for (std::size_t i = 0; i <= spans; ++i)
        times.push_back(static_cast<double>(i) * dt_);
    return times;
}

} // namespace ompl_mav
