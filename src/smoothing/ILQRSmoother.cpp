#include <ompl_mav/collision/SphereTracing.h>
#include <ompl_mav/smoothing/ILQRSmoother.h>

#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/environment/TiledInstanceMap.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <unordered_map>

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
    if (!(speed > 0.0) || !std::isfinite(speed))
        throw std::invalid_argument("ILQRSmoother::setCruiseSpeed: speed must be positive and finite, got " +
                                    std::to_string(speed));
    cruiseSpeed_ = speed;
}

void ILQRSmoother::setTimeStep(double dt)
{
    if (!(dt > 0.0) || !std::isfinite(dt))
        throw std::invalid_argument("ILQRSmoother::setTimeStep: dt must be positive and finite, got " +
                                    std::to_string(dt));
    dt_ = dt;
}

void ILQRSmoother::setOutputSubsteps(unsigned substeps)
{
    if (substeps == 0)
        throw std::invalid_argument("ILQRSmoother::setOutputSubsteps: at least one state per step is needed");
    outputSubsteps_ = substeps;
}

void ILQRSmoother::setMaxWindowHalfLength(double length)
{
    if (!(length > 0.0))
        throw std::invalid_argument("ILQRSmoother::setMaxWindowHalfLength: length must be positive, got " +
                                    std::to_string(length));
    maxHalfLength_ = length;
}

void ILQRSmoother::setSnapTolerance(double tolerance)
{
    if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
        throw std::invalid_argument(
            "ILQRSmoother::setSnapTolerance: tolerance must be finite and >= 0, got " +
            std::to_string(tolerance));
    snapTolerance_ = tolerance;
}

void ILQRSmoother::setMaxAttempts(unsigned attempts)
{
    if (attempts == 0)
        throw std::invalid_argument("ILQRSmoother::setMaxAttempts: at least one attempt is needed");
    maxAttempts_ = attempts;
}

