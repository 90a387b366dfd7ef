#include <ompl_mav/collision/ClearanceMotionValidator.h>
#include <ompl_mav/collision/ConservativeMotionValidator.h>
#include <ompl_mav/collision/FastSphereValidityChecker.h>
#include <ompl_mav/collision/SphereTracing.h>

#include <ompl_mav/util/Arguments.h>

#include <ompl/base/SpaceInformation.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ompl_mav
{

ClearanceMotionValidator::ClearanceMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                                   std::shared_ptr<const FastSphereValidityChecker> checker,
                                                   double minStep)
    : ompl::base::MotionValidator(si), checker_(std::move(checker)), minStep_(minStep)
{
    if (!checker_)
        throw std::invalid_argument("ClearanceMotionValidator: null validity checker");
    if (!(minStep >= 0.5 * kMinMotionStep) || !std::isfinite(minStep))
        throw std::invalid_argument("ClearanceMotionValidator: minimum step must be finite and >= " +
                                    args::text(0.5 * kMinMotionStep) + " m, got " + args::text(minStep));
}

bool ClearanceMotionValidator::sphereTraced() const
{
    return !checker_->unknownIsOccupied();
}

double ClearanceMotionValidator::freeFraction(const ompl::base::State* s1, const ompl::base::State* s2) const
{
    const Eigen::Vector3d a = checker_->position(s1), b = checker_->position(s2);
    const double length = (b - a).norm();
    const double radius = checker_->robotRadius();
    if (checker_->unknownIsOccupied())
    {
        // unknown space is not in the distance field: fixed steps of 2 minStep with the sphere grown by
        // half a step, as ConservativeMotionValidator does (longer steps, grown more, past its interval cap)
        const unsigned n = motionSegments(length, 2.0 * minStep_);
        if (n == 0)
            return 0.0;
        const double grow = std::max(minStep_, 0.5 * length / n);
        ompl::base::State* probe = si_->allocState();
        double free = 1.0;
        for (unsigned i = 0; i <= n; ++i)
        {
            si_->getStateSpace()->interpolate(s1, s2, static_cast<double>(i) / n, probe);
            if (!checker_->isValidInflated(probe, grow))
            {
                free = i == 0 ? 0.0 : static_cast<double>(i - 1) / n;
                break;
            }
        }
        si_->freeState(probe);
        return free;
    }
    return sphereTraceFreeFraction(
        a, b, minStep_, [this](const Eigen::Vector3d& p) { return checker_->clearanceLowerBound(p); },
        [this, radius](const Eigen::Vector3d& p) { return checker_->exactCentreDistance(p) - radius; });
}

bool ClearanceMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const
{
    // OMPL's valid_/invalid_ counters are plain integers that concurrent planners would race on: not kept.
    return motionFromFreeFraction(*si_, s1, s2, freeFraction(s1, s2), nullptr);
}

bool ClearanceMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                                           std::pair<ompl::base::State*, double>& lastValid) const
{
    return motionFromFreeFraction(*si_, s1, s2, freeFraction(s1, s2), &lastValid);
}

} // namespace ompl_mav
