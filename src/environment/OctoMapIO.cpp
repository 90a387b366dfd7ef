#include <ompl_mav/environment/OctoMapIO.h>

#include <ompl_mav/util/Arguments.h>

#include <octomap/OcTree.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace ompl_mav
{
namespace
{
const std::string kBinaryHeader = "# Octomap OcTree binary file";
const std::string kFullHeader = "# Octomap OcTree file";

std::string extensionOf(const std::string& path)
{
    const auto dot = path.find_last_of('.');
    const auto slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
        return "";
    return path.substr(dot);
}

[[noreturn]] void fail(const std::string& path, const std::string& what)
{
    throw std::runtime_error("OctoMap file '" + path + "': " + what);
}

bool hasOccupiedLeaf(const octomap::OcTree& tree)
{
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
        if (tree.isNodeOccupied(*it))
            return true;
    return false;
}
} // namespace

std::shared_ptr<octomap::OcTree> loadOctoMap(const std::string& path)
{
    const std::string ext = extensionOf(path);
    if (ext != ".bt" && ext != ".ot")
        fail(path, "unknown extension '" + ext + "' (expected .bt or .ot)");
    std::ifstream file(path, std::ios::binary);
    if (!file)
        fail(path, "cannot open (missing or unreadable)");
    std::stringstream buffer;
    buffer << file.rdbuf();
    return loadOctoMapFromBytes(buffer.str(), path);
}

std::shared_ptr<octomap::OcTree> loadOctoMapFromBytes(const std::string& bytes, const std::string& path)
{
    const std::string ext = extensionOf(path);
    if (ext != ".bt" && ext != ".ot")
        fail(path, "unknown extension '" + ext + "' (expected .bt or .ot)");
    const std::string& header = ext == ".bt" ? kBinaryHeader : kFullHeader;
    if (bytes.compare(0, header.size(), header) != 0)
        fail(path, "wrong format: does not start with '" + header + "'");

    if (ext == ".ot")
    {
        // OctoMap reads a cut .ot file's nodes from a failed stream and recurses without end: check that
        // the header's node count fits the data (a value and a child byte per node) before reading.
        const auto sizeAt = bytes.find("\nsize ");
        const auto dataAt = bytes.find("\ndata\n");
        if (sizeAt == std::string::npos || dataAt == std::string::npos || dataAt < sizeAt)
            fail(path, "truncated or corrupt header");
        const unsigned long long nodes = std::strtoull(bytes.c_str() + sizeAt + 6, nullptr, 10);
        const std::size_t data = bytes.size() - (dataAt + 6);
        if (nodes > data / (sizeof(float) + 1))
            fail(path, "truncated data: " + std::to_string(nodes) + " nodes need more than " +
                           std::to_string(data) + " bytes");
    }
    std::istringstream in(bytes);
    std::shared_ptr<octomap::OcTree> tree;
    if (ext == ".bt")
    {
        tree = std::make_shared<octomap::OcTree>(0.1);
        if (!tree->readBinary(in) || in.fail())
            fail(path, "truncated or corrupt binary data");
    }
    else
    {
        std::unique_ptr<octomap::AbstractOcTree> abstract(octomap::AbstractOcTree::read(in));
        if (!abstract || in.fail())
            fail(path, "truncated or corrupt data");
        auto* occupancy = dynamic_cast<octomap::OcTree*>(abstract.get());
        if (!occupancy)
            fail(path, "holds a '" + abstract->getTreeType() + "', not an occupancy OcTree");
        abstract.release();
        tree.reset(occupancy);
    }
    // OctoMap reads node by node and stops quietly at the end of the stream: a file cut short leaves
    // bytes unread or the stream failed, and a complete file ends exactly at its last node.
    if (in.peek() != std::char_traits<char>::eof())
        fail(path, "unexpected data after the tree");
    // OctoMap's 16-bit keys span 2^16 voxels a side: at 1e308 m the map's corners are infinite, below
    // 0.1 mm it covers a few metres. Real scans lie between 1 cm and 1 m.
    const double resolution = tree->getResolution();
    if (!std::isfinite(resolution) || resolution < kMinMapResolution || resolution > kMaxMapResolution)
        fail(path, "resolution " + args::text(resolution) + " m is outside [" +
                       args::text(kMinMapResolution) + ", " + args::text(kMaxMapResolution) + "] m");
    if (!hasOccupiedLeaf(*tree))
        fail(path, "the tree has no occupied node");
    return tree;
}

void saveOctoMap(const octomap::OcTree& tree, const std::string& path)
{
    const std::string ext = extensionOf(path);
    bool ok = false;
    if (ext == ".bt")
        ok = tree.writeBinaryConst(path);
    else if (ext == ".ot")
        ok = tree.write(path);
    else
        fail(path, "unknown extension '" + ext + "' (expected .bt or .ot)");
    if (!ok)
        fail(path, "write failed");
}

} // namespace ompl_mav