void ILQRSmoother::setSafetyClearance(double clearance)
{
    if (!(clearance >= 0.0) || !std::isfinite(clearance))
        throw std::invalid_argument(
            "ILQRSmoother::setSafetyClearance: the safety clearance must be finite and >= 0, got " +
            std::to_string(clearance));
    safety_ = clearance;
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
    if (!(radius >= 0.0) || !std::isfinite(radius))
        throw std::invalid_argument("ILQRSmoother::setRobotRadius: radius must be finite and >= 0, got " +
                                    std::to_string(radius));
    robotRadius_ = radius;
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

bool ILQRSmoother::smooth(ompl::geometric::PathGeometric& path,
                          const ompl::base::PlannerTerminationCondition& ptc)
{
    windows_.clear();
    activeDistance_ = nullptr;
    const auto& space = si_->getStateSpace();
    const bool isR3 = space->getType() == ompl::base::STATE_SPACE_REAL_VECTOR && space->getDimension() == 3;
    if (!isR3 && !isSE3_)
        throw ompl::Exception("ILQRSmoother: state space '" + space->getName() +
                              "' is neither RealVectorStateSpace(3) nor SE3StateSpace");
    if (path.getStateCount() < 3)
        return false;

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

    // The waypoints the windows use: all of them, or those left by the greedy shortcut. The shortcut
    // chooses among the waypoints and the midpoints of the segments between them (OMPL's subdivide()),
    // so a shortcut may also leave a segment half-way.
    ompl::geometric::PathGeometric candidates(si_);
    const ompl::geometric::PathGeometric* source = &path;
    if (shortcutFirst_)
    {
        candidates = path;
        for (unsigned d = 0; d < shortcutSubdivisions_; ++d)
            candidates.subdivide();
        source = &candidates;
        points.resize(candidates.getStateCount());
        for (std::size_t i = 0; i < points.size(); ++i)
            points[i] = position(candidates.getState(i));
    }
    const ompl::geometric::PathGeometric& input = *source;
    std::vector<std::size_t> kept(points.size());
    for (std::size_t i = 0; i < kept.size(); ++i)
        kept[i] = i;
    // With a safety clearance and the shortcut: for each kept chord kept[k] -> kept[k + 1], the least
    // clearance (at most the safety clearance) of the input segments it replaces (-inf: not known, the
    // chord is an input segment).
    std::vector<double> chordInputClearance;
    const bool band = safety_ > 0.0 && weights_.safetyBand > 0.0;
    activeDistance_ = weights_.obstacle > 0.0 || band ? prepareDistance() : nullptr;

    // The clearance source of the safety checks (none without a safety clearance).
    clearanceChecker_ = nullptr;
    clearanceDistance_ = nullptr;
    if (safety_ > 0.0)
    {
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
    const bool keepClearance = clearanceChecker_ || clearanceDistance_;
    const auto clearance = [this](const Eigen::Vector3d& p) { return clearanceAt(p); };
    if (shortcutFirst_)
    {
        // A straight motion is tried only when the obstacle distances show it clear (sphere tracing: every
        // point of the segment within the traced distances is clear of the obstacles by the vehicle radius
        // plus shortcutClearance). The motion validator has the final word on every motion the shortcut
        // keeps.
        const double radius = getRobotRadius();
        // With the default distances, the pre-screen asks the checker's OcTree directly (an exact
        // branch-and-bound search), so the chords it tries build no maps.
        const auto checker =
            distance_
                ? nullptr
                : std::dynamic_pointer_cast<const OctoMapValidityChecker>(si_->getStateValidityChecker());
        auto blocked = [&](const Eigen::Vector3d& from, const Eigen::Vector3d& to)
        {
            if (!activeDistance_)
                return false;
            const auto clearance = [&](const Eigen::Vector3d& p)
            { return (checker ? checker->centreDistance(p) : activeDistance_->distance(p)) - radius; };
            return sphereTraceFreeFraction(from, to, shortcutClearance, clearance, clearance) < 1.0;
        };
        // With a safety clearance, the clearance of each segment of the candidates' polyline (at most the
        // safety clearance): a shortcut over segments from .. far - 1 must keep min(safety, their least)
        // minus the tolerance.
        std::vector<double> segmentClearance;
        if (keepClearance)
        {
            segmentClearance.resize(points.size() - 1);
            for (std::size_t k = 0; k + 1 < points.size(); ++k)
                segmentClearance[k] =
                    segmentClearanceMinimum(points[k], points[k + 1], safety_, clearanceStep, clearance);
        }
        double unused = 0.0;
        auto keeps = [&](std::size_t from, std::size_t to, double least)
        {
            return !keepClearance ||
                   segmentKeepsClearance(points[from], points[to], least - clearanceTolerance, clearanceStep,
                                         clearance, unused);
        };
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
                chordInputClearance.push_back(least);
            }
            kept.push_back(far);
        }
    }
    chordInputClearance.resize(kept.size() - 1, -std::numeric_limits<double>::infinity());
    const std::size_t n = kept.size();
    {
        std::vector<Eigen::Vector3d> reduced(n);
        for (std::size_t i = 0; i < n; ++i)
            reduced[i] = points[kept[i]];
        points.swap(reduced);
    }
    if (n < 3)
    {
        if (n == path.getStateCount())
            return false;
        ompl::geometric::PathGeometric shortcut(si_);
        for (std::size_t i : kept)
            shortcut.append(input.getState(i));
        path = shortcut;
        return true;
    }

    cost_.setObstacles(activeDistance_, getRobotRadius(), safety_);
    const QuadrotorModel& model = solver_.model();
    const double v = cruiseSpeed_;

    ompl::geometric::PathGeometric out(si_);
    out.append(input.getState(0));
    ompl::base::State* scratch = si_->allocState();
    std::vector<ompl::base::State*> trial;
    auto appendPoint = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& attitude)
    {
        writeState(p, attitude, scratch);
        if (si_->distance(out.getState(out.getStateCount() - 1), scratch) > degenerateLength)
            out.append(scratch);
    };
    auto appendInput = [&](std::size_t i)
    {
        const ompl::base::State* state = input.getState(kept[i]);
        if (si_->distance(out.getState(out.getStateCount() - 1), state) > degenerateLength)
            out.append(state);
    };

    // Window geometry: ends a (on the incoming segment) and b (on the outgoing one), and the curvature
    // vectors (1/m) of the cut corner, the quadratic Bezier a -> P_i -> b, at both ends.
    struct Geometry
    {
        bool degenerate{true};
        Eigen::Vector3d u1, u2, a, b, curvatureIn, curvatureOut;
        double h1{0.0}, h2{0.0};
    };
    std::vector<Geometry> geometry(n);
    for (std::size_t i = 1; i + 1 < n; ++i)
    {
        Geometry& g = geometry[i];
        const Eigen::Vector3d d1 = points[i] - points[i - 1];
        const Eigen::Vector3d d2 = points[i + 1] - points[i];
        const double l1 = d1.norm(), l2 = d2.norm();
        if (l1 < degenerateLength || l2 < degenerateLength)
            continue;
        g.degenerate = false;
        g.u1 = d1 / l1;
        g.u2 = d2 / l2;
        g.h1 = std::min(0.5 * l1, maxHalfLength_);
        g.h2 = std::min(0.5 * l2, maxHalfLength_);
        g.a = points[i] - g.h1 * g.u1;
        g.b = points[i] + g.h2 * g.u2;
        const Eigen::Vector3d second = 2.0 * (g.a - 2.0 * points[i] + g.b);
        g.curvatureIn = (second - second.dot(g.u1) * g.u1) / (4.0 * g.h1 * g.h1);
        g.curvatureOut = (second - second.dot(g.u2) * g.u2) / (4.0 * g.h2 * g.h2);
    }
    // The acceleration (m/s^2) the vehicle has where window i starts (in) and ends (out). Where two windows
    // meet at a segment's midpoint, both use the mean of their corners' curvatures there (times v^2), so
    // a run of turns the same way keeps turning through the join instead of straightening out between
    // corners, and an S-bend passes through zero; elsewhere (next to a straight part) it is zero.
    std::vector<Eigen::Vector3d> accelerationIn(n, Eigen::Vector3d::Zero()),
        accelerationOut(n, Eigen::Vector3d::Zero());
    if (curvedJoins_)
        for (std::size_t i = 1; i + 2 < n; ++i)
        {
            const Geometry& g = geometry[i];
            const Geometry& h = geometry[i + 1];
            if (g.degenerate || h.degenerate || (g.b - h.a).norm() > degenerateLength)
                continue;
            Eigen::Vector3d acc = 0.5 * v * v * (g.curvatureOut + h.curvatureIn);
            const double limit = maxJoinAcceleration * model.parameters().gravity;
            if (acc.norm() > limit)
                acc *= limit / acc.norm();
            accelerationOut[i] = acc;
            accelerationIn[i + 1] = acc;
        }

    bool changed = false;
    ILQRSolver::States reference;
    windows_.resize(n - 2);
    for (std::size_t i = 1; i + 1 < n; ++i)
    {
        Window& window = windows_[i - 1];
        WindowStatistics& stats = window.statistics;
        stats.waypoint = kept[i];
        const Geometry& g = geometry[i];
        if (g.degenerate)
        {
            stats.rejection = "zero-length segment";
            appendInput(i);
            continue;
        }
        const Eigen::Vector3d u1 = g.u1, u2 = g.u2;
        const double h1 = g.h1, h2 = g.h2;
        const Eigen::Vector3d a = g.a, b = g.b;

        // The reference's attitude is that of straight flight along each segment (the attitude term then
        // costs the lateral acceleration, i.e. the curvature); the window's end states carry the joins'.
        double forceIn = 0.0, forceOut = 0.0, unused = 0.0;
        State trimIn = model.trimState(v * u1, forceIn);
        trimIn.head<3>() = a;
        State trimOut = model.trimState(v * u2, forceOut);
        trimOut.head<3>() = b;
        State x0 = model.flatState(v * u1, accelerationIn[i], unused);
        x0.head<3>() = a;
        State goal = model.flatState(v * u2, accelerationOut[i], unused);
        goal.head<3>() = b;

        if (ptc())
        {
            stats.rejection = "not attempted: termination condition";
            appendPoint(a, x0.segment<3>(6));
            appendInput(i);
            appendPoint(b, goal.segment<3>(6));
            continue;
        }

        // The horizon is the time the corner takes at cruise speed once it is cut: the length of the
        // quadratic Bezier a -> P_i -> b (which has the window's end tangents), not of the polyline; the
        // reference runs along the polyline in that time.
        const double length = h1 + h2;
        constexpr int arcSamples = 32;
        double arcLength[arcSamples + 1];
        arcLength[0] = 0.0;
        Eigen::Vector3d previous = a;
        for (int j = 1; j <= arcSamples; ++j)
        {
            const double t = static_cast<double>(j) / arcSamples;
            const Eigen::Vector3d q = (1 - t) * (1 - t) * a + 2 * t * (1 - t) * points[i] + t * t * b;
            arcLength[j] = arcLength[j - 1] + (q - previous).norm();
            previous = q;
        }
        const double cutLength = arcLength[arcSamples];
        const unsigned steps = std::max(4u, static_cast<unsigned>(std::lround(cutLength / (v * dt_))));
        stats.steps = steps;
        reference.resize(steps + 1);
        ILQRSolver::Controls guess(steps);
        for (unsigned k = 0; k <= steps; ++k)
        {
            const double s = length * k / steps;
            if (k == steps)
                reference[k] = goal;
            else if (s < h1)
            {
                reference[k] = trimIn;
                reference[k].head<3>() = a + s * u1;
            }
            else
            {
                reference[k] = trimOut;
                reference[k].head<3>() = points[i] + (s - h1) * u2;
            }
        }
        if (trackingGuess_)
            trackingGuess(model, x0, a, points[i], b, arcLength, arcSamples, steps, dt_, guess);
        else
            for (unsigned k = 0; k < steps; ++k)
                guess[k] = Control::Constant(length * k / steps < h1 ? forceIn : forceOut);

        // The clearance the window must keep: min(safety, its input polyline's) minus the tolerance, where
        // the shortcut made that polyline, at least the least clearance of the input segments its two
        // chords replace (the shortcut kept that minus the tolerance), so the bound never falls below
        // min(safety, the input's least clearance) minus the tolerance, and the input the window keeps
        // when rejected meets it.
        const double clearanceBound =
            keepClearance
                ? std::max(std::min(segmentClearanceMinimum(a, points[i], safety_, clearanceStep, clearance),
                                    segmentClearanceMinimum(points[i], b, safety_, clearanceStep, clearance)),
                           std::min(chordInputClearance[i - 1], chordInputClearance[i])) -
                      clearanceTolerance
                : 0.0;
        const Control hover = Control::Constant(model.hoverForce());
        SmoothingCost::Weights weights = weights_;
        for (unsigned attempt = 0; attempt < maxAttempts_; ++attempt)
        {
            if (attempt > 0 && ptc())
                break;
            cost_.setProblem(reference, hover, weights);
            window.controls = guess;
            const ILQRSolver::Result r = solver_.solve(x0, dt_, cost_, window.controls, window.states, ptc);
            ++stats.attempts;
            stats.iterations += r.iterations;
            if (attempt == 0)
                stats.initialCost = r.initialCost;
            stats.finalCost = r.finalCost;
            stats.converged = r.converged;
            weights.position *= 10.0;

            // Acceptance: controls within bounds, end snapped, all states and motions valid.
            bool ok = true;
            for (const Control& u : window.controls)
                ok = ok && model.withinBounds(u) && u.allFinite();
            if (!ok)
            {
                stats.rejection = "control out of bounds";
                continue;
            }
            const State& last = window.states.back();
            if (!last.allFinite() || (last.head<3>() - b).norm() > snapTolerance_)
            {
                stats.rejection = "end state not within the snap tolerance";
                continue;
            }
            // The output states: every solver state and, between two of them, the model's own state at
            // each output substep (the RK4 step of x_k under u_k over j dt / substeps), so the path has a
            // state every dt / substeps seconds along the trajectory the controls fly.
            const unsigned outputs = steps * outputSubsteps_ + 1;
            if (trial.size() < outputs)
            {
                si_->freeStates(trial);
                trial.resize(outputs);
                si_->allocStates(trial);
            }
            for (unsigned k = 0; ok && k <= steps; ++k)
                ok = window.states[k].allFinite();
            for (unsigned k = 0; ok && k < steps; ++k)
            {
                writeState(window.states[k].head<3>(), window.states[k].segment<3>(6),
                           trial[k * outputSubsteps_]);
                for (unsigned j = 1; ok && j < outputSubsteps_; ++j)
                {
                    const State xj =
                        model.step(window.states[k], window.controls[k], dt_ * j / outputSubsteps_);
                    ok = xj.allFinite();
                    writeState(xj.head<3>(), xj.segment<3>(6), trial[k * outputSubsteps_ + j]);
                }
            }
            writeState(b, goal.segment<3>(6), trial[outputs - 1]);
            // The first state is checked here; checkMotion(s1, s2) checks s2 (OMPL's MotionValidator
            // contract), so the chain of motions checks every other state too.
            if (!ok || !si_->isValid(trial[0]))
            {
                stats.rejection = "invalid state";
                continue;
            }
            for (unsigned k = 0; ok && k + 1 < outputs; ++k)
                ok = si_->checkMotion(trial[k], trial[k + 1]);
            if (!ok)
            {
                stats.rejection = "invalid motion";
                continue;
            }
            if (keepClearance)
            {
                // Every output state and every straight motion between consecutive ones.
                double lowest = std::numeric_limits<double>::infinity();
                for (unsigned k = 0; ok && k + 1 < outputs; ++k)
                    ok = segmentKeepsClearance(position(trial[k]), position(trial[k + 1]), clearanceBound,
                                               clearanceStep, clearance, lowest);
                if (!ok)
                {
                    stats.rejection = "clearance " + metres(lowest) + " below " + metres(clearanceBound);
                    continue;
                }
            }
            stats.accepted = true;
            stats.rejection.clear();
            break;
        }

        if (stats.accepted)
        {
            changed = true;
            for (unsigned k = 0; k <= steps * outputSubsteps_; ++k)
                if (si_->distance(out.getState(out.getStateCount() - 1), trial[k]) > degenerateLength)
                    out.append(trial[k]);
        }
        else
        {
            OMPL_DEBUG("ILQRSmoother: window at waypoint %zu keeps its input (%s)", i,
                       stats.rejection.c_str());
            appendPoint(a, x0.segment<3>(6));
            appendInput(i);
            appendPoint(b, goal.segment<3>(6));
        }
    }
    appendInput(n - 1);
    si_->freeStates(trial);
    si_->freeState(scratch);

    const std::size_t rejected = windows_.size() - acceptedWindows();
    if (rejected > 0)
        OMPL_INFORM("ILQRSmoother: %zu of %zu windows kept their input", rejected, windows_.size());
    if (changed || n != path.getStateCount())
    {
        path = out;
        return true;
    }
    return false;
}

} // namespace ompl_mav
