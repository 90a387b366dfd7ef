#pragma once

#include <ompl_mav/collision/PathClearance.h>

#include <ompl/geometric/PathGeometric.h>

namespace ompl_mav
{

/** How centrePath works on a path; distances in metres. */
struct CentringSettings
{
    /** Largest spacing of the waypoints in the stretches being centred (the stretch is subdivided). */
    double spacing{0.1};
    /** How far beyond each stretch below the margin the path is subdivided and may move. */
    double reach{0.3};
    /** Largest move of one waypoint in one sweep. */
    double maxStep{0.02};
    /** Sweeps over the waypoints; each sweep moves every waypoint below the margin at most once. */
    unsigned sweeps{40};
    /** Spacing of the clearance samples of pathClearance before and after (ParallelPlan's clearance_step). */
    double clearanceStep{0.05};
};

/**
 * Moves a path away from obstacles where it comes closer than `margin` (m), as far as the free space
 * allows: a local centring step for paths that a length-optimising planner pulled against a door frame or
 * a pillar. The stretches pathClearance reports below the margin, widened by `reach` on each side, are
 * subdivided so that no segment there is longer than `spacing`; then, for at most `sweeps` sweeps, every
 * waypoint of those stretches whose clearance is below the margin climbs the exact clearance (central
 * differences of OctoMapValidityChecker::exactCentreDistance) by at most `maxStep`, halving the step when
 * the move does not help. A move is kept only when the moved state is valid, both of its motions pass the
 * space's motion validator, and the smallest clearance at the ends and midpoints of its two segments does
 * not fall. Sweeps end when one raised the smallest of
 * those clearances by less than 0.1 mm. The start and the last waypoint never move. A
 * door exactly as wide as the vehicle plus twice the margin is left with its centre line, within a millimetre
 * or so below the margin.
 *
 * The path is replaced only when its minimum clearance rises; the profile of the path as returned is
 * returned (margin `margin`, samples every `clearanceStep`). Needs an OctoMapValidityChecker for a sphere
 * (the path is then left as it is). Bounded work: at most sweeps x waypoints x 18 distance queries.
 */
PathClearance centrePath(ompl::geometric::PathGeometric& path, double margin,
                         const CentringSettings& settings = CentringSettings{});

/** The same from the path's profile as pathClearance(path, margin, settings.clearanceStep) returned it
 *  (saves computing it again). */
PathClearance centrePath(ompl::geometric::PathGeometric& path, PathClearance profile, double margin,
                         const CentringSettings& settings = CentringSettings{});

} // namespace ompl_mav
