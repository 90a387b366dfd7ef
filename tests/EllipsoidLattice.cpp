#include <ompl_mav/sampling/EllipsoidLattice.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <set>
#include <stdexcept>
#include <tuple>

using ompl_mav::EllipsoidLattice;

namespace
{
const Eigen::Vector3d kHuge(1e4, 1e4, 1e4);

// Brute-force count of the points h (i, j, k) inside the ellipsoid, over a box generously larger than it.
std::size_t bruteForceCount(const Eigen::Vector3d& r, double h)
{
    const int m = static_cast<int>(std::ceil(r.maxCoeff() / h)) + 2;
    std::size_t n = 0;
    for (int i = -m; i <= m; ++i)
        for (int j = -m; j <= m; ++j)
            for (int k = -m; k <= m; ++k)
            {
                const Eigen::Vector3d q(h * i, h * j, h * k);
                if (q.cwiseQuotient(r).squaredNorm() <= 1.0 + 1e-12)
                    ++n;
            }
    return n;
}

std::tuple<long, long, long> indices(const EllipsoidLattice& l, const Eigen::Vector3d& p)
{
    const Eigen::Vector3d q = l.toLocal(p) / l.spacing();
    return {std::lround(q.x()), std::lround(q.y()), std::lround(q.z())};
}
} // namespace

TEST(EllipsoidLattice, SpacingAndOrderAlongTheSmallestAxis)
{
    const Eigen::Vector3d r(6.0, 4.0, 9.0);
    EllipsoidLattice l(r, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), -kHuge, kHuge, 4);
    EXPECT_DOUBLE_EQ(l.spacing(), 2.0 * 4.0 / 9.0);
    // Exactly 2n+1 points on the y axis (the smallest one).
    int onY = 0;
    for (const auto& p : l.points())
        if (std::abs(p.x()) < 1e-9 && std::abs(p.z()) < 1e-9)
            ++onY;
    EXPECT_EQ(onY, 9);
}

TEST(EllipsoidLattice, CountEqualsBruteForceAndPointsAreOnTheGrid)
{
    for (const Eigen::Vector3d& r :
         {Eigen::Vector3d(4, 4, 4), Eigen::Vector3d(4, 4, 25.5), Eigen::Vector3d(2.5, 7, 3.3)})
        for (unsigned n : {1u, 3u, 4u, 6u})
        {
            const Eigen::Matrix3d R = EllipsoidLattice::rotationOnto(Eigen::Vector3d(1, -2, 0.5));
            const Eigen::Vector3d c(3, -1, 2);
            EllipsoidLattice l(r, R, c, -kHuge, kHuge, n);
            const double h = 2.0 * r.minCoeff() / (2.0 * n + 1.0);
            ASSERT_DOUBLE_EQ(l.spacing(), h);
            EXPECT_EQ(l.size(), bruteForceCount(r, h)) << r.transpose() << " n=" << n;
            EXPECT_EQ(l.size(), l.unclippedSize());
            std::set<std::tuple<long, long, long>> seen;
            for (const auto& p : l.points())
            {
                EXPECT_TRUE(l.insideEllipsoid(p));
                const Eigen::Vector3d q = l.toLocal(p) / h;
                EXPECT_LT((q - q.array().round().matrix()).norm(), 1e-6); // on the lattice of spacing h
                EXPECT_TRUE(seen.insert(indices(l, p)).second);           // no duplicates
            }
        }
}

TEST(EllipsoidLattice, SymmetricInAllEightOctantsBeforeRotation)
{
    const Eigen::Vector3d r(5.0, 4.0, 11.0);
    const Eigen::Matrix3d R = EllipsoidLattice::rotationOnto(Eigen::Vector3d(0.3, 0.9, -0.2));
    EllipsoidLattice l(r, R, Eigen::Vector3d(1, 2, 3), -kHuge, kHuge, 4);
    std::set<std::tuple<long, long, long>> set;
    for (const auto& p : l.points())
        set.insert(indices(l, p));
    ASSERT_EQ(set.size(), l.size());
    for (const auto& [i, j, k] : set)
        for (int sx : {-1, 1})
            for (int sy : {-1, 1})
                for (int sz : {-1, 1})
                    EXPECT_TRUE(set.count({sx * i, sy * j, sz * k})) << i << " " << j << " " << k;
    EXPECT_TRUE(set.count({0, 0, 0})); // the centre
}

