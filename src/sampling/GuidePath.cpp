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
// Pieces one polyline segment is cut into by subdivide(), at most.
constexpr int kMaxPieces = 1 << 20;

/** v rounded down and clamped to [lo, hi] in double before the cast (NaN gives lo): never overflows. */
int clampedFloor(double v, int lo, int hi)
{
    const double f = std::floor(v);
    if (!(f > lo))
        return lo;
    return f < hi ? static_cast<int>(f) : hi;
}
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
        const int pieces = clampedFloor(std::ceil(l / maxLength), 1, kMaxPieces);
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

namespace
{

/** The per-cell arrays of a Grid, kept per thread between searches: a grid over a storey or a forest has
 *  ~10^5 cells, and allocating its megabytes afresh for each search (the Replanner runs one per Gen cycle)
 *  cost more page faults and zeroing than the search itself. */
struct GridStorage
{
    std::vector<std::uint8_t> status, known, closed, preferred;
    std::vector<float> cost;
    std::vector<std::int32_t> parent;
};

GridStorage& threadGridStorage()
{
    thread_local GridStorage storage;
    return storage;
}

/** The search's grid over the bounds: cell status (judged lazily or up front), weighted A* with lazily
 *  checked edges, and the polyline of a found chain of cells. One Grid at a time per thread (its arrays are
 *  the thread's GridStorage). */
class Grid
{
public:
    Grid(const ob::SpaceInformation& si, const ob::State* templateState, std::size_t maxChecks,
         GuidePath::Stats& stats, const GuidePath::PointTest& pointFree)
        : si_(si), space_(si.getStateSpace().get()), maxChecks_(maxChecks), st_(stats), pointFree_(pointFree),
          storage_(threadGridStorage()), known_(storage_.known), status_(storage_.status),
          cost_(storage_.cost), parent_(storage_.parent), closed_(storage_.closed),
          preferred_(storage_.preferred)
    {
        known_.clear();
        preferred_.clear();
        probe_ = si.allocState();
        si.copyState(probe_, templateState);
        other_ = si.allocState();
        si.copyState(other_, templateState);
    }
    ~Grid()
    {
        si_.freeState(probe_);
        si_.freeState(other_);
    }
    Grid(const Grid&) = delete;
    Grid& operator=(const Grid&) = delete;

    /** Cells of `resolution` from lower + offset, coarsened until at most kMaxCells. */
    void layOut(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, const Eigen::Vector3d& offset,
                double resolution);
    /** Every cell free, then each occupied leaf in the bounds (grown by the radius) blocks the cells whose
     *  centres lie within the radius of its box. */
    /** Blocks the cells of occupancy.avoid's spheres. */
    void markAvoided(const GuidePath::Occupancy& occupancy);
    /** The index box [k0, k1] of the cells whose centres lie within `radius` of c along each axis. */
    void cellsAround(const Eigen::Vector3d& c, double radius, Eigen::Vector3i& k0, Eigen::Vector3i& k1) const;
    /** Marks the cells within occupancy.preferredWidth of occupancy.preferred, whose moves then cost
     *  occupancy.preferredWeight times as much (nothing without a polyline or with a weight of 1). */
    void markPreferred(const GuidePath::Occupancy& occupancy);
    /** Blocks the unknown cells of occupancy's blind cone (after markOccupancy). */
    void markBlind(const GuidePath::Occupancy& occupancy);
    /** Marks the cells whose centres lie in the box [bmin, bmax] (a leaf of the tree) known. */
    void markKnown(const Eigen::Vector3d& bmin, const Eigen::Vector3d& bmax);
    /** Vertical parts of moves cost `climb` times their length (into cells whose centre is unknown in the
     *  tree the larger of `climb` and `unknownClimb`), moves into unknown cells `unknown` times (all >= 1:
     *  the heuristic stays a lower bound); moves straight up or down into unknown cells are refused
     *  unless `verticalIntoUnknown`. Before markOccupancy. */
    void setWeights(double climb, double unknown, double unknownClimb, bool verticalIntoUnknown)
    {
        climb2_ = climb * climb;
        unknownClimb2_ = std::max(climb, unknownClimb) * std::max(climb, unknownClimb);
        unknown_ = unknown;
        verticalIntoUnknown_ = verticalIntoUnknown;
    }
    void markOccupancy(const GuidePath::Occupancy& occupancy, const Eigen::Vector3d& lower,
                       const Eigen::Vector3d& upper);
    /** The valid cell centre nearest p among the 27 around p's cell (cells() when none). */
    std::size_t attach(const Eigen::Vector3d& p);
    /** Weighted A* from s to g, repaired after blocked edges; the chain of cells in chain_. */
    bool findChain(std::size_t s, std::size_t g, const std::function<bool()>& stop);
    /** start, the chain's cells where the direction changes, goal (repeated points dropped). */
    void polyline(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                  std::vector<Eigen::Vector3d>& out) const;

