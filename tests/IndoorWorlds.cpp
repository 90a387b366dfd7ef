// The indoor worlds (office, storeys) and scan noise, against brute-force references: determinism leaf by
// leaf, free start and goal, doors that pass or stop the 0.3 m sphere, a path in the true map by grid
// search, and holes of scan noise that open no passage.
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>

#include "support/BruteForce.h"
#include "support/Throws.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <sstream>

using namespace ompl_mav;

namespace
{
constexpr double kRadius = 0.3;

std::string serialise(const octomap::OcTree& tree)
{
    std::ostringstream out;
    tree.writeBinaryConst(out);
    return out.str();
}

/** Whether two trees have the same leaves (key, depth, log-odds), in order. */
bool sameLeaves(const octomap::OcTree& a, const octomap::OcTree& b)
{
    auto i = a.begin_leafs(), ie = a.end_leafs();
    auto j = b.begin_leafs(), je = b.end_leafs();
    for (; i != ie && j != je; ++i, ++j)
        if (i.getKey() != j.getKey() || i.getDepth() != j.getDepth() || i->getLogOdds() != j->getLogOdds())
            return false;
    return i == ie && j == je;
}

std::vector<Box> voxelBoxes(const octomap::OcTree& tree)
{
    std::vector<Box> out;
    for (const test::VoxelBox& v : test::occupiedBoxes(tree))
        out.push_back(Box{v.min, v.max});
    return out;
}

/** The boxes within `margin` of `region` (to keep brute-force loops local). */
std::vector<Box> near(const std::vector<Box>& boxes, const Box& region, double margin)
{
    std::vector<Box> out;
    const Box grown{region.min.array() - margin, region.max.array() + margin};
    for (const Box& b : boxes)
        if ((b.min.array() <= grown.max.array()).all() && (grown.min.array() <= b.max.array()).all())
            out.push_back(b);
    return out;
}

double boxBoxDistance(const Box& a, const Box& b)
{
    return (a.min - b.max).cwiseMax(b.min - a.max).cwiseMax(0.0).norm();
}

double distanceTo(const std::vector<Box>& boxes, const Eigen::Vector3d& p)
{
    double best = std::numeric_limits<double>::infinity();
    for (const Box& b : boxes)
        best = std::min(best, b.distance(p));
    return best;
}

/**
 * Reference grid search for a sphere of `radius`: nodes at multiples of h (0.1 m, the layouts' grid) in
 * [lower, upper]; a node is free when the cube of side h around it is farther than `radius` from every
 * obstacle box, so a chain of 6-neighbouring free nodes is a path whose every point is free (the segment
 * between two neighbours lies in their cubes). Exact box-box distances, no sampling.
 */
class Grid
{
public:
    Grid(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, const std::vector<Box>& obstacles,
         double radius, double h = 0.1)
        : h_(h)
    {
        for (int a = 0; a < 3; ++a)
        {
            first_[a] = static_cast<long>(std::ceil(lower[a] / h - 1e-9));
            n_[a] = static_cast<long>(std::floor(upper[a] / h + 1e-9)) - first_[a] + 1;
        }
        blocked_.assign(n_.prod(), 0);
        for (const Box& b : obstacles)
        {
            Eigen::Matrix<long, 3, 1> lo, hi;
            for (int a = 0; a < 3; ++a)
            {
                lo[a] = std::max(0L, static_cast<long>(std::floor((b.min[a] - radius - h) / h)) - first_[a]);
                hi[a] = std::min(n_[a] - 1,
                                 static_cast<long>(std::ceil((b.max[a] + radius + h) / h)) - first_[a]);
            }
            for (long i = lo[0]; i <= hi[0]; ++i)
                for (long j = lo[1]; j <= hi[1]; ++j)
                    for (long k = lo[2]; k <= hi[2]; ++k)
                    {
                        const long id = index(i, j, k);
                        if (blocked_[id])
                            continue;
                        const Eigen::Vector3d c = centre(i, j, k);
                        const Box cube{c.array() - 0.5 * h, c.array() + 0.5 * h};
                        if (boxBoxDistance(cube, b) <= radius)
                            blocked_[id] = 1;
                    }
        }
    }

