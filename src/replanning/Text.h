#pragma once
// Fixed-point text of positions and distances (m) for the replanning stage's log and failure reasons.

#include <Eigen/Core>

#include <cstdio>
#include <string>

namespace ompl_mav::replanning_text
{

/** "(x, y, z)" with two decimals. */
inline std::string fmt(const Eigen::Vector3d& p)
{
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.2f, %.2f, %.2f)", p.x(), p.y(), p.z());
    return buf;
}

/** v with `precision` decimals. */
inline std::string fmt(double v, int precision = 2)
{
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*f", precision, v);
    return buf;
}

} // namespace ompl_mav::replanning_text
