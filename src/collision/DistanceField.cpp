#include <ompl_mav/collision/DistanceField.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ompl_mav
{
namespace
{
constexpr double kFar = 1e30; // "no site": large enough never to win, finite so the envelope arithmetic holds
/** Largest grid: 2^28 cells of 4 bytes, 1 GB (a 100 x 100 x 20 m box at 0.1 m is 2 * 10^8 cells). */
constexpr double kMaxCells = 268435456.0;

// Felzenszwalb-Huttenlocher 1-D squared distance transform of f (n samples, stride apart) in place: the
// lower envelope of the parabolas (q - v)^2 + f(v). Scratch buffers come from the caller.
void transform1d(float* f, long n, long stride, std::vector<double>& in, std::vector<long>& v,
                 std::vector<double>& z)
{
    for (long q = 0; q < n; ++q)
        in[q] = f[q * stride];
    const auto intersection = [&](long q, long p)
    { return ((in[q] + double(q) * q) - (in[p] + double(p) * p)) / (2.0 * (q - p)); };
    long k = 0;
    v[0] = 0;
    z[0] = -std::numeric_limits<double>::infinity();
    z[1] = std::numeric_limits<double>::infinity();
    for (long q = 1; q < n; ++q)
    {
        double s = intersection(q, v[k]);
        while (s <= z[k])
        {
            --k;
            s = intersection(q, v[k]);
        }
        ++k;
        v[k] = q;
        z[k] = s;
        z[k + 1] = std::numeric_limits<double>::infinity();
    }
    k = 0;
    for (long q = 0; q < n; ++q)
    {
        while (z[k + 1] < q)
            ++k;
        const double d = static_cast<double>(q - v[k]);
        f[q * stride] = static_cast<float>(std::min(kFar, d * d + in[v[k]]));
    }
}
// The highest set bit of row in cells [lo, hi] (lo <= hi), or -1.
long highestSet(const std::uint64_t* row, long lo, long hi)
{
    for (long w = hi >> 6; w >= (lo >> 6); --w)
    {
        std::uint64_t bits = row[w];
        if (w == (hi >> 6) && (hi & 63) != 63)
            bits &= (std::uint64_t(1) << ((hi & 63) + 1)) - 1;
        if (w == (lo >> 6))
            bits &= ~((std::uint64_t(1) << (lo & 63)) - 1);
        if (bits)
            return 64 * w + 63 - __builtin_clzll(bits);
    }
    return -1;
}

// The lowest set bit of row in cells [lo, hi] (lo <= hi), or -1.
long lowestSet(const std::uint64_t* row, long lo, long hi)
{
    for (long w = lo >> 6; w <= (hi >> 6); ++w)
    {
        std::uint64_t bits = row[w];
        if (w == (lo >> 6))
            bits &= ~((std::uint64_t(1) << (lo & 63)) - 1);
        if (w == (hi >> 6) && (hi & 63) != 63)
            bits &= (std::uint64_t(1) << ((hi & 63) + 1)) - 1;
        if (bits)
            return 64 * w + __builtin_ctzll(bits);
    }
    return -1;
}

// Distance (cells) from coordinate g to the cell interval [i, i + 1].
inline double toCell(double g, long i)
{
    return std::max({0.0, static_cast<double>(i) - g, g - static_cast<double>(i + 1)});
}
} // namespace

bool DistanceField::exactDistance(const Eigen::Vector3d& p, double maxDistance, double& distance) const
{
    if (!(maxDistance >= 0.0) || !std::isfinite(maxDistance) || !p.allFinite())
        return false;
    // In cell units: cells whose interval meets [g - R, g + R] on every axis, all inside the grid.
    const Eigen::Vector3d g = (p - origin_) / resolution_;
    const double reach = maxDistance / resolution_;
    long lo[3], hi[3];
    for (int a = 0; a < 3; ++a)
    {
        // in double first: far points must not overflow the cast
        if (!(g[a] - reach >= 0.0) || !(g[a] + reach < static_cast<double>(dims_[a])))
            return false;
        lo[a] = static_cast<long>(std::floor(g[a] - reach));
        hi[a] = static_cast<long>(std::floor(g[a] + reach));
        if (lo[a] < 0 || hi[a] >= dims_[a])
            return false;
    }
    const long cx = static_cast<long>(std::floor(g.x())), cy = static_cast<long>(std::floor(g.y())),
               cz = static_cast<long>(std::floor(g.z()));
    double best = reach * reach; // squared, cells; only nearer (or equally near) voxels replace it
    bool found = false;
    const auto scanRow = [&](long j, long k, double yz2)
    {
        const double w = std::sqrt(best - yz2);
        const long i0 = std::max(lo[0], static_cast<long>(std::floor(g.x() - w)));
        const long i1 = std::min(hi[0], static_cast<long>(std::floor(g.x() + w)));
        if (i0 > i1)
            return;
        const std::uint64_t* row = &occupied_[static_cast<std::size_t>((k * dims_.y() + j) * rowWords_)];
        // the nearest occupied cell of this row on each side of p's column
        const long candidates[2] = {i0 <= std::min(cx, i1) ? highestSet(row, i0, std::min(cx, i1)) : -1,
                                    std::max(cx + 1, i0) <= i1 ? lowestSet(row, std::max(cx + 1, i0), i1)
                                                               : -1};
        for (const long i : candidates)
        {
            if (i < 0)
                continue;
            const double dx = toCell(g.x(), i);
            if (dx * dx + yz2 <= best)
            {
                best = dx * dx + yz2;
                found = true;
            }
        }
    };
    // Rows outwards from p's own, each direction stopped as soon as its rows lie farther than the best
    // voxel so far: near a surface only a few rows are read.
    const auto scanPlane = [&](long k, double z2)
    {
        for (long j = cy; j >= lo[1]; --j)
        {
            const double dy = toCell(g.y(), j);
            if (dy * dy + z2 > best)
                break;
            scanRow(j, k, dy * dy + z2);
        }
        for (long j = cy + 1; j <= hi[1]; ++j)
        {
            const double dy = toCell(g.y(), j);
            if (dy * dy + z2 > best)
                break;
            scanRow(j, k, dy * dy + z2);
        }
    };
    for (long k = cz; k >= lo[2]; --k)
    {
        const double dz = toCell(g.z(), k);
        if (dz * dz > best)
            break;
        scanPlane(k, dz * dz);
    }
    for (long k = cz + 1; k <= hi[2]; ++k)
    {
        const double dz = toCell(g.z(), k);
        if (dz * dz > best)
            break;
        scanPlane(k, dz * dz);
    }
    distance = found ? std::sqrt(best) * resolution_ : std::numeric_limits<double>::infinity();
    return true;
}

DistanceField::DistanceField(const octomap::OcTree& tree, const Eigen::Vector3d& lower,
                             const Eigen::Vector3d& upper, double margin)
    : resolution_(tree.getResolution()),
      halfDiagonal_(0.5 * std::sqrt(3.0) * tree.getResolution() + kRounding)
{
    if (!(upper.array() > lower.array()).all() || !(margin >= 0.0))
        throw std::invalid_argument("DistanceField: empty box or negative margin");
    // The grid's size is checked before it is rounded to integers or allocated: a huge box or margin (or an
    // infinite one) is an error, not a failed allocation or an overflow.
    const double cells = ((upper - lower).array() + 2.0 * margin + 2.0 * resolution_).prod() /
                         (resolution_ * resolution_ * resolution_);
    if (!std::isfinite(cells) || cells > kMaxCells)
        throw std::invalid_argument("DistanceField: a grid of " + std::to_string(cells) +
                                    " cells (box plus margin " + std::to_string(margin) + " m) exceeds " +
                                    std::to_string(kMaxCells));
    origin_ = ((lower.array() - margin) / resolution_).floor() * resolution_;
    const Eigen::Vector3d top = ((upper.array() + margin) / resolution_).ceil() * resolution_;
    dims_ = ((top - origin_) / resolution_).array().round().cast<long>();
    const std::size_t total = static_cast<std::size_t>(dims_.prod());
    cells_.assign(total, static_cast<float>(kFar));
    rowWords_ = (dims_.x() + 63) / 64;
    occupied_.assign(static_cast<std::size_t>(rowWords_ * dims_.y() * dims_.z()), 0);

    // sites: every cell inside an occupied leaf (pruned leaves cover several cells)
    const auto index = [&](long i, long j, long k)
    { return static_cast<std::size_t>((k * dims_.y() + j) * dims_.x() + i); };
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    {
        if (!tree.isNodeOccupied(*it))
            continue;
        const double half = 0.5 * it.getSize();
        const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
        Eigen::Matrix<long, 3, 1> lo, hi;
        for (int a = 0; a < 3; ++a)
        {
            lo[a] = std::max<long>(0, std::lround((c[a] - half - origin_[a]) / resolution_));
            hi[a] = std::min<long>(dims_[a], std::lround((c[a] + half - origin_[a]) / resolution_));
        }
        for (long k = lo.z(); k < hi.z(); ++k)
            for (long j = lo.y(); j < hi.y(); ++j)
                for (long i = lo.x(); i < hi.x(); ++i)
                {
                    cells_[index(i, j, k)] = 0.0f;
                    occupied_[static_cast<std::size_t>((k * dims_.y() + j) * rowWords_ + (i >> 6))] |=
                        std::uint64_t(1) << (i & 63);
                }
    }

    const long longest = dims_.maxCoeff();
    std::vector<double> in(longest), z(longest + 1);
    std::vector<long> v(longest);
    for (long k = 0; k < dims_.z(); ++k)
        for (long j = 0; j < dims_.y(); ++j)
            transform1d(&cells_[index(0, j, k)], dims_.x(), 1, in, v, z);
    for (long k = 0; k < dims_.z(); ++k)
        for (long i = 0; i < dims_.x(); ++i)
            transform1d(&cells_[index(i, 0, k)], dims_.y(), dims_.x(), in, v, z);
    for (long j = 0; j < dims_.y(); ++j)
        for (long i = 0; i < dims_.x(); ++i)
            transform1d(&cells_[index(i, j, 0)], dims_.z(), dims_.x() * dims_.y(), in, v, z);
    for (float& c : cells_)
        c = c >= static_cast<float>(kFar) ? std::numeric_limits<float>::infinity()
                                          : std::sqrt(c) * static_cast<float>(resolution_);
}

} // namespace ompl_mav
