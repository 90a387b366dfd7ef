#include <ompl_mav/environment/InstanceMap.h>

#include <octomap/OcTree.h>

#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <boost/iterator/function_output_iterator.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;

namespace ompl_mav
{
namespace
{
using BPoint = bg::model::point<double, 3, bg::cs::cartesian>;
using BBox = bg::model::box<BPoint>;

/**
 * Bump storage for one R-tree's nodes (or the packing's scratch): allocation is a pointer increment,
 * deallocation is nothing, and reset() keeps the memory for the next tree. Once warm, a rebuild calls
 * malloc only for the snapshot object itself: on a machine where other code churns the heap (the
 * benchmark's distance fields), malloc's consolidation passes otherwise land in the rebuild.
 */
class Arena
{
public:
    void* allocate(std::size_t bytes, std::size_t align)
    {
        std::size_t offset = (used_ + align - 1) & ~(align - 1);
        if (offset + bytes > capacity_)
        {
            // Keep the filled block alive (the tree points into it) and start a bigger one.
            if (block_)
                retired_.push_back(std::move(block_));
            capacity_ = std::max({2 * capacity_, bytes + align, std::size_t(16384)});
            block_ = std::make_unique<std::max_align_t[]>(capacity_ / sizeof(std::max_align_t) + 1);
            offset = 0;
        }
        used_ = offset + bytes;
        return reinterpret_cast<char*>(block_.get()) + offset;
    }

    /** Forgets every allocation; the next tree reuses the largest block (all of it, after a growth). */
    void reset()
    {
        retired_.clear();
        used_ = 0;
    }

private:
    std::unique_ptr<std::max_align_t[]> block_;
    std::vector<std::unique_ptr<std::max_align_t[]>> retired_;
    std::size_t capacity_{0};
    std::size_t used_{0};
};

/** Standard allocator interface over an Arena (the R-tree's nodes and the packing's scratch). */
template <typename T> struct ArenaAllocator
{
    using value_type = T;

    explicit ArenaAllocator(Arena* a) noexcept : arena(a) {}
    template <typename U> ArenaAllocator(const ArenaAllocator<U>& other) noexcept : arena(other.arena) {}

    T* allocate(std::size_t n) { return static_cast<T*>(arena->allocate(n * sizeof(T), alignof(T))); }
    void deallocate(T*, std::size_t) noexcept {}

    template <typename U> bool operator==(const ArenaAllocator<U>& other) const noexcept
    {
        return arena == other.arena;
    }
    template <typename U> bool operator!=(const ArenaAllocator<U>& other) const noexcept
    {
        return arena != other.arena;
    }

    Arena* arena;
};

// 8 entries per node: measured fastest for both building (packing) and queries on these maps, against
// quadratic<16>, <32>, linear<4> and rstar<8> (the split algorithm itself is unused by packing).
using RTree =
    bgi::rtree<BBox, bgi::quadratic<8, 4>, bgi::indexable<BBox>, bgi::equal_to<BBox>, ArenaAllocator<BBox>>;

/** Closest point of box b to p, and the squared distance to it; exact, 0 inside. */
double closestOnBox(const BBox& b, const Eigen::Vector3d& p, Eigen::Vector3d& closest)
{
    closest.x() = std::clamp(p.x(), bg::get<bg::min_corner, 0>(b), bg::get<bg::max_corner, 0>(b));
    closest.y() = std::clamp(p.y(), bg::get<bg::min_corner, 1>(b), bg::get<bg::max_corner, 1>(b));
    closest.z() = std::clamp(p.z(), bg::get<bg::min_corner, 2>(b), bg::get<bg::max_corner, 2>(b));
    return (closest - p).squaredNorm();
}

/** The bits [x0, x1) that fall in word w of a bit row. */
inline std::uint64_t wordMask(int w, int x0, int x1)
{
    const int lo = std::max(x0 - 64 * w, 0);
    const int hi = std::min(x1 - 64 * w, 64);
    const std::uint64_t below = hi >= 64 ? ~std::uint64_t(0) : ((std::uint64_t(1) << hi) - 1);
    return below & ~((std::uint64_t(1) << lo) - 1);
}

inline bool allSet(const std::uint64_t* row, int x0, int x1)
{
    for (int w = x0 >> 6; w <= (x1 - 1) >> 6; ++w)
    {
        const std::uint64_t m = wordMask(w, x0, x1);
        if ((row[w] & m) != m)
            return false;
    }
    return true;
}

inline void setBits(std::uint64_t* row, int x0, int x1)
{
    for (int w = x0 >> 6; w <= (x1 - 1) >> 6; ++w)
        row[w] |= wordMask(w, x0, x1);
}

inline void clearBits(std::uint64_t* row, int x0, int x1)
{
    for (int w = x0 >> 6; w <= (x1 - 1) >> 6; ++w)
        row[w] &= ~wordMask(w, x0, x1);
}

/** The first clear bit after the set bit x0 of a row of `words` words (64 * words if none). */
inline int runEnd(const std::uint64_t* row, int x0, int words)
{
    int w = x0 >> 6;
    std::uint64_t clear = ~row[w] & ~((std::uint64_t(1) << (x0 & 63)) - 1);
    while (clear == 0)
    {
        if (++w == words)
            return 64 * words;
        clear = ~row[w];
    }
    return 64 * w + __builtin_ctzll(clear);
}

/** OctoMap keeps a node's children array protected (only its tree class reads it), but the walk needs
 *  the array's address to prefetch it; a pointer to the protected member, formed in a derived class, reads
 *  it without touching the array. */
struct ChildrenAccess : octomap::OcTreeNode
{
    static octomap::AbstractOcTreeNode* const* get(const octomap::OcTreeNode* node)
    {
        return node->*(&ChildrenAccess::children);
    }
};

inline octomap::AbstractOcTreeNode* const* childrenOf(const octomap::OcTreeNode* node)
{
    return ChildrenAccess::get(node);
}

/** Arenas of snapshots that are gone, for the next ones. Shared with the snapshots, which may outlive
 *  their InstanceMap; the last reader of a snapshot hands its arena back, under the mutex. */
struct ArenaPool
{
    std::mutex mutex;
    std::vector<std::unique_ptr<Arena>> spare;

