// The indoor worlds `office` and `storeys` and scan noise (WorldGenerators.h has their definitions).
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/util/Arguments.h>

#include "PortableUniform.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ompl_mav
{
namespace
{
using detail::PortableUniform;

constexpr double kLength = 40.0;     // building extent along x (m)
constexpr double kWidth = 20.0;      // building extent along y (m)
constexpr double kStorey = 3.0;      // storey pitch (m)
constexpr double kFloor = 0.2;       // floor slab above a storey's base (m)
constexpr double kCeiling = 0.1;     // ceiling slab below the next storey's base (m)
constexpr double kOuterWall = 0.2;   // exterior wall thickness (m)
constexpr double kMinRoom = 3.0;     // narrowest room (m)
constexpr double kMaxRoom = 6.0;     // widest room drawn at once (m)
constexpr double kDoorClear = 1.3;   // depth of the furniture-free zone in front of a door (m)
constexpr double kClosedDoor = 0.25; // probability that a door is closed
constexpr double kMaxRadius = 0.35;  // widest vehicle radius the 0.8 m doors admit (m)

// Architectural dimensions are drawn on a 0.1 m grid.
double snap(double x)
{
    return std::round(x * 10.0) / 10.0;
}

Box box(double x0, double y0, double z0, double x1, double y1, double z1)
{
    return Box{Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1)};
}

bool overlaps(const Box& a, const Box& b)
{
    return (a.min.array() < b.max.array()).all() && (b.min.array() < a.max.array()).all();
}

// The corridors shared by every storey of a building (m).
struct Core
{
    double corridorY0, corridorY1; // free y range of the main corridor (along x)
    double southWall, northWall;   // thickness of its south and north walls
    double crossX0, crossX1;       // free x range of the cross corridor (along y)
    double westWall, eastWall;     // thickness of its west and east walls
};

// A block of rooms: the free region between the exterior walls and the corridors' walls.
struct Block
{
    double x0, x1, y0, y1;
    bool south;     // the main corridor is at y1 (south block) or at y0 (north block)
    bool crossAtX1; // the cross corridor is at x1 (west block) or at x0 (east block)
};

Core drawCore(PortableUniform& uniform)
{
    Core c;
    const double corridor = snap(uniform(1.5, 2.5));
    c.corridorY0 = snap(uniform(9.0, 11.0) - 0.5 * corridor);
    c.corridorY1 = snap(c.corridorY0 + corridor);
    c.southWall = snap(uniform(0.1, 0.2));
    c.northWall = snap(uniform(0.1, 0.2));
    const double cross = snap(uniform(1.5, 2.5));
    c.crossX0 = snap(uniform(16.0, 24.0 - cross));
    c.crossX1 = snap(c.crossX0 + cross);
    c.westWall = snap(uniform(0.1, 0.2));
    c.eastWall = snap(uniform(0.1, 0.2));
    return c;
}

std::vector<Block> blocks(const Core& c)
{
    const double w = kOuterWall;
    return {{w, c.crossX0 - c.westWall, w, c.corridorY0 - c.southWall, true, true},
            {c.crossX1 + c.eastWall, kLength - w, w, c.corridorY0 - c.southWall, true, false},
            {w, c.crossX0 - c.westWall, c.corridorY1 + c.northWall, kWidth - w, false, true},
            {c.crossX1 + c.eastWall, kLength - w, c.corridorY1 + c.northWall, kWidth - w, false, false}};
}

// A gap in a wall: [from, to] along the wall, open from the floor up to `top` (m).
struct Gap
{
    double from, to, top;
};

// A wall along axis `along` (0 = x, 1 = y) over [a, b], thickness [t0, t1] on the other axis, from zFloor
// to zCeiling, with gaps (a door leaves a lintel above it).
void addWall(std::vector<Box>& out, int along, double a, double b, double t0, double t1, double zFloor,
             double zCeiling, std::vector<Gap> gaps)
{
    std::sort(gaps.begin(), gaps.end(), [](const Gap& l, const Gap& r) { return l.from < r.from; });
    const auto add = [&](double u0, double u1, double z0, double z1)
    {
        if (u1 - u0 <= 1e-9 || z1 - z0 <= 1e-9)
            return;
        out.push_back(along == 0 ? box(u0, t0, z0, u1, t1, z1) : box(t0, u0, z0, t1, u1, z1));
    };
    double u = a;
    for (const Gap& g : gaps)
    {
        add(u, g.from, zFloor, zCeiling);
        add(g.from, g.to, g.top, zCeiling);
        u = g.to;
    }
    add(u, b, zFloor, zCeiling);
}

// Splits [a, b] into room spans of kMinRoom-kMaxRoom (the last two share what is left) separated by
// partition walls of 0.1-0.2 m, which go to `walls` as x ranges.
std::vector<std::pair<double, double>> splitRooms(PortableUniform& uniform, double a, double b,
                                                  std::vector<std::pair<double, double>>& walls)
{
    std::vector<std::pair<double, double>> rooms;
    double x = a;
    while (b - x > kMaxRoom + kMinRoom + 0.2)
    {
        const double w = snap(uniform(kMinRoom, kMaxRoom));
        const double t = snap(uniform(0.1, 0.2));
        rooms.emplace_back(x, snap(x + w));
        walls.emplace_back(snap(x + w), snap(x + w + t));
        x = snap(x + w + t);
    }
    if (b - x > kMaxRoom + 0.2)
    {
        const double t = snap(uniform(0.1, 0.2));
        const double w = snap(0.5 * (b - x - t));
        rooms.emplace_back(x, snap(x + w));
        walls.emplace_back(snap(x + w), snap(x + w + t));
        x = snap(x + w + t);
    }
    rooms.emplace_back(x, b);
    return rooms;
}

// The builder of one indoor world: storeys stacked on the same core, optionally an atrium.
class Building
{
public:
    Building(std::uint64_t seed, double robotRadius, const char* who) : uniform_(seed), radius_(robotRadius)
    {
        if (!(robotRadius > 0.0) || robotRadius > kMaxRadius)
            throw std::invalid_argument(std::string(who) + ": robotRadius " + std::to_string(robotRadius) +
                                        " m leaves no room: the doors are 0.8-1.0 m wide, so the radius "
                                        "must be in (0, 0.35] m");
    }

    World build(const std::string& name, int storeys, bool atrium, double resolution)
    {
        World& w = world_;
        w.name = name;
        const double height = kStorey * storeys;
        w.lower = Eigen::Vector3d::Zero();
        w.upper = Eigen::Vector3d(kLength, kWidth, height);
        core_ = drawCore(uniform_);
        const std::vector<Block> all = blocks(core_);

        // The atrium: a slot of one block, as deep as the block, open onto the main corridor.
        if (atrium)
        {
            const Block& b = all[uniform_.integer(0, 3)];
            const double width = snap(uniform_(2.4, 3.0));
            const double x0 = snap(uniform_(b.x0 + 3.4, b.x1 - 3.4 - width));
            shaft_ = box(x0, b.y0, kFloor, x0 + width, b.y1, height - kCeiling);
            shaftBlock_ = &b - all.data();
            const double tWest = snap(uniform_(0.1, 0.2)), tEast = snap(uniform_(0.1, 0.2));
            w.boxes.push_back(box(x0 - tWest, b.y0, 0.0, x0, b.y1, height));
            w.boxes.push_back(box(x0 + width, b.y0, 0.0, x0 + width + tEast, b.y1, height));
            shaftWalls_ = {x0 - tWest, x0 + width + tEast};
            w.layout.shafts.push_back(*shaft_);
        }

        // Slabs: the ground floor, the top ceiling, one slab between each two storeys (cut by the atrium).
        w.boxes.push_back(box(0, 0, 0, kLength, kWidth, kFloor));
        w.boxes.push_back(box(0, 0, height - kCeiling, kLength, kWidth, height));
        for (int k = 1; k < storeys; ++k)
            addSlab(kStorey * k - kCeiling, kStorey * k + kFloor);
        // Exterior walls, full height.
        const double o = kOuterWall;
        w.boxes.push_back(box(0, 0, 0, o, kWidth, height));
        w.boxes.push_back(box(kLength - o, 0, 0, kLength, kWidth, height));
        w.boxes.push_back(box(o, 0, 0, kLength - o, o, height));
        w.boxes.push_back(box(o, kWidth - o, 0, kLength - o, kWidth, height));

        const bool startSouth = uniform_.chance(0.5);
        for (int k = 0; k < storeys; ++k)
        {
            const bool first = k == 0, last = k == storeys - 1;
            addStorey(k, all, first ? (startSouth ? 0 : 2) : -1, last ? (startSouth ? 3 : 1) : -1);
        }
        w.tree = voxelise(w, resolution);
        return w;
    }

private:
    void addSlab(double z0, double z1)
    {
        std::vector<Box>& out = world_.boxes;
        if (!shaft_)
        {
            out.push_back(box(0, 0, z0, kLength, kWidth, z1));
            return;
        }
        const Box& s = *shaft_;
        out.push_back(box(0, 0, z0, s.min.x(), kWidth, z1));
        out.push_back(box(s.max.x(), 0, z0, kLength, kWidth, z1));
        out.push_back(box(s.min.x(), 0, z0, s.max.x(), s.min.y(), z1));
        out.push_back(box(s.min.x(), s.max.y(), z0, s.max.x(), kWidth, z1));
    }

    // One storey: corridor and partition walls with their doors, furniture, and the start (in block
    // `startBlock`'s room at the west end) or the goal (in `goalBlock`'s room at the east end).
    void addStorey(int storey, const std::vector<Block>& all, int startBlock, int goalBlock)
    {
        World& w = world_;
        const double zf = kStorey * storey + kFloor, zc = kStorey * (storey + 1) - kCeiling;
        const Core& c = core_;
        w.layout.corridors.push_back(
            box(kOuterWall, c.corridorY0, zf, kLength - kOuterWall, c.corridorY1, zc));
        w.layout.corridors.push_back(box(c.crossX0, kOuterWall, zf, c.crossX1, kWidth - kOuterWall, zc));
        for (std::size_t bi = 0; bi < all.size(); ++bi)
            addBlock(storey, bi, all[bi], static_cast<int>(bi) == startBlock,
                     static_cast<int>(bi) == goalBlock, zf, zc);
    }

    // The walls of one block towards the corridors, and the gaps its open doors leave in them.
    struct BlockWalls
    {
        double wallY0, wallY1;         // the wall onto the main corridor (y extent)
        double crossWall0, crossWall1; // the wall onto the cross corridor (x extent)
        std::vector<Gap> corridorGaps, crossGaps;
    };

    // The rooms of block `bi` on one storey (floor zf, ceiling zc) with their partitions, doors, walls,
    // furniture and the start or goal.
    void addBlock(int storey, std::size_t bi, const Block& b, bool hasStart, bool hasGoal, double zf,
                  double zc)
    {
        World& w = world_;
        const Core& c = core_;
        // room spans along x, skipping the atrium's slot
        std::vector<std::pair<double, double>> spans, partitions;
        if (shaft_ && static_cast<long>(bi) == shaftBlock_)
        {
            spans = splitRooms(uniform_, b.x0, shaftWalls_.first, partitions);
            const auto east = splitRooms(uniform_, shaftWalls_.second, b.x1, partitions);
            spans.insert(spans.end(), east.begin(), east.end());
        }
        else
            spans = splitRooms(uniform_, b.x0, b.x1, partitions);
        for (const auto& [p0, p1] : partitions)
            w.boxes.push_back(box(p0, b.y0, zf, p1, b.y1, zc));

        const std::size_t firstRoom = w.layout.rooms.size();
        for (const auto& [r0, r1] : spans)
        {
            w.layout.rooms.push_back(box(r0, b.y0, zf, r1, b.y1, zc));
            w.layout.roomStoreys.push_back(storey);
        }
        const std::size_t lastRoom = w.layout.rooms.size() - 1;
        std::optional<std::size_t> endpointRoom;
        if (hasStart)
            endpointRoom = firstRoom; // west end
        if (hasGoal)
            endpointRoom = lastRoom; // east end

        BlockWalls walls;
        // doors onto the main corridor and the wall they pierce
        walls.wallY0 = b.south ? b.y1 : c.corridorY1;
        walls.wallY1 = b.south ? c.corridorY0 : b.y0;
        if (shaft_ && static_cast<long>(bi) == shaftBlock_)
            walls.corridorGaps.push_back({shaft_->min.x(), shaft_->max.x(), zc});
        // doors onto the cross corridor, in the wall at the block's end next to it
        walls.crossWall0 = b.crossAtX1 ? b.x1 : c.crossX1;
        walls.crossWall1 = b.crossAtX1 ? c.crossX0 : b.x0;
        for (std::size_t r = firstRoom; r <= lastRoom; ++r)
        {
            const bool nextToCross = b.crossAtX1 ? r == lastRoom : r == firstRoom;
            addRoomDoors(r, b, zf, endpointRoom && *endpointRoom == r, nextToCross, walls);
        }
        addWall(w.boxes, 0, b.x0, b.x1, walls.wallY0, walls.wallY1, zf, zc, walls.corridorGaps);
        // the cross corridor's wall runs from the exterior wall to the main corridor
        const double crossY0 = b.south ? kOuterWall : c.corridorY1,
                     crossY1 = b.south ? c.corridorY0 : kWidth - kOuterWall;
        addWall(w.boxes, 1, crossY0, crossY1, walls.crossWall0, walls.crossWall1, zf, zc, walls.crossGaps);

        for (std::size_t r = firstRoom; r <= lastRoom; ++r)
        {
            if (endpointRoom && *endpointRoom == r)
                placeEndpoint(r, hasStart);
            furnish(r, b);
        }
    }

    // Room r's doors onto the main corridor (one, or two in a wide room; the first forced open in the room
    // of the start or goal) and, next to the cross corridor, maybe one onto it.
    void addRoomDoors(std::size_t r, const Block& b, double zf, bool forceOpen, bool nextToCross,
                      BlockWalls& walls)
    {
        const Box& room = world_.layout.rooms[r];
        const double r0 = room.min.x(), r1 = room.max.x();
        std::vector<std::pair<double, double>> doorSpans;
        if (r1 - r0 >= 4.4 && uniform_.chance(0.4))
        {
            const double mid = 0.5 * (r0 + r1);
            doorSpans = {{r0 + 0.3, mid - 0.3}, {mid + 0.3, r1 - 0.3}};
        }
        else
            doorSpans = {{r0 + 0.3, r1 - 0.3}};
        for (std::size_t d = 0; d < doorSpans.size(); ++d)
        {
            const double width = snap(uniform_(0.8, 1.0)), height = snap(uniform_(2.0, 2.1));
            const double x0 = snap(uniform_(doorSpans[d].first, doorSpans[d].second - width));
            const bool open = (forceOpen && d == 0) || !uniform_.chance(kClosedDoor);
            addDoor(r, box(x0, walls.wallY0, zf, x0 + width, walls.wallY1, zf + height), open,
                    open ? &walls.corridorGaps : nullptr, b.south ? 1 : -1, 1);
        }
        if (nextToCross && uniform_.chance(0.5))
        {
            const double width = snap(uniform_(0.8, 1.0)), height = snap(uniform_(2.0, 2.1));
            const double y0 = snap(uniform_(room.min.y() + 0.3, room.max.y() - 0.3 - width));
            const bool open = !uniform_.chance(kClosedDoor);
            addDoor(r, box(walls.crossWall0, y0, zf, walls.crossWall1, y0 + width, zf + height), open,
                    open ? &walls.crossGaps : nullptr, b.crossAtX1 ? 1 : -1, 0);
        }
    }

    // Records a door of room `r` and the furniture-free zone in front of it: `side` is the direction
    // (+1 / -1) from the room to the corridor along axis `normal` (1 = y, 0 = x).
    void addDoor(std::size_t r, const Box& opening, bool open, std::vector<Gap>* gaps, int side, int normal)
    {
        world_.layout.doors.push_back({opening, open, r});
        const int along = 1 - normal;
        if (gaps)
            gaps->push_back({opening.min[along], opening.max[along], opening.max.z()});
        Box zone = opening;
        zone.min[along] -= radius_ + 0.2;
        zone.max[along] += radius_ + 0.2;
        if (side > 0)
            zone.min[normal] -= kDoorClear;
        else
            zone.max[normal] += kDoorClear;
        zone.max.z() = world_.layout.rooms[r].max.z();
        doorZones_.push_back(zone);
    }

    void placeEndpoint(std::size_t r, bool start)
    {
        const Box& room = world_.layout.rooms[r];
        const double m = std::max(1.0, radius_ + 0.4);
        const Eigen::Vector3d p(uniform_(room.min.x() + m, room.max.x() - m),
                                uniform_(room.min.y() + m + 0.5, room.max.y() - m - 0.5),
                                uniform_(room.min.z() + 0.8, room.min.z() + 1.3));
        (start ? world_.start : world_.goal) = p;
        (start ? world_.layout.startRoom : world_.layout.goalRoom) = r;
    }

    // Furniture in room r: 1-4 pieces, each drawn at most 10 times. Tables stand anywhere; shelves and
    // cabinets (some to the ceiling) stand against the back or side walls, at most 0.6 m deep.
    void furnish(std::size_t r, const Block& b)
    {
        const Box room = world_.layout.rooms[r];
        const double zf = room.min.z(), zc = room.max.z();
        const int pieces = uniform_.integer(1, 4);
        std::vector<Box> placed;
        for (int n = 0; n < pieces; ++n)
            for (int attempt = 0; attempt < 10; ++attempt)
            {
                const double kind = uniform_(0.0, 1.0);
                Box f;
                if (kind < 0.35) // a table
                {
                    double lx = uniform_(0.8, 1.8), ly = uniform_(0.6, 1.0);
                    if (uniform_.chance(0.5))
                        std::swap(lx, ly);
                    const double x = uniform_(room.min.x() + 0.1, room.max.x() - 0.1 - lx);
                    const double y = uniform_(room.min.y() + 0.1, room.max.y() - 0.1 - ly);
                    f = box(x, y, zf, x + lx, y + ly, zf + uniform_(0.72, 0.76));
                }
                else
                {
                    double depth, length, top;
                    if (kind < 0.65) // a shelf
                    {
                        depth = uniform_(0.3, 0.45);
                        length = uniform_(0.8, 2.0);
                        top = zf + uniform_(1.8, 2.2);
                    }
                    else if (kind < 0.85) // a low cabinet
                    {
                        depth = uniform_(0.45, 0.6);
                        length = uniform_(0.5, 1.2);
                        top = zf + uniform_(0.8, 1.2);
                    }
                    else // a cabinet up to the ceiling
                    {
                        depth = uniform_(0.45, 0.6);
                        length = uniform_(0.6, 1.2);
                        top = zc;
                    }
                    const int wall = uniform_.integer(0, 2); // 0 back, 1 west side, 2 east side
                    if (wall == 0)
                    {
                        const double x = uniform_(room.min.x(), room.max.x() - length);
                        f = b.south ? box(x, room.min.y(), zf, x + length, room.min.y() + depth, top)
                                    : box(x, room.max.y() - depth, zf, x + length, room.max.y(), top);
                    }
                    else
                    {
                        const double y = uniform_(room.min.y(), room.max.y() - length);
                        f = wall == 1 ? box(room.min.x(), y, zf, room.min.x() + depth, y + length, top)
                                      : box(room.max.x() - depth, y, zf, room.max.x(), y + length, top);
                    }
                }
                const double keep = radius_ + 0.25;
                if (f.distance(world_.start) <= keep || f.distance(world_.goal) <= keep)
                    continue;
                if (std::any_of(doorZones_.begin(), doorZones_.end(),
                                [&](const Box& z) { return overlaps(f, z); }) ||
                    std::any_of(placed.begin(), placed.end(), [&](const Box& p) { return overlaps(f, p); }))
                    continue;
                placed.push_back(f);
                world_.boxes.push_back(f);
                break;
            }
    }

    PortableUniform uniform_;
    double radius_;
    World world_;
    Core core_{};
    std::optional<Box> shaft_;
    long shaftBlock_{-1};
    std::pair<double, double> shaftWalls_{0.0, 0.0};
    std::vector<Box> doorZones_;
};

bool occupiedAt(const octomap::OcTree& tree, const octomap::OcTreeKey& key)
{
    const octomap::OcTreeNode* n = tree.search(key);
    return n && tree.isNodeOccupied(n);
}

} // namespace

