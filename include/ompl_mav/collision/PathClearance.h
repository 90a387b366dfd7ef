#pragma once

#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>

#include <limits>
#include <utility>
#include <vector>

namespace ompl_mav
{

/** The clearance profile of a path: how close it comes to obstacles and where it is closer than a margin. */
struct PathClearance
{
    /** Minimum clearance (m) over the samples: the checker's clearance(), <= 0 where the path touches. */
    double minimum{std::numeric_limits<double>::infinity()};
    /** Arc length (m) from the path's start at which the minimum was sampled. */
    double minimumArcLength{0.0};
    /** Where the clearance is below the margin: [from, to] in arc length (m), to within the step. */
    std::vector<std::pair<double, double>> below;

    bool safe() const { return below.empty(); }
};

/**
 * Samples `path` at most every `step` m (> 0) of arc length with the space's validity checker's
 * clearance() and reports the minimum and the stretches below `margin` (m). With an
 * OctoMapValidityChecker for a sphere the exact clearance is 1-Lipschitz in the position, so after a
 * sample of clearance c the walk skips c - max(minimum so far, margin) (at least `step`): no skipped point
 * can lower the minimum or fall below the margin; a sample below the margin is confirmed with
 * isValidInflated(state, margin). Any other checker is sampled every `step`. Allocates one state.
 */
PathClearance pathClearance(const ompl::geometric::PathGeometric& path, double margin = 0.0,
                            double step = 0.05);

} // namespace ompl_mav
