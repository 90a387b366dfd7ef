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
constexpr double kFar = 1e30;  // "no site": large enough never to win, finite so the envelope arithmetic holds

// Felzenszwalb-Huttenlocher 1-D squared distance transform of f (n samples, stride apart) in place: the
// lower envelope of the parabolas (q - v)^2 + f(v). Scratch buffers come from the caller.
void transform1d(float* f, long n, long stride, std::vector<double>& in, std::vector<long>& v, std::vector<double>& z)
{
    for (long q = 0; q < n; ++q)
        in[q] = f[q * stride];
    const auto intersection = [&](long q, long p) {
        return ((in[q] + double(q) * q) - (in[p] + double(p) * p)) / (2.0 * (q - p));
    };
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
}  // namespace

DistanceField::DistanceField(const octomap::OcTree& tree, const Eigen::Vector3d& lower, const Eigen::Vector3d& upper,
                             double margin)
  : resolution_(tree.getResolution()), slack_(std::sqrt(3.0) * tree.getResolution() + 1e-5)
{
    if (!(upper.array() > lower.array()).all() || !(margin >= 0.0))
        throw std::invalid_argument("DistanceField: empty box or negative margin");
    origin_ = ((lower.array() - margin) / resolution_).floor() * resolution_;
    const Eigen::Vector3d top = ((upper.array() + margin) / resolution_).ceil() * resolution_;
    dims_ = ((top - origin_) / resolution_).array().round().cast<long>();
    const std::size_t total = static_cast<std::size_t>(dims_.prod());
    cells_.assign(total, static_cast<float>(kFar));

    // sites: every cell inside an occupied leaf (pruned leaves cover several cells)
    const auto index = [&](long i, long j, long k) { return static_cast<std::size_t>((k * dims_.y() + j) * dims_.x() + i); };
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
                    cells_[index(i, j, k)] = 0.0f;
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

}  // namespace ompl_mav
