#include <ompl_mav/collision/PathClearance.h>

#include <ompl_mav/collision/OctoMapValidityChecker.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace ob = ompl::base;

namespace ompl_mav
{

PathClearance pathClearance(const ompl::geometric::PathGeometric& path, double margin, double step)
{
    if (!(step > 0.0) || !std::isfinite(step))
        throw std::invalid_argument("pathClearance: step must be positive and finite, got " +
                                    std::to_string(step));
    PathClearance result;
    const std::size_t count = path.getStateCount();
    if (count == 0)
        return result;
    const ob::SpaceInformationPtr& si = path.getSpaceInformation();
    const ob::StateValidityChecker& checker = *si->getStateValidityChecker();
    const auto* octo = OctoMapValidityChecker::of(*si);
    const bool lipschitz = octo != nullptr && octo->isSphere();

    bool inBelow = false;
    double arc = 0.0; // arc length (m) of the current sample
    auto sample = [&](const ob::State* s)
    {
        const double c = checker.clearance(s);
        const bool below = c < margin && !(lipschitz && octo->isValidInflated(s, margin));
        if (below && !inBelow)
            result.below.emplace_back(arc, arc);
        if (below)
            result.below.back().second = arc;
        inBelow = below;
        if (c < result.minimum)
        {
            result.minimum = c;
            result.minimumArcLength = arc;
        }
        return lipschitz ? std::max(step, c - std::max(result.minimum, margin)) : step;
    };
    auto segmentLength = [&](const ob::State* a, const ob::State* b)
    { return lipschitz ? (octo->position(b) - octo->position(a)).norm() : si->distance(a, b); };

    ob::State* scratch = si->allocState();
    double next = 0.0; // arc length from the current segment's start to the next sample
    double segmentStart = 0.0;
    for (std::size_t k = 0; k + 1 < count; ++k)
    {
        const ob::State* a = path.getState(k);
        const ob::State* b = path.getState(k + 1);
        const double length = segmentLength(a, b);
        while (next < length)
        {
            arc = segmentStart + std::max(0.0, next);
            if (next <= 0.0)
                next += sample(a);
            else
            {
                si->getStateSpace()->interpolate(a, b, next / length, scratch);
                next += sample(scratch);
            }
        }
        next -= length;
        segmentStart += length;
    }
    si->freeState(scratch);
    arc = segmentStart;
    sample(path.getState(count - 1));
    return result;
}

} // namespace ompl_mav
