#include <ompl_mav/smoothing/ILQRSmoother.h>

#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/environment/InstanceMap.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ompl_mav
{
namespace
{
using State = QuadrotorModel::State;
using Control = QuadrotorModel::Control;
constexpr double degenerateLength = 1e-9;
/** Extra range (m) of the default InstanceMap beyond the path's bounding sphere. */
constexpr double mapMargin = 1.0;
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

const ObstacleDistance* ILQRSmoother::prepareDistance(const std::vector<Eigen::Vector3d>& points)
{
    if (distance_)
        return distance_.get();
    auto checker = std::dynamic_pointer_cast<const OctoMapValidityChecker>(si_->getStateValidityChecker());
    if (!checker)
        return nullptr;
    Eigen::Vector3d lo = points.front(), hi = points.front();
    for (const Eigen::Vector3d& p : points)
    {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    const double range = 0.5 * (hi - lo).norm() + weights_.obstacleCutoff + getRobotRadius() + mapMargin;
    auto tree = checker->treePtr();
    const bool covered = defaultMap_ && defaultMapTree_ == tree &&
                         (centre - defaultMapCentre_).norm() + range <= defaultMapRange_;
    if (!covered)
    {
        if (!defaultMap_)
            defaultMap_ = std::make_unique<InstanceMap>();
        defaultMap_->update(*tree, centre, range);
        defaultMapTree_ = tree;
        defaultMapCentre_ = centre;
        defaultMapRange_ = range;
    }
    return defaultMap_.get();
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

    // The waypoints the windows use: all of them, or those left by the greedy shortcut.
    std::vector<std::size_t> kept(points.size());
    for (std::size_t i = 0; i < kept.size(); ++i)
        kept[i] = i;
    if (shortcutFirst_)
    {
        kept.assign(1, 0);
        while (kept.back() + 1 < points.size())
        {
            std::size_t far = kept.back() + 1;
            while (far + 1 < points.size() &&
                   si_->checkMotion(path.getState(kept.back()), path.getState(far + 1)))
                ++far;
            kept.push_back(far);
        }
    }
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
            shortcut.append(path.getState(i));
        path = shortcut;
        return true;
    }

    activeDistance_ = weights_.obstacle > 0.0 ? prepareDistance(points) : nullptr;
    cost_.setObstacles(activeDistance_, getRobotRadius());
    const QuadrotorModel& model = solver_.model();
    const double v = cruiseSpeed_;

    ompl::geometric::PathGeometric out(si_);
    out.append(path.getState(0));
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
        const ompl::base::State* input = path.getState(kept[i]);
        if (si_->distance(out.getState(out.getStateCount() - 1), input) > degenerateLength)
            out.append(input);
    };

    bool changed = false;
    ILQRSolver::States reference;
    windows_.resize(n - 2);
    for (std::size_t i = 1; i + 1 < n; ++i)
    {
        Window& window = windows_[i - 1];
        WindowStatistics& stats = window.statistics;
        stats.waypoint = kept[i];
        const Eigen::Vector3d d1 = points[i] - points[i - 1];
        const Eigen::Vector3d d2 = points[i + 1] - points[i];
        const double l1 = d1.norm(), l2 = d2.norm();
        if (l1 < degenerateLength || l2 < degenerateLength)
        {
            stats.rejection = "zero-length segment";
            appendInput(i);
            continue;
        }
        const Eigen::Vector3d u1 = d1 / l1, u2 = d2 / l2;
        const double h1 = std::min(0.5 * l1, maxHalfLength_), h2 = std::min(0.5 * l2, maxHalfLength_);
        const Eigen::Vector3d a = points[i] - h1 * u1, b = points[i] + h2 * u2;

        double forceIn = 0.0, forceOut = 0.0;
        State x0 = model.trimState(v * u1, forceIn);
        x0.head<3>() = a;
        State goal = model.trimState(v * u2, forceOut);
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
        double cutLength = 0.0;
        Eigen::Vector3d previous = a;
        for (int j = 1; j <= 32; ++j)
        {
            const double t = j / 32.0;
            const Eigen::Vector3d q = (1 - t) * (1 - t) * a + 2 * t * (1 - t) * points[i] + t * t * b;
            cutLength += (q - previous).norm();
            previous = q;
        }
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
                reference[k] = x0;
                reference[k].head<3>() = a + s * u1;
            }
            else
            {
                reference[k] = goal;
                reference[k].head<3>() = points[i] + (s - h1) * u2;
            }
            if (k < steps)
                guess[k] = Control::Constant(s < h1 ? forceIn : forceOut);
        }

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
            if (trial.size() < steps + 1)
            {
                si_->freeStates(trial);
                trial.resize(steps + 1);
                si_->allocStates(trial);
            }
            for (unsigned k = 0; k < steps; ++k)
                writeState(window.states[k].head<3>(), window.states[k].segment<3>(6), trial[k]);
            writeState(b, goal.segment<3>(6), trial[steps]);
            for (unsigned k = 0; ok && k <= steps; ++k)
                ok = window.states[k].allFinite() && si_->isValid(trial[k]);
            if (!ok)
            {
                stats.rejection = "invalid state";
                continue;
            }
            for (unsigned k = 0; ok && k < steps; ++k)
                ok = si_->checkMotion(trial[k], trial[k + 1]);
            if (!ok)
            {
                stats.rejection = "invalid motion";
                continue;
            }
            stats.accepted = true;
            stats.rejection.clear();
            break;
        }

        if (stats.accepted)
        {
            changed = true;
            for (unsigned k = 0; k <= steps; ++k)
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
