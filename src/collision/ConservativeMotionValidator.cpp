#include <ompl_mav/collision/ConservativeMotionValidator.h>
#include <ompl_mav/collision/OctoMapValidityChecker.h>

#include <ompl/base/SpaceInformation.h>
#include <ompl/util/Exception.h>

#include <algorithm>
#include <cmath>

namespace ompl_mav
{

ConservativeMotionValidator::ConservativeMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                                         std::shared_ptr<const OctoMapValidityChecker> checker,
                                                         double step)
  : ompl::base::MotionValidator(si), checker_(std::move(checker)), step_(step)
{
    if (!checker_)
        throw ompl::Exception("ConservativeMotionValidator: null validity checker");
    if (!(step > 0.0) || !std::isfinite(step))
        throw ompl::Exception("ConservativeMotionValidator: step must be positive and finite, got " +
                              std::to_string(step));
}

bool ConservativeMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const
{
    std::pair<ompl::base::State*, double> unused(nullptr, 0.0);
    return checkMotion(s1, s2, unused);
}

bool ConservativeMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                                              std::pair<ompl::base::State*, double>& lastValid) const
{
    // Every point of the segment lies within step/2 of a sample, and each sample is checked with the
    // sphere grown by step/2 (which also covers s2 at its true size). A vehicle that is not a sphere
    // sweeps its bounding radius times the rotation angle as well.
    const Eigen::Vector3d a = checker_->position(s1), b = checker_->position(s2);
    double length = (b - a).norm();
    if (!checker_->isSphere())
        length += checker_->robotRadius() * std::max(0.0, si_->distance(s1, s2) - length);
    const unsigned segments = std::max(1u, static_cast<unsigned>(std::ceil(length / step_)));
    bool valid = true;
    unsigned i = 0;
    if (checker_->isSphere())
    {
        // Positions interpolate linearly in R^3 and SE3 and the bounds are a box: with s2 inside them,
        // so is every sample, and the check needs no state (nothing is allocated).
        const double inflated = checker_->robotRadius() + 0.5 * step_;
        if (!si_->satisfiesBounds(s2) || !b.allFinite())
            valid = false;
        for (; valid && i <= segments; ++i)
            if (!checker_->sphereFree(a + (static_cast<double>(i) / segments) * (b - a), inflated))
            {
                valid = false;
                break;
            }
    }
    else
    {
        ompl::base::State* probe = si_->allocState();
        for (; i <= segments; ++i)
        {
            si_->getStateSpace()->interpolate(s1, s2, static_cast<double>(i) / segments, probe);
            if (!checker_->isValid(probe))
            {
                valid = false;
                break;
            }
        }
        si_->freeState(probe);
    }
    // OMPL's valid_/invalid_ counters are plain integers that many planner threads would race on; this
    // validator is shared, so it leaves them alone.
    if (!valid)
    {
        const double t = i == 0 ? 0.0 : static_cast<double>(i - 1) / segments;
        if (lastValid.first)
            si_->getStateSpace()->interpolate(s1, s2, t, lastValid.first);
        lastValid.second = t;
    }
    return valid;
}

}  // namespace ompl_mav