    std::unique_ptr<Arena> take()
    {
        std::lock_guard<std::mutex> lock(mutex);
        if (spare.empty())
            return std::make_unique<Arena>();
        std::unique_ptr<Arena> a = std::move(spare.back());
        spare.pop_back();
        return a;
    }
};

/** A snapshot's hold on its arena: returns it to the pool when the snapshot (after its tree) is destroyed. */
struct ArenaLease
{
    explicit ArenaLease(std::shared_ptr<ArenaPool> p) : pool(std::move(p)), arena(pool->take()) {}
    ArenaLease(const ArenaLease&) = delete;
    ArenaLease& operator=(const ArenaLease&) = delete;
    ~ArenaLease()
    {
        arena->reset();
        std::lock_guard<std::mutex> lock(pool->mutex);
        pool->spare.push_back(std::move(arena));
    }

    std::shared_ptr<ArenaPool> pool;
    std::unique_ptr<Arena> arena;
};
} // namespace

class InstanceMap::Snapshot
{
public:
    Snapshot(const std::vector<BBox>& boxes, Arena& scratch, std::shared_ptr<ArenaPool> pool,
             const Eigen::Vector3d& centre, double range, double resolution, std::size_t voxels)
        : lease(std::move(pool)),
          tree(boxes.begin(), boxes.end(), bgi::quadratic<8, 4>(), bgi::indexable<BBox>(),
               bgi::equal_to<BBox>(), ArenaAllocator<BBox>(lease.arena.get()),
               ArenaAllocator<BBox>(&scratch)),
          centre(centre), range(range), resolution(resolution), voxels(voxels)
    {
    }