    /** The node nearest p, or -1 outside the grid. */
    long nodeOf(const Eigen::Vector3d& p) const
    {
        long ijk[3];
        for (int a = 0; a < 3; ++a)
        {
            ijk[a] = std::lround(p[a] / h_) - first_[a];
            if (ijk[a] < 0 || ijk[a] >= n_[a])
                return -1;
        }
        return index(ijk[0], ijk[1], ijk[2]);
    }
    bool free(long id) const { return id >= 0 && !blocked_[id]; }

    /** Every node reachable from `from` through free nodes (6-connected). */
    std::vector<char> reach(long from) const
    {
        std::vector<char> seen(blocked_.size(), 0);
        if (!free(from))
            return seen;
        std::deque<long> queue{from};
        seen[from] = 1;
        const long strides[3] = {n_[1] * n_[2], n_[2], 1};
        while (!queue.empty())
        {
            const long id = queue.front();
            queue.pop_front();
            const long ijk[3] = {id / strides[0], (id / strides[1]) % n_[1], id % n_[2]};
            for (int a = 0; a < 3; ++a)
                for (int step : {-1, 1})
                {
                    if (ijk[a] + step < 0 || ijk[a] + step >= n_[a])
                        continue;
                    const long next = id + step * strides[a];
                    if (!blocked_[next] && !seen[next])
                    {
                        seen[next] = 1;
                        queue.push_back(next);
                    }
                }
        }
        return seen;
    }

    Eigen::Vector3d centreOf(long id) const
    {
        return centre(id / (n_[1] * n_[2]), (id / n_[2]) % n_[1], id % n_[2]);
    }

private:
    long index(long i, long j, long k) const { return (i * n_[1] + j) * n_[2] + k; }
    Eigen::Vector3d centre(long i, long j, long k) const
    {
        return Eigen::Vector3d((i + first_[0]) * h_, (j + first_[1]) * h_, (k + first_[2]) * h_);
    }

    double h_;
    Eigen::Matrix<long, 3, 1> first_, n_;
    std::vector<char> blocked_;
};

/** Whether the grid search joins start and goal (each within 0.09 m of its node, which is free). */
bool gridPath(const World& w, const std::vector<Box>& obstacles)
{
    const Grid grid(w.lower, w.upper, obstacles, kRadius);
    const long s = grid.nodeOf(w.start), g = grid.nodeOf(w.goal);
    EXPECT_TRUE(grid.free(s) && grid.free(g)) << w.name;
    return grid.reach(s)[g] != 0;
}

const std::vector<std::uint64_t> kSeeds{0, 1, 2, 3, 4, 5, 6, 7, 8, 9};

} // namespace

TEST(IndoorWorlds, SameSeedGivesTheSameTreeLeafByLeaf)
{
    for (const char* name : {"office", "storeys"})
    {
        const World a = makeWorld(name, 42), b = makeWorld(name, 42), c = makeWorld(name, 43);
        EXPECT_TRUE(sameLeaves(*a.tree, *b.tree)) << name;
        EXPECT_EQ(serialise(*a.tree), serialise(*b.tree)) << name;
        EXPECT_FALSE(sameLeaves(*a.tree, *c.tree)) << name;
        ASSERT_EQ(a.boxes.size(), b.boxes.size());
        for (std::size_t i = 0; i < a.boxes.size(); ++i)
            EXPECT_TRUE(a.boxes[i].min == b.boxes[i].min && a.boxes[i].max == b.boxes[i].max);
        EXPECT_EQ(a.start, b.start);
        EXPECT_NE(a.start, c.start);
    }
}