World makeOffice(std::uint64_t seed, double resolution, double robotRadius)
{
    args::requireInRange("makeOffice", "resolution", resolution, kMinResolution, kMaxResolution);
    return Building(seed, robotRadius, "makeOffice").build("office", 1, false, resolution);
}

World makeStoreys(std::uint64_t seed, double resolution, double robotRadius)
{
    args::requireInRange("makeStoreys", "resolution", resolution, kMinResolution, kMaxResolution);
    Building building(seed, robotRadius, "makeStoreys");
    PortableUniform count(seed ^ 0x73746f72657973ULL); // "storeys": the storey count's own stream
    return building.build("storeys", count.integer(2, 3), true, resolution);
}

namespace
{

// Whether the voxel's centre lies inside the world's bounds.
bool centreInBounds(const octomap::OcTree& tree, const World& world, const octomap::OcTreeKey& k)
{
    for (int a = 0; a < 3; ++a)
    {
        const double c = tree.keyToCoord(k[a]);
        if (c < world.lower[a] || c > world.upper[a])
            return false;
    }
    return true;
}

// The occupied voxels in the bounds with a free face neighbour in the bounds, in the tree's (deterministic)
// leaf order.
std::vector<octomap::OcTreeKey> surfaceVoxels(const octomap::OcTree& tree, const World& world)
{
    const unsigned maxDepth = tree.getTreeDepth();
    std::vector<octomap::OcTreeKey> surface;
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    {
        if (!tree.isNodeOccupied(*it))
            continue;
        const int size = 1 << (maxDepth - it.getDepth());
        const octomap::OcTreeKey base = it.getIndexKey();
        for (int i = 0; i < size; ++i)
            for (int j = 0; j < size; ++j)
                for (int k = 0; k < size; ++k)
                {
                    const int offset[3] = {i, j, k};
                    bool onFace = false;
                    for (int a = 0; a < 3; ++a)
                        onFace = onFace || offset[a] == 0 || offset[a] == size - 1;
                    if (!onFace)
                        continue;
                    const octomap::OcTreeKey key(base[0] + i, base[1] + j, base[2] + k);
                    if (!centreInBounds(tree, world, key))
                        continue;
                    bool exposed = false;
                    for (int a = 0; a < 3 && !exposed; ++a)
                        for (int step : {-1, 1})
                        {
                            if ((step < 0 && offset[a] != 0) || (step > 0 && offset[a] != size - 1))
                                continue;
                            octomap::OcTreeKey n = key;
                            n[a] = static_cast<octomap::key_type>(n[a] + step);
                            if (centreInBounds(tree, world, n) && !occupiedAt(tree, n))
                            {
                                exposed = true;
                                break;
                            }
                        }
                    if (exposed)
                        surface.push_back(key);
                }
    }
    return surface;
}

// Up to `wanted` isolated occupied voxels at uniform places in the bounds (none within robotRadius + 0.1 m
// of the start or goal, none next to an occupied voxel); the number added.
std::size_t addSpeckles(octomap::OcTree& tree, const World& world, std::size_t wanted, double robotRadius,
                        PortableUniform& uniform)
{
    const double res = tree.getResolution();
    const double keep = robotRadius + 0.1;
    std::size_t speckles = 0;
    for (std::size_t attempt = 0; attempt < 20 * wanted + 100 && speckles < wanted; ++attempt)
    {
        const Eigen::Vector3d p(uniform(world.lower.x(), world.upper.x()),
                                uniform(world.lower.y(), world.upper.y()),
                                uniform(world.lower.z(), world.upper.z()));
        octomap::OcTreeKey key;
        if (!tree.coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), key) ||
            !centreInBounds(tree, world, key))
            continue;
        Eigen::Vector3d centre;
        for (int a = 0; a < 3; ++a)
            centre[a] = tree.keyToCoord(key[a]);
        const Box voxel{centre.array() - 0.5 * res, centre.array() + 0.5 * res};
        if (voxel.distance(world.start) <= keep || voxel.distance(world.goal) <= keep)
            continue;
        bool isolated = true;
        for (int dx = -1; dx <= 1 && isolated; ++dx)
            for (int dy = -1; dy <= 1 && isolated; ++dy)
                for (int dz = -1; dz <= 1 && isolated; ++dz)
                {
                    const octomap::OcTreeKey n(static_cast<octomap::key_type>(key[0] + dx),
                                               static_cast<octomap::key_type>(key[1] + dy),
                                               static_cast<octomap::key_type>(key[2] + dz));
                    isolated = !occupiedAt(tree, n);
                }
        if (!isolated)
            continue;
        tree.updateNode(key, tree.getClampingThresMaxLog(), true);
        ++speckles;
    }
    return speckles;
}

} // namespace

