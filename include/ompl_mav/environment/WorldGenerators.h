#pragma once

#include <ompl_mav/environment/World.h>

#include <cstdint>
#include <string>

namespace ompl_mav
{

/**
 * The benchmark worlds of BENCHMARKS.md, generated deterministically from a seed: the same seed gives
 * the same shapes and the same OcTree, node for node, on every run and machine (the generator uses its
 * own portable mapping of std::mt19937_64 output, not the library's distributions).
 */

/** `paper-boxes` (the paper's Table I): cube [0, 20]^3 m, 50 axis-aligned boxes with half-edges uniform
 *  in [0.2, 2.0] m per axis, none within `robotRadius` (m) of start (1, 1, 1) or goal (19, 19, 19). */
World makePaperBoxes(std::uint64_t seed, double resolution = 0.1, double robotRadius = 0.3);

/** `forest` (Fast-Planner's random_forest): 40 x 20 x 5 m, 150 full-height pillars 0.5-0.7 m wide
 *  (diameter), none within 2 m (plus `robotRadius`) of start (-19, 0, 1) or goal (19, 0, 1). */
World makeForest(std::uint64_t seed, double resolution = 0.1, double robotRadius = 0.3);

/** Dispatch by name ("paper-boxes" or "forest"); throws std::invalid_argument naming an unknown world. */
World makeWorld(const std::string& name, std::uint64_t seed, double resolution = 0.1, double robotRadius = 0.3);

/** Marks every voxel overlapping the world's shapes as occupied in a fresh OcTree of `resolution` (m). */
std::shared_ptr<octomap::OcTree> voxelise(const World& world, double resolution);

}  // namespace ompl_mav