TEST(IndoorWorlds, LayoutMatchesTheDefinition)
{
    int closed = 0, twoDoorRooms = 0, ceilingHigh = 0, threeStoreys = 0;
    for (const char* name : {"office", "storeys"})
        for (std::uint64_t seed : kSeeds)
        {
            SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed));
            const World w = makeWorld(name, seed, 0.1, kRadius);
            const IndoorLayout& L = w.layout;
            const int storeys = static_cast<int>(std::lround(w.upper.z() / 3.0));
            EXPECT_EQ(w.lower, Eigen::Vector3d::Zero());
            EXPECT_EQ(w.upper.head<2>(), Eigen::Vector2d(40.0, 20.0));
            if (std::string(name) == "office")
            {
                EXPECT_EQ(storeys, 1);
                EXPECT_TRUE(L.shafts.empty());
            }
            else
            {
                EXPECT_TRUE(storeys == 2 || storeys == 3);
                threeStoreys += storeys == 3;
                ASSERT_EQ(L.shafts.size(), 1u);
                const Box& s = L.shafts.front();
                EXPECT_GE(s.max.x() - s.min.x(), 2.0 - 1e-9);
                EXPECT_GE(s.max.y() - s.min.y(), 2.0 - 1e-9);
                EXPECT_NE(L.roomStoreys[L.startRoom], L.roomStoreys[L.goalRoom]);
                // the shaft is free of true shapes from the ground floor to the top ceiling
                const Eigen::Vector3d mid = 0.5 * (s.min + s.max);
                for (double z = s.min.z() + 0.31; z < s.max.z() - 0.31; z += 0.05)
                    EXPECT_FALSE(w.sphereCollides(Eigen::Vector3d(mid.x(), mid.y(), z), kRadius)) << z;
            }
            EXPECT_EQ(L.corridors.size(), 2u * storeys);
            for (const Box& c : L.corridors)
            {
                const double width = std::min(c.max.x() - c.min.x(), c.max.y() - c.min.y());
                EXPECT_GE(width, 1.5 - 1e-9);
                EXPECT_LE(width, 2.5 + 1e-9);
                EXPECT_NEAR(c.max.z() - c.min.z(), 2.7, 1e-9); // free interior height
            }
            std::vector<int> openDoors(L.rooms.size(), 0), doors(L.rooms.size(), 0);
            for (const IndoorLayout::Door& d : L.doors)
            {
                const Eigen::Vector3d e = d.opening.max - d.opening.min;
                const double width = std::max(e.x(), e.y()), wall = std::min(e.x(), e.y());
                EXPECT_GE(width, 0.8 - 1e-9);
                EXPECT_LE(width, 1.0 + 1e-9);
                EXPECT_GE(wall, 0.1 - 1e-9);
                EXPECT_LE(wall, 0.2 + 1e-9);
                EXPECT_GE(e.z(), 2.0 - 1e-9);
                EXPECT_LE(e.z(), 2.1 + 1e-9);
                ++doors[d.room];
                openDoors[d.room] += d.open;
                closed += !d.open;
            }
            for (std::size_t r = 0; r < L.rooms.size(); ++r)
            {
                EXPECT_GE(doors[r], 1);
                twoDoorRooms += doors[r] >= 2;
                EXPECT_GE(L.rooms[r].max.x() - L.rooms[r].min.x(), 3.0 - 1e-9);
            }
            EXPECT_GE(openDoors[L.startRoom], 1);
            EXPECT_GE(openDoors[L.goalRoom], 1);
            EXPECT_LT(L.rooms[L.startRoom].max.x(), 20.0); // opposite ends of the building
            EXPECT_GT(L.rooms[L.goalRoom].min.x(), 20.0);
            for (const Eigen::Vector3d& p : {w.start, w.goal})
            {
                const double above = std::fmod(p.z(), 3.0);
                EXPECT_GE(above, 1.0);
                EXPECT_LE(above, 1.5);
            }
            for (const Box& b : w.boxes)
                ceilingHigh += std::fabs(std::fmod(b.max.z(), 3.0) - 2.9) < 1e-9 &&
                               b.max.x() - b.min.x() < 1.3 &&
                               b.max.y() - b.min.y() < 1.3; // cabinets up to the ceiling
        }
    EXPECT_GT(closed, 0);
    EXPECT_GT(twoDoorRooms, 0);
    EXPECT_GT(ceilingHigh, 0);
    EXPECT_GT(threeStoreys, 0);
}

TEST(IndoorWorlds, StartAndGoalAreFreeWithMarginInShapesAndTree)
{
    for (const char* name : {"office", "storeys"})
        for (std::uint64_t seed : kSeeds)
        {
            SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed));
            const World w = makeWorld(name, seed, 0.1, kRadius);
            const std::vector<Box> voxels = voxelBoxes(*w.tree);
            for (const Eigen::Vector3d& p : {w.start, w.goal})
            {
                EXPECT_FALSE(w.sphereCollides(p, kRadius + 0.2)) << p.transpose(); // brute force, true shapes
                EXPECT_GT(distanceTo(voxels, p), kRadius) << p.transpose();        // every occupied leaf
            }
        }
}

