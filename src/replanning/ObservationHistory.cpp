#include <ompl_mav/replanning/ObservationHistory.h>
#include <ompl_mav/util/Arguments.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ompl_mav
{

ObservationHistory::ObservationHistory(const DepthCameraSettings& camera, const ObservationSettings& settings,
                                       std::shared_ptr<const ObstacleDistance> map)
    : camera_(camera), settings_(settings), map_(std::move(map))
{
    const std::string owner = "Replanner";
    if (!map_)
        throw std::invalid_argument("ObservationHistory: null map");
    args::requirePositive(owner, "setting camera.horizontalFov", camera.horizontalFov);
    args::requirePositive(owner, "setting camera.verticalFov", camera.verticalFov);
    args::requirePositive(owner, "setting camera.maxRange", camera.maxRange);
    args::requireNonNegative(owner, "setting camera.minRange", camera.minRange);
    args::requireNonNegative(owner, "setting observation.gap", settings.gap);
    if (settings.scans < 1 || settings.scans > kCapacity)
        args::fail(owner, "setting observation.scans", "in [1, 64]", settings.scans);
    tanHalfHorizontal_ = std::tan(0.5 * camera.horizontalFov);
    tanHalfVertical_ = std::tan(0.5 * camera.verticalFov);
}

void ObservationHistory::add(const Eigen::Vector3d& origin, double yaw)
{
    if (!origin.allFinite() || !std::isfinite(yaw))
        return;
    scans_[next_] = {origin, yaw};
    next_ = (next_ + 1) % scans_.size();
    count_ = std::min<std::size_t>(count_ + 1, std::min<std::size_t>(scans_.size(), settings_.scans));
}

bool ObservationHistory::seenFrom(const ScanPose& pose, const Eigen::Vector3d& p) const
{
    const Eigen::Vector3d r = p - pose.origin;
    const double c = std::cos(pose.yaw), sn = std::sin(pose.yaw);
    const double forward = c * r.x() + sn * r.y();
    const double left = -sn * r.x() + c * r.y();
    if (forward < camera_.minRange || forward > camera_.maxRange ||
        std::abs(left) > forward * tanHalfHorizontal_ ||
        (settings_.vertical && std::abs(r.z()) > forward * tanHalfVertical_))
        return false;
    // In the field of view; seen unless an occupied voxel lies on the line of sight.
    const double length = r.norm();
    const Eigen::Vector3d dir = r / length;
    for (double t = 0.0; t < length;)
    {
        const double d = map_->distance(pose.origin + t * dir);
        if (d < 0.02)
            return false;
        t += d;
    }
    return true;
}

bool ObservationHistory::observed(const Eigen::Vector3d& p) const
{
    for (std::size_t k = 0; k < count_; ++k)
        if (seenFrom(scans_[(next_ + scans_.size() - 1 - k) % scans_.size()], p))
            return true;
    return false;
}

bool ObservationHistory::gapObserved(const Eigen::Vector3d& p, double radius, Eigen::Vector3d& where) const
{
    if (settings_.gap <= 0.0)
        return true;
    ObstacleProximity nearest{};
    if (map_->nearest(p, 1, &nearest) == 0 || nearest.distance >= radius + settings_.gap)
        return true;
    Eigen::Vector3d towards = nearest.closestPoint - p;
    if (towards.norm() < 1e-9)
        return false;
    towards.normalize();
    // The sphere's point towards the nearest voxel, and the two 45 deg either side about the vertical.
    const double c = std::sqrt(0.5);
    const Eigen::Vector3d turned[3] = {
        towards,
        Eigen::Vector3d(c * towards.x() - c * towards.y(), c * towards.x() + c * towards.y(), towards.z()),
        Eigen::Vector3d(c * towards.x() + c * towards.y(), -c * towards.x() + c * towards.y(), towards.z())};
    for (const Eigen::Vector3d& u : turned)
    {
        const Eigen::Vector3d q = p + radius * u;
        if (!observed(q))
        {
            where = q;
            return false;
        }
    }
    return true;
}

bool ObservationHistory::knownFree(const Eigen::Vector3d& p) const
{
    if (!tree_ || !p.allFinite())
        return false;
    const octomap::OcTreeNode* node =
        tree_->search(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    return node != nullptr && !tree_->isNodeOccupied(node);
}

bool ObservationHistory::columnKnown(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                     double radius) const
{
    const double dz = to.z() - from.z();
    if (!from.allFinite() || !to.allFinite())
        return false;
    // Within the wedge the camera covers at a radius: the sphere's top (bottom) moved no higher (lower)
    // than what the scans see a radius ahead. A fitted curve settling at its end takes 5 cm steps that
    // are mostly vertical: judged as climbs, every fit beside unknown space "collided" at its goal.
    if (std::abs(dz) <= radius * tanHalfVertical_)
        return true;
    const Eigen::Vector3d lead(0.0, 0.0, dz > 0.0 ? radius : -radius);
    const double step = 0.5 * (tree_ ? tree_->getResolution() : 0.1);
    // Bounded work: a column of more than 1e5 steps (5 km at 0.1 m) is not known.
    if (!(std::abs(dz) / step <= 1e5))
        return false;
    const int n = static_cast<int>(std::ceil(std::abs(dz) / step));
    for (int k = 1; k <= n; ++k)
    {
        const Eigen::Vector3d q = from + (static_cast<double>(k) / n) * (to - from) + lead;
        if (!knownFree(q) && !observed(q))
            return false;
    }
    return true;
}

} // namespace ompl_mav