    std::size_t cells() const { return cells_; }

private:
    using Entry = std::pair<double, std::size_t>;
    using Open = std::priority_queue<Entry, std::vector<Entry>, std::greater<>>;

    std::size_t index(int x, int y, int z) const
    {
        return static_cast<std::size_t>(x) +
               static_cast<std::size_t>(n_[0]) * (y + static_cast<std::size_t>(n_[1]) * z);
    }
    Eigen::Vector3i coords(std::size_t i) const
    {
        return Eigen::Vector3i(static_cast<int>(i % n_[0]), static_cast<int>((i / n_[0]) % n_[1]),
                               static_cast<int>(i / (static_cast<std::size_t>(n_[0]) * n_[1])));
    }
    Eigen::Vector3d centre(std::size_t i) const
    {
        const Eigen::Vector3i c = coords(i);
        return Eigen::Vector3d(origin_.x() + (c.x() + 0.5) * res_, origin_.y() + (c.y() + 0.5) * res_,
                               origin_.z() + (c.z() + 0.5) * res_);
    }
    int cellOf(const Eigen::Vector3d& p, int a) const
    {
        return clampedFloor((p[a] - origin_[a]) / res_, 0, n_[a] - 1);
    }
    bool inside(int x, int y, int z) const
    {
        return x >= 0 && y >= 0 && z >= 0 && x < n_[0] && y < n_[1] && z < n_[2];
    }
    static int direction(int dx, int dy, int dz) { return (dx + 1) + 3 * (dy + 1) + 9 * (dz + 1); }

    bool valid(std::size_t i);
    /** One A* search; whether it reached g (false also when stopped or out of budget). */
    bool astar(std::size_t s, std::size_t g, const std::function<bool()>& stop);
    void expand(std::size_t i, const Eigen::Vector3d& gc, Open& open);
    /** Checks the chain's edges with the space's motion validator (or pointFree); every blocked one is
     *  removed from the graph (both ways). Whether all were free. */
    bool chainIsFree();

    const ob::SpaceInformation& si_;
    const ob::StateSpace* space_;
    std::size_t maxChecks_;
    GuidePath::Stats& st_;
    const GuidePath::PointTest& pointFree_;
    ob::State* probe_{nullptr};
    ob::State* other_{nullptr};
    bool budget_{true};
    double climb2_{1.0};        // the square of the climb weight
    double unknownClimb2_{1.0}; // ... into unknown cells
    double unknown_{1.0};
    bool verticalIntoUnknown_{true};
    GridStorage& storage_;
    // per cell: its centre lies in a known leaf (only when unknown_ > 1 or !verticalIntoUnknown_)
    std::vector<std::uint8_t>& known_;

    double res_{0.0};
    Eigen::Vector3d origin_{Eigen::Vector3d::Zero()};
    Eigen::Vector3i n_{Eigen::Vector3i::Zero()};
    std::size_t cells_{0};
    std::vector<std::uint8_t>& status_; // 0 unknown, 1 free, 2 blocked