ScanNoiseStats applyScanNoise(World& world, double fraction, std::uint64_t seed, double robotRadius)
{
    if (!(fraction >= 0.0 && fraction < 1.0))
        throw std::invalid_argument("applyScanNoise: fraction must be in [0, 1), got " +
                                    std::to_string(fraction));
    if (!world.tree)
        throw std::invalid_argument("applyScanNoise: the world has no OcTree");
    ScanNoiseStats stats;
    if (fraction == 0.0)
        return stats;
    octomap::OcTree& tree = *world.tree;
    octomap::OcTreeKey lowKey, highKey;
    if (!tree.coordToKeyChecked(octomap::point3d(world.lower.x(), world.lower.y(), world.lower.z()),
                                lowKey) ||
        !tree.coordToKeyChecked(octomap::point3d(world.upper.x(), world.upper.y(), world.upper.z()), highKey))
        throw std::invalid_argument("applyScanNoise: the bounds are outside the OcTree's addressable range");

    const std::vector<octomap::OcTreeKey> surface = surfaceVoxels(tree, world);
    stats.surfaceVoxels = surface.size();
    PortableUniform uniform(seed ^ 0x6e6f697365ULL); // "noise": not the generators' stream
    for (const octomap::OcTreeKey& key : surface)
        if (uniform.chance(fraction))
        {
            // observed free, as a ray through a missed surface leaves it (OctoMap 1.9's deleteNode frees a
            // node whose children were all deleted with its child array still allocated, an assertion)
            tree.setNodeValue(key, tree.getClampingThresMinLog(), true);
            ++stats.removed;
        }
    const std::size_t wanted = static_cast<std::size_t>(std::llround(fraction * surface.size() / 100.0));
    stats.speckles = addSpeckles(tree, world, wanted, robotRadius, uniform);
    tree.updateInnerOccupancy();
    tree.prune();
    return stats;
}

} // namespace ompl_mav
