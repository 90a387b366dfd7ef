#include <ompl_mav/collision/ConservativeMotionValidator.h>
#include <ompl_mav/collision/OctoMapValidityChecker.h>

#include <ompl/base/SpaceInformation.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ompl_mav
{

ConservativeMotionValidator::ConservativeMotionValidator(
    const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const OctoMapValidityChecker> checker,
    double step)
    : ompl::base::MotionValidator(si), checker_(std::move(checker)), step_(step)
{
    if (!checker_)
        throw std::invalid_argument("ConservativeMotionValidator: null validity checker");
    if (!(step > 0.0) || !std::isfinite(step))
        throw std::invalid_argument("ConservativeMotionValidator: step must be positive and finite, got " +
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
    // The segment is cut into n intervals no longer than `step`. For a sphere, each interval's midpoint is
    // checked with the sphere grown by half the interval, which covers every point of that interval at
    // the true radius: the whole segment, s2 included, in n checks (s1, valid by OMPL's contract, is not
    // checked again, so consecutive short motions do not check their shared states twice). A vehicle that
    // is not a sphere sweeps its bounding radius times the rotation angle as well; its samples are the
    // interval ends after s1, checked with the plain geometry.
    const Eigen::Vector3d a = checker_->position(s1), b = checker_->position(s2);
    double length = (b - a).norm();
    if (!checker_->isSphere())
        length += checker_->robotRadius() * std::max(0.0, si_->distance(s1, s2) - length);
    // A motion that would take more than kMaxSegments checks (or whose length is not finite) is invalid:
    // its count would overflow the unsigned.
    constexpr double kMaxSegments = 1e5;
    const double count = std::ceil(length / step_);
    bool valid = count <= kMaxSegments;
    const unsigned segments = valid ? std::max(1u, static_cast<unsigned>(count)) : 1u;
    double lastFree = 0.0; // fraction of the segment known free when a check fails
    if (checker_->isSphere())
    {
        // Positions interpolate linearly in R^3 and SE3 and the bounds are a box: with s2 inside them,
        // so is every sample, and the check needs no state (nothing is allocated).
        const double inflated = checker_->robotRadius() + 0.5 * (b - a).norm() / segments;
        if (!si_->satisfiesBounds(s2) || !b.allFinite())
            valid = false;
        for (unsigned i = 0; valid && i < segments; ++i)
            if (!checker_->sphereFree(a + ((i + 0.5) / segments) * (b - a), inflated))
            {
                valid = false;
                lastFree = static_cast<double>(i) / segments;
            }
    }
    else
    {
        ompl::base::State* probe = si_->allocState();
        for (unsigned i = 1; valid && i <= segments; ++i)
        {
            si_->getStateSpace()->interpolate(s1, s2, static_cast<double>(i) / segments, probe);
            if (!checker_->isValid(probe))
            {
                valid = false;
                lastFree = static_cast<double>(i - 1) / segments;
            }
        }
        si_->freeState(probe);
    }
    // OMPL's valid_/invalid_ counters are plain integers that many planner threads would race on; this
    // validator is shared, so it leaves them alone.
    if (!valid)
    {
        if (lastValid.first)
            si_->getStateSpace()->interpolate(s1, s2, lastFree, lastValid.first);
        lastValid.second = lastFree;
    }
    return valid;
}

} // namespace ompl_mav
