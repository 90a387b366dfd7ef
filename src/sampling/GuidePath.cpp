#include <ompl_mav/sampling/GuidePath.h>

#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/sampling/AdaptiveEllipsoidSampler.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_set>
#include <utility>

namespace ompl_mav
{

namespace ob = ompl::base;

namespace
{
// Weight of the heuristic: the guide only needs to be in the right corridor, not the shortest grid path,
// and the weight cuts the cells expanded (and checked) in open space by a large factor.
constexpr double kHeuristicWeight = 2.0;
// Grids larger than this many cells are coarsened (resolution doubled) until they fit.
constexpr std::size_t kMaxCells = 8'000'000;
// Searches repeated after a blocked edge of the found path, at most.
constexpr std::size_t kMaxRepairs = 2000;
} // namespace

double GuidePath::length(const std::vector<Eigen::Vector3d>& polyline)
{
    double l = 0.0;
    for (std::size_t i = 1; i < polyline.size(); ++i)
        l += (polyline[i] - polyline[i - 1]).norm();
    return l;
}

std::vector<Eigen::Vector3d> GuidePath::subdivide(const std::vector<Eigen::Vector3d>& polyline,
                                                  double maxLength)
{
    std::vector<Eigen::Vector3d> out;
    if (polyline.empty())
        return out;
    out.push_back(polyline.front());
    for (std::size_t i = 1; i < polyline.size(); ++i)
    {
        const Eigen::Vector3d a = polyline[i - 1], b = polyline[i];
        const double l = (b - a).norm();
        if (!(l > 0.0))
            continue;
        const int pieces = std::max(1, static_cast<int>(std::ceil(l / maxLength)));
        for (int k = 1; k <= pieces; ++k)
            out.push_back(a + (b - a) * (static_cast<double>(k) / pieces));
    }
    return out;
}

GuidePath::PointTest GuidePath::relaxedSphereTest(const ob::SpaceInformation& si, double resolution)
{
    const auto checker =
        std::dynamic_pointer_cast<const OctoMapValidityChecker>(si.getStateValidityChecker());
    if (!checker || !checker->isSphere())
        return {};
    const double radius = std::max(0.0, checker->robotRadius() - 0.5 * resolution);
    return [checker, radius](const Eigen::Vector3d& p) { return checker->sphereFree(p, radius); };
}

GuidePath::Occupancy GuidePath::relaxedOccupancy(const ob::SpaceInformation& si, double resolution)
{
    const auto checker =
        std::dynamic_pointer_cast<const OctoMapValidityChecker>(si.getStateValidityChecker());
    // The distance field answers one cell in ~0.1 us: there the lazy per-cell test is cheaper than a pass
    // over every occupied leaf.
    if (!checker || !checker->isSphere() || checker->unknownIsOccupied() || checker->distanceField())
        return {};
    return {&checker->tree(), std::max(0.0, checker->robotRadius() - 0.5 * resolution)};
}

bool GuidePath::search(const ob::SpaceInformation& si, const ob::State* templateState,
                       const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double resolution,
                       const Eigen::Vector3d& offset, std::size_t maxChecks,
                       std::vector<Eigen::Vector3d>& out, Stats* stats, const std::function<bool()>& stop,
                       const PointTest& pointFree, const Occupancy* occupancy)
{
    out.clear();
    Stats local;
    Stats& st = stats ? *stats : local;
    st = Stats{};
    const ob::StateSpace* space = si.getStateSpace().get();
    if (!AdaptiveEllipsoidSampler::supports(space) || !(resolution > 0.0))
        return false;
    Eigen::Vector3d lower, upper;
    AdaptiveEllipsoidSampler::positionBounds(space, lower, upper);
    double res = resolution;
    Eigen::Vector3d origin;
    Eigen::Vector3i n;
    for (;;)
    {
        origin = lower + offset.cwiseMax(0.0).cwiseMin(res * 0.999);
        for (int a = 0; a < 3; ++a)
            n[a] = std::max(1, static_cast<int>(std::floor((upper[a] - origin[a]) / res)));
        if (static_cast<double>(n[0]) * n[1] * n[2] <= static_cast<double>(kMaxCells))
            break;
        res *= 2.0;
    }
    const std::size_t cells = static_cast<std::size_t>(n[0]) * n[1] * n[2];
    st.cells = cells;
    const auto index = [&](int x, int y, int z)
    {
        return static_cast<std::size_t>(x) +
               static_cast<std::size_t>(n[0]) * (y + static_cast<std::size_t>(n[1]) * z);
    };
    const auto centre = [&](std::size_t i)
    {
        const int x = static_cast<int>(i % n[0]);
        const int y = static_cast<int>((i / n[0]) % n[1]);
        const int z = static_cast<int>(i / (static_cast<std::size_t>(n[0]) * n[1]));
        return Eigen::Vector3d(origin.x() + (x + 0.5) * res, origin.y() + (y + 0.5) * res,
                               origin.z() + (z + 0.5) * res);
    };
    const auto cellOf = [&](const Eigen::Vector3d& p, int a)
    { return std::clamp(static_cast<int>(std::floor((p[a] - origin[a]) / res)), 0, n[a] - 1); };

    // 0 unknown, 1 free, 2 blocked
    std::vector<std::uint8_t> status(cells, 0);
    if (occupancy && occupancy->tree)
    {
        // Every cell free, then each occupied leaf in the bounds (grown by the radius) blocks the cells whose
        // centres lie within the radius of its box.
        std::fill(status.begin(), status.end(), 1);
        const octomap::OcTree& tree = *occupancy->tree;
        const double r = occupancy->radius, r2 = r * r;
        const octomap::point3d lo(static_cast<float>(lower.x() - r), static_cast<float>(lower.y() - r),
                                  static_cast<float>(lower.z() - r));
        const octomap::point3d hi(static_cast<float>(upper.x() + r), static_cast<float>(upper.y() + r),
                                  static_cast<float>(upper.z() + r));
        for (auto it = tree.begin_leafs_bbx(lo, hi), end = tree.end_leafs_bbx(); it != end; ++it)
        {
            if (!tree.isNodeOccupied(*it))
                continue;
            const double half = 0.5 * it.getSize();
            const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
            const Eigen::Vector3d bmin = c.array() - half, bmax = c.array() + half;
            Eigen::Vector3i k0, k1;
            for (int a = 0; a < 3; ++a)
            {
                k0[a] = std::max(0, static_cast<int>(std::ceil((bmin[a] - r - origin[a]) / res - 0.5)));
                k1[a] =
                    std::min(n[a] - 1, static_cast<int>(std::floor((bmax[a] + r - origin[a]) / res - 0.5)));
            }
            for (int z = k0.z(); z <= k1.z(); ++z)
                for (int y = k0.y(); y <= k1.y(); ++y)
                    for (int x = k0.x(); x <= k1.x(); ++x)
                    {
                        const std::size_t i = index(x, y, z);
                        if (status[i] == 2)
                            continue;
                        const Eigen::Vector3d p = centre(i);
                        if ((bmin - p).cwiseMax(p - bmax).cwiseMax(0.0).squaredNorm() <= r2)
                            status[i] = 2;
                    }
        }
    }
    ob::State* probe = si.allocState();
    si.copyState(probe, templateState);
    bool budget = true;
    const auto valid = [&](std::size_t i)
    {
        if (status[i] == 0)
        {
            if (st.checked >= maxChecks)
            {
                budget = false;
                return false;
            }
            ++st.checked;
            AdaptiveEllipsoidSampler::setPosition(space, probe, centre(i));
            const bool free =
                si.satisfiesBounds(probe) && (pointFree ? pointFree(centre(i)) : si.isValid(probe));
            status[i] = free ? 1 : 2;
        }
        return status[i] == 1;
    };
    // The valid cell centre nearest p among the 27 around p's cell (cells.size() when none).
    const auto attach = [&](const Eigen::Vector3d& p)
    {
        const int cx = cellOf(p, 0), cy = cellOf(p, 1), cz = cellOf(p, 2);
        std::size_t best = cells;
        double bestD = std::numeric_limits<double>::infinity();
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                {
                    const int x = cx + dx, y = cy + dy, z = cz + dz;
                    if (x < 0 || y < 0 || z < 0 || x >= n[0] || y >= n[1] || z >= n[2])
                        continue;
                    const std::size_t i = index(x, y, z);
                    const double d = (centre(i) - p).norm();
                    if (d < bestD && valid(i))
                    {
                        best = i;
                        bestD = d;
                    }
                }
        return best;
    };

    const std::size_t s = attach(start), g = attach(goal);
    bool found = false;
    if (s < cells && g < cells)
    {
        std::vector<float> cost(cells);
        std::vector<std::int32_t> parent(cells);
        std::vector<std::uint8_t> closed(cells);
        // Edges of a found path that si->checkMotion rejected, as (cell * 27 + direction), both ways.
        std::unordered_set<std::uint64_t> blockedEdges;
        const auto direction = [](int dx, int dy, int dz) { return (dx + 1) + 3 * (dy + 1) + 9 * (dz + 1); };
        using Entry = std::pair<double, std::size_t>;
        const Eigen::Vector3d gc = centre(g);
        ob::State* other = si.allocState();
        si.copyState(other, templateState);
        std::vector<std::size_t> chain;
        for (std::size_t repair = 0; repair <= kMaxRepairs && budget; ++repair)
        {
            std::fill(cost.begin(), cost.end(), std::numeric_limits<float>::infinity());
            std::fill(parent.begin(), parent.end(), -1);
            std::fill(closed.begin(), closed.end(), 0);
            std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
            cost[s] = 0.0f;
            open.emplace(kHeuristicWeight * (centre(s) - gc).norm(), s);
            std::size_t polls = 0;
            bool reached = false, stopped = false;
            while (!open.empty())
            {
                const std::size_t i = open.top().second;
                open.pop();
                if (closed[i])
                    continue;
                closed[i] = 1;
                ++st.expanded;
                if (i == g)
                {
                    reached = true;
                    break;
                }
                if (!budget || (stop && (++polls & 63u) == 0 && stop()))
                {
                    stopped = true;
                    break;
                }
                const int x = static_cast<int>(i % n[0]);
                const int y = static_cast<int>((i / n[0]) % n[1]);
                const int z = static_cast<int>(i / (static_cast<std::size_t>(n[0]) * n[1]));
                for (int dz = -1; dz <= 1; ++dz)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx)
                        {
                            if (dx == 0 && dy == 0 && dz == 0)
                                continue;
                            const int X = x + dx, Y = y + dy, Z = z + dz;
                            if (X < 0 || Y < 0 || Z < 0 || X >= n[0] || Y >= n[1] || Z >= n[2])
                                continue;
                            const std::size_t j = index(X, Y, Z);
                            if (closed[j])
                                continue;
                            const double c =
                                cost[i] + res * std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz));
                            if (c >= cost[j] || !valid(j))
                                continue;
                            // No corner cutting: a diagonal move needs the cells it passes beside free too
                            // (those reached by any part of the move), or it would graze a wall's edge.
                            const int full = (dx != 0 ? 1 : 0) | (dy != 0 ? 2 : 0) | (dz != 0 ? 4 : 0);
                            bool corners = true;
                            for (int m = 1; m < full && corners; ++m)
                                if ((m & full) == m)
                                    corners = valid(index(x + ((m & 1) ? dx : 0), y + ((m & 2) ? dy : 0),
                                                          z + ((m & 4) ? dz : 0)));
                            if (!corners)
                                continue;
                            if (!blockedEdges.empty() && blockedEdges.count(i * 27 + direction(dx, dy, dz)))
                                continue;
                            cost[j] = static_cast<float>(c);
                            parent[j] = static_cast<std::int32_t>(i);
                            open.emplace(c + kHeuristicWeight * (centre(j) - gc).norm(), j);
                        }
            }
            if (!reached || stopped)
                break;
            chain.clear();
            for (std::int64_t i = static_cast<std::int64_t>(g); i >= 0;
                 i = parent[static_cast<std::size_t>(i)])
                chain.push_back(static_cast<std::size_t>(i));
            std::reverse(chain.begin(), chain.end());
            // Check the path's edges with the space's motion validator; remove every blocked one and search
            // again (the cells' validity is kept).
            bool clean = true;
            for (std::size_t k = 1; k < chain.size(); ++k)
            {
                const Eigen::Vector3d a = centre(chain[k - 1]), b = centre(chain[k]);
                ++st.edgeChecks;
                bool edgeFree = true;
                if (pointFree)
                {
                    // the test at points every resolution/6 between the (tested) ends
                    const int steps = std::max(2, static_cast<int>(std::ceil(6.0 * (b - a).norm() / res)));
                    for (int q = 1; q < steps && edgeFree; ++q)
                        edgeFree = pointFree(a + (b - a) * (static_cast<double>(q) / steps));
                }
                else
                {
                    AdaptiveEllipsoidSampler::setPosition(space, probe, a);
                    AdaptiveEllipsoidSampler::setPosition(space, other, b);
                    edgeFree = si.checkMotion(probe, other);
                }
                if (edgeFree)
                    continue;
                clean = false;
                const auto coords = [&](std::size_t c)
                {
                    return Eigen::Vector3i(static_cast<int>(c % n[0]), static_cast<int>((c / n[0]) % n[1]),
                                           static_cast<int>(c / (static_cast<std::size_t>(n[0]) * n[1])));
                };
                const Eigen::Vector3i d = coords(chain[k]) - coords(chain[k - 1]);
                blockedEdges.insert(chain[k - 1] * 27 + direction(d.x(), d.y(), d.z()));
                blockedEdges.insert(chain[k] * 27 + direction(-d.x(), -d.y(), -d.z()));
            }
            if (clean)
            {
                found = true;
                break;
            }
            ++st.repairs;
        }
        si.freeState(other);
        if (found)
        {
            out.push_back(start);
            for (std::size_t k = 0; k < chain.size(); ++k)
            {
                // keep only the cells where the direction changes (and the first and last)
                if (k > 0 && k + 1 < chain.size())
                {
                    const Eigen::Vector3d d1 = centre(chain[k]) - centre(chain[k - 1]);
                    const Eigen::Vector3d d2 = centre(chain[k + 1]) - centre(chain[k]);
                    if ((d1 - d2).squaredNorm() < 1e-12 * res * res)
                        continue;
                }
                out.push_back(centre(chain[k]));
            }
            out.push_back(goal);
            // drop repeated points (start or goal at a cell centre)
            out.erase(std::unique(out.begin(), out.end(),
                                  [](const Eigen::Vector3d& a, const Eigen::Vector3d& b)
                                  { return (a - b).squaredNorm() < 1e-18; }),
                      out.end());
        }
    }
    si.freeState(probe);
    return found;
}

} // namespace ompl_mav