TEST(IndoorWorlds, OpenDoorsPassTheSphereClosedDoorsDoNot)
{
    for (const char* name : {"office", "storeys"})
        for (std::uint64_t seed : {0u, 1u, 2u})
        {
            SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed));
            const World w = makeWorld(name, seed, 0.1, kRadius);
            const std::vector<Box> allVoxels = voxelBoxes(*w.tree);
            for (const IndoorLayout::Door& d : w.layout.doors)
            {
                const Box& o = d.opening;
                const std::vector<Box> voxels = near(allVoxels, o, 1.5);
                const int normal = (o.max.x() - o.min.x()) < (o.max.y() - o.min.y()) ? 0 : 1,
                          along = 1 - normal;
                if (d.open)
                {
                    // the sphere flies straight through the middle of the opening, 1 cm steps, from 0.8 m
                    // inside the room to 0.8 m into the corridor: free of the true shapes and the voxels
                    Eigen::Vector3d p;
                    p[along] = 0.5 * (o.min[along] + o.max[along]);
                    p.z() = o.min.z() + 1.0;
                    for (double u = o.min[normal] - 0.8; u <= o.max[normal] + 0.8; u += 0.01)
                    {
                        p[normal] = u;
                        ASSERT_FALSE(w.sphereCollides(p, kRadius)) << p.transpose();
                        ASSERT_GT(distanceTo(voxels, p), kRadius) << p.transpose();
                    }
                }
                else
                {
                    // every point of the opening's box (2 cm lattice) is inside the wall, in shapes and
                    // voxels
                    for (double x = o.min.x() + 0.01; x < o.max.x(); x += 0.02)
                        for (double y = o.min.y() + 0.01; y < o.max.y(); y += 0.02)
                            for (double z = o.min.z() + 0.01; z < o.max.z(); z += 0.02)
                            {
                                const Eigen::Vector3d p(x, y, z);
                                ASSERT_EQ(w.distanceToObstacles(p), 0.0) << p.transpose();
                                const octomap::OcTreeNode* n = w.tree->search(x, y, z);
                                ASSERT_TRUE(n && w.tree->isNodeOccupied(n)) << p.transpose();
                            }
                }
            }
        }
}

TEST(IndoorWorlds, GridSearchFindsAPathInTheTrueMap)
{
    for (const char* name : {"office", "storeys"})
        for (std::uint64_t seed : kSeeds)
        {
            const World w = makeWorld(name, seed, 0.1, kRadius);
            EXPECT_TRUE(gridPath(w, w.boxes)) << name << " seed " << seed;
        }
    // and in the voxels the planners see
    for (const char* name : {"office", "storeys"})
    {
        const World w = makeWorld(name, 0, 0.1, kRadius);
        EXPECT_TRUE(gridPath(w, voxelBoxes(*w.tree))) << name;
    }
}

TEST(IndoorWorlds, ClosedRoomsAreSealedForTheSphere)
{
    // A room whose doors are all closed: the grid search from inside it stays inside, in the true shapes.
    int sealed = 0;
    for (std::uint64_t seed : kSeeds)
    {
        const World w = makeOffice(seed);
        std::vector<int> open(w.layout.rooms.size(), 0);
        for (const auto& d : w.layout.doors)
            open[d.room] += d.open;
        for (std::size_t r = 0; r < open.size() && sealed < 3; ++r)
        {
            if (open[r] != 0)
                continue;
            const Box& room = w.layout.rooms[r];
            const Eigen::Vector3d lo = (room.min.array() - 1.0).cwiseMax(w.lower.array());
            const Eigen::Vector3d hi = (room.max.array() + 1.0).cwiseMin(w.upper.array());
            const Grid grid(lo, hi, w.boxes, kRadius);
            const Eigen::Vector3d inside(0.5 * (room.min.x() + room.max.x()),
                                         0.5 * (room.min.y() + room.max.y()), room.min.z() + 2.0);
            const long from = grid.nodeOf(inside);
            ASSERT_TRUE(grid.free(from)) << "seed " << seed << " room " << r;
            const std::vector<char> seen = grid.reach(from);
            for (std::size_t id = 0; id < seen.size(); ++id)
                if (seen[id])
                {
                    const Eigen::Vector3d c = grid.centreOf(static_cast<long>(id));
                    ASSERT_TRUE((c.array() > room.min.array()).all() && (c.array() < room.max.array()).all())
                        << "seed " << seed << " room " << r << " escapes at " << c.transpose();
                }
            ++sealed;
        }
    }
    EXPECT_GT(sealed, 0);
}

