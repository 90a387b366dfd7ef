#include <ompl_mav/environment/DepthCamera.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ompl_mav
{
namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();

/** Narrows the ray-parameter interval [t0, t1] to where o + t d lies in the slab [lo, hi] of one axis. */
bool clipSlab(double o, double d, double lo, double hi, double& t0, double& t1)
{
    if (d == 0.0)
        return o >= lo && o <= hi;
    double a = (lo - o) / d;
    double b = (hi - o) / d;
    if (a > b)
        std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    return t0 <= t1;
}

/** Entry parameter t >= 0 of the unit ray into the box, or +inf when it misses; 0 when o is inside. */
double rayBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
              const Eigen::Vector3d& hi)
{
    double t0 = 0.0, t1 = kInf;
    for (int a = 0; a < 3; ++a)
        if (!clipSlab(o[a], d[a], lo[a], hi[a], t0, t1))
            return kInf;
    return t0;
}

/** Entry parameter t >= 0 of the unit ray into the solid vertical cylinder (side or caps), or +inf. */
double rayCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Cylinder& c)
{
    double t0 = 0.0, t1 = kInf;
    if (!clipSlab(o.z(), d.z(), c.zMin, c.zMax, t0, t1))
        return kInf;
    const double ox = o.x() - c.centre.x(), oy = o.y() - c.centre.y();
    const double a = d.x() * d.x() + d.y() * d.y();
    const double cc = ox * ox + oy * oy - c.radius * c.radius;
    if (a == 0.0)
        return cc <= 0.0 ? t0 : kInf;
    const double b = ox * d.x() + oy * d.y();
    const double disc = b * b - a * cc;
    if (disc < 0.0)
        return kInf;
    // Numerically stable roots of a t^2 + 2 b t + cc = 0.
    const double sq = std::sqrt(disc);
    const double q = b >= 0.0 ? -(b + sq) : -(b - sq);
    double r0 = q / a;
    double r1 = q != 0.0 ? cc / q : r0;
    if (r0 > r1)
        std::swap(r0, r1);
    t0 = std::max(t0, r0);
    t1 = std::min(t1, r1);
    return t0 <= t1 ? t0 : kInf;
}
} // namespace

DepthCamera::DepthCamera(const DepthCameraSettings& settings) : settings_(settings)
{
    init();
}

DepthCamera::DepthCamera(const DepthCameraSettings& settings, std::uint_fast32_t seed)
    : settings_(settings), rng_(seed)
{
    init();
}

void DepthCamera::init()
{
    const DepthCameraSettings& s = settings_;
    if (s.width == 0 || s.height == 0)
        throw std::invalid_argument("DepthCamera: image size must be positive, got " +
                                    std::to_string(s.width) + " x " + std::to_string(s.height));
    if (!(s.horizontalFov > 0.0 && s.horizontalFov < kPi) || !(s.verticalFov > 0.0 && s.verticalFov < kPi))
        throw std::invalid_argument("DepthCamera: field of view must be in (0, pi) rad, got " +
                                    std::to_string(s.horizontalFov) + " x " + std::to_string(s.verticalFov));
    if (!(s.minRange >= 0.0 && s.minRange < s.maxRange && std::isfinite(s.maxRange)))
        throw std::invalid_argument("DepthCamera: need 0 <= minRange < maxRange < inf, got minRange " +
                                    std::to_string(s.minRange) + ", maxRange " + std::to_string(s.maxRange));
    if (!(s.noiseStdDev >= 0.0 && std::isfinite(s.noiseStdDev)))
        throw std::invalid_argument("DepthCamera: noiseStdDev must be >= 0, got " +
                                    std::to_string(s.noiseStdDev));

    const double tu = std::tan(0.5 * s.horizontalFov), tv = std::tan(0.5 * s.verticalFov);
    rays_.clear();
    rays_.reserve(std::size_t(s.width) * s.height);
    for (unsigned j = 0; j < s.height; ++j)
        for (unsigned i = 0; i < s.width; ++i)
        {
            const double u = tu * (1.0 - 2.0 * (i + 0.5) / s.width);
            const double v = tv * (1.0 - 2.0 * (j + 0.5) / s.height);
            rays_.push_back(Eigen::Vector3d(1.0, u, v).normalized());
        }
}

