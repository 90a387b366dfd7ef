#include <ompl_mav/collision/MapMotionValidator.h>
#include <ompl_mav/collision/MapValidityChecker.h>
#include <ompl_mav/collision/SphereTracing.h>
#include <ompl_mav/util/Arguments.h>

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
        args::fail("MapMotionValidator", "minStep", "> 0", minStep);
}

void MapMotionValidator::setMaxSlope(double slope, double column)
{
    args::requireNonNegative("MapMotionValidator::setMaxSlope", "slope", slope);
    args::requireNonNegative("MapMotionValidator::setMaxSlope", "column", column);
    maxSlope_ = slope;
    column_ = column;
}

bool MapMotionValidator::slopeValid(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) const
{
    if (maxSlope_ <= 0.0)
        return true;
    const Eigen::Vector3d d = p2 - p1;
    const double horizontal = d.head<2>().norm();
    if (std::abs(d.z()) <= maxSlope_ * horizontal)
        return true;
    return horizontal <= column_ && (!columnTest_ || columnTest_(p1, p2));
}

double MapMotionValidator::freeFraction(const ompl::base::State* s1, const ompl::base::State* s2) const
{
    if (!slopeValid(checker_->position(s1), checker_->position(s2)))
        return 0.0;
    // The InstanceMap's distance is exact: it is its own lower bound.
    const auto clearance = [this](const Eigen::Vector3d& p) { return checker_->clearance(p); };
    return sphereTraceFreeFraction(checker_->position(s1), checker_->position(s2), minStep_, clearance,
                                   clearance);
}

bool MapMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const
{
    // OMPL's valid_/invalid_ counters are plain integers that MultiRRTstar's threads would race on.
    return motionFromFreeFraction(*si_, s1, s2, freeFraction(s1, s2), nullptr);
}

bool MapMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                                     std::pair<ompl::base::State*, double>& lastValid) const
{
    return motionFromFreeFraction(*si_, s1, s2, freeFraction(s1, s2), &lastValid);
}

} // namespace ompl_mav
