#pragma once

#include <ompl_mav/environment/World.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace ompl_mav
{

/**
 * The benchmark worlds (docs/benchmarks.md), generated deterministically from a seed: the same seed gives
 * the same shapes and the same OcTree, node for node, on every run and machine (the generator uses its
 * own portable mapping of std::mt19937_64 output, not the library's distributions).
 */

/** Voxel sizes (m) the generators take: every generator throws std::invalid_argument outside
 *  [kMinResolution, kMaxResolution] (coarser voxels than this blot out the worlds' gaps, finer ones make
 *  trees of many millions of nodes). */
constexpr double kMinResolution = 0.01;
constexpr double kMaxResolution = 2.0;

/** Every generator throws std::invalid_argument for a robotRadius (m) outside its range ([0, 2] outdoors;
 *  indoors, the doors' limit) and, should its obstacles not fit in a bounded number of draws,
 *  std::runtime_error, never loops without end. */

/** `paper-boxes` (the paper's Table I): cube [0, 20]^3 m, 50 axis-aligned boxes with half-edges uniform
 *  in [0.2, 2.0] m per axis, none within `robotRadius` (m) of start (1, 1, 1) or goal (19, 19, 19). */
World makePaperBoxes(std::uint64_t seed, double resolution = 0.1, double robotRadius = 0.3);

/** The `forest`'s default pillar density (pillars per m^2 of ground): 150 in 40 x 20 m. */
constexpr double kForestDensity = 150.0 / 800.0;

/** `forest` (Fast-Planner's random_forest): 40 x 20 x 5 m, round(density * 800) full-height pillars
 *  0.5-0.7 m wide (diameter; 150 at the default density), none within 2 m (plus `robotRadius`) of start
 *  (-19, 0, 1) or goal (19, 0, 1). The first pillars of a denser forest are those of the default one with
 *  the same seed. Throws std::invalid_argument unless 0 < density <= 1; a path from start to goal is not
 *  guaranteed at any density (at the default, every seed the benchmarks fly has one). */
World makeForest(std::uint64_t seed, double resolution = 0.1, double robotRadius = 0.3,
                 double density = kForestDensity);

/**
 * `office`: one storey of an office building, 40 x 20 x 3 m (the state-space bounds are the building's box;
 * walls, floor and ceiling lie inside it). Floor slab z in [0, 0.2] m and ceiling slab [2.9, 3.0] m are
 * occupied, as a scan sees them, leaving a free interior 2.7 m high. A main corridor 1.5-2.5 m wide runs
 * along x near y = 10 and a cross corridor 1.5-2.5 m wide along y near x = 20; rooms 3-6 m wide fill the
 * four blocks between them behind 0.1-0.2 m walls. Every room has one or two doors 0.8-1.0 m wide and
 * 2.0-2.1 m high onto the main corridor (rooms next to the cross corridor sometimes one onto it too);
 * a quarter of the doors are closed (the wall continues). Furniture (tables, shelves, cabinets, some
 * cabinets up to the ceiling) stands in the rooms, tall pieces only along the walls, none in front of a
 * door. Start and goal (z 1.0-1.5 m) lie in the west-most room of one side and the east-most room of the
 * other, each with at least one open door, and at least robotRadius + 0.2 m from every shape.
 *
 * The layout is drawn on a 0.1 m grid (walls, doors, corridors; furniture is not), so at the default
 * 0.1 m resolution the voxels cover walls and door openings exactly. World::layout records the rooms,
 * doors and corridors. Throws std::invalid_argument unless 0 < robotRadius <= 0.35 m (a wider vehicle
 * would not pass a 0.8 m door with 0.05 m to spare each side).
 */
World makeOffice(std::uint64_t seed, double resolution = 0.1, double robotRadius = 0.3);

/**
 * `storeys`: two or three (by the seed) office storeys of 3 m stacked, 40 x 20 x 6 or 9 m. The corridors
 * repeat on every storey, the rooms, doors and furniture are drawn per storey. A slab between storeys,
 * z in [3k - 0.1, 3k + 0.2] m, is the lower storey's ceiling and the upper one's floor. An atrium
 * (stair shaft) 2.4-3.0 m wide and as deep as a block of rooms (7-9 m) goes through every slab; its
 * whole width is open onto the main corridor on every storey. The start is in a room of the ground
 * storey, the goal in a room of the top storey at the other end of the building. Same rules and
 * exceptions as makeOffice; World::layout::shafts holds the atrium.
 */
World makeStoreys(std::uint64_t seed, double resolution = 0.1, double robotRadius = 0.3);

/** What applyScanNoise did: occupied surface voxels found and removed, speckle voxels added. */
struct ScanNoiseStats
{
    std::size_t surfaceVoxels{0};
    std::size_t removed{0};
    std::size_t speckles{0};
};

/**
 * Degrades world.tree as a real scan would; the true shapes (boxes, cylinders) stay unchanged.
 * - Holes: every occupied surface voxel (a finest-resolution voxel of an occupied leaf with a 6-neighbour
 *   inside the world's bounds that is not occupied) becomes free (as a ray that missed the surface
 *   leaves it) with probability `fraction`.
 * - Speckle: round(fraction * surfaceVoxels / 100) isolated occupied voxels (no occupied voxel among their
 *   26 neighbours) at uniform places in the bounds, none within robotRadius + 0.1 m of the start or goal.
 *   Places are drawn at most 20 times per speckle (plus 100), so fewer may be added.
 * A hole does not open a passage for a sphere unless a disc of the sphere's radius fits through it: a
 * 0.3 m sphere needs a hole at least 0.6 m across in both directions (6 x 6 voxels at 0.1 m), so holes of
 * one or a few voxels in a wall or closed door leave it closed (tests/IndoorWorlds.cpp shows both).
 * Seeded and deterministic like the generators. Throws std::invalid_argument unless 0 <= fraction < 1
 * and world.tree is set.
 */
ScanNoiseStats applyScanNoise(World& world, double fraction, std::uint64_t seed, double robotRadius = 0.3);

/** Dispatch by name ("paper-boxes", "forest", "office" or "storeys"); throws std::invalid_argument naming
 *  an unknown world. */
World makeWorld(const std::string& name, std::uint64_t seed, double resolution = 0.1,
                double robotRadius = 0.3);

/** Marks every voxel overlapping the world's shapes as occupied in a fresh OcTree of `resolution` (m). */
std::shared_ptr<octomap::OcTree> voxelise(const World& world, double resolution);

} // namespace ompl_mav
