#pragma once

#include <ompl/util/RandomNumbers.h>

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace ompl_mav
{

/**
 * The deterministic search space of the paper (Section III.B, the intent of Algorithm 1): the points of a
 * cubic lattice of spacing h = 2 r_min / (2n + 1) (r_min the smallest semi-axis, n the order) that lie in
 * an ellipsoid with semi-axes r, rotated by R and centred at c, clipped to the state-space bounds.
 *
 * In the ellipsoid's own frame the lattice is {h (i, j, k) : i, j, k integers, sum (h i / r_x)^2 + ... <= 1}:
 * it contains the centre and is symmetric in all eight octants; the world point is c + R p. Along the
 * smallest axis there are exactly 2n + 1 points. All lengths in metres, world frame.
 *
 * between() builds the paper's adaptive search space for a start and a goal; see there for how the
 * semi-axes are defined and why.
 */
class EllipsoidLattice
{
public:
    /** An empty lattice (no points). */
    EllipsoidLattice() = default;

    /**
     * Throws std::invalid_argument when a semi-axis is not positive and finite, `order` is 0, R is not a
     * rotation, the bounds are not ordered or the lattice would exceed `maxPoints` candidate points.
     */
    EllipsoidLattice(const Eigen::Vector3d& semiAxes, const Eigen::Matrix3d& rotation,
                     const Eigen::Vector3d& centre, const Eigen::Vector3d& lower,
                     const Eigen::Vector3d& upper, unsigned order = 4, std::size_t maxPoints = 5000000);

    /**
     * The adaptive search space between `start` and `goal`: centre at the midpoint, R = rotationOnto(goal -
     * start), semi-axes semiAxesBetween(start, goal, minRadius).
     */
    static EllipsoidLattice between(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                    const Eigen::Vector3d& lower, const Eigen::Vector3d& upper,
                                    double minRadius = 4.0, unsigned order = 4);

    /**
     * Semi-axes r_i = max(minRadius, |goal_i - start_i|), with goal - start expressed in the ellipsoid's
     * frame (where it is |goal - start| e_z): r = (minRadius, minRadius, max(minRadius, |goal - start|)). The
     * paper takes the components in the world frame and then rotates the ellipsoid; that puts start and goal
     * outside it whenever the line between them is not diagonal (forest: r_z = 4 m along a 38 m line). In the
     * ellipsoid's frame the same formula always contains both (they lie at +-|goal - start|/2 on z).
     */
    static Eigen::Vector3d semiAxesBetween(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                           double minRadius = 4.0);

    /**
     * The rotation that turns e_z onto `direction` (Rodrigues: R = I + [v]x + [v]x^2 (1 - c) / s^2, v = e_z x
     * d, s = |v|, c = e_z . d). Identity for a zero direction or one parallel to e_z; a half turn about x for
     * one antiparallel to e_z.
     */
    static Eigen::Matrix3d rotationOnto(const Eigen::Vector3d& direction);

    /** The lattice points inside the bounds, world frame (m). */
    const std::vector<Eigen::Vector3d>& points() const { return points_; }
    std::size_t size() const { return points_.size(); }
    bool empty() const { return points_.empty(); }
    /** Number of lattice points in the ellipsoid before clipping to the bounds. */
    std::size_t unclippedSize() const { return unclipped_; }

    /** Lattice spacing h (m); 0 for an empty default lattice. */
    double spacing() const { return h_; }
    unsigned order() const { return order_; }
    const Eigen::Vector3d& semiAxes() const { return r_; }
    const Eigen::Matrix3d& rotation() const { return R_; }
    const Eigen::Vector3d& centre() const { return c_; }
    const Eigen::Vector3d& lower() const { return lower_; }
    const Eigen::Vector3d& upper() const { return upper_; }

    /** A jittered lattice pick (m, world frame): a point drawn uniformly, plus a jitter uniform in
     *  [-h/2, h/2] along each axis of the ellipsoid's frame, clamped to [lower, upper]. Draws from `rng`
     *  the index, then the jitter's three components. Not for an empty lattice. */
    Eigen::Vector3d jitteredPoint(ompl::RNG& rng, const Eigen::Vector3d& lower,
                                  const Eigen::Vector3d& upper) const
    {
        const Eigen::Vector3d& p =
            points_[static_cast<std::size_t>(rng.uniformInt(0, static_cast<int>(points_.size()) - 1))];
        const double half = 0.5 * h_;
        const Eigen::Vector3d jitter(rng.uniformReal(-half, half), rng.uniformReal(-half, half),
                                     rng.uniformReal(-half, half));
        return (p + R_ * jitter).cwiseMax(lower).cwiseMin(upper);
    }

    /** A world point in the ellipsoid's frame: R^T (p - c). */
    Eigen::Vector3d toLocal(const Eigen::Vector3d& p) const { return R_.transpose() * (p - c_); }
    /** A point of the ellipsoid's frame in the world: c + R q. */
    Eigen::Vector3d toWorld(const Eigen::Vector3d& q) const { return c_ + R_ * q; }
    /** Whether a world point lies in the (closed) ellipsoid, up to a relative tolerance. */
    bool insideEllipsoid(const Eigen::Vector3d& p, double tolerance = 1e-9) const;

private:
    std::vector<Eigen::Vector3d> points_;
    Eigen::Vector3d r_{Eigen::Vector3d::Zero()};
    Eigen::Matrix3d R_{Eigen::Matrix3d::Identity()};
    Eigen::Vector3d c_{Eigen::Vector3d::Zero()};
    Eigen::Vector3d lower_{Eigen::Vector3d::Zero()};
    Eigen::Vector3d upper_{Eigen::Vector3d::Zero()};
    double h_{0.0};
    unsigned order_{0};
    std::size_t unclipped_{0};
};

} // namespace ompl_mav