    std::vector<float>& cost_;
    std::vector<std::int32_t>& parent_;
    std::vector<std::uint8_t>& closed_;
    // per cell: near the preferred polyline (empty: none)
    std::vector<std::uint8_t>& preferred_;
    double preferredWeight_{1.0};
    // Edges of a found path that si->checkMotion rejected, as (cell * 27 + direction), both ways.
    std::unordered_set<std::uint64_t> blockedEdges_;
    std::vector<std::size_t> chain_;
};

void Grid::layOut(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, const Eigen::Vector3d& offset,
                  double resolution)
{
    res_ = resolution;
    for (;;)
    {
        origin_ = lower + offset.cwiseMax(0.0).cwiseMin(res_ * 0.999);
        // clamped in double before the cast: one past kMaxCells keeps coarsening, and huge extents
        // (or tiny resolutions) never overflow int
        for (int a = 0; a < 3; ++a)
            n_[a] = clampedFloor((upper[a] - origin_[a]) / res_, 1, static_cast<int>(kMaxCells) + 1);
        if (static_cast<double>(n_[0]) * n_[1] * n_[2] <= static_cast<double>(kMaxCells))
            break;
        res_ *= 2.0;
    }
    cells_ = static_cast<std::size_t>(n_[0]) * n_[1] * n_[2];
    st_.cells = cells_;
    status_.assign(cells_, 0);
}

void Grid::markOccupancy(const GuidePath::Occupancy& occupancy, const Eigen::Vector3d& lower,
                         const Eigen::Vector3d& upper)
{
    std::fill(status_.begin(), status_.end(), 1);
    const octomap::OcTree& tree = *occupancy.tree;
    const double r = occupancy.radius, r2 = r * r;
    // The box searched: the bounds grown by r, within what the tree's 16-bit keys address (OctoMap's keys
    // overflow beyond it; huge bounds would not even fit a float). Not the tree's metric extent: a const
    // tree whose size changed computes that by visiting every leaf, on each call.
    const double reach = (32767.0 - 1.0) * tree.getResolution();
    const Eigen::Vector3d b0 = (lower.array() - r).max(-reach).matrix();
    const Eigen::Vector3d b1 = (upper.array() + r).min(reach).matrix();
    if (tree.size() == 0 || !(b0.array() <= b1.array()).all())
        return;
    const octomap::point3d lo(static_cast<float>(b0.x()), static_cast<float>(b0.y()),
                              static_cast<float>(b0.z()));
    const octomap::point3d hi(static_cast<float>(b1.x()), static_cast<float>(b1.y()),
                              static_cast<float>(b1.z()));
    if (unknown_ > 1.0 || unknownClimb2_ > climb2_ || !verticalIntoUnknown_ || occupancy.blindRange > 0.0)
        known_.assign(cells_, 0);
    for (auto it = tree.begin_leafs_bbx(lo, hi), end = tree.end_leafs_bbx(); it != end; ++it)
    {
        const double half = 0.5 * it.getSize();
        const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
        const Eigen::Vector3d bmin = c.array() - half, bmax = c.array() + half;
        if (!known_.empty())
            markKnown(bmin, bmax);
        if (!tree.isNodeOccupied(*it))
            continue;
        Eigen::Vector3i k0, k1;
        for (int a = 0; a < 3; ++a)
        {
            k0[a] = -clampedFloor(-((bmin[a] - r - origin_[a]) / res_ - 0.5), -n_[a], 0); // ceil, >= 0
            k1[a] = clampedFloor((bmax[a] + r - origin_[a]) / res_ - 0.5, -1, n_[a] - 1);
        }
        for (int z = k0.z(); z <= k1.z(); ++z)
            for (int y = k0.y(); y <= k1.y(); ++y)
                for (int x = k0.x(); x <= k1.x(); ++x)
                {
                    const std::size_t i = index(x, y, z);
                    if (status_[i] == 2)
                        continue;
                    const Eigen::Vector3d p = centre(i);
                    if ((bmin - p).cwiseMax(p - bmax).cwiseMax(0.0).squaredNorm() <= r2)
                        status_[i] = 2;
                }
    }
}

void Grid::markKnown(const Eigen::Vector3d& bmin, const Eigen::Vector3d& bmax)
{
    Eigen::Vector3i k0, k1;
    for (int a = 0; a < 3; ++a)
    {
        k0[a] = -clampedFloor(-((bmin[a] - origin_[a]) / res_ - 0.5), -n_[a], 0); // ceil, >= 0
        k1[a] = clampedFloor((bmax[a] - origin_[a]) / res_ - 0.5, -1, n_[a] - 1);
    }
    for (int z = k0.z(); z <= k1.z(); ++z)
        for (int y = k0.y(); y <= k1.y(); ++y)
            for (int x = k0.x(); x <= k1.x(); ++x)
                known_[index(x, y, z)] = 1;
}

void Grid::cellsAround(const Eigen::Vector3d& c, double radius, Eigen::Vector3i& k0,
                       Eigen::Vector3i& k1) const
{
    for (int a = 0; a < 3; ++a)
    {
        k0[a] = -clampedFloor(-((c[a] - radius - origin_[a]) / res_ - 0.5), -n_[a], 0); // ceil, >= 0
        k1[a] = clampedFloor((c[a] + radius - origin_[a]) / res_ - 0.5, -1, n_[a] - 1);
    }
}

void Grid::markAvoided(const GuidePath::Occupancy& occupancy)
{
    for (const auto& [c, radius] : occupancy.avoid)
    {
        Eigen::Vector3i k0, k1;
        cellsAround(c, radius, k0, k1);
        for (int z = k0.z(); z <= k1.z(); ++z)
            for (int y = k0.y(); y <= k1.y(); ++y)
                for (int x = k0.x(); x <= k1.x(); ++x)
                {
                    const std::size_t i = index(x, y, z);
                    if ((centre(i) - c).squaredNorm() <= radius * radius)
                        status_[i] = 2;
                }
    }
}

void Grid::markPreferred(const GuidePath::Occupancy& occupancy)
{
    const std::vector<Eigen::Vector3d>* line = occupancy.preferred;
    const double width = occupancy.preferredWidth;
    if (!line || line->size() < 2 || !(occupancy.preferredWeight > 0.0 && occupancy.preferredWeight < 1.0) ||
        !(width > 0.0) || !std::isfinite(width))
        return;
    preferredWeight_ = occupancy.preferredWeight;
    preferred_.assign(cells_, 0);
    for (std::size_t s = 1; s < line->size(); ++s)
    {
        const Eigen::Vector3d a = (*line)[s - 1], e = (*line)[s] - a;
        if (!a.allFinite() || !e.allFinite())
            continue;
        Eigen::Vector3i k0, k1, m0, m1;
        cellsAround(a, width, k0, k1);
        cellsAround((*line)[s], width, m0, m1);
        k0 = k0.cwiseMin(m0);
        k1 = k1.cwiseMax(m1);
        const double e2 = e.squaredNorm();
        for (int z = k0.z(); z <= k1.z(); ++z)
            for (int y = k0.y(); y <= k1.y(); ++y)
                for (int x = k0.x(); x <= k1.x(); ++x)
                {
                    const std::size_t i = index(x, y, z);
                    const Eigen::Vector3d p = centre(i);
                    const double t = e2 > 0.0 ? std::clamp((p - a).dot(e) / e2, 0.0, 1.0) : 0.0;
                    if ((a + t * e - p).squaredNorm() <= width * width)
                        preferred_[i] = 1;
                }
    }
}

void Grid::markBlind(const GuidePath::Occupancy& occupancy)
{
    const double range = occupancy.blindRange;
    const Eigen::Vector3d& apex = occupancy.blindApex;
    if (!(range > 0.0) || known_.empty() || !apex.allFinite() || !std::isfinite(range))
        return;
    Eigen::Vector3i k0, k1;
    cellsAround(apex, range, k0, k1);
    for (int z = k0.z(); z <= k1.z(); ++z)
        for (int y = k0.y(); y <= k1.y(); ++y)
            for (int x = k0.x(); x <= k1.x(); ++x)
            {
                const std::size_t i = index(x, y, z);
                if (known_[i] || status_[i] == 2)
                    continue;
                // (the cells around the apex stay: the route's start attaches to one of them)
                const Eigen::Vector3d d = centre(i) - apex;
                if (d.squaredNorm() > 3.0 * res_ * res_ && d.squaredNorm() <= range * range &&
                    std::abs(d.z()) > occupancy.blindSlope * d.head<2>().norm() &&
                    !((centre(i) - occupancy.blindExempt).squaredNorm() <= 1.0))
                    status_[i] = 2;
            }
}

bool Grid::valid(std::size_t i)
{
    if (status_[i] == 0)
    {
        if (st_.checked >= maxChecks_)
        {
            budget_ = false;
            return false;
        }
        ++st_.checked;
        AdaptiveEllipsoidSampler::setPosition(space_, probe_, centre(i));
        const bool free =
            si_.satisfiesBounds(probe_) && (pointFree_ ? pointFree_(centre(i)) : si_.isValid(probe_));
        status_[i] = free ? 1 : 2;
    }
    return status_[i] == 1;
}

std::size_t Grid::attach(const Eigen::Vector3d& p)
{
    const int cx = cellOf(p, 0), cy = cellOf(p, 1), cz = cellOf(p, 2);
    std::size_t best = cells_;
    double bestD = std::numeric_limits<double>::infinity();
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
            {
                const int x = cx + dx, y = cy + dy, z = cz + dz;
                if (!inside(x, y, z))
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
}

void Grid::expand(std::size_t i, const Eigen::Vector3d& gc, Open& open)
{
    const Eigen::Vector3i xyz = coords(i);
    const int x = xyz.x(), y = xyz.y(), z = xyz.z();
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
            {
                if (dx == 0 && dy == 0 && dz == 0)
                    continue;
                const int X = x + dx, Y = y + dy, Z = z + dz;
                if (!inside(X, Y, Z))
                    continue;
                const std::size_t j = index(X, Y, Z);
                if (closed_[j])
                    continue;
                const bool known = known_.empty() || known_[j];
                if (!known && dx == 0 && dy == 0 && !verticalIntoUnknown_)
                    continue;
                const double step = res_ * std::sqrt(static_cast<double>(dx * dx + dy * dy) +
                                                     (known ? climb2_ : unknownClimb2_) * dz * dz);
                const double weight = (known ? 1.0 : unknown_) *
                                      (!preferred_.empty() && preferred_[j] ? preferredWeight_ : 1.0);
                const double c = cost_[i] + weight * step;
                if (c >= cost_[j] || !valid(j))
                    continue;
                // No corner cutting: a diagonal move needs the cells it passes beside free too (those
                // reached by any part of the move), or it would graze a wall's edge.
                const int full = (dx != 0 ? 1 : 0) | (dy != 0 ? 2 : 0) | (dz != 0 ? 4 : 0);
                bool corners = true;
                for (int m = 1; m < full && corners; ++m)
                    if ((m & full) == m)
                        corners = valid(
                            index(x + ((m & 1) ? dx : 0), y + ((m & 2) ? dy : 0), z + ((m & 4) ? dz : 0)));
                if (!corners)
                    continue;
                if (!blockedEdges_.empty() && blockedEdges_.count(i * 27 + direction(dx, dy, dz)))
                    continue;
                cost_[j] = static_cast<float>(c);
                parent_[j] = static_cast<std::int32_t>(i);
                open.emplace(c + kHeuristicWeight * (centre(j) - gc).norm(), j);
            }
}

bool Grid::astar(std::size_t s, std::size_t g, const std::function<bool()>& stop)
{
    std::fill(cost_.begin(), cost_.end(), std::numeric_limits<float>::infinity());
    std::fill(parent_.begin(), parent_.end(), -1);
    std::fill(closed_.begin(), closed_.end(), 0);
    const Eigen::Vector3d gc = centre(g);
    Open open;
    cost_[s] = 0.0f;
    open.emplace(kHeuristicWeight * (centre(s) - gc).norm(), s);
    std::size_t polls = 0;
    while (!open.empty())
    {
        const std::size_t i = open.top().second;
        open.pop();
        if (closed_[i])
            continue;
        closed_[i] = 1;
        ++st_.expanded;
        if (i == g)
            return true;
        if (!budget_ || (stop && (++polls & 63u) == 0 && stop()))
            return false;
        expand(i, gc, open);
    }
    return false;
}

bool Grid::chainIsFree()
{
    bool clean = true;
    for (std::size_t k = 1; k < chain_.size(); ++k)
    {
        const Eigen::Vector3d a = centre(chain_[k - 1]), b = centre(chain_[k]);
        ++st_.edgeChecks;
        bool edgeFree = true;
        if (pointFree_)
        {
            // the test at points every resolution/6 between the (tested) ends
            const int steps = std::max(2, static_cast<int>(std::ceil(6.0 * (b - a).norm() / res_)));
            for (int q = 1; q < steps && edgeFree; ++q)
                edgeFree = pointFree_(a + (b - a) * (static_cast<double>(q) / steps));
        }
        else
        {
            AdaptiveEllipsoidSampler::setPosition(space_, probe_, a);
            AdaptiveEllipsoidSampler::setPosition(space_, other_, b);
            edgeFree = si_.checkMotion(probe_, other_);
        }
        if (edgeFree)
            continue;
        clean = false;
        const Eigen::Vector3i d = coords(chain_[k]) - coords(chain_[k - 1]);
        blockedEdges_.insert(chain_[k - 1] * 27 + direction(d.x(), d.y(), d.z()));
        blockedEdges_.insert(chain_[k] * 27 + direction(-d.x(), -d.y(), -d.z()));
    }
    return clean;
}

bool Grid::findChain(std::size_t s, std::size_t g, const std::function<bool()>& stop)
{
    cost_.resize(cells_);
    parent_.resize(cells_);
    closed_.resize(cells_);
    for (std::size_t repair = 0; repair <= kMaxRepairs && budget_; ++repair)
    {
        if (!astar(s, g, stop))
            return false;
        chain_.clear();
        for (std::int64_t i = static_cast<std::int64_t>(g); i >= 0; i = parent_[static_cast<std::size_t>(i)])
            chain_.push_back(static_cast<std::size_t>(i));
        std::reverse(chain_.begin(), chain_.end());
        // Check the path's edges with the space's motion validator; remove every blocked one and search
        // again (the cells' validity is kept).
        if (chainIsFree())
            return true;
        ++st_.repairs;
    }
    return false;
}

void Grid::polyline(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                    std::vector<Eigen::Vector3d>& out) const
{
    out.push_back(start);
    for (std::size_t k = 0; k < chain_.size(); ++k)
    {
        // keep only the cells where the direction changes (and the first and last)
        if (k > 0 && k + 1 < chain_.size())
        {
            const Eigen::Vector3d d1 = centre(chain_[k]) - centre(chain_[k - 1]);
            const Eigen::Vector3d d2 = centre(chain_[k + 1]) - centre(chain_[k]);
            if ((d1 - d2).squaredNorm() < 1e-12 * res_ * res_)
                continue;
        }
        out.push_back(centre(chain_[k]));
    }
    out.push_back(goal);
    // drop repeated points (start or goal at a cell centre)
    out.erase(std::unique(out.begin(), out.end(),
                          [](const Eigen::Vector3d& a, const Eigen::Vector3d& b)
                          { return (a - b).squaredNorm() < 1e-18; }),
              out.end());
}

} // namespace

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
    // a grid needs finite bounds and a finite cell size (the coarsening loop ends because both are)
    if (!(upper - lower).allFinite() || !std::isfinite(resolution) || !start.allFinite() || !goal.allFinite())
        return false;
    Grid grid(si, templateState, maxChecks, st, pointFree);
    grid.layOut(lower, upper, offset, resolution);
    if (occupancy && occupancy->tree)
    {
        grid.setWeights(std::max(1.0, occupancy->climbWeight), std::max(1.0, occupancy->unknownWeight),
                        std::max(1.0, occupancy->unknownClimbWeight), occupancy->verticalIntoUnknown);
        grid.markOccupancy(*occupancy, lower, upper);
        grid.markAvoided(*occupancy);
        grid.markBlind(*occupancy);
        grid.markPreferred(*occupancy);
    }
    const std::size_t s = grid.attach(start), g = grid.attach(goal);
    if (s >= grid.cells() || g >= grid.cells() || !grid.findChain(s, g, stop))
        return false;
    grid.polyline(start, goal, out);
    return true;
}

} // namespace ompl_mav
