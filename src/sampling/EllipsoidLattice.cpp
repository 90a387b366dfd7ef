#include <ompl_mav/sampling/EllipsoidLattice.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ompl_mav
{

namespace
{
std::string str(const Eigen::Vector3d& v)
{
    std::ostringstream s;
    s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
    return s.str();
}
} // namespace

EllipsoidLattice::EllipsoidLattice(const Eigen::Vector3d& semiAxes, const Eigen::Matrix3d& rotation,
                                   const Eigen::Vector3d& centre, const Eigen::Vector3d& lower,
                                   const Eigen::Vector3d& upper, unsigned order, std::size_t maxPoints)
    : r_(semiAxes), R_(rotation), c_(centre), lower_(lower), upper_(upper), order_(order)
{
    if (!(semiAxes.array() > 0.0).all() || !semiAxes.allFinite())
        throw std::invalid_argument("EllipsoidLattice: semi-axes must be positive and finite, got " +
                                    str(semiAxes));
    if (order == 0)
        throw std::invalid_argument("EllipsoidLattice: order must be at least 1, got 0");
    if (!rotation.allFinite() ||
        (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        rotation.determinant() < 0.0)
        throw std::invalid_argument("EllipsoidLattice: the rotation matrix is not a proper rotation");
    if (!centre.allFinite())
        throw std::invalid_argument("EllipsoidLattice: centre is not finite: " + str(centre));
    if (!(lower.array() <= upper.array()).all())
        throw std::invalid_argument("EllipsoidLattice: bounds not ordered, lower " + str(lower) + " upper " +
                                    str(upper));

    const double rMin = semiAxes.minCoeff();
    h_ = 2.0 * rMin / (2.0 * order + 1.0);
    // Half-counts per axis: the largest m with m h <= r_i (a tiny tolerance keeps r_i = m h exactly).
    // Counted in doubles and checked before the conversion to int: a very elongated ellipsoid's count does
    // not fit in an int.
    const Eigen::Vector3d halfCounts = (semiAxes / h_ * (1.0 + 1e-12)).array().floor();
    const double candidates =
        (2.0 * halfCounts[0] + 1.0) * (2.0 * halfCounts[1] + 1.0) * (2.0 * halfCounts[2] + 1.0);
    if (!(candidates <= static_cast<double>(maxPoints)))
    {
        std::ostringstream s;
        s << "EllipsoidLattice: semi-axes " << str(semiAxes) << " at order " << order << " give "
          << candidates << " candidate points, more than the limit " << maxPoints;
        throw std::invalid_argument(s.str());
    }
    const Eigen::Vector3i m = halfCounts.cast<int>();

    const Eigen::Vector3d inv = semiAxes.cwiseInverse();
    const double tol = 1e-9;
    points_.reserve(static_cast<std::size_t>(candidates * 0.53) + 1); // ellipsoid / box volume = pi / 6
    for (int k = -m[2]; k <= m[2]; ++k)
        for (int j = -m[1]; j <= m[1]; ++j)
            for (int i = -m[0]; i <= m[0]; ++i)
            {
                const Eigen::Vector3d q(h_ * i, h_ * j, h_ * k);
                if (q.cwiseProduct(inv).squaredNorm() > 1.0 + 1e-12)
                    continue;
                ++unclipped_;
                const Eigen::Vector3d p = c_ + R_ * q;
                if ((p.array() >= lower.array() - tol).all() && (p.array() <= upper.array() + tol).all())
                    points_.push_back(p.cwiseMax(lower).cwiseMin(upper));
            }
}

EllipsoidLattice EllipsoidLattice::between(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                           const Eigen::Vector3d& lower, const Eigen::Vector3d& upper,
                                           double minRadius, unsigned order)
{
    return EllipsoidLattice(semiAxesBetween(start, goal, minRadius), rotationOnto(goal - start),
                            0.5 * (start + goal), lower, upper, order);
}

Eigen::Vector3d EllipsoidLattice::semiAxesBetween(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                                  double minRadius)
{
    if (!(minRadius > 0.0) || !std::isfinite(minRadius))
        throw std::invalid_argument("EllipsoidLattice: minRadius must be positive and finite, got " +
                                    std::to_string(minRadius));
    if (!start.allFinite() || !goal.allFinite())
        throw std::invalid_argument("EllipsoidLattice: start " + str(start) + " or goal " + str(goal) +
                                    " is not finite");
    return Eigen::Vector3d(minRadius, minRadius, std::max(minRadius, (goal - start).norm()));
}

Eigen::Matrix3d EllipsoidLattice::rotationOnto(const Eigen::Vector3d& direction)
{
    const double n = direction.norm();
    if (!(n > 1e-12) || !std::isfinite(n))
        return Eigen::Matrix3d::Identity();
    const Eigen::Vector3d d = direction / n;
    const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d v = ez.cross(d);
    const double s = v.norm();
    const double c = ez.dot(d);
    if (s < 1e-12)
    {
        if (c > 0.0)
            return Eigen::Matrix3d::Identity();
        return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
    }
    Eigen::Matrix3d vx;
    vx << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
    return Eigen::Matrix3d::Identity() + vx + vx * vx * ((1.0 - c) / (s * s));
}

bool EllipsoidLattice::insideEllipsoid(const Eigen::Vector3d& p, double tolerance) const
{
    if (h_ == 0.0)
        return false;
    return toLocal(p).cwiseQuotient(r_).squaredNorm() <= 1.0 + tolerance;
}

} // namespace ompl_mav
