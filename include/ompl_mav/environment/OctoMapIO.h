#pragma once

#include <memory>
#include <string>

namespace octomap
{
class OcTree;
}

namespace ompl_mav
{

/** Smallest and largest voxel size (m) a loaded map may have. */
constexpr double kMinMapResolution = 1e-4;
constexpr double kMaxMapResolution = 100.0;

/**
 * Loads an occupancy OcTree from a `.bt` (binary, occupancy only) or `.ot` (full serialisation) file.
 * Throws std::runtime_error naming the path and the problem: missing file, wrong format (not an
 * OctoMap, or an `.ot` of another tree type), truncated data, a resolution outside [kMinMapResolution,
 * kMaxMapResolution], or a tree with no occupied node.
 */
std::shared_ptr<octomap::OcTree> loadOctoMap(const std::string& path);

/** The same from a map file's bytes (`bytes`, held in memory); `name` names it in the errors and its
 *  extension picks the format. The tree's resolution must lie in [kMinMapResolution, kMaxMapResolution]. */
std::shared_ptr<octomap::OcTree> loadOctoMapFromBytes(const std::string& bytes, const std::string& name);

/** Writes `tree` as `.bt` or `.ot`, chosen by the extension; throws std::runtime_error naming the path
 *  on an unknown extension or a write failure. */
void saveOctoMap(const octomap::OcTree& tree, const std::string& path);

} // namespace ompl_mav
