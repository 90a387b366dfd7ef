#include <ompl_mav/environment/OctoMapMapper.h>

#include <octomap/OcTree.h>
#include <octomap/Pointcloud.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace ompl_mav
{

OctoMapMapper::OctoMapMapper(const OctoMapMapperSettings& settings)
    : settings_(settings), cloud_(std::make_unique<octomap::Pointcloud>())
{
    const OctoMapMapperSettings& s = settings_;
    if (!(s.resolution > 0.0) || !std::isfinite(s.resolution))
        throw std::invalid_argument("OctoMapMapper: resolution must be positive, got " +
                                    std::to_string(s.resolution));
    if (!(s.probHit > 0.5 && s.probHit < 1.0))
        throw std::invalid_argument("OctoMapMapper: probHit must be in (0.5, 1), got " +
                                    std::to_string(s.probHit));
    if (!(s.probMiss > 0.0 && s.probMiss < 0.5))
        throw std::invalid_argument("OctoMapMapper: probMiss must be in (0, 0.5), got " +
                                    std::to_string(s.probMiss));
    if (!(s.clampingMin > 0.0 && s.clampingMin <= s.occupancyThreshold &&
          s.occupancyThreshold <= s.clampingMax && s.clampingMax < 1.0))
        throw std::invalid_argument(
            "OctoMapMapper: need 0 < clampingMin <= occupancyThreshold <= clampingMax < 1, got " +
            std::to_string(s.clampingMin) + ", " + std::to_string(s.occupancyThreshold) + ", " +
            std::to_string(s.clampingMax));
    if (!(s.surfaceDepth >= 0.0) || !std::isfinite(s.surfaceDepth))
        throw std::invalid_argument("OctoMapMapper: surfaceDepth must be finite and >= 0, got " +
                                    std::to_string(s.surfaceDepth));
    tree_ = std::make_shared<octomap::OcTree>(s.resolution);
    tree_->setProbHit(s.probHit);
    tree_->setProbMiss(s.probMiss);
    tree_->setClampingThresMin(s.clampingMin);
    tree_->setClampingThresMax(s.clampingMax);
    tree_->setOccupancyThres(s.occupancyThreshold);
}

OctoMapMapper::~OctoMapMapper() = default;

void OctoMapMapper::insert(const DepthScan& scan)
{
    insert(scan.points, scan.origin);
}

void OctoMapMapper::insert(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin)
{
    if (!origin.allFinite())
        throw std::invalid_argument("OctoMapMapper::insert: sensor origin is not finite");
    cloud_->clear();
    cloud_->reserve(points.size());
    for (const Eigen::Vector3d& point : points)
    {
        Eigen::Vector3d p = point;
        const double length = (p - origin).norm();
        if (settings_.surfaceDepth > 0.0 && length > 0.0)
            p += (settings_.surfaceDepth / length) * (p - origin);
        cloud_->push_back(float(p.x()), float(p.y()), float(p.z()));
    }
    tree_->insertPointCloud(*cloud_,
                            octomap::point3d(float(origin.x()), float(origin.y()), float(origin.z())),
                            settings_.maxRange, false, settings_.discretize);
    ++scans_;
}

} // namespace ompl_mav