TEST(IndoorWorlds, ScanNoiseRemovesSurfaceAddsSpeckleAndOpensNoPassage)
{
    World w = makeOffice(3);
    const World clean = makeOffice(3);
    const ScanNoiseStats stats = applyScanNoise(w, 0.1, 3, kRadius);
    EXPECT_GT(stats.surfaceVoxels, 100000u);
    EXPECT_NEAR(static_cast<double>(stats.removed) / stats.surfaceVoxels, 0.1, 0.01);
    EXPECT_GT(stats.speckles, stats.surfaceVoxels / 1000 / 2);
    EXPECT_NE(serialise(*w.tree), serialise(*clean.tree));
    // the true shapes are untouched
    ASSERT_EQ(w.boxes.size(), clean.boxes.size());
    for (std::size_t i = 0; i < w.boxes.size(); ++i)
        EXPECT_TRUE(w.boxes[i].min == clean.boxes[i].min && w.boxes[i].max == clean.boxes[i].max);
    // deterministic
    World again = makeOffice(3);
    applyScanNoise(again, 0.1, 3, kRadius);
    EXPECT_TRUE(sameLeaves(*w.tree, *again.tree));

    const std::vector<Box> noisy = voxelBoxes(*w.tree);
    EXPECT_GT(noisy.size(), voxelBoxes(*clean.tree).size()); // holes and speckle break the pruning
    // speckle keeps robotRadius + 0.1 m from start and goal (other voxels are farther still)
    EXPECT_GT(distanceTo(noisy, w.start), kRadius + 0.1);
    EXPECT_GT(distanceTo(noisy, w.goal), kRadius + 0.1);

    // A closed door with holes is still closed: the sphere's centre would have to cross the wall's
    // mid-plane somewhere in the opening, and at every point of it (2 cm lattice) the sphere touches a voxel.
    int closedDoors = 0;
    for (const IndoorLayout::Door& d : w.layout.doors)
    {
        if (d.open)
            continue;
        ++closedDoors;
        const Box& o = d.opening;
        const int normal = (o.max.x() - o.min.x()) < (o.max.y() - o.min.y()) ? 0 : 1, along = 1 - normal;
        const std::vector<Box> local = near(noisy, o, 0.5);
        Eigen::Vector3d p;
        p[normal] = 0.5 * (o.min[normal] + o.max[normal]);
        for (double u = o.min[along]; u <= o.max[along]; u += 0.02)
            for (double z = o.min.z(); z <= o.max.z(); z += 0.02)
            {
                p[along] = u;
                p.z() = z;
                ASSERT_LE(distanceTo(local, p), kRadius) << p.transpose();
            }
    }
    EXPECT_GT(closedDoors, 0);

    // Every room with only closed doors stays sealed in the noisy voxels.
    std::vector<int> open(w.layout.rooms.size(), 0);
    for (const auto& d : w.layout.doors)
        open[d.room] += d.open;
    int sealed = 0;
    for (std::size_t r = 0; r < open.size(); ++r)
    {
        if (open[r] != 0)
            continue;
        ++sealed;
        const Box& room = w.layout.rooms[r];
        const Eigen::Vector3d lo = (room.min.array() - 1.0).cwiseMax(w.lower.array());
        const Eigen::Vector3d hi = (room.max.array() + 1.0).cwiseMin(w.upper.array());
        const Grid grid(lo, hi, noisy, kRadius);
        long from = -1;
        for (double z = room.min.z() + 1.0; z < room.max.z() - 0.4 && !grid.free(from); z += 0.1)
            from = grid.nodeOf(
                Eigen::Vector3d(0.5 * (room.min.x() + room.max.x()), 0.5 * (room.min.y() + room.max.y()), z));
        ASSERT_TRUE(grid.free(from)) << "room " << r;
        const std::vector<char> seen = grid.reach(from);
        for (std::size_t id = 0; id < seen.size(); ++id)
            if (seen[id])
            {
                const Eigen::Vector3d c = grid.centreOf(static_cast<long>(id));
                ASSERT_TRUE((c.array() > room.min.array()).all() && (c.array() < room.max.array()).all())
                    << "room " << r << " escapes at " << c.transpose();
            }
    }
    EXPECT_GT(sealed, 0) << "office seed 3 has no room with only closed doors; pick another seed";
}

