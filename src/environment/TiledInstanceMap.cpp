#include <ompl_mav/environment/TiledInstanceMap.h>

#include <ompl_mav/util/Arguments.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>

namespace ompl_mav
{

TiledInstanceMap::TiledInstanceMap(std::shared_ptr<const octomap::OcTree> tree, double reach)
{
    reset(std::move(tree), reach);
}

TiledInstanceMap::~TiledInstanceMap() = default;

void TiledInstanceMap::reset(std::shared_ptr<const octomap::OcTree> tree, double reach)
{
    args::requireNonNegative("TiledInstanceMap::reset", "reach", reach);
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& cell : cells_)
        pool_.push_back(std::move(cell.second));
    cells_.clear();
    last_ = nullptr;
    tree_ = std::move(tree);
    reach_ = reach;
    boxes_ = 0;
}

double TiledInstanceMap::distance(const Eigen::Vector3d& p) const
{
    if (!p.allFinite())
        return 0.0; // no map cell holds it: as close to an obstacle as can be
    return std::min(map(p).distance(p), reach_);
}

std::size_t TiledInstanceMap::nearest(const Eigen::Vector3d& p, std::size_t k, ObstacleProximity* out) const
{
    if (k == 0 || !p.allFinite())
        return 0;
    std::size_t n = map(p).nearest(p, k, out);
    while (n > 0 && out[n - 1].distance > reach_)
        --n;
    if (n == 0)
    {
        out[0].distance = reach_;
        out[0].closestPoint = p + Eigen::Vector3d(reach_, 0.0, 0.0);
        n = 1;
    }
    return n;
}

std::size_t TiledInstanceMap::boxes() const
{
    std::lock_guard<std::mutex> lock(mutex_);
    return boxes_;
}

std::size_t TiledInstanceMap::cells() const
{
    std::lock_guard<std::mutex> lock(mutex_);
    return cells_.size();
}

std::size_t TiledInstanceMap::KeyHash::operator()(const Key& k) const
{
    // in unsigned arithmetic: keys as far out as 1e15 cells must not overflow (signed overflow is undefined)
    const auto u = [](long v) { return static_cast<std::size_t>(v); };
    return u(k[0]) * 73856093u ^ u(k[1]) * 19349663u ^ u(k[2]) * 83492791u;
}

const InstanceMap& TiledInstanceMap::map(const Eigen::Vector3d& p) const
{
    // finite p only (distance() and nearest() check); the key stays within long for any such p
    const Eigen::Vector3d c = (p / cellSize).array().floor().cwiseMax(-1e15).cwiseMin(1e15);
    const Key key{static_cast<long>(c.x()), static_cast<long>(c.y()), static_cast<long>(c.z())};
    std::lock_guard<std::mutex> lock(mutex_);
    if (last_ && key == lastKey_)
        return *last_;
    auto it = cells_.find(key);
    if (it == cells_.end())
    {
        std::unique_ptr<InstanceMap> m;
        if (!pool_.empty())
        {
            m = std::move(pool_.back());
            pool_.pop_back();
        }
        else
            m = std::make_unique<InstanceMap>(InstanceMap::BoxMode::Merged);
        const double halfDiagonal = 0.5 * std::sqrt(3.0) * cellSize;
        boxes_ += m->update(*tree_, (c.array() + 0.5).matrix() * cellSize, halfDiagonal + reach_);
        it = cells_.emplace(key, std::move(m)).first;
    }
    last_ = it->second.get();
    lastKey_ = key;
    return *last_;
}

} // namespace ompl_mav
