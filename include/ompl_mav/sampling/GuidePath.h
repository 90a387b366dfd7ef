#pragma once

#include <ompl/base/SpaceInformation.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

namespace octomap
{
class OcTree;
}

namespace ompl_mav
{

/**
 * A coarse guide path for a sampling planner: weighted A* (f = g + 2 h, Euclidean h, 26-connected) on a
 * voxel grid over the position bounds of an R^3 / SE(3) space, each node's validity judged by the space's
 * own validity checker (si->isValid of a copy of `templateState` moved to the cell centre), lazily and
 * once per cell. Edges are checked lazily, as GridAStar does: once a path is found, its edges between cell
 * centres go through si->checkMotion, the first blocked one is removed from the graph and the search is
 * repeated (the cells' validity kept), so the guide does not lead through a wall between two free cells
 * (a diagonal between wall voxels, a ceiling). The result is start, the centres of the cells on the grid path
 * with collinear runs merged, and goal (all in m, world frame).
 *
 * The grid is offset from the lower bound by `offset` (each component in [0, resolution)), so planners
 * with different offsets see different grids (a door narrower than a cell can be found by one and missed
 * by another). The start (goal) is joined to the nearest valid cell centre among the 27 around it; when
 * none is valid the search fails. The search stops, failing, after `maxChecks` validity checks or when
 * `stop` (may be empty) returns true; it is meant to take milliseconds (docs/adaptive-rrtstar.md).
 *
 * Its grid (a few bytes per cell) is laid out afresh on every call, in arrays each thread keeps between
 * calls; call it once per problem, not per iteration.
 */
class GuidePath
{
public:
    struct Stats
    {
        std::size_t checked{0};    ///< validity checks of cell centres
        std::size_t expanded{0};   ///< cells expanded
        std::size_t cells{0};      ///< cells in the grid
        std::size_t edgeChecks{0}; ///< si->checkMotion calls on edges of found paths
        std::size_t repairs{0};    ///< searches repeated after a blocked edge
    };

    /** Cells judged from an OcTree up front instead of one check each: a cell is blocked when its centre
     *  lies within `radius` (m) of an occupied leaf's box (unknown space free), by one pass over the occupied
     *  leaves in the bounds (each marks the cells within radius of its box). The same answer as
     *  OctoMapValidityChecker::sphereFree(centre, radius) for known space, at a few ms for a whole storey,
     *  where one FCL check per cell costs ~10 us. Not counted in Stats::checked. */
    struct Occupancy
    {
        const octomap::OcTree* tree{nullptr};
        double radius{0.0};
        /** Spheres (centre, radius; m) whose cell centres are blocked too: places the caller found
         *  impassable (GlobalRoute::avoid). */
        std::vector<std::pair<Eigen::Vector3d, double>> avoid{};
        /** A move's vertical part counts this many times (>= 1) in its cost: a route that keeps its height
         *  unless it must change it (GlobalRouteSettings::climbWeight). */
        double climbWeight{1.0};
        /** A move into a cell whose centre no leaf of the tree covers (unknown space) costs this many times
         *  its length (>= 1): a route through what the map has seen where it can. */
        double unknownWeight{1.0};
        /** The climb weight of moves into unknown cells (the larger of it and climbWeight counts there): a
         *  route that changes height where the map has seen the space free (a stair shaft) rather than
         *  where it has seen nothing, as a level camera leaves the ceiling straight above the vehicle. */
        double unknownClimbWeight{1.0};
        /** Whether a move straight up or down may enter a cell whose centre is unknown. false: only moves
         *  with a horizontal part climb or descend into unknown space, which a level camera sees ahead of
         *  the vehicle as it goes; straight above or below it, it never looks (GlobalRouteSettings). */
        bool verticalIntoUnknown{true};
        /** With blindRange > 0: the unknown cells within blindRange (m) of blindApex whose elevation from it
         *  exceeds the slope blindSlope (|dz| > blindSlope * |dxy|) are blocked. A level camera at the apex
         *  never looks there, so a route through them (straight above the vehicle) is one no plan can fly
         *  or reveal; elsewhere unknown space comes into view as the vehicle approaches it. */
        Eigen::Vector3d blindApex{Eigen::Vector3d::Zero()};
        double blindSlope{0.0};
        double blindRange{0.0};
        /** The cells within 1 m of this point stay out of the cone (the search's goal: a goal above the
         *  vehicle is reached from its side). */
        Eigen::Vector3d blindExempt{Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())};
        /** A polyline (m) the search prefers (may be nullptr): moves into the cells whose centres lie within
         *  preferredWidth (m) of it cost preferredWeight (in (0, 1]) times as much, so that a way away from
         *  it wins only where it is shorter by that factor (GlobalRoute's hysteresis). */
        const std::vector<Eigen::Vector3d>* preferred{nullptr};
        double preferredWidth{1.0};
        double preferredWeight{1.0};
    };
    /** The Occupancy for relaxedSphereTest's checker and radius (tree nullptr when that test is empty, the
     *  checker counts unknown space as occupied, or it is a FastSphereValidityChecker, whose distance field
     *  answers each cell faster than the pass). */
    static Occupancy relaxedOccupancy(const ompl::base::SpaceInformation& si, double resolution);

    /** Whether a position (m) is free for the guide's purpose. */
    using PointTest = std::function<bool(const Eigen::Vector3d&)>;

    /** Returns false (out cleared) when no path was found within the budget. With `pointFree` set, cells
     *  (inside the bounds) and the lazily checked edges (at points every resolution/6) are judged by it
     *  instead of si->isValid / si->checkMotion: see relaxedSphereTest. */
    static bool search(const ompl::base::SpaceInformation& si, const ompl::base::State* templateState,
                       const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double resolution,
                       const Eigen::Vector3d& offset, std::size_t maxChecks,
                       std::vector<Eigen::Vector3d>& out, Stats* stats = nullptr,
                       const std::function<bool()>& stop = {}, const PointTest& pointFree = {},
                       const Occupancy* occupancy = nullptr);

    /** For a sphere vehicle on an OctoMapValidityChecker (FCL or distance field): the sphere of radius
     *  max(0, robot radius - resolution/2) is free (sphereFree). A door whose free window for the centre is
     *  narrower than a cell is then still found on any grid offset (the window grows by a cell), while an
     *  axis move still cannot cross a wall (both ends keep resolution/2 from it). Empty for any other
     *  checker (then search uses si). */
    static PointTest relaxedSphereTest(const ompl::base::SpaceInformation& si, double resolution);

    /** Splits the polyline into pieces of at most `maxLength` (m), equal within each original segment. */
    static std::vector<Eigen::Vector3d> subdivide(const std::vector<Eigen::Vector3d>& polyline,
                                                  double maxLength);

    /** Length (m) of a polyline. */
    static double length(const std::vector<Eigen::Vector3d>& polyline);
};

} // namespace ompl_mav