TEST(IndoorWorlds, AHoleSmallerThanTheSphereIsNoPassage)
{
    // A 0.1 m wall (one voxel) across a 4 m box with a square hole of k voxels. The sphere of 0.3 m must
    // cross the wall's mid-plane; it fits through (the OctoMap checker accepts a centre in the hole) only
    // when the hole is at least 0.6 m across: holes of 1-5 voxels stay closed, 7 voxels open.
    for (int k : {1, 2, 3, 4, 5, 7})
    {
        World w;
        w.name = "wall";
        w.lower = Eigen::Vector3d::Zero();
        w.upper = Eigen::Vector3d::Constant(4.0);
        w.boxes.push_back(Box{Eigen::Vector3d(0.0, 2.0, 0.0), Eigen::Vector3d(4.0, 2.1, 4.0)});
        w.tree = voxelise(w, 0.1);
        for (int i = 0; i < k; ++i)
            for (int j = 0; j < k; ++j)
                w.tree->setNodeValue(octomap::point3d(static_cast<float>(1.55 + 0.1 * i), 2.05f,
                                                      static_cast<float>(1.55 + 0.1 * j)),
                                     w.tree->getClampingThresMinLog(), true);
        w.tree->updateInnerOccupancy();
        const auto si = makeSpaceInformation(w, kRadius);
        const std::vector<Box> voxels = voxelBoxes(*w.tree);
        bool passable = false;
        ompl::base::ScopedState<ompl::base::RealVectorStateSpace> s(si->getStateSpace());
        for (int i = 0; i <= 85; ++i)
            for (int j = 0; j <= 85; ++j)
            {
                const double x = 1.0 + 0.02 * i + 0.001, z = 1.0 + 0.02 * j + 0.001; // off the ties
                s[0] = x;
                s[1] = 2.05;
                s[2] = z;
                const bool valid = si->isValid(s.get());
                EXPECT_EQ(valid, distanceTo(voxels, Eigen::Vector3d(x, 2.05, z)) > kRadius) << x << " " << z;
                passable = passable || valid;
            }
        EXPECT_EQ(passable, k >= 7) << "hole of " << k << " voxels";
    }
}

TEST(IndoorWorlds, BadArgumentsAreErrors)
{
    EXPECT_THROW(makeOffice(0, 0.1, 0.5), std::invalid_argument);
    EXPECT_THROW(makeStoreys(0, 0.1, 0.0), std::invalid_argument);
    EXPECT_THROW_MESSAGE(makeWorld("office", 0, 0.1, 0.4), std::invalid_argument, "robotRadius");
    EXPECT_THROW(makeOffice(0, 0.0), std::invalid_argument);
    EXPECT_THROW_MESSAGE(makeWorld("moon", 0), std::invalid_argument, "office, storeys");
    World w = makeOffice(0);
    EXPECT_THROW(applyScanNoise(w, 1.0, 0), std::invalid_argument);
    EXPECT_THROW(applyScanNoise(w, -0.1, 0), std::invalid_argument);
    EXPECT_EQ(applyScanNoise(w, 0.0, 0).removed, 0u);
}

TEST(IndoorWorlds, GridSearchFindsAPathInTheNoisyTree)
{
    // scan_noise = 0.02 (the problem files' suggestion) keeps the worlds solvable for the sphere: holes
    // only widen passages, and the speckle (isolated voxels) does not close a door or corridor here.
    for (const char* name : {"office", "storeys"})
        for (std::uint64_t seed : {0u, 1u, 2u})
        {
            World w = makeWorld(name, seed, 0.1, kRadius);
            applyScanNoise(w, 0.02, seed, kRadius);
            EXPECT_TRUE(gridPath(w, voxelBoxes(*w.tree))) << name << " seed " << seed;
        }
}
