#include <ompl_mav/replanning/MapMotionValidator.h>
#include <ompl_mav/replanning/MapValidityChecker.h>

#include <ompl/base/SpaceInformation.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace ompl_mav
{

MapMotionValidator::MapMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                       std::shared_ptr<const MapValidityChecker> checker, double minStep)
    : ompl::base::MotionValidator(si), checker_(std::move(checker)), minStep_(minStep)
{
    if (!checker_)
        throw std::invalid_argument("MapMotionValidator: null validity checker");
    if (!(minStep > 0.0))
        throw std::invalid_argument("MapMotionValidator: minStep must be > 0, got " +
                                    std::to_string(minStep));
}

double MapMotionValidator::freeFraction(const ompl::base::State* s1, const ompl::base::State* s2) const
{
    const Eigen::Vector3d a = MapValidityChecker::position(s1);
    const Eigen::Vector3d b = MapValidityChecker::position(s2);
    if (!si_->isValid(s2))
        return 0.0;
    const double length = (b - a).norm();
    if (!std::isfinite(length))
        return 0.0;
    // The bounds are a box, hence convex: with both ends inside, the whole segment is.
    double s = 0.0;
    while (s < length)
    {
        const double c = checker_->clearance(a + (s / length) * (b - a));
        if (!(c >= minStep_))
            return s / length;
        s += c;
    }
    return 1.0;
}

bool MapMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const
{
    // OMPL's valid_/invalid_ counters are plain integers that MultiRRTstar's threads would race on.
    return freeFraction(s1, s2) >= 1.0;
}

bool MapMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                                     std::pair<ompl::base::State*, double>& lastValid) const
{
    const double f = freeFraction(s1, s2);
    if (f >= 1.0)
        return true;
    if (lastValid.first)
        si_->getStateSpace()->interpolate(s1, s2, f, lastValid.first);
    lastValid.second = f;
    return false;
}

} // namespace ompl_mav
