#pragma once

#include <ompl/base/SpaceInformation.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace ompl_mav
{

/**
 * Sphere tracing along the straight segment from a to b (positions in m), the walk shared by every
 * distance-backed motion validator (ClearanceMotionValidator over the distance field, MapMotionValidator
 * over the Replanner's InstanceMap).
 *
 * `bound(p)` is a lower bound (m) on the vehicle's clearance at p, and `exact(p)` its exact clearance,
 * asked only where the bound is below `minStep`. If the clearance at p is c > 0, no obstacle lies within c
 * of the vehicle there, so the vehicle moving up to c along the segment stays free: the walk jumps by c.
 * Any lower bound is sound; a tighter one only jumps farther. Where even the exact clearance is below
 * `minStep` (m), the walk stops unless that point's free ball reaches b: false collisions therefore lie
 * within `minStep` of a surface, and a motion shorter than its start's clearance is free however close
 * to the surface it starts (a fitted curve's last millimetre steps into a target near the margin).
 *
 * Returns the fraction of the segment known free: 1 when the whole segment is free; otherwise the point
 * `minStep` short of where the walk stopped (0 at the start), which lies inside the last jump's free ball
 * and is therefore collision-free. A non-finite segment returns 0. Allocates nothing; the callables are
 * inlined (no virtual call per query).
 */
template <class Bound, class Exact>
double sphereTraceFreeFraction(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double minStep,
                               const Bound& bound, const Exact& exact)
{
    const Eigen::Vector3d d = b - a;
    const double length = d.norm();
    if (!std::isfinite(length))
        return 0.0;
    double travelled = 0.0;
    while (true)
    {
        const Eigen::Vector3d p = length > 0.0 ? Eigen::Vector3d(a + (travelled / length) * d) : a;
        double c = bound(p);
        if (!(c >= minStep))
            c = exact(p);
        if (c > 0.0 && travelled + c >= length)
            return 1.0;
        if (!(c >= minStep))
            return length > 0.0 ? std::max(0.0, travelled - minStep) / length : 0.0;
        travelled += c;
    }
}

/**
 * min(cap, the least of clearance(p) over the segment a-b) (m, clearance(p) any 1-Lipschitz clearance of
 * the vehicle at p). A walk from a that jumps, from a point of clearance c, by c - m (m the least
 * clearance seen so far, at most cap): nothing it jumps over is below m, and it ends once such a jump
 * reaches b. Where c - m < `minStep` (m) it steps by minStep, so the result may exceed the true minimum
 * by at most minStep / 2. A non-finite segment returns -inf. Allocates nothing.
 */
template <class Clearance>
double segmentClearanceMinimum(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double cap, double minStep,
                               const Clearance& clearance)
{
    const Eigen::Vector3d d = b - a;
    const double length = d.norm();
    if (!std::isfinite(length))
        return -std::numeric_limits<double>::infinity();
    double m = cap, travelled = 0.0;
    while (true)
    {
        const Eigen::Vector3d p = length > 0.0 ? Eigen::Vector3d(a + (travelled / length) * d) : a;
        const double c = clearance(p);
        m = std::min(m, c);
        if (travelled + (c - m) >= length)
            return m;
        travelled = std::min(length, travelled + std::max(c - m, minStep));
    }
}

/**
 * Whether every point of the segment a-b has clearance(p) >= bound (m), proved by sphere tracing on
 * clearance - bound (false negatives lie within `minStep` m of the bound); `lowest` is lowered to the
 * least clearance sampled. Allocates nothing.
 */
template <class Clearance>
bool segmentKeepsClearance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double bound, double minStep,
                           const Clearance& clearance, double& lowest)
{
    const auto surplus = [&](const Eigen::Vector3d& p)
    {
        const double c = clearance(p);
        lowest = std::min(lowest, c);
        return c - bound;
    };
    return sphereTraceFreeFraction(a, b, minStep, surplus, surplus) >= 1.0;
}

/**
 * The answer of OMPL's two `checkMotion` variants from the free fraction of a segment s1 -> s2: valid
 * when the whole segment is free and s2 satisfies the bounds (the bounds are a box, hence convex: with
 * both ends inside, the whole segment is). When invalid and `lastValid` is given, its state (if any) is
 * set to the last free point and its fraction to where that point lies (strictly below 1).
 */
inline bool motionFromFreeFraction(const ompl::base::SpaceInformation& si, const ompl::base::State* s1,
                                   const ompl::base::State* s2, double freeFraction,
                                   std::pair<ompl::base::State*, double>* lastValid)
{
    const bool valid = freeFraction >= 1.0 && si.satisfiesBounds(s2);
    if (!valid && lastValid)
    {
        const double t = std::min(freeFraction, 1.0 - 1e-9);
        if (lastValid->first)
            si.getStateSpace()->interpolate(s1, s2, t, lastValid->first);
        lastValid->second = t;
    }
    return valid;
}

} // namespace ompl_mav
