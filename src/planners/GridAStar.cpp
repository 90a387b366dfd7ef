#include <ompl_mav/collision/OctoMapValidityChecker.h>
#include <ompl_mav/planners/DeclaredRange.h>
#include <ompl_mav/planners/GridAStar.h>

#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>

#include <octomap/OcTree.h>

#include <boost/functional/hash.hpp>
#include <boost/graph/astar_search.hpp>
#include <boost/graph/graph_traits.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace ompl_mav
{
namespace
{
namespace ob = ompl::base;

using Vertex = std::uint64_t;
using Edge = std::pair<Vertex, Vertex>;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct EdgeHash
{
    std::size_t operator()(const Edge& e) const
    {
        std::size_t h = 0;
        boost::hash_combine(h, e.first);
        boost::hash_combine(h, e.second);
        return h;
    }
};

void setPosition(const ob::State* state, const Eigen::Vector3d& p)
{
    double* values = const_cast<ob::State*>(state)->as<ob::RealVectorStateSpace::StateType>()->values;
    values[0] = p.x();
    values[1] = p.y();
    values[2] = p.z();
}

Eigen::Vector3d getPosition(const ob::State* state)
{
    const double* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    return {values[0], values[1], values[2]};
}

/** Length of the shortest 26-connected grid path along offset d in free space (m), the grid's own
 *  norm: with |d| sorted a <= b <= c, sqrt(3) a + sqrt(2) (b - a) + (c - b). Never below |d|. */
double octileNorm(const Eigen::Vector3d& offset)
{
    Eigen::Vector3d d = offset.cwiseAbs();
    std::sort(d.data(), d.data() + 3);
    return std::sqrt(3.0) * d[0] + std::sqrt(2.0) * (d[1] - d[0]) + (d[2] - d[1]);
}

/**
 * The implicit 26-connected grid graph, a Boost.Graph IncidenceGraph: out-edges are generated on demand
 * into a buffer (breadth_first_visit walks one vertex's out-edges completely before asking for the next
 * vertex's), skipping nodes the checker rejects and edges found invalid on an earlier candidate path.
 */
class VoxelGraph
{
public:
    using vertex_descriptor = Vertex;
    using edge_descriptor = Edge;
    using directed_category = boost::directed_tag;
    using edge_parallel_category = boost::disallow_parallel_edge_tag;
    using traversal_category = boost::incidence_graph_tag;
    using out_edge_iterator = std::vector<Edge>::const_iterator;
    using degree_size_type = std::size_t;
    using vertices_size_type = std::size_t;
    using edges_size_type = std::size_t;
    using adjacency_iterator = void;
    using in_edge_iterator = void;
    using vertex_iterator = void;
    using edge_iterator = void;
    static Vertex null_vertex() { return std::numeric_limits<Vertex>::max(); }

    VoxelGraph(const ob::SpaceInformationPtr& si, const Eigen::Vector3d& origin, double cell,
               const Eigen::Vector3i& dims, const Eigen::Vector3d& start, const Eigen::Vector3d& goal)
        : si_(si), origin_(origin), cell_(cell), dims_(dims), start_(start), goal_(goal),
          cellCount_(static_cast<Vertex>(dims.x()) * dims.y() * dims.z()), scratch_(si), other_(si)
    {
        buffer_.reserve(32);
        valid_.reserve(1 << 16);
    }

    Vertex startVertex() const { return cellCount_; }
    Vertex goalVertex() const { return cellCount_ + 1; }
    bool isCell(Vertex v) const { return v < cellCount_; }

    Eigen::Vector3d position(Vertex v) const
    {
        if (v == startVertex())
            return start_;
        if (v == goalVertex())
            return goal_;
        const auto nx = static_cast<Vertex>(dims_.x());
        const auto ny = static_cast<Vertex>(dims_.y());
        const Vertex i = v % nx;
        const Vertex j = (v / nx) % ny;
        const Vertex k = v / (nx * ny);
        return origin_ + cell_ * Eigen::Vector3d(static_cast<double>(i), static_cast<double>(j),
                                                 static_cast<double>(k));
    }

    /** Joins start and goal to the usable nodes of the 27 cells around them (checked with checkMotion),
     *  and start to goal directly when they are that close. */
    void connectEnds()
    {
        const double reach = 2.0 * std::sqrt(3.0) * cell_;
        forCellsAround(start_,
                       [&](Vertex v)
                       {
                           if (nodeValid(v) && motionValid(start_, position(v)))
                               startEdges_.emplace_back(startVertex(), v);
                       });
        forCellsAround(goal_,
                       [&](Vertex v)
                       {
                           if (nodeValid(v) && motionValid(position(v), goal_))
                               goalNeighbours_.insert(v);
                       });
        if ((goal_ - start_).norm() <= reach && motionValid(start_, goal_))
            startEdges_.emplace_back(startVertex(), goalVertex());
    }

    const std::vector<Edge>& outEdges(Vertex u) const
    {
        buffer_.clear();
        if (u == startVertex())
        {
            buffer_ = startEdges_;
            return buffer_;
        }
        if (!isCell(u))
            return buffer_;
        const auto nx = static_cast<Vertex>(dims_.x());
        const auto ny = static_cast<Vertex>(dims_.y());
        const auto i = static_cast<int>(u % nx);
        const auto j = static_cast<int>((u / nx) % ny);
        const auto k = static_cast<int>(u / (nx * ny));
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                {
                    if (dx == 0 && dy == 0 && dz == 0)
                        continue;
                    const int ni = i + dx, nj = j + dy, nk = k + dz;
                    if (ni < 0 || nj < 0 || nk < 0 || ni >= dims_.x() || nj >= dims_.y() || nk >= dims_.z())
                        continue;
                    const Vertex v = encode(ni, nj, nk);
                    if (!nodeValid(v))
                        continue;
                    if (!blocked_.empty() && blocked_.count(Edge(u, v)) != 0)
                        continue;
                    buffer_.emplace_back(u, v);
                }
        if (goalNeighbours_.count(u) != 0)
            buffer_.emplace_back(u, goalVertex());
        return buffer_;
    }

    /** Checks a grid edge of a candidate path; remembers the answer, removes the edge when invalid. */
    bool edgeValid(Vertex a, Vertex b)
    {
        if (!isCell(a) || !isCell(b))
            return true; // edges to start and goal were checked when they were made
        const Edge e(std::min(a, b), std::max(a, b));
        if (validEdges_.count(e) != 0)
            return true;
        if (motionValid(position(a), position(b)))
        {
            validEdges_.insert(e);
            return true;
        }
        blocked_.insert(Edge(a, b));
        blocked_.insert(Edge(b, a));
        return false;
    }

    std::size_t checkedNodes() const { return valid_.size(); }

    /** max over the goal's grid neighbours u of octile(u - goal) - |u - goal| (m), after connectEnds(). */
    double goalSlack() const
    {
        double slack = 0.0;
        for (Vertex u : goalNeighbours_)
        {
            const Eigen::Vector3d d = position(u) - goal_;
            slack = std::max(slack, octileNorm(d) - d.norm());
        }
        return slack;
    }

private:
    Vertex encode(int i, int j, int k) const
    {
        return static_cast<Vertex>(i) +
               static_cast<Vertex>(dims_.x()) * (static_cast<Vertex>(j) + static_cast<Vertex>(dims_.y()) * k);
    }

    template <typename F> void forCellsAround(const Eigen::Vector3d& p, F&& f) const
    {
        const Eigen::Vector3d rel = (p - origin_) / cell_;
        Eigen::Vector3i c;
        for (int a = 0; a < 3; ++a)
            c[a] = std::min(std::max(static_cast<int>(std::lround(rel[a])), 0), dims_[a] - 1);
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                {
                    const int i = c.x() + dx, j = c.y() + dy, k = c.z() + dz;
                    if (i >= 0 && j >= 0 && k >= 0 && i < dims_.x() && j < dims_.y() && k < dims_.z())
                        f(encode(i, j, k));
                }
    }

    bool nodeValid(Vertex v) const
    {
        const auto it = valid_.find(v);
        if (it != valid_.end())
            return it->second;
        setPosition(scratch_.get(), position(v));
        // A motion validator checks a motion's end state, so a zero-length motion accepts exactly the
        // states it considers valid, with whatever margin it applies (one query for plain validators).
        const bool ok = si_->checkMotion(scratch_.get(), scratch_.get());
        valid_.emplace(v, ok);
        return ok;
    }

    bool motionValid(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const
    {
        setPosition(scratch_.get(), a);
        setPosition(other_.get(), b);
        return si_->checkMotion(scratch_.get(), other_.get());
    }

    ob::SpaceInformationPtr si_;
    Eigen::Vector3d origin_;
    double cell_;
    Eigen::Vector3i dims_;
    Eigen::Vector3d start_;
    Eigen::Vector3d goal_;
    Vertex cellCount_;
    ob::ScopedState<> scratch_;
    ob::ScopedState<> other_;
    std::vector<Edge> startEdges_;
    std::unordered_set<Vertex> goalNeighbours_;
    std::unordered_set<Edge, EdgeHash> blocked_;
    std::unordered_set<Edge, EdgeHash> validEdges_;
    mutable std::unordered_map<Vertex, bool> valid_;
    mutable std::vector<Edge> buffer_;
};

std::pair<VoxelGraph::out_edge_iterator, VoxelGraph::out_edge_iterator> out_edges(Vertex u,
                                                                                  const VoxelGraph& g)
{
    const std::vector<Edge>& edges = g.outEdges(u);
    return {edges.begin(), edges.end()};
}
std::size_t out_degree(Vertex u, const VoxelGraph& g)
{
    return g.outEdges(u).size();
}
Vertex source(const Edge& e, const VoxelGraph& /*g*/)
{
    return e.first;
}
Vertex target(const Edge& e, const VoxelGraph& /*g*/)
{
    return e.second;
}

/** Per-search values of the vertices reached so far, in one hash map; `id` numbers vertices densely in
 *  order of first touch, for the heap's index map. */
struct SearchNode
{
    double g{kInf};
    double f{kInf};
    Vertex pred{0};
    boost::default_color_type color{boost::white_color};
    std::size_t id{0};
};

struct SearchTable
{
    std::unordered_map<Vertex, SearchNode> nodes;

    SearchNode& at(Vertex v)
    {
        auto [it, inserted] = nodes.try_emplace(v);
        if (inserted)
            it->second.id = nodes.size() - 1;
        return it->second;
    }
    const SearchNode* find(Vertex v) const
    {
        const auto it = nodes.find(v);
        return it == nodes.end() ? nullptr : &it->second;
    }
};

/** A read/write property map onto one field of SearchNode; vertices never reached read as `fallback`. */
template <typename T, T SearchNode::*Field> struct FieldMap
{
    using key_type = Vertex;
    using value_type = T;
    using reference = T;
    using category = boost::read_write_property_map_tag;
    SearchTable* table;
    T fallback;
};

template <typename T, T SearchNode::*Field> T get(const FieldMap<T, Field>& m, Vertex v)
{
    const SearchNode* n = m.table->find(v);
    return n != nullptr ? n->*Field : m.fallback;
}

template <typename T, T SearchNode::*Field>
void put(const FieldMap<T, Field>& m, Vertex v, typename FieldMap<T, Field>::value_type value)
{
    m.table->at(v).*Field = value;
}

struct IndexMap
{
    using key_type = Vertex;
    using value_type = std::size_t;
    using reference = std::size_t;
    using category = boost::readable_property_map_tag;
    SearchTable* table;
};
std::size_t get(const IndexMap& m, Vertex v)
{
    return m.table->at(v).id;
}

struct WeightMap
{
    using key_type = Edge;
    using value_type = double;
    using reference = double;
    using category = boost::readable_property_map_tag;
    const VoxelGraph* graph;
};
double get(const WeightMap& m, const Edge& e)
{
    return (m.graph->position(e.first) - m.graph->position(e.second)).norm();
}

/**
 * h(v) = max(|v - goal|, N(v - goal) - slack), N the octile norm when `octile`, else the Euclidean
 * distance alone. Both are consistent: grid edges cost exactly N of their offset, so N(. - goal) changes
 * by at most an edge's cost along it; the goal is off the grid and joined by straight edges (cost
 * |u - goal| <= N(u - goal)), and slack = max over those goal neighbours u of N(u - goal) - |u - goal|
 * keeps h(u) <= cost(u, goal). Scaled by 1 + 1e-9 so that among vertices of equal f the one nearer the
 * goal is expanded first (a tie-break: the path stays within 1e-9 * h(start) of the shortest).
 */
class GridHeuristic : public boost::astar_heuristic<VoxelGraph, double>
{
public:
    GridHeuristic(const VoxelGraph& graph, const Eigen::Vector3d& goal, bool octile, double slack)
        : graph_(&graph), goal_(goal), octile_(octile), slack_(slack)
    {
    }
    double operator()(Vertex v) const
    {
        const Eigen::Vector3d d = graph_->position(v) - goal_;
        double h = d.norm();
        if (octile_)
            h = std::max(h, octileNorm(d) - slack_);
        return (1.0 + 1e-9) * h;
    }

private:
    const VoxelGraph* graph_;
    Eigen::Vector3d goal_;
    bool octile_;
    double slack_;
};

struct GoalReached
{
};
struct Terminated
{
};

class SearchVisitor : public boost::default_astar_visitor
{
public:
    SearchVisitor(Vertex goal, const ob::PlannerTerminationCondition& ptc, std::size_t& expanded)
        : goal_(goal), ptc_(&ptc), expanded_(&expanded)
    {
    }
    void examine_vertex(Vertex u, const VoxelGraph& /*g*/) const
    {
        ++*expanded_;
        if (u == goal_)
            throw GoalReached();
        if ((*expanded_ & 63u) == 1 && (*ptc_)())
            throw Terminated();
    }

private:
    Vertex goal_;
    const ob::PlannerTerminationCondition* ptc_;
    std::size_t* expanded_;
};

enum class SearchResult
{
    Found,
    Exhausted,
    Terminated
};

SearchResult search(const VoxelGraph& graph, const Eigen::Vector3d& goal, bool octile,
                    const ob::PlannerTerminationCondition& ptc, std::size_t& expanded, SearchTable& table)
{
    table.nodes.clear();
    table.nodes.reserve(1 << 16);
    const Vertex s = graph.startVertex();
    GridHeuristic h(graph, goal, octile, graph.goalSlack());
    FieldMap<double, &SearchNode::g> distance{&table, kInf};
    FieldMap<double, &SearchNode::f> cost{&table, kInf};
    FieldMap<Vertex, &SearchNode::pred> predecessor{&table, VoxelGraph::null_vertex()};
    FieldMap<boost::default_color_type, &SearchNode::color> color{&table, boost::white_color};
    put(distance, s, 0.0);
    put(cost, s, h(s));
    put(predecessor, s, s);
    try
    {
        boost::astar_search_no_init(graph, s, h, SearchVisitor(graph.goalVertex(), ptc, expanded),
                                    predecessor, cost, distance, WeightMap{&graph}, color, IndexMap{&table},
                                    std::less<double>(), std::plus<double>(), kInf, 0.0);
    }
    catch (const GoalReached&)
    {
        return SearchResult::Found;
    }
    catch (const Terminated&)
    {
        return SearchResult::Terminated;
    }
    return SearchResult::Exhausted;
}

} // namespace

GridAStar::GridAStar(const ob::SpaceInformationPtr& si) : ob::Planner(si, "GridAStar")
{
    specs_.approximateSolutions = false;
    specs_.optimizingPaths = false;
    specs_.directed = true;
    declareParam<double>("resolution", this, &GridAStar::setResolution, &GridAStar::getResolution,
                         "0.:0.01:10.");
    declareParam<std::string>("heuristic", this, &GridAStar::setHeuristic, &GridAStar::getHeuristic,
                              "euclidean,octile");
    guardParameters(params());
}

void GridAStar::setHeuristic(const std::string& name)
{
    if (name != "euclidean" && name != "octile")
        throw std::invalid_argument("GridAStar: heuristic must be 'euclidean' or 'octile', got '" + name +
                                    "'");
    octile_ = name == "octile";
}

GridAStar::~GridAStar() = default;

void GridAStar::setResolution(double resolution)
{
    requireDeclaredRange(*this, "resolution", resolution);
    if (!(resolution >= 0.0) || !std::isfinite(resolution))
        throw std::invalid_argument("GridAStar: resolution must be finite and >= 0 (0 = the map's), got " +
                                    std::to_string(resolution));
    resolution_ = resolution;
    setup_ = false;
}

void GridAStar::setup()
{
    ob::Planner::setup();
    const auto* space = dynamic_cast<const ob::RealVectorStateSpace*>(si_->getStateSpace().get());
    if (space == nullptr || space->getDimension() != 3)
        throw std::invalid_argument(getName() + ": needs a RealVectorStateSpace of dimension 3, got " +
                                    si_->getStateSpace()->getName());
    const ob::RealVectorBounds& bounds = space->getBounds();
    cell_ = resolution_;
    if (cell_ <= 0.0)
    {
        if (const auto* checker = OctoMapValidityChecker::of(*si_))
            cell_ = checker->tree().getResolution();
        else
            cell_ = 0.01 * si_->getMaximumExtent();
    }
    for (int a = 0; a < 3; ++a)
    {
        // The first voxel centre (k + 1/2) * cell at or above the lower bound.
        origin_[a] = (std::ceil(bounds.low[a] / cell_ - 0.5) + 0.5) * cell_;
        const double span = bounds.high[a] - origin_[a];
        dims_[a] = span < 0.0 ? 0 : static_cast<int>(std::floor(span / cell_ + 1e-9)) + 1;
        if (dims_[a] <= 0)
            throw std::invalid_argument(getName() + ": resolution " + std::to_string(cell_) +
                                        " m leaves no grid node inside the bounds on axis " +
                                        std::to_string(a));
    }
}

void GridAStar::clear()
{
    ob::Planner::clear();
    lastPath_.clear();
    expanded_ = checkedNodes_ = repairs_ = 0;
}

ob::PlannerStatus GridAStar::solve(const ob::PlannerTerminationCondition& ptc)
{
    checkValidity();
    expanded_ = checkedNodes_ = repairs_ = 0;
    if (pdef_->getStartStateCount() == 0 || !si_->isValid(pdef_->getStartState(0)))
    {
        OMPL_ERROR("%s: no valid start state", getName().c_str());
        return ob::PlannerStatus::INVALID_START;
    }
    auto* goalRegion = dynamic_cast<ob::GoalSampleableRegion*>(pdef_->getGoal().get());
    if (goalRegion == nullptr)
    {
        OMPL_ERROR("%s: the goal must be sampleable (e.g. a GoalState)", getName().c_str());
        return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
    }
    ob::ScopedState<> goalState(si_);
    bool haveGoal = false;
    for (int attempt = 0; attempt < 100 && !haveGoal && goalRegion->canSample(); ++attempt)
    {
        goalRegion->sampleGoal(goalState.get());
        haveGoal = si_->isValid(goalState.get());
    }
    if (!haveGoal)
    {
        OMPL_ERROR("%s: no valid goal state", getName().c_str());
        return ob::PlannerStatus::INVALID_GOAL;
    }

    if (ptc)
        return ob::PlannerStatus::TIMEOUT;
    const Eigen::Vector3d start = getPosition(pdef_->getStartState(0));
    const Eigen::Vector3d goal = getPosition(goalState.get());
    VoxelGraph graph(si_, origin_, cell_, dims_, start, goal);
    graph.connectEnds();

    SearchTable table;
    std::vector<Vertex> vertices;
    while (true)
    {
        const SearchResult result = search(graph, goal, octile_, ptc, expanded_, table);
        checkedNodes_ = graph.checkedNodes();
        if (result == SearchResult::Terminated)
            return ob::PlannerStatus::TIMEOUT;
        if (result == SearchResult::Exhausted)
        {
            OMPL_WARN("%s: the grid (%.3f m) has no collision-free path to the goal", getName().c_str(),
                      cell_);
            return ob::PlannerStatus::ABORT;
        }
        vertices.clear();
        for (Vertex v = graph.goalVertex(); v != graph.startVertex(); v = table.find(v)->pred)
            vertices.push_back(v);
        vertices.push_back(graph.startVertex());
        std::reverse(vertices.begin(), vertices.end());
        bool valid = true;
        for (std::size_t i = 1; i < vertices.size(); ++i)
            valid = graph.edgeValid(vertices[i - 1], vertices[i]) && valid;
        if (valid)
            break;
        ++repairs_;
        if (ptc)
            return ob::PlannerStatus::TIMEOUT;
    }

    lastPath_.clear();
    auto path = std::make_shared<ompl::geometric::PathGeometric>(si_);
    ob::ScopedState<> state(si_);
    for (Vertex v : vertices)
    {
        lastPath_.push_back(graph.position(v));
        setPosition(state.get(), lastPath_.back());
        path->append(state.get());
    }
    if (pdef_->hasOptimizationObjective() && pdef_->getIntermediateSolutionCallback())
    {
        std::vector<const ob::State*> states(path->getStates().begin(), path->getStates().end());
        pdef_->getIntermediateSolutionCallback()(this, states, path->cost(pdef_->getOptimizationObjective()));
    }
    pdef_->addSolutionPath(path, false, 0.0, getName());
    return ob::PlannerStatus::EXACT_SOLUTION;
}

void GridAStar::getPlannerData(ob::PlannerData& data) const
{
    ob::Planner::getPlannerData(data);
    ob::ScopedState<> a(si_), b(si_);
    for (std::size_t i = 0; i < lastPath_.size(); ++i)
    {
        setPosition(b.get(), lastPath_[i]);
        if (i == 0)
            data.addStartVertex(ob::PlannerDataVertex(b.get()));
        else if (i + 1 == lastPath_.size())
            data.addGoalVertex(ob::PlannerDataVertex(b.get()));
        if (i > 0)
            data.addEdge(ob::PlannerDataVertex(a.get()), ob::PlannerDataVertex(b.get()));
        setPosition(a.get(), lastPath_[i]);
    }
    data.properties["expanded vertices INTEGER"] = std::to_string(expanded_);
    data.properties["checked nodes INTEGER"] = std::to_string(checkedNodes_);
    data.properties["lazy repairs INTEGER"] = std::to_string(repairs_);
}

} // namespace ompl_mav