Eigen::Isometry3d DepthCamera::pose(const Eigen::Vector3d& position, double yaw, double pitch)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                     .toRotationMatrix();
    T.translation() = position;
    return T;
}

double DepthCamera::maxLength(std::size_t k) const
{
    // Noise can pull a reading from slightly beyond maxRange back into range: look 5 sigma further.
    return (settings_.maxRange + 5.0 * settings_.noiseStdDev) / rays_[k].x();
}

void DepthCamera::emit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dirWorld, std::size_t k,
                       double t, DepthScan& out)
{
    double depth = t * rays_[k].x();
    if (settings_.noiseStdDev > 0.0)
        depth += rng_.gaussian(0.0, settings_.noiseStdDev);
    if (depth < settings_.minRange || depth > settings_.maxRange)
        return;
    out.points.push_back(origin + dirWorld * (depth / rays_[k].x()));
}

void DepthCamera::scan(const World& world, const Eigen::Isometry3d& pose, DepthScan& out)
{
    const Eigen::Vector3d origin = pose.translation();
    const Eigen::Matrix3d R = pose.linear();
    out.origin = origin;
    out.points.clear();

    // Only shapes within the longest useful ray can be hit.
    double longest = 0.0;
    for (std::size_t k = 0; k < rays_.size(); ++k)
        longest = std::max(longest, maxLength(k));
    nearBoxes_.clear();
    nearCylinders_.clear();
    for (std::size_t b = 0; b < world.boxes.size(); ++b)
        if (world.boxes[b].distance(origin) <= longest)
            nearBoxes_.push_back(b);
    for (std::size_t c = 0; c < world.cylinders.size(); ++c)
        if (world.cylinders[c].distance(origin) <= longest)
            nearCylinders_.push_back(c);

    for (std::size_t k = 0; k < rays_.size(); ++k)
    {
        const Eigen::Vector3d d = R * rays_[k];
        double best = maxLength(k);
        bool hit = false;
        for (const std::size_t b : nearBoxes_)
        {
            const double t = rayBox(origin, d, world.boxes[b].min, world.boxes[b].max);
            if (t <= best)
            {
                best = t;
                hit = true;
            }
        }
        for (const std::size_t c : nearCylinders_)
        {
            const double t = rayCylinder(origin, d, world.cylinders[c]);
            if (t <= best)
            {
                best = t;
                hit = true;
            }
        }
        if (hit)
            emit(origin, d, k, best, out);
    }
}

DepthScan DepthCamera::scan(const World& world, const Eigen::Isometry3d& pose)
{
    DepthScan out;
    scan(world, pose, out);
    return out;
}

void DepthCamera::scan(const octomap::OcTree& tree, const Eigen::Isometry3d& pose, DepthScan& out)
{
    const Eigen::Vector3d origin = pose.translation();
    const Eigen::Matrix3d R = pose.linear();
    out.origin = origin;
    out.points.clear();
    const octomap::point3d o(float(origin.x()), float(origin.y()), float(origin.z()));
    const double half = 0.5 * tree.getResolution();
    octomap::point3d end;
    for (std::size_t k = 0; k < rays_.size(); ++k)
    {
        const Eigen::Vector3d d = R * rays_[k];
        const double len = maxLength(k);
        if (!tree.castRay(o, octomap::point3d(float(d.x()), float(d.y()), float(d.z())), end, true, len))
            continue;
        // castRay reports the hit voxel's centre: intersect the ray with that voxel's box exactly.
        const octomap::OcTreeKey key = tree.coordToKey(end);
        const Eigen::Vector3d c(tree.keyToCoord(key[0]), tree.keyToCoord(key[1]), tree.keyToCoord(key[2]));
        double t = rayBox(origin, d, c.array() - half, c.array() + half);
        if (!std::isfinite(t))
            t = std::max(0.0,
                         (c - origin).dot(d) - half); // float traversal grazed a voxel the exact ray misses
        if (t <= len)
            emit(origin, d, k, t, out);
    }
}

DepthScan DepthCamera::scan(const octomap::OcTree& tree, const Eigen::Isometry3d& pose)
{
    DepthScan out;
    scan(tree, pose, out);
    return out;
}

} // namespace ompl_mav
