#include <ompl_mav/collision/SphereTracing.h>
#include <ompl_mav/smoothing/ILQRSmoother.h>

#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/environment/TiledInstanceMap.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace ompl_mav
{
namespace
{
using State = QuadrotorModel::State;
using Control = QuadrotorModel::Control;
constexpr double degenerateLength = 1e-9;
/** Largest acceleration at a join between windows, as a share of g. */
constexpr double maxJoinAcceleration = 0.5;
/** Clearance (m, beyond the vehicle radius) the obstacle distances must show along a shortcut before the
 *  motion validator is asked; motion validators check a slightly inflated vehicle (half their step). */
constexpr double shortcutClearance = 0.05;
/** How far (m) a window's or a shortcut's clearance may fall below min(safety clearance, its input's). */
constexpr double clearanceTolerance = 0.01;
/** Smallest step (m) of the walks that bound the clearance along a segment. */
constexpr double clearanceStep = 0.002;

std::string metres(double value)
{
    char text[32];
    std::snprintf(text, sizeof text, "%.3f m", value);
    return text;
}

/**
 * The initial guess of a window's controls: a closed-loop rollout of the model that tracks the cut corner
 * (the quadratic Bezier a -> corner -> b at constant speed along it) with a cascaded controller, position
 * PD to a commanded acceleration, its thrust direction by differential flatness, attitude PD to body
 * torques, mixed into rotor forces and clamped to their bounds. The open-loop replay of these controls is
 * the same rollout, so the solver starts from a trajectory that already turns the corner and ends near
 * the window's end state, instead of from straight flight that misses it by metres.
 */
void trackingGuess(const QuadrotorModel& model, const State& x0, const Eigen::Vector3d& a,
                   const Eigen::Vector3d& corner, const Eigen::Vector3d& b, const double* arcLength,
                   int arcSamples, unsigned steps, double dt, ILQRSolver::Controls& guess)
{
    const auto& prm = model.parameters();
    constexpr double kp = 4.0, kd = 2.8;    // position loop, ~2 rad/s
    constexpr double kr = 100.0, kw = 16.0; // attitude loop, ~10 rad/s
    const double total = arcLength[arcSamples];
    const double speed = total / (steps * dt);
    const Eigen::Vector3d second = 2.0 * (a - 2.0 * corner + b);
    State x = x0;
    guess.resize(steps);
    for (unsigned k = 0; k < steps; ++k)
    {
        // Bezier parameter at arc length speed * t, by linear interpolation of the arc-length table.
        const double sigma = std::min(total, speed * k * dt);
        int j = 0;
        while (j + 1 < arcSamples && arcLength[j + 1] < sigma)
            ++j;
        const double span = arcLength[j + 1] - arcLength[j];
        const double tau = (j + (span > 0.0 ? (sigma - arcLength[j]) / span : 0.0)) / arcSamples;
        const Eigen::Vector3d pd = (1 - tau) * (1 - tau) * a + 2 * tau * (1 - tau) * corner + tau * tau * b;
        const Eigen::Vector3d d1 = 2.0 * (1 - tau) * (corner - a) + 2.0 * tau * (b - corner);
        const double d1n = std::max(d1.norm(), degenerateLength);
        const Eigen::Vector3d tangent = d1 / d1n;
        const Eigen::Vector3d vd = speed * tangent;
        const Eigen::Vector3d ad = speed * speed * (second - second.dot(tangent) * tangent) / (d1n * d1n);

        const Eigen::Vector3d p = x.head<3>(), v = x.segment<3>(3), w = x.segment<3>(9);
        const Eigen::Vector3d command = ad + kp * (pd - p) + kd * (vd - v);
        double unused = 0.0;
        const State desired = model.flatState(v, command, unused);
        const Eigen::Matrix3d r = QuadrotorModel::rotation(x.segment<3>(6));
        const Eigen::Matrix3d rd = QuadrotorModel::rotation(desired.segment<3>(6));
        const Eigen::Matrix3d e = r.transpose() * rd - rd.transpose() * r;
        const Eigen::Vector3d attitudeError(0.5 * e(2, 1), 0.5 * e(0, 2), 0.5 * e(1, 0));
        Eigen::Vector3d force = prm.mass * command + prm.dragCoefficient * v;
        force.z() += prm.mass * prm.gravity;
        const double thrust = std::max(0.0, force.dot(r.col(2)));
        const Eigen::Vector3d torque = prm.inertia * (kr * attitudeError - kw * w) + w.cross(prm.inertia * w);
        const double rho = prm.armLength, km = prm.momentConstant;
        const double s13 = 0.5 * (thrust + torque.z() / km), s24 = 0.5 * (thrust - torque.z() / km);
        Control u;
        u << 0.5 * (s13 - torque.y() / rho), 0.5 * (s24 + torque.x() / rho), 0.5 * (s13 + torque.y() / rho),
            0.5 * (s24 - torque.x() / rho);
        u = u.cwiseMax(prm.minRotorForce).cwiseMin(prm.maxRotorForce);
        guess[k] = u;
        x = model.step(x, u, dt);
    }
}
} // namespace

ILQRSmoother::ILQRSmoother(const ompl::base::SpaceInformationPtr& si, const QuadrotorModel& model)
    : si_(si), solver_(model)
{
    if (!si_)
        throw std::invalid_argument("ILQRSmoother: the SpaceInformation is null");
    const auto& space = si_->getStateSpace();
    isSE3_ = space->getType() == ompl::base::STATE_SPACE_SE3;
}

ILQRSmoother::~ILQRSmoother() = default;

void ILQRSmoother::setCruiseSpeed(double speed)
{
    cruiseSpeed_ = args::requirePositive("ILQRSmoother::setCruiseSpeed", "speed", speed);
}

void ILQRSmoother::setTimeStep(double dt)
{
    dt_ = args::requirePositive("ILQRSmoother::setTimeStep", "dt", dt);
}

void ILQRSmoother::setOutputSubsteps(unsigned substeps)
{
    if (substeps == 0)
        throw std::invalid_argument("ILQRSmoother::setOutputSubsteps: at least one state per step is needed");
    outputSubsteps_ = substeps;
}

void ILQRSmoother::setMaxWindowHalfLength(double length)
{
    // +inf is allowed: windows from midpoint to midpoint.
    if (!(length > 0.0))
        args::fail("ILQRSmoother::setMaxWindowHalfLength", "length", "> 0", length);
    maxHalfLength_ = length;
}

void ILQRSmoother::setSnapTolerance(double tolerance)
{
    snapTolerance_ = args::requireNonNegative("ILQRSmoother::setSnapTolerance", "tolerance", tolerance);
}

void ILQRSmoother::setMaxAttempts(unsigned attempts)
{
    if (attempts == 0)
        throw std::invalid_argument("ILQRSmoother::setMaxAttempts: at least one attempt is needed");
    maxAttempts_ = attempts;
}

void ILQRSmoother::setSafetyClearance(double clearance)
{
    safety_ = args::requireNonNegative("ILQRSmoother::setSafetyClearance", "clearance", clearance);
}

double ILQRSmoother::clearanceAt(const Eigen::Vector3d& p) const
{
    if (clearanceChecker_)
        return clearanceChecker_->exactCentreDistance(p) - clearanceRadius_;
    if (clearanceDistance_)
        return clearanceDistance_->distance(p) - clearanceRadius_;
    return std::numeric_limits<double>::infinity();
}

void ILQRSmoother::setRobotRadius(double radius)
{
    robotRadius_ = args::requireNonNegative("ILQRSmoother::setRobotRadius", "radius", radius);
}

double ILQRSmoother::getRobotRadius() const
{
    if (robotRadius_ >= 0.0)
        return robotRadius_;
    auto checker = std::dynamic_pointer_cast<const OctoMapValidityChecker>(si_->getStateValidityChecker());
    return checker ? checker->robotRadius() : 0.0;
}

std::size_t ILQRSmoother::acceptedWindows() const
{
    return static_cast<std::size_t>(std::count_if(windows_.begin(), windows_.end(),
                                                  [](const Window& w) { return w.statistics.accepted; }));
}

unsigned ILQRSmoother::totalIterations() const
{
    unsigned total = 0;
    for (const Window& w : windows_)
        total += w.statistics.iterations;
    return total;
}

const ObstacleDistance* ILQRSmoother::prepareDistance()
{
    if (distance_)
        return distance_.get();
    auto checker = std::dynamic_pointer_cast<const OctoMapValidityChecker>(si_->getStateValidityChecker());
    if (!checker)
        return nullptr;
    if (!defaultMap_)
        defaultMap_ = std::make_unique<TiledInstanceMap>();
    // The reach covers the obstacle term's cutoff from the vehicle's surface, and a voxel's half diagonal
    // (voxels are taken by their centres).
    defaultMap_->reset(checker->treePtr(), std::max(weights_.obstacleCutoff, safety_) + getRobotRadius() +
                                               checker->tree().getResolution());
    return defaultMap_.get();
}

Eigen::Vector3d ILQRSmoother::position(const ompl::base::State* state) const
{
    if (isSE3_)
    {
        const auto* se3 = state->as<ompl::base::SE3StateSpace::StateType>();
        return Eigen::Vector3d(se3->getX(), se3->getY(), se3->getZ());
    }
    const double* v = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
    return Eigen::Vector3d(v[0], v[1], v[2]);
}

void ILQRSmoother::writeState(const Eigen::Vector3d& p, const Eigen::Vector3d& attitude,
                              ompl::base::State* state) const
{
    if (isSE3_)
    {
        auto* s = state->as<ompl::base::SE3StateSpace::StateType>();
        s->setXYZ(p.x(), p.y(), p.z());
        const Eigen::Quaterniond q = QuadrotorModel::quaternion(attitude);
        s->rotation().x = q.x();
        s->rotation().y = q.y();
        s->rotation().z = q.z();
        s->rotation().w = q.w();
    }
    else
    {
        double* v = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
        v[0] = p.x();
        v[1] = p.y();
        v[2] = p.z();
    }
}

bool ILQRSmoother::smooth(ompl::geometric::PathGeometric& path)
{
    return smooth(path, ompl::base::plannerNonTerminatingCondition());
}

namespace
{
/** Window geometry: ends a (on the incoming segment) and b (on the outgoing one), and the curvature
 *  vectors (1/m) of the cut corner, the quadratic Bezier a -> P_i -> b, at both ends. */
struct Corner
{
    bool degenerate{true};
    Eigen::Vector3d u1, u2, a, b, curvatureIn, curvatureOut;
    double h1{0.0}, h2{0.0};
};

/** One window's end states, and the trim states and forces of straight flight along its two segments. */
struct Ends
{
    State x0, goal, trimIn, trimOut;
    double forceIn{0.0}, forceOut{0.0};
};

constexpr int arcSamples = 32;
} // namespace

/** The state one smooth() call shares between its steps. */
struct ILQRSmoother::Pass
{
    explicit Pass(const ompl::base::SpaceInformationPtr& si) : out(si) {}

    /** The path the waypoints index: the input path, or its subdivision when shortcutting. */
    const ompl::geometric::PathGeometric* input{nullptr};
    /** The windows' waypoints (positions), and their indices in *input. */
    std::vector<Eigen::Vector3d> points;
    std::vector<std::size_t> kept;
    /** With a safety clearance and the shortcut: for each kept chord kept[k] -> kept[k + 1], the least
     *  clearance (at most the safety clearance) of the input segments it replaces (-inf: not known, the
     *  chord is an input segment). */
    std::vector<double> chordInputClearance;
    bool keepClearance{false};
    std::vector<Corner> corners;
    /** The acceleration (m/s^2) the vehicle has where window i starts (in) and ends (out). */
    std::vector<Eigen::Vector3d> accelerationIn, accelerationOut;
    /** The current window's ends, reference, initial guess and the arc-length table of its cut corner. */
    Ends ends;
    ILQRSolver::States reference;
    ILQRSolver::Controls guess;
    double arcLength[arcSamples + 1];
    /** The output path, a scratch state and the current window's output states. */
    ompl::geometric::PathGeometric out;
    ompl::base::State* scratch{nullptr};
    std::vector<ompl::base::State*> trial;
};

namespace
{
/** The corner geometry of every interior waypoint (windows at most maxHalfLength m on each side). */
void cornerGeometry(const std::vector<Eigen::Vector3d>& points, double maxHalfLength,
                    std::vector<Corner>& corners)
{
    const std::size_t n = points.size();
    corners.assign(n, Corner());
    for (std::size_t i = 1; i + 1 < n; ++i)
    {
        Corner& g = corners[i];
        const Eigen::Vector3d d1 = points[i] - points[i - 1];
        const Eigen::Vector3d d2 = points[i + 1] - points[i];
        const double l1 = d1.norm(), l2 = d2.norm();
        if (l1 < degenerateLength || l2 < degenerateLength)
            continue;
        g.degenerate = false;
        g.u1 = d1 / l1;
        g.u2 = d2 / l2;
        g.h1 = std::min(0.5 * l1, maxHalfLength);
        g.h2 = std::min(0.5 * l2, maxHalfLength);
        g.a = points[i] - g.h1 * g.u1;
        g.b = points[i] + g.h2 * g.u2;
        const Eigen::Vector3d second = 2.0 * (g.a - 2.0 * points[i] + g.b);
        g.curvatureIn = (second - second.dot(g.u1) * g.u1) / (4.0 * g.h1 * g.h1);
        g.curvatureOut = (second - second.dot(g.u2) * g.u2) / (4.0 * g.h2 * g.h2);
    }
}

/**
 * The accelerations at the window ends. Where two windows meet at a segment's midpoint, both use the mean
 * of their corners' curvatures there (times v^2, at most `limit` m/s^2), so a run of turns the same way
 * keeps turning through the join instead of straightening out between corners, and an S-bend passes
 * through zero; elsewhere (next to a straight part) it is zero.
 */
void joinAccelerations(const std::vector<Corner>& corners, double v, double limit, bool curved,
                       std::vector<Eigen::Vector3d>& in, std::vector<Eigen::Vector3d>& out)
{
    const std::size_t n = corners.size();
    in.assign(n, Eigen::Vector3d::Zero());
    out.assign(n, Eigen::Vector3d::Zero());
    if (!curved)
        return;
    for (std::size_t i = 1; i + 2 < n; ++i)
    {
        const Corner& g = corners[i];
        const Corner& h = corners[i + 1];
        if (g.degenerate || h.degenerate || (g.b - h.a).norm() > degenerateLength)
            continue;
        Eigen::Vector3d acc = 0.5 * v * v * (g.curvatureOut + h.curvatureIn);
        if (acc.norm() > limit)
            acc *= limit / acc.norm();
        out[i] = acc;
        in[i + 1] = acc;
    }
}

/** Arc length at samples j / samples, j = 0 .. samples, of the quadratic Bezier a -> corner -> b. */
void bezierArcLength(const Eigen::Vector3d& a, const Eigen::Vector3d& corner, const Eigen::Vector3d& b,
                     int samples, double* arcLength)
{
    arcLength[0] = 0.0;
    Eigen::Vector3d previous = a;
    for (int j = 1; j <= samples; ++j)
    {
        const double t = static_cast<double>(j) / samples;
        const Eigen::Vector3d q = (1 - t) * (1 - t) * a + 2 * t * (1 - t) * corner + t * t * b;
        arcLength[j] = arcLength[j - 1] + (q - previous).norm();
        previous = q;
    }
}
} // namespace

bool ILQRSmoother::smooth(ompl::geometric::PathGeometric& path,
                          const ompl::base::PlannerTerminationCondition& ptc)
{
    windows_.clear();
    activeDistance_ = nullptr;
    const auto& space = si_->getStateSpace();
    const bool isR3 = space->getType() == ompl::base::STATE_SPACE_REAL_VECTOR && space->getDimension() == 3;
    if (!isR3 && !isSE3_)
        throw std::invalid_argument("ILQRSmoother: state space '" + space->getName() +
                                    "' is neither RealVectorStateSpace(3) nor SE3StateSpace");
    if (path.getStateCount() < 3)
        return false;

    Pass pass(si_);
    pass.points = waypoints(path);
    // The waypoints the windows use: all of them, or those left by the greedy shortcut. The shortcut
    // chooses among the waypoints and the midpoints of the segments between them (OMPL's subdivide()),
    // so a shortcut may also leave a segment half-way.
    ompl::geometric::PathGeometric candidates(si_);
    pass.input = &path;
    if (shortcutFirst_)
    {
        candidates = path;
        for (unsigned d = 0; d < shortcutSubdivisions_; ++d)
            candidates.subdivide();
        pass.input = &candidates;
        pass.points.resize(candidates.getStateCount());
        for (std::size_t i = 0; i < pass.points.size(); ++i)
            pass.points[i] = position(candidates.getState(i));
    }
    pass.kept.resize(pass.points.size());
    for (std::size_t i = 0; i < pass.kept.size(); ++i)
        pass.kept[i] = i;
    const bool band = safety_ > 0.0 && weights_.safetyBand > 0.0;
    activeDistance_ = weights_.obstacle > 0.0 || band ? prepareDistance() : nullptr;
    selectClearanceSource();
    pass.keepClearance = clearanceChecker_ || clearanceDistance_;
    if (shortcutFirst_)
        shortcut(pass);
    pass.chordInputClearance.resize(pass.kept.size() - 1, -std::numeric_limits<double>::infinity());
    const std::size_t n = pass.kept.size();
    {
        std::vector<Eigen::Vector3d> reduced(n);
        for (std::size_t i = 0; i < n; ++i)
            reduced[i] = pass.points[pass.kept[i]];
        pass.points.swap(reduced);
    }
    if (n < 3)
    {
        if (n == path.getStateCount())
            return false;
        ompl::geometric::PathGeometric shortcut(si_);
        for (std::size_t i : pass.kept)
            shortcut.append(pass.input->getState(i));
        path = shortcut;
        return true;
    }
    return smoothWindows(pass, path, ptc);
}

std::vector<Eigen::Vector3d> ILQRSmoother::waypoints(const ompl::geometric::PathGeometric& path) const
{
    std::vector<Eigen::Vector3d> points(path.getStateCount());
    for (std::size_t i = 0; i < points.size(); ++i)
    {
        const ompl::base::State* s = path.getState(i);
        bool finite;
        if (isSE3_)
        {
            const auto* se3 = s->as<ompl::base::SE3StateSpace::StateType>();
            points[i] = Eigen::Vector3d(se3->getX(), se3->getY(), se3->getZ());
            const auto& r = se3->rotation();
            finite = points[i].allFinite() && std::isfinite(r.x) && std::isfinite(r.y) &&
                     std::isfinite(r.z) && std::isfinite(r.w);
        }
        else
        {
            const double* v = s->as<ompl::base::RealVectorStateSpace::StateType>()->values;
            points[i] = Eigen::Vector3d(v[0], v[1], v[2]);
            finite = points[i].allFinite();
        }
        if (!finite)
            throw std::invalid_argument("ILQRSmoother::smooth: state " + std::to_string(i) +
                                        " of the path is not finite");
    }
    return points;
}

void ILQRSmoother::selectClearanceSource()
{
    // The clearance source of the safety checks (none without a safety clearance).
    clearanceChecker_ = nullptr;
    clearanceDistance_ = nullptr;
    if (!(safety_ > 0.0))
        return;
    const auto* checker = OctoMapValidityChecker::of(*si_);
    if (checker && checker->isSphere())
    {
        clearanceChecker_ = checker;
        clearanceRadius_ = checker->robotRadius();
    }
    else if (distance_)
    {
        clearanceDistance_ = distance_.get();
        clearanceRadius_ = getRobotRadius();
    }
}

std::vector<double> ILQRSmoother::segmentClearances(const std::vector<Eigen::Vector3d>& points) const
{
    const auto clearance = [this](const Eigen::Vector3d& p) { return clearanceAt(p); };
    std::vector<double> out(points.size() - 1);
    for (std::size_t k = 0; k + 1 < points.size(); ++k)
        out[k] = segmentClearanceMinimum(points[k], points[k + 1], safety_, clearanceStep, clearance);
    return out;
}

void ILQRSmoother::shortcut(Pass& pass) const
{
    const std::vector<Eigen::Vector3d>& points = pass.points;
    const ompl::geometric::PathGeometric& input = *pass.input;
    const bool keepClearance = pass.keepClearance;
    const auto clearance = [this](const Eigen::Vector3d& p) { return clearanceAt(p); };
    // A straight motion is tried only when the obstacle distances show it clear (sphere tracing: every
    // point of the segment within the traced distances is clear of the obstacles by the vehicle radius
    // plus shortcutClearance). The motion validator has the final word on every motion the shortcut
    // keeps.
    const double radius = getRobotRadius();
    // With the default distances, the pre-screen asks the checker's OcTree directly (an exact
    // branch-and-bound search), so the chords it tries build no maps.
    const auto checker =
        distance_ ? nullptr
                  : std::dynamic_pointer_cast<const OctoMapValidityChecker>(si_->getStateValidityChecker());
    auto blocked = [&](const Eigen::Vector3d& from, const Eigen::Vector3d& to)
    {
        if (!activeDistance_)
            return false;
        const auto clearance = [&](const Eigen::Vector3d& p)
        { return (checker ? checker->centreDistance(p) : activeDistance_->distance(p)) - radius; };
        return sphereTraceFreeFraction(from, to, shortcutClearance, clearance, clearance) < 1.0;
    };
    // With a safety clearance, a shortcut over segments from .. far - 1 must keep min(safety, their least
    // clearance) minus the tolerance.
    const std::vector<double> segmentClearance =
        keepClearance ? segmentClearances(points) : std::vector<double>();
    double unused = 0.0;
    auto keeps = [&](std::size_t from, std::size_t to, double least)
    {
        return !keepClearance || segmentKeepsClearance(points[from], points[to], least - clearanceTolerance,
                                                       clearanceStep, clearance, unused);
    };
    std::vector<std::size_t>& kept = pass.kept;
    kept.assign(1, 0);
    while (kept.back() + 1 < points.size())
    {
        const std::size_t from = kept.back();
        std::size_t far = from + 1;
        // The least clearance (capped at the safety clearance) of the segments from .. far - 1.
        double least = keepClearance ? segmentClearance[from] : 0.0;
        const auto extend = [&]()
        {
            const double next = keepClearance ? std::min(least, segmentClearance[far]) : 0.0;
            if (!keeps(from, far + 1, next))
                return false;
            least = next;
            return true;
        };
        if (activeDistance_)
        {
            // The farthest waypoint before the first one the distances show blocked, confirmed by the
            // motion validator (stepping back while it disagrees): one validator call per shortcut in
            // the usual case, instead of one per waypoint tried.
            while (far + 1 < points.size() && !blocked(points[from], points[far + 1]) && extend())
                ++far;
            while (far > from + 1 && !si_->checkMotion(input.getState(from), input.getState(far)))
                --far;
        }
        else
            while (far + 1 < points.size() && extend() &&
                   si_->checkMotion(input.getState(from), input.getState(far + 1)))
                ++far;
        if (keepClearance)
        {
            least = segmentClearance[from];
            for (std::size_t k = from + 1; k < far; ++k)
                least = std::min(least, segmentClearance[k]);
            pass.chordInputClearance.push_back(least);
        }
        kept.push_back(far);
    }
}

bool ILQRSmoother::smoothWindows(Pass& pass, ompl::geometric::PathGeometric& path,
                                 const ompl::base::PlannerTerminationCondition& ptc)
{
    const std::size_t n = pass.kept.size();
    cost_.setObstacles(activeDistance_, getRobotRadius(), safety_);
    cornerGeometry(pass.points, maxHalfLength_, pass.corners);
    joinAccelerations(pass.corners, cruiseSpeed_, maxJoinAcceleration * solver_.model().parameters().gravity,
                      curvedJoins_, pass.accelerationIn, pass.accelerationOut);

    pass.out.append(pass.input->getState(0));
    pass.scratch = si_->allocState();
    bool changed = false;
    windows_.resize(n - 2);
    for (std::size_t i = 1; i + 1 < n; ++i)
        changed = smoothWindow(pass, i, ptc) || changed;
    appendInput(pass, n - 1);
    si_->freeStates(pass.trial);
    si_->freeState(pass.scratch);

    const std::size_t rejected = windows_.size() - acceptedWindows();
    if (rejected > 0)
        OMPL_INFORM("ILQRSmoother: %zu of %zu windows kept their input", rejected, windows_.size());
    if (changed || n != path.getStateCount())
    {
        path = pass.out;
        return true;
    }
    return false;
}

void ILQRSmoother::appendPoint(Pass& pass, const Eigen::Vector3d& p, const Eigen::Vector3d& attitude) const
{
    writeState(p, attitude, pass.scratch);
    if (si_->distance(pass.out.getState(pass.out.getStateCount() - 1), pass.scratch) > degenerateLength)
        pass.out.append(pass.scratch);
}

void ILQRSmoother::appendInput(Pass& pass, std::size_t i) const
{
    const ompl::base::State* state = pass.input->getState(pass.kept[i]);
    if (si_->distance(pass.out.getState(pass.out.getStateCount() - 1), state) > degenerateLength)
        pass.out.append(state);
}

void ILQRSmoother::keepInput(Pass& pass, std::size_t i) const
{
    appendPoint(pass, pass.corners[i].a, pass.ends.x0.segment<3>(6));
    appendInput(pass, i);
    appendPoint(pass, pass.corners[i].b, pass.ends.goal.segment<3>(6));
}

bool ILQRSmoother::smoothWindow(Pass& pass, std::size_t i, const ompl::base::PlannerTerminationCondition& ptc)
{
    Window& window = windows_[i - 1];
    WindowStatistics& stats = window.statistics;
    stats.waypoint = pass.kept[i];
    const Corner& g = pass.corners[i];
    if (g.degenerate)
    {
        stats.rejection = "zero-length segment";
        appendInput(pass, i);
        return false;
    }
    windowEnds(pass, i);
    if (ptc())
    {
        stats.rejection = "not attempted: termination condition";
        keepInput(pass, i);
        return false;
    }
    const unsigned steps = windowProblem(pass, i);
    stats.steps = steps;
    solveWindow(pass, i, steps, ptc);
    if (!stats.accepted)
    {
        OMPL_DEBUG("ILQRSmoother: window at waypoint %zu keeps its input (%s)", i, stats.rejection.c_str());
        keepInput(pass, i);
        return false;
    }
    for (unsigned k = 0; k <= steps * outputSubsteps_; ++k)
        if (si_->distance(pass.out.getState(pass.out.getStateCount() - 1), pass.trial[k]) > degenerateLength)
            pass.out.append(pass.trial[k]);
    return true;
}

void ILQRSmoother::windowEnds(Pass& pass, std::size_t i) const
{
    // The reference's attitude is that of straight flight along each segment (the attitude term then
    // costs the lateral acceleration, i.e. the curvature); the window's end states carry the joins'.
    const QuadrotorModel& model = solver_.model();
    const double v = cruiseSpeed_;
    const Corner& g = pass.corners[i];
    Ends& e = pass.ends;
    double unused = 0.0;
    e.trimIn = model.trimState(v * g.u1, e.forceIn);
    e.trimIn.head<3>() = g.a;
    e.trimOut = model.trimState(v * g.u2, e.forceOut);
    e.trimOut.head<3>() = g.b;
    e.x0 = model.flatState(v * g.u1, pass.accelerationIn[i], unused);
    e.x0.head<3>() = g.a;
    e.goal = model.flatState(v * g.u2, pass.accelerationOut[i], unused);
    e.goal.head<3>() = g.b;
}

unsigned ILQRSmoother::windowProblem(Pass& pass, std::size_t i) const
{
    const Ends& ends = pass.ends;
    // The horizon is the time the corner takes at cruise speed once it is cut: the length of the
    // quadratic Bezier a -> P_i -> b (which has the window's end tangents), not of the polyline; the
    // reference runs along the polyline in that time.
    const Corner& g = pass.corners[i];
    const Eigen::Vector3d& corner = pass.points[i];
    const double length = g.h1 + g.h2;
    bezierArcLength(g.a, corner, g.b, arcSamples, pass.arcLength);
    const double cutLength = pass.arcLength[arcSamples];
    // At most 10^4 steps: a tiny time step or cruise speed would otherwise make a window of billions of
    // steps (or overflow the count); such a window's guess is too fast for the limits and is rejected.
    const double wanted = std::round(cutLength / (cruiseSpeed_ * dt_));
    const unsigned steps = wanted <= 1e4 ? std::max(4u, static_cast<unsigned>(wanted)) : 10000u;
    pass.reference.resize(steps + 1);
    pass.guess.resize(steps);
    for (unsigned k = 0; k <= steps; ++k)
    {
        const double s = length * k / steps;
        if (k == steps)
            pass.reference[k] = ends.goal;
        else if (s < g.h1)
        {
            pass.reference[k] = ends.trimIn;
            pass.reference[k].head<3>() = g.a + s * g.u1;
        }
        else
        {
            pass.reference[k] = ends.trimOut;
            pass.reference[k].head<3>() = corner + (s - g.h1) * g.u2;
        }
    }
    if (trackingGuess_)
        trackingGuess(solver_.model(), ends.x0, g.a, corner, g.b, pass.arcLength, arcSamples, steps, dt_,
                      pass.guess);
    else
        for (unsigned k = 0; k < steps; ++k)
            pass.guess[k] = Control::Constant(length * k / steps < g.h1 ? ends.forceIn : ends.forceOut);
    return steps;
}

double ILQRSmoother::windowClearanceBound(const Pass& pass, std::size_t i) const
{
    // The clearance the window must keep: min(safety, its input polyline's) minus the tolerance, where
    // the shortcut made that polyline, at least the least clearance of the input segments its two
    // chords replace (the shortcut kept that minus the tolerance), so the bound never falls below
    // min(safety, the input's least clearance) minus the tolerance, and the input the window keeps
    // when rejected meets it.
    if (!pass.keepClearance)
        return 0.0;
    const auto clearance = [this](const Eigen::Vector3d& p) { return clearanceAt(p); };
    const Corner& g = pass.corners[i];
    const Eigen::Vector3d& corner = pass.points[i];
    return std::max(std::min(segmentClearanceMinimum(g.a, corner, safety_, clearanceStep, clearance),
                             segmentClearanceMinimum(corner, g.b, safety_, clearanceStep, clearance)),
                    std::min(pass.chordInputClearance[i - 1], pass.chordInputClearance[i])) -
           clearanceTolerance;
}

void ILQRSmoother::solveWindow(Pass& pass, std::size_t i, unsigned steps,
                               const ompl::base::PlannerTerminationCondition& ptc)
{
    const Ends& ends = pass.ends;
    Window& window = windows_[i - 1];
    WindowStatistics& stats = window.statistics;
    const double clearanceBound = windowClearanceBound(pass, i);
    const Control hover = Control::Constant(solver_.model().hoverForce());
    SmoothingCost::Weights weights = weights_;
    for (unsigned attempt = 0; attempt < maxAttempts_; ++attempt)
    {
        if (attempt > 0 && ptc())
            break;
        cost_.setProblem(pass.reference, hover, weights);
        window.controls = pass.guess;
        const ILQRSolver::Result r = solver_.solve(ends.x0, dt_, cost_, window.controls, window.states, ptc);
        ++stats.attempts;
        stats.iterations += r.iterations;
        if (attempt == 0)
            stats.initialCost = r.initialCost;
        stats.finalCost = r.finalCost;
        stats.converged = r.converged;
        weights.position *= 10.0;
        if (acceptable(pass, window, i, steps, clearanceBound))
        {
            stats.accepted = true;
            stats.rejection.clear();
            return;
        }
    }
}

bool ILQRSmoother::acceptable(Pass& pass, Window& window, std::size_t i, unsigned steps,
                              double clearanceBound) const
{
    const Eigen::Vector3d& b = pass.corners[i].b;
    // Acceptance: controls within bounds, end snapped, all states and motions valid.
    const QuadrotorModel& model = solver_.model();
    WindowStatistics& stats = window.statistics;
    bool ok = true;
    for (const Control& u : window.controls)
        ok = ok && model.withinBounds(u) && u.allFinite();
    if (!ok)
    {
        stats.rejection = "control out of bounds";
        return false;
    }
    const State& last = window.states.back();
    if (!last.allFinite() || (last.head<3>() - b).norm() > snapTolerance_)
    {
        stats.rejection = "end state not within the snap tolerance";
        return false;
    }
    const unsigned outputs = steps * outputSubsteps_ + 1;
    // The first state is checked here; checkMotion(s1, s2) checks s2 (OMPL's MotionValidator
    // contract), so the chain of motions checks every other state too.
    if (!writeTrial(pass, window, steps) || !si_->isValid(pass.trial[0]))
    {
        stats.rejection = "invalid state";
        return false;
    }
    for (unsigned k = 0; ok && k + 1 < outputs; ++k)
        ok = si_->checkMotion(pass.trial[k], pass.trial[k + 1]);
    if (!ok)
    {
        stats.rejection = "invalid motion";
        return false;
    }
    if (pass.keepClearance)
    {
        // Every output state and every straight motion between consecutive ones.
        const auto clearance = [this](const Eigen::Vector3d& p) { return clearanceAt(p); };
        double lowest = std::numeric_limits<double>::infinity();
        for (unsigned k = 0; ok && k + 1 < outputs; ++k)
            ok = segmentKeepsClearance(position(pass.trial[k]), position(pass.trial[k + 1]), clearanceBound,
                                       clearanceStep, clearance, lowest);
        if (!ok)
        {
            stats.rejection = "clearance " + metres(lowest) + " below " + metres(clearanceBound);
            return false;
        }
    }
    return true;
}

bool ILQRSmoother::writeTrial(Pass& pass, const Window& window, unsigned steps) const
{
    const State& goal = pass.ends.goal;
    // The output states: every solver state and, between two of them, the model's own state at
    // each output substep (the RK4 step of x_k under u_k over j dt / substeps), so the path has a
    // state every dt / substeps seconds along the trajectory the controls fly.
    const QuadrotorModel& model = solver_.model();
    const unsigned outputs = steps * outputSubsteps_ + 1;
    std::vector<ompl::base::State*>& trial = pass.trial;
    if (trial.size() < outputs)
    {
        si_->freeStates(trial);
        trial.resize(outputs);
        si_->allocStates(trial);
    }
    bool ok = true;
    for (unsigned k = 0; ok && k <= steps; ++k)
        ok = window.states[k].allFinite();
    for (unsigned k = 0; ok && k < steps; ++k)
    {
        writeState(window.states[k].head<3>(), window.states[k].segment<3>(6), trial[k * outputSubsteps_]);
        for (unsigned j = 1; ok && j < outputSubsteps_; ++j)
        {
            const State xj = model.step(window.states[k], window.controls[k], dt_ * j / outputSubsteps_);
            ok = xj.allFinite();
            writeState(xj.head<3>(), xj.segment<3>(6), trial[k * outputSubsteps_ + j]);
        }
    }
    writeState(goal.head<3>(), goal.segment<3>(6), trial[outputs - 1]); // goal's position is the end b
    return ok;
}

} // namespace ompl_mav