TEST(EllipsoidLattice, ClippedToTheBoundsAgainstBruteForce)
{
    const Eigen::Vector3d start(1, 1, 1), goal(19, 19, 19), lo(0, 0, 0), hi(20, 20, 20);
    const auto l = EllipsoidLattice::between(start, goal, lo, hi, 4.0, 4);
    EllipsoidLattice unclipped(l.semiAxes(), l.rotation(), l.centre(), -kHuge, kHuge, 4);
    std::size_t inside = 0;
    for (const auto& p : unclipped.points())
        if ((p.array() >= lo.array() - 1e-9).all() && (p.array() <= hi.array() + 1e-9).all())
            ++inside;
    EXPECT_EQ(l.size(), inside);
    EXPECT_LT(l.size(), l.unclippedSize());
    for (const auto& p : l.points())
    {
        EXPECT_TRUE((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) << p.transpose();
        EXPECT_TRUE(l.insideEllipsoid(p, 1e-6));
    }
}

TEST(EllipsoidLattice, BetweenStartAndGoal)
{
    const Eigen::Vector3d lo(-20, -10, 0), hi(20, 10, 5);
    const Eigen::Vector3d start(-19, 0, 1), goal(19, 0, 1);
    const auto l = EllipsoidLattice::between(start, goal, lo, hi, 4.0, 4);
    EXPECT_TRUE(l.centre().isApprox(Eigen::Vector3d(0, 0, 1)));
    EXPECT_TRUE(l.semiAxes().isApprox(Eigen::Vector3d(4, 4, 38)));
    EXPECT_TRUE(l.insideEllipsoid(start));
    EXPECT_TRUE(l.insideEllipsoid(goal));
    // A short move gives the minimum radius everywhere: a sphere of radius 4.
    const auto s =
        EllipsoidLattice::between(Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(1, 0, 2), lo, hi, 4.0, 4);
    EXPECT_TRUE(s.semiAxes().isApprox(Eigen::Vector3d(4, 4, 4)));
}

TEST(EllipsoidLattice, RotationTurnsZOntoTheDirection)
{
    for (const Eigen::Vector3d& d :
         {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(18, 18, 18), Eigen::Vector3d(0, -3, 0),
          Eigen::Vector3d(0.1, 0.2, -5), Eigen::Vector3d(0, 0, 7), Eigen::Vector3d(0, 0, -2),
          Eigen::Vector3d(1e-9, 0, -1)})
    {
        const Eigen::Matrix3d R = EllipsoidLattice::rotationOnto(d);
        EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12) << d.transpose();
        EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
        EXPECT_LT((R * Eigen::Vector3d::UnitZ() - d.normalized()).norm(), 1e-9) << d.transpose();
    }
    EXPECT_TRUE(EllipsoidLattice::rotationOnto(Eigen::Vector3d::Zero()).isIdentity());
}

TEST(EllipsoidLattice, StartEqualsGoal)
{
    const Eigen::Vector3d p(5, 5, 5);
    const auto l =
        EllipsoidLattice::between(p, p, Eigen::Vector3d::Zero(), Eigen::Vector3d(20, 20, 20), 4.0, 4);
    EXPECT_TRUE(l.rotation().isIdentity());
    EXPECT_TRUE(l.semiAxes().isApprox(Eigen::Vector3d(4, 4, 4)));
    EXPECT_EQ(l.size(), bruteForceCount(l.semiAxes(), l.spacing()));
}

TEST(EllipsoidLattice, RejectsBadInputNamingIt)
{
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    EXPECT_THROW(EllipsoidLattice(Eigen::Vector3d(0, 1, 1), I, Eigen::Vector3d::Zero(), -kHuge, kHuge),
                 std::invalid_argument);
    EXPECT_THROW(EllipsoidLattice(Eigen::Vector3d(1, 1, 1), I, Eigen::Vector3d::Zero(), -kHuge, kHuge, 0),
                 std::invalid_argument);
    EXPECT_THROW(EllipsoidLattice(Eigen::Vector3d(1, 1, 1), 2.0 * I, Eigen::Vector3d::Zero(), -kHuge, kHuge),
                 std::invalid_argument);
    EXPECT_THROW(EllipsoidLattice(Eigen::Vector3d(1, 1, 1), I, Eigen::Vector3d::Zero(), kHuge, -kHuge),
                 std::invalid_argument);
    EXPECT_THROW(
        EllipsoidLattice(Eigen::Vector3d(0.001, 1000, 1000), I, Eigen::Vector3d::Zero(), -kHuge, kHuge),
        std::invalid_argument);
    EXPECT_THROW(EllipsoidLattice::semiAxesBetween(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), -1.0),
                 std::invalid_argument);
}
