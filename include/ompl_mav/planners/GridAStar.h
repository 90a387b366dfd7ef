#pragma once

#include <ompl/base/Planner.h>

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

namespace ompl_mav
{

/**
 * A* on a 26-connected voxel grid over the space's bounds, as an ompl::base::Planner so it runs in the
 * same ompl::tools::Benchmark as the sampling planners (the paper's A* column).
 *
 * Grid nodes are voxel centres (k + 1/2) * resolution (m) inside the bounds, aligned with the OctoMap's
 * voxels when the resolution is the map's; the start and goal states are extra vertices joined to the
 * 27 nodes around them. Edge cost is the Euclidean length; the heuristic is the Euclidean distance to the
 * goal (admissible), scaled by 1 + 1e-9 to break ties towards the goal, so the path is a shortest path
 * of the grid graph to within 1e-9 of its length. Parameter `heuristic` = `octile` takes instead the
 * larger of that and the grid's own free-space distance (the octile norm, less a slack for the off-grid
 * goal's straight final edge): also consistent, so the path is as short, and on paper-boxes worlds 0-5
 * 2-76x fewer vertices are expanded (the Euclidean distance underestimates every 26-connected path off
 * the lattice directions, so the Euclidean search expands a wide band around the shortest path).
 * The search runs
 * Boost.Graph's astar_search_no_init on an implicit graph: nodes are generated when first reached and
 * every per-node value lives in hash maps, so memory grows with the explored region only.
 *
 * Validity is the space's own: a node is usable when a zero-length si->checkMotion accepts it (a motion
 * validator checks a motion's end state, with its own margin, e.g. the conservative validator's
 * inflation); edges are checked lazily with si->checkMotion once they lie on a candidate path, and a
 * failing edge is removed and the search repeated, so the returned path is valid by exactly the checker
 * and motion validator the sampling planners use. Works on RealVectorStateSpace(3) only.
 *
 * Parameter `resolution` (m): grid spacing; 0 (default) means the OctoMap's resolution when the validity
 * checker is an OctoMapValidityChecker, otherwise 1 % of the space's largest extent.
 */
class GridAStar : public ompl::base::Planner
{
public:
    explicit GridAStar(const ompl::base::SpaceInformationPtr& si);
    ~GridAStar() override;

    ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
    void clear() override;
    void setup() override;
    void getPlannerData(ompl::base::PlannerData& data) const override;

    void setResolution(double resolution);
    double getResolution() const { return resolution_; }
    /** `euclidean` (default, the Euclidean distance to the goal) or `octile` (see above); throws
     *  std::invalid_argument for another name (params().setParam returns false). */
    void setHeuristic(const std::string& name);
    std::string getHeuristic() const { return octile_ ? "octile" : "euclidean"; }
    /** The grid spacing (m) the planner uses after setup(). */
    double effectiveResolution() const { return cell_; }

    /** Statistics of the last solve(): vertices expanded (over all searches), nodes whose validity was
     *  checked, and the number of searches repeated after an edge of the candidate path failed. */
    std::size_t expandedVertices() const { return expanded_; }
    std::size_t checkedNodes() const { return checkedNodes_; }
    std::size_t repairs() const { return repairs_; }

private:
    double resolution_{0.0};
    bool octile_{false};
    double cell_{0.0};
    Eigen::Vector3d origin_{Eigen::Vector3d::Zero()};
    Eigen::Vector3i dims_{Eigen::Vector3i::Zero()};
    std::vector<Eigen::Vector3d> lastPath_;
    std::size_t expanded_{0};
    std::size_t checkedNodes_{0};
    std::size_t repairs_{0};
};

} // namespace ompl_mav
