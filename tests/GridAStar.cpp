// GridAStar against a brute-force Dijkstra over the same 26-connected grid, and on a real world.
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/GridAStar.h>

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <queue>
#include <stdexcept>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace
{

struct AlignedBox
{
    Eigen::Vector3d lo, hi;
    bool contains(const Eigen::Vector3d& p) const
    {
        return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
    }
};

Eigen::Vector3d pos(const ob::State* s)
{
    const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    return {v[0], v[1], v[2]};
}

/** A point robot among boxes in [0, side]^3, motions checked every millimetre. */
ob::SpaceInformationPtr boxSpace(double side, std::vector<AlignedBox> boxes)
{
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(0.0, side);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(
        [space, boxes](const ob::State* s) // not si: the checker it holds would keep it alive
        {
            if (!space->satisfiesBounds(s))
                return false;
            const Eigen::Vector3d p = pos(s);
            for (const AlignedBox& b : boxes)
                if (b.contains(p))
                    return false;
            return true;
        });
    si->setStateValidityCheckingResolution(0.001 / si->getMaximumExtent());
    si->setup();
    return si;
}

/** Shortest path length over the grid of cell centres (k + 1/2) * cell, every node and edge checked with
 *  the space's isValid / checkMotion before use. */
double bruteForceDijkstra(const ob::SpaceInformationPtr& si, double side, double cell,
                          const Eigen::Vector3i& from, const Eigen::Vector3i& to)
{
    const int n = static_cast<int>(std::lround(side / cell));
    auto index = [n](int i, int j, int k) { return i + n * (j + n * k); };
    auto position = [cell](int i, int j, int k)
    { return Eigen::Vector3d((i + 0.5) * cell, (j + 0.5) * cell, (k + 0.5) * cell); };
    ob::ScopedState<> a(si), b(si);
    auto set = [](ob::ScopedState<>& s, const Eigen::Vector3d& p)
    {
        for (int d = 0; d < 3; ++d)
            s[d] = p[d];
    };
    std::vector<char> valid(static_cast<std::size_t>(n * n * n));
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
            {
                set(a, position(i, j, k));
                valid[index(i, j, k)] = si->isValid(a.get()) && si->checkMotion(a.get(), a.get());
            }
    std::vector<double> dist(valid.size(), std::numeric_limits<double>::infinity());
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    dist[index(from.x(), from.y(), from.z())] = 0.0;
    queue.emplace(0.0, index(from.x(), from.y(), from.z()));
    while (!queue.empty())
    {
        const auto [d, u] = queue.top();
        queue.pop();
        if (d > dist[u])
            continue;
        const int i = u % n, j = (u / n) % n, k = u / (n * n);
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                {
                    const int ni = i + dx, nj = j + dy, nk = k + dz;
                    if ((dx == 0 && dy == 0 && dz == 0) || ni < 0 || nj < 0 || nk < 0 || ni >= n || nj >= n ||
                        nk >= n || !valid[index(ni, nj, nk)])
                        continue;
                    set(a, position(i, j, k));
                    set(b, position(ni, nj, nk));
                    if (!si->checkMotion(a.get(), b.get()))
                        continue;
                    const double nd = d + (position(ni, nj, nk) - position(i, j, k)).norm();
                    const int v = index(ni, nj, nk);
                    if (nd < dist[v])
                    {
                        dist[v] = nd;
                        queue.emplace(nd, v);
                    }
                }
    }
    return dist[index(to.x(), to.y(), to.z())];
}

struct Outcome
{
    ob::PlannerStatus status;
    double length;
    bool allMotionsValid;
    std::size_t repairs;
};

Outcome planAStar(const ob::SpaceInformationPtr& si, const Eigen::Vector3d& start,
                  const Eigen::Vector3d& goal, double resolution, double seconds = 30.0,
                  const std::string& heuristic = "euclidean")
{
    og::SimpleSetup setup(si);
    ob::ScopedState<> s(si), g(si);
    for (int d = 0; d < 3; ++d)
    {
        s[d] = start[d];
        g[d] = goal[d];
    }
    setup.setStartAndGoalStates(s, g);
    auto planner = std::make_shared<ompl_mav::GridAStar>(si);
    planner->setResolution(resolution);
    planner->setHeuristic(heuristic);
    setup.setPlanner(planner);
    Outcome out{setup.solve(seconds), std::numeric_limits<double>::infinity(), false, planner->repairs()};
    if (setup.haveExactSolutionPath())
    {
        const og::PathGeometric& path = setup.getSolutionPath();
        out.length = path.length();
        out.allMotionsValid = true;
        for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i)
            out.allMotionsValid = out.allMotionsValid && si->isValid(path.getState(i)) &&
                                  si->checkMotion(path.getState(i), path.getState(i + 1));
        EXPECT_LT((pos(path.getState(0)) - start).norm(), 1e-12);
        EXPECT_LT((pos(path.getState(path.getStateCount() - 1)) - goal).norm(), 1e-12);
    }
    return out;
}

class GridAStarTest : public ::testing::Test
{
protected:
    void SetUp() override { ompl::msg::setLogLevel(ompl::msg::LOG_WARN); }
};

