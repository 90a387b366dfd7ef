#pragma once

#include <Eigen/Core>

#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace octomap
{
class OcTree;
}
namespace ompl
{
namespace base
{
class SpaceInformation;
class State;
} // namespace base
} // namespace ompl

namespace ompl_mav
{

/** Settings of a GlobalRoute (m). */
struct GlobalRouteSettings
{
    /** Whether the Replanner follows a route (false: the paper's straight line to the goal). */
    bool enabled{true};
    /** Cell size of the route's grid (m). Cells whose centre lies within robotRadius - resolution/2 of an
     *  occupied voxel are blocked, so a door a sphere of robotRadius passes is found on any grid. */
    double resolution{0.3};
    /** A route's climbs and descents cost this many times their length (>= 1): the route keeps to the
     *  height flown, where the level camera has looked, and changes height where it must (a stair shaft),
     *  instead of slipping over a wall through the unseen band under the ceiling, which no plan passes. */
    double climbWeight{3.0};
    /** A route's moves through unknown space cost this many times their length (>= 1): the route keeps to
     *  space the camera has seen free where it can (a room's seen door rather than the unseen band over a
     *  partition), and still crosses unknown space when there is no other way. */
    double unknownWeight{2.0};
    /** The climb weight (>= 1) of moves into unknown space, where it exceeds climbWeight: a route changes
     *  height where the camera has seen the space free (a stair shaft or atrium it looked up into) rather
     *  than through space it has not seen, which a level camera leaves straight above the vehicle and
     *  which is mostly the ceiling. */
    double unknownClimbWeight{10.0};
    /** Whether the route may climb or descend straight up or down into unknown space. Off (default): it
     *  changes height in unknown space only while it also moves across, where the level camera looks as
     *  the vehicle goes; straight above or below the vehicle it never looks, and no plan flies there
     *  (ObservationHistory::columnKnown), so a route that did would be one the vehicle cannot follow. */
    bool verticalIntoUnknown{false};
    /** With a camera slope set (setCameraSlope), the unknown cells within this distance (m) of the route's
     *  start that lie above or below the camera's vertical field of view from there are blocked: the
     *  unseen patch of ceiling straight above the vehicle, which its level camera cannot reveal, so that a
     *  route climbs where the vehicle can see its way (GuidePath::Occupancy::blindRange). Where no route
     *  avoids them, they are free again (the search is repeated without them). 0: off. */
    double blindRange{4.0};
    /** For the same goal, a search prefers the last route: moves within keepWidth (m) of it cost
     *  1 / (1 + hysteresis) times as much, so that a way elsewhere is taken only where it is shorter by more
     *  than that fraction, or where the last one is blocked (then the nearest way round the block). The
     *  route does not flip between two ways round an obstacle of nearly the same length as the camera
     *  reveals them, which had the vehicle fly back and forth between them. 0: no preference. */
    double hysteresis{0.15};
    double keepWidth{1.0}; ///< m, > 0: how near the last route a move counts as keeping to it
};

/**
 * A coarse route from the vehicle to the goal on the current map, for the Replanner's horizon targets in
 * buildings, where the way to the goal often leads away from it first. A weighted A* on a voxel grid over
 * the map's bounds (GuidePath: 26-connected, f = g + 2 h), with the cells near occupied voxels of the
 * OcTree blocked and unknown space free (optimistic, as the Replanner treats it). Bounded work: a grid
 * over 8 million cells is coarsened (GuidePath), and a search over a storey takes milliseconds; the Replanner
 * runs one per Gen cycle, so the route follows the map as the camera reveals walls and closed doors.
 *
 * pointAlong() gives the horizon target's direction: the route point a given length (m) along it.
 * Positions are metres in the map frame.
 */
class GlobalRoute
{
public:
    /** `lower`/`upper`: the map's bounds (m); `robotRadius` (m). Throws std::invalid_argument naming a bad
     *  setting. */
    GlobalRoute(const GlobalRouteSettings& settings, const Eigen::Vector3d& lower,
                const Eigen::Vector3d& upper, double robotRadius);
    ~GlobalRoute();
    GlobalRoute(const GlobalRoute&) = delete;
    GlobalRoute& operator=(const GlobalRoute&) = delete;

    /** Searches a route from `from` to `goal` on `tree`, for robotRadius (first with the blind cone at
     *  `from` blocked, see blindRange, then without) and, when there is none, for half of it, preferring
     *  the last route to the same goal (hysteresis); false (and an empty route) when none exists in the
     *  known map. `blocked`: spheres (centre, radius; m) blocked in this search only, as avoid() blocks
     *  them in every later one. */
    bool update(const octomap::OcTree& tree, const Eigen::Vector3d& from, const Eigen::Vector3d& goal,
                const std::vector<std::pair<Eigen::Vector3d, double>>& blocked = {});

    /** Blocks the cells within `radius` (m) of `centre` in every later search: a place the vehicle found it
     *  cannot pass (a gap the route takes but no plan gets through). */
    void avoid(const Eigen::Vector3d& centre, double radius);
    /** The slope (tan of the vertical half field of view) of the level camera at the route's start, for
     *  blindRange (0, the default: no blind cone). Throws std::invalid_argument unless finite and >= 0. */
    void setCameraSlope(double slope);
    /** Forgets the places avoid() blocked (a new goal). */
    void clearAvoided() { avoided_.clear(); }
    const std::vector<std::pair<Eigen::Vector3d, double>>& avoided() const { return avoided_; }

    /** The last route found: from, the grid cells where it turns, goal (empty when the last search failed).
     */
    const std::vector<Eigen::Vector3d>& route() const { return route_; }
    /** Its length (m); +inf when there is none. */
    double length() const { return length_; }
    /** The point `distance` (m) along the route from its start (its end beyond its length). */
    Eigen::Vector3d pointAlong(double distance) const;

    const GlobalRouteSettings& settings() const { return settings_; }

private:
    GlobalRouteSettings settings_;
    double robotRadius_;
    double cameraSlope_{0.0};
    std::shared_ptr<ompl::base::SpaceInformation> si_;
    ompl::base::State* state_{nullptr};
    std::vector<Eigen::Vector3d> route_;
    double length_;
    std::vector<std::pair<Eigen::Vector3d, double>> avoided_;
    Eigen::Vector3d goal_{Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())};
};

} // namespace ompl_mav
