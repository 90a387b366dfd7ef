// The octomap target: the bytes are a map file, read as a .bt when they start with the binary header and
// as a .ot otherwise (loadOctoMapFromBytes). A std::runtime_error naming the file is the expected answer to
// a bad map; a loaded tree must have finite bounds and answer a lookup.
#include "../common/Targets.h"

#include <ompl_mav/environment/OctoMapIO.h>

#include <octomap/OcTree.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace ompl_mav::fuzz
{

int octoMap(const std::uint8_t* data, std::size_t size)
{
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    const bool binary = bytes.rfind("# Octomap OcTree binary file", 0) == 0;
    std::shared_ptr<octomap::OcTree> tree;
    try
    {
        tree = loadOctoMapFromBytes(bytes, binary ? "fuzz.bt" : "fuzz.ot");
    }
    catch (const std::runtime_error&)
    {
        return 0;
    }
    double x0, y0, z0, x1, y1, z1;
    tree->getMetricMin(x0, y0, z0);
    tree->getMetricMax(x1, y1, z1);
    if (!(std::isfinite(x0) && std::isfinite(y0) && std::isfinite(z0) && std::isfinite(x1) &&
          std::isfinite(y1) && std::isfinite(z1)))
        std::abort();
    (void)tree->search(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1));
    return 0;
}

} // namespace ompl_mav::fuzz