TEST_F(GridAStarTest, EqualsDijkstraAroundThickBoxes)
{
    const double side = 1.6, cell = 0.1;
    auto si = boxSpace(side, {{{0.3, 0.0, 0.0}, {0.7, 1.2, 1.6}}, {{0.9, 0.4, 0.0}, {1.3, 1.6, 1.3}}});
    const Eigen::Vector3i from(1, 2, 3), to(14, 13, 12);
    const double reference = bruteForceDijkstra(si, side, cell, from, to);
    ASSERT_TRUE(std::isfinite(reference));
    for (const std::string heuristic : {"euclidean", "octile"})
    {
        const Outcome a = planAStar(si, (from.cast<double>().array() + 0.5) * cell,
                                    (to.cast<double>().array() + 0.5) * cell, cell, 30.0, heuristic);
        ASSERT_EQ(a.status, ob::PlannerStatus::EXACT_SOLUTION) << heuristic;
        EXPECT_NEAR(a.length, reference, 1e-6) << heuristic;
        EXPECT_TRUE(a.allMotionsValid) << heuristic;
    }
}

TEST_F(GridAStarTest, EqualsDijkstraThroughThinWallHole)
{
    // A wall thinner than the grid spacing between node layers: every node is valid, but only the edges
    // through the hole are, so the lazy edge checks must repair candidate paths until the hole is used.
    const double side = 1.2, cell = 0.1;
    auto si = boxSpace(side, {{{0.57, 0.0, 0.0}, {0.63, 1.2, 0.8}}, {{0.57, 0.0, 0.8}, {0.63, 0.8, 1.2}}});
    const Eigen::Vector3i from(1, 1, 1), to(10, 2, 3);
    const double reference = bruteForceDijkstra(si, side, cell, from, to);
    ASSERT_TRUE(std::isfinite(reference));
    for (const std::string heuristic : {"euclidean", "octile"})
    {
        const Outcome a = planAStar(si, (from.cast<double>().array() + 0.5) * cell,
                                    (to.cast<double>().array() + 0.5) * cell, cell, 30.0, heuristic);
        ASSERT_EQ(a.status, ob::PlannerStatus::EXACT_SOLUTION) << heuristic;
        EXPECT_NEAR(a.length, reference, 1e-6) << heuristic;
        EXPECT_TRUE(a.allMotionsValid) << heuristic;
        EXPECT_GT(a.repairs, 0u) << heuristic;
    }
}

TEST_F(GridAStarTest, ReportsEnclosedGoal)
{
    // The goal sits in a closed shell: the search exhausts the reachable grid and finds no path.
    const double side = 1.2, cell = 0.1;
    auto si = boxSpace(side, {{{0.7, 0.7, 0.7}, {1.1, 1.1, 0.75}},
                              {{0.7, 0.7, 1.05}, {1.1, 1.1, 1.1}},
                              {{0.7, 0.7, 0.7}, {0.75, 1.1, 1.1}},
                              {{1.05, 0.7, 0.7}, {1.1, 1.1, 1.1}},
                              {{0.7, 0.7, 0.7}, {1.1, 0.75, 1.1}},
                              {{0.7, 1.05, 0.7}, {1.1, 1.1, 1.1}}});
    const Outcome a = planAStar(si, {0.15, 0.15, 0.15}, {0.9, 0.9, 0.9}, cell);
    EXPECT_NE(a.status, ob::PlannerStatus::EXACT_SOLUTION);
}

TEST_F(GridAStarTest, InvalidStartAndTerminatedSearch)
{
    auto si = boxSpace(1.2, {{{0.0, 0.0, 0.0}, {0.3, 0.3, 0.3}}});
    EXPECT_EQ(planAStar(si, {0.1, 0.1, 0.1}, {1.0, 1.0, 1.0}, 0.1).status, ob::PlannerStatus::INVALID_START);
    EXPECT_EQ(planAStar(si, {1.0, 1.0, 1.0}, {0.1, 0.1, 0.1}, 0.1).status, ob::PlannerStatus::INVALID_GOAL);
    EXPECT_EQ(planAStar(si, {1.0, 1.0, 1.0}, {0.5, 0.5, 0.5}, 0.01, 0.0).status, ob::PlannerStatus::TIMEOUT);
}

TEST_F(GridAStarTest, PaperBoxesPathValidByProjectChecker)
{
    // The map's resolution by default (0.2 m here, to keep the test short); the path must pass the
    // project's FCL checker and conservative motion validator on every edge.
    const ompl_mav::World world = ompl_mav::makePaperBoxes(3, 0.2, 0.3);
    auto si = ompl_mav::makeSpaceInformation(world, 0.3);
    ompl_mav::GridAStar probe(si);
    probe.setup();
    EXPECT_DOUBLE_EQ(probe.effectiveResolution(), 0.2);
    const Outcome a = planAStar(si, world.start, world.goal, 0.0, 60.0);
    ASSERT_EQ(a.status, ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_TRUE(a.allMotionsValid);
    EXPECT_GE(a.length, (world.goal - world.start).norm() - 1e-9);
    // The octile heuristic (with the slack for the off-grid start and goal) is admissible: the same
    // shortest grid path length as the Euclidean search, whose optimality the Dijkstra cases check.
    const Outcome o = planAStar(si, world.start, world.goal, 0.0, 60.0, "octile");
    ASSERT_EQ(o.status, ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_TRUE(o.allMotionsValid);
    EXPECT_NEAR(o.length, a.length, 1e-6);
}

TEST_F(GridAStarTest, RejectsUnknownHeuristic)
{
    auto si = boxSpace(1.2, {});
    ompl_mav::GridAStar planner(si);
    EXPECT_THROW(planner.setHeuristic("manhattan"), std::invalid_argument);
    EXPECT_FALSE(planner.params().setParam("heuristic", "manhattan"));
    EXPECT_EQ(planner.getHeuristic(), "euclidean");
    EXPECT_TRUE(planner.params().setParam("heuristic", "octile"));
    EXPECT_EQ(planner.getHeuristic(), "octile");
}

} // namespace