    ArenaLease lease; // declared before the tree: destroyed after it
    RTree tree;
    Eigen::Vector3d centre;
    double range;
    double resolution;
    std::size_t voxels;
};

struct InstanceMap::Builder
{
    /** An OcTree node and the lowest voxel key it covers. */
    struct Frame
    {
        const octomap::OcTreeNode* node;
        std::array<int, 3> minKey;
    };
    /** An occupied cube of voxels in range: its lowest key and edge length in voxels. */
    struct Cube
    {
        std::array<int, 3> minKey;
        int size;
    };

    /** Starts an update: clears the staging storage and takes the tree, the ball and the key frame. */
    void begin(const octomap::OcTree& octree, const Eigen::Vector3d& ballCentre, double range);
    /** 1. The occupied voxels in range, as cubes (pruned leaves wholly in range stay whole). */
    void collectCubes();
    /** 2. The boxes of the cubes, as `mode` asks. */
    void makeBoxes(BoxMode mode);

    // Staging storage, reused from one update to the next.
    std::vector<Frame> level, candidates, nextLevel;
    std::vector<Cube> cubes;
    std::vector<std::uint64_t> grid;
    std::vector<BBox> boxes;
    Arena scratch;
    std::shared_ptr<ArenaPool> pool = std::make_shared<ArenaPool>();

    // The update in progress.
    const octomap::OcTree* tree{nullptr};
    Eigen::Vector3d centre{Eigen::Vector3d::Zero()};
    double res{0.0};
    double range2{0.0};
    unsigned maxDepth{0};
    double maxVal{0.0}; // the key of the voxel [0, res)
    std::array<int, 3> kmin{}, kmax{};
    std::size_t voxels{0};

private:
    /** Lower corner (m) of the voxel with key index k on one axis; every box corner is one of these. */
    double lowerCorner(int k) const { return (double(k) - maxVal) * res; }
    Eigen::Vector3d nodeCorner(const std::array<int, 3>& key) const
    {
        return Eigen::Vector3d(lowerCorner(key[0]), lowerCorner(key[1]), lowerCorner(key[2]));
    }
    /** Whether the box of a node (lowest key, edge in voxels) reaches into the range ball. */
    bool overlaps(const std::array<int, 3>& key, int size) const
    {
        const Eigen::Vector3d lo = nodeCorner(key);
        const Eigen::Vector3d hi = lo.array() + size * res;
        return (centre.cwiseMax(lo).cwiseMin(hi) - centre).squaredNorm() <= range2;
    }
    void addCube(const std::array<int, 3>& k, int size)
    {
        cubes.push_back({k, size});
        voxels += std::size_t(size) * std::size_t(size) * std::size_t(size);
        for (int a = 0; a < 3; ++a)
        {
            kmin[a] = std::min(kmin[a], k[a]);
            kmax[a] = std::max(kmax[a], k[a] + size - 1);
        }
    }
    void emitLeaf(const std::array<int, 3>& key, int size);
    /** One level of the breadth-first walk: level -> nextLevel, leaves emitted. */
    void walkLevel(int childSize);
    void pushBox(int x0, int y0, int z0, int x1, int y1, int z1)
    {
        boxes.emplace_back(BPoint(lowerCorner(x0), lowerCorner(y0), lowerCorner(z0)),
                           BPoint(lowerCorner(x1), lowerCorner(y1), lowerCorner(z1)));
    }
    void mergedBoxes(int ny, int nz, int words, std::size_t gridWords);
};

void InstanceMap::Builder::begin(const octomap::OcTree& octree, const Eigen::Vector3d& ballCentre,
                                 double range)
{
    cubes.clear();
    boxes.clear();
    scratch.reset();
    tree = &octree;
    centre = ballCentre;
    res = octree.getResolution();
    range2 = range * range;
    maxDepth = octree.getTreeDepth();
    maxVal = double(octree.coordToKey(0.0));
    kmin = {std::numeric_limits<int>::max(), std::numeric_limits<int>::max(),
            std::numeric_limits<int>::max()};
    kmax = {std::numeric_limits<int>::min(), std::numeric_limits<int>::min(),
            std::numeric_limits<int>::min()};
    voxels = 0;
}

// An occupied leaf: whole if its farthest voxel centre is in range, else the voxels whose centre is.
void InstanceMap::Builder::emitLeaf(const std::array<int, 3>& key, int size)
{
    const Eigen::Vector3d cLo = nodeCorner(key).array() + 0.5 * res;
    const Eigen::Vector3d cHi = cLo.array() + (size - 1) * res;
    if ((cLo - centre).cwiseAbs().cwiseMax((cHi - centre).cwiseAbs()).squaredNorm() <= range2)
    {
        addCube(key, size);
        return;
    }
    Eigen::Vector3d c;
    for (int dx = 0; dx < size; ++dx)
    {
        c.x() = cLo.x() + dx * res;
        for (int dy = 0; dy < size; ++dy)
        {
            c.y() = cLo.y() + dy * res;
            for (int dz = 0; dz < size; ++dz)
            {
                c.z() = cLo.z() + dz * res;
                if ((c - centre).squaredNorm() <= range2)
                    addCube({key[0] + dx, key[1] + dy, key[2] + dz}, 1);
            }
        }
    }
}

// The walk only enters nodes that reach into the ball and are occupied: an inner node's occupancy is the
// maximum of its children's (OctoMap keeps it so on every non-lazy update), so a free or unknown subtree
// holds no occupied voxel and is skipped whole, and the free space the rays carve is never visited. It goes
// breadth-first, one tree level at a time, because it is bound by memory latency: the children arrays of a
// whole level are prefetched, then the children that reach into the ball, then those are tested, so that
// many loads are in flight at once.
void InstanceMap::Builder::collectCubes()
{
    level.clear();
    const octomap::OcTreeNode* root = tree->getRoot();
    if (root != nullptr && tree->isNodeOccupied(root) && overlaps({0, 0, 0}, 1 << maxDepth))
    {
        if (childrenOf(root) != nullptr)
            level.push_back({root, {0, 0, 0}});
        else
            emitLeaf({0, 0, 0}, 1 << maxDepth);
    }
    for (unsigned depth = 0; !level.empty(); ++depth)
    {
        walkLevel(1 << (maxDepth - depth - 1));
        level.swap(nextLevel);
    }
}

void InstanceMap::Builder::walkLevel(int childSize)
{
    for (const Frame& f : level)
    {
        // Eight pointers, 16-byte aligned by new[]: usually on two cache lines.
        const auto* children = reinterpret_cast<const char*>(childrenOf(f.node));
        __builtin_prefetch(children);
        __builtin_prefetch(children + 8 * sizeof(void*) - 1);
    }
    candidates.clear();
    for (const Frame& f : level)
    {
        octomap::AbstractOcTreeNode* const* children = childrenOf(f.node);
        bool anyChild = false;
        for (unsigned i = 0; i < 8; ++i)
        {
            const auto* child = static_cast<const octomap::OcTreeNode*>(children[i]);
            if (child == nullptr)
                continue;
            anyChild = true;
            const std::array<int, 3> key{f.minKey[0] + ((i & 1) ? childSize : 0),
                                         f.minKey[1] + ((i & 2) ? childSize : 0),
                                         f.minKey[2] + ((i & 4) ? childSize : 0)};
            if (!overlaps(key, childSize))
                continue;
            __builtin_prefetch(child);
            candidates.push_back({child, key});
        }
        if (!anyChild) // an emptied children array: the node is a leaf
            emitLeaf(f.minKey, 2 * childSize);
    }
    nextLevel.clear();
    for (const Frame& c : candidates)
    {
        if (!tree->isNodeOccupied(c.node))
            continue;
        if (childrenOf(c.node) != nullptr)
            nextLevel.push_back(c);
        else
            emitLeaf(c.minKey, childSize);
    }
}

// Merged: the cubes are drawn into a bit grid over their bounding box (one bit per voxel, rows along x),
// which is then covered greedily by disjoint boxes: from the first set voxel, a run along x, grown along y
// while the next row holds the whole run, then along z while the next layer holds the whole rectangle. The
// boxes cover exactly the voxels in range, so distance() is exact.
void InstanceMap::Builder::mergedBoxes(int ny, int nz, int words, std::size_t gridWords)
{
    grid.assign(gridWords, 0);
    std::uint64_t* bits = grid.data();
    const auto row = [&](int y, int z) { return bits + (std::size_t(z) * std::size_t(ny) + y) * words; };
    for (const Cube& c : cubes)
    {
        const int x0 = c.minKey[0] - kmin[0], y0 = c.minKey[1] - kmin[1], z0 = c.minKey[2] - kmin[2];
        for (int z = z0; z < z0 + c.size; ++z)
            for (int y = y0; y < y0 + c.size; ++y)
                setBits(row(y, z), x0, x0 + c.size);
    }
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
        {
            std::uint64_t* r = row(y, z);
            for (int w = 0; w < words; ++w)
                while (r[w] != 0)
                {
                    const int x0 = 64 * w + __builtin_ctzll(r[w]);
                    const int x1 = runEnd(r, x0, words);
                    int y1 = y + 1;
                    while (y1 < ny && allSet(row(y1, z), x0, x1))
                        ++y1;
                    int z1 = z + 1;
                    for (bool full = true; z1 < nz; ++z1)
                    {
                        for (int yy = y; yy < y1 && full; ++yy)
                            full = allSet(row(yy, z1), x0, x1);
                        if (!full)
                            break;
                    }
                    for (int zz = z; zz < z1; ++zz)
                        for (int yy = y; yy < y1; ++yy)
                            clearBits(row(yy, zz), x0, x1);
                    pushBox(kmin[0] + x0, kmin[1] + y, kmin[2] + z, kmin[0] + x1, kmin[1] + y1, kmin[2] + z1);
                }
        }
}

void InstanceMap::Builder::makeBoxes(BoxMode mode)
{
    const int nx = cubes.empty() ? 0 : kmax[0] - kmin[0] + 1;
    const int ny = cubes.empty() ? 0 : kmax[1] - kmin[1] + 1;
    const int nz = cubes.empty() ? 0 : kmax[2] - kmin[2] + 1;
    const int words = (nx + 63) / 64;
    const std::size_t gridWords = std::size_t(words) * std::size_t(ny) * std::size_t(nz);
    // Beyond 32 MB of grid (a range of hundreds of metres), the cubes are stored as they are.
    const bool merge = mode == BoxMode::Merged && gridWords <= (std::size_t(1) << 22);
    if (mode == BoxMode::Voxels)
    {
        for (const Cube& c : cubes)
            for (int dx = 0; dx < c.size; ++dx)
                for (int dy = 0; dy < c.size; ++dy)
                    for (int dz = 0; dz < c.size; ++dz)
                        pushBox(c.minKey[0] + dx, c.minKey[1] + dy, c.minKey[2] + dz, c.minKey[0] + dx + 1,
                                c.minKey[1] + dy + 1, c.minKey[2] + dz + 1);
    }
    else if (!merge)
    {
        for (const Cube& c : cubes)
            pushBox(c.minKey[0], c.minKey[1], c.minKey[2], c.minKey[0] + c.size, c.minKey[1] + c.size,
                    c.minKey[2] + c.size);
    }
    else
        mergedBoxes(ny, nz, words, gridWords);
}

InstanceMap::InstanceMap(BoxMode mode) : mode_(mode), builder_(std::make_unique<Builder>()) {}

InstanceMap::~InstanceMap() = default;

std::size_t InstanceMap::update(const octomap::OcTree& tree, const Eigen::Vector3d& centre, double range)
{
    if (!(range > 0.0) || !std::isfinite(range))
        throw std::invalid_argument("InstanceMap::update: range must be positive and finite, got " +
                                    std::to_string(range));
    if (!centre.allFinite())
        throw std::invalid_argument("InstanceMap::update: centre must be finite, got (" +
                                    std::to_string(centre.x()) + ", " + std::to_string(centre.y()) + ", " +
                                    std::to_string(centre.z()) + ")");

    std::lock_guard<std::mutex> lock(updateMutex_);
    Builder& b = *builder_;
    b.begin(tree, centre, range);
    b.collectCubes();
    b.makeBoxes(mode_);

    // 3. Bulk-load (packing constructor) the new tree into a spare arena, then publish it.
    auto next = std::make_shared<const Snapshot>(b.boxes, b.scratch, b.pool, centre, range, b.res, b.voxels);
    const std::size_t n = next->tree.size();
    std::atomic_store(&front_, std::shared_ptr<const Snapshot>(std::move(next)));
    return n;
}

std::shared_ptr<const InstanceMap::Snapshot> InstanceMap::snapshot() const
{
    return std::atomic_load(&front_);
}

double InstanceMap::distance(const Snapshot* map, const Eigen::Vector3d& p)
{
    if (map == nullptr || map->tree.empty())
        return std::numeric_limits<double>::infinity();
    // The non-incremental query is cheaper than the query iterator; its one result is the box with the
    // least comparable (squared) point-box distance, which is the exact nearest box.
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d closest;
    map->tree.query(bgi::nearest(BPoint(p.x(), p.y(), p.z()), 1),
                    boost::make_function_output_iterator(
                        [&](const BBox& b) { best = std::min(best, closestOnBox(b, p, closest)); }));
    return std::sqrt(best);
}

double InstanceMap::distance(const Eigen::Vector3d& p) const
{
    const std::shared_ptr<const Snapshot> map = snapshot();
    return distance(map.get(), p);
}

std::size_t InstanceMap::nearest(const Eigen::Vector3d& p, std::size_t k, ObstacleProximity* out) const
{
    const std::shared_ptr<const Snapshot> map = snapshot();
    if (!map || map->tree.empty() || k == 0)
        return 0;
    // The query returns the k boxes of least comparable (squared) point-box distance in no stated order:
    // sort them by their exact distance.
    std::size_t n = 0;
    map->tree.query(bgi::nearest(BPoint(p.x(), p.y(), p.z()), static_cast<unsigned>(k)),
                    boost::make_function_output_iterator(
                        [&](const BBox& b)
                        {
                            if (n < k)
                            {
                                out[n].distance = std::sqrt(closestOnBox(b, p, out[n].closestPoint));
                                ++n;
                            }
                        }));
    std::sort(out, out + n,
              [](const ObstacleProximity& a, const ObstacleProximity& b) { return a.distance < b.distance; });
    return n;
}

std::vector<ObstacleProximity> InstanceMap::nearest(const Eigen::Vector3d& p, std::size_t k) const
{
    std::vector<ObstacleProximity> result(std::min(k, size()));
    result.resize(nearest(p, result.size(), result.data()));
    return result;
}

std::size_t InstanceMap::size() const
{
    const auto map = snapshot();
    return map ? map->tree.size() : 0;
}

std::size_t InstanceMap::voxelCount() const
{
    const auto map = snapshot();
    return map ? map->voxels : 0;
}

Eigen::Vector3d InstanceMap::centre() const
{
    const auto map = snapshot();
    return map ? map->centre : Eigen::Vector3d::Zero();
}

double InstanceMap::range() const
{
    const auto map = snapshot();
    return map ? map->range : 0.0;
}

double InstanceMap::resolution() const
{
    const auto map = snapshot();
    return map ? map->resolution : 0.0;
}

std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> InstanceMap::boxes() const
{
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> result;
    const auto map = snapshot();
    if (!map)
        return result;
    result.reserve(map->tree.size());
    for (const BBox& b : map->tree)
        result.emplace_back(Eigen::Vector3d(bg::get<bg::min_corner, 0>(b), bg::get<bg::min_corner, 1>(b),
                                            bg::get<bg::min_corner, 2>(b)),
                            Eigen::Vector3d(bg::get<bg::max_corner, 0>(b), bg::get<bg::max_corner, 1>(b),
                                            bg::get<bg::max_corner, 2>(b)));
    return result;
}

} // namespace ompl_mav
