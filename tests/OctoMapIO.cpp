#include <ompl_mav/environment/OctoMapIO.h>
#include <ompl_mav/environment/WorldGenerators.h>

#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace ompl_mav;
namespace fs = std::filesystem;

namespace
{
class OctoMapIOTest : public ::testing::Test
{
protected:
    void SetUp() override
    {
        dir_ = fs::temp_directory_path() / ("ompl_mav_io_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string path(const std::string& name) const { return (dir_ / name).string(); }

    // The message must name the path and contain `what`.
    void expectError(const std::string& file, const std::string& what)
    {
        try
        {
            loadOctoMap(file);
            ADD_FAILURE() << "no exception for " << file;
        }
        catch (const std::runtime_error& e)
        {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(file), std::string::npos) << msg;
            EXPECT_NE(msg.find(what), std::string::npos) << msg;
        }
    }

    fs::path dir_;
};

std::string leaves(const octomap::OcTree& t)
{
    std::ostringstream out;
    t.writeBinaryConst(out);
    return out.str();
}
} // namespace

TEST_F(OctoMapIOTest, RoundTripsBinaryAndFullFormats)
{
    const World w = makePaperBoxes(2, 0.2);
    for (const char* ext : {".bt", ".ot"})
    {
        const std::string file = path(std::string("world") + ext);
        saveOctoMap(*w.tree, file);
        const auto loaded = loadOctoMap(file);
        EXPECT_DOUBLE_EQ(loaded->getResolution(), 0.2);
        EXPECT_EQ(loaded->getNumLeafNodes(), w.tree->getNumLeafNodes()) << ext;
        EXPECT_EQ(leaves(*loaded), leaves(*w.tree)) << ext;
    }
}

TEST_F(OctoMapIOTest, LoadsDebiansRealScan)
{
    const std::string scan = "/usr/share/doc/liboctomap-dev/examples/data/geb079.bt";
    if (!fs::exists(scan))
        GTEST_SKIP() << scan << " not installed";
    const auto tree = loadOctoMap(scan);
    EXPECT_GT(tree->getNumLeafNodes(), 1000u);
}

TEST_F(OctoMapIOTest, MissingFile)
{
    expectError(path("nothing.bt"), "cannot open");
}

TEST_F(OctoMapIOTest, UnknownExtension)
{
    std::ofstream(path("map.txt")) << "x";
    expectError(path("map.txt"), "unknown extension");
    EXPECT_THROW(saveOctoMap(octomap::OcTree(0.1), path("map.png")), std::runtime_error);
}

TEST_F(OctoMapIOTest, WrongFormat)
{
    std::ofstream(path("text.bt")) << "this is not an octomap\n";
    expectError(path("text.bt"), "wrong format");
    // a binary file given the full-format extension
    const World w = makePaperBoxes(0, 0.4);
    saveOctoMap(*w.tree, path("real.bt"));
    fs::copy_file(path("real.bt"), path("renamed.ot"));
    expectError(path("renamed.ot"), "wrong format");
}

TEST_F(OctoMapIOTest, OtherTreeType)
{
    octomap::ColorOcTree color(0.1);
    color.updateNode(octomap::point3d(1, 1, 1), true);
    ASSERT_TRUE(color.write(path("color.ot")));
    expectError(path("color.ot"), "ColorOcTree");
}

TEST_F(OctoMapIOTest, TruncatedFiles)
{
    const World w = makePaperBoxes(0, 0.2);
    for (const char* ext : {".bt", ".ot"})
    {
        const std::string full = path(std::string("full") + ext);
        saveOctoMap(*w.tree, full);
        const auto size = fs::file_size(full);
        for (double fraction : {0.9, 0.5, 0.1})
        {
            const std::string cut = path("cut" + std::to_string(int(fraction * 100)) + ext);
            fs::copy_file(full, cut, fs::copy_options::overwrite_existing);
            fs::resize_file(cut, static_cast<std::uintmax_t>(size * fraction));
            expectError(cut, "truncated");
        }
    }
}

TEST_F(OctoMapIOTest, TreeWithoutOccupiedNode)
{
    octomap::OcTree freeOnly(0.1);
    freeOnly.updateNode(octomap::point3d(1, 1, 1), false);
    saveOctoMap(freeOnly, path("free.bt"));
    expectError(path("free.bt"), "no occupied node");
    saveOctoMap(octomap::OcTree(0.1), path("empty.ot"));
    expectError(path("empty.ot"), "no occupied node");
}

// A voxel size whose 2^16-voxel extent is infinite (1e308 m, a finding of the octomap fuzz target) or that
// no scan has is an error naming the file and the resolution; the limits themselves load.
TEST_F(OctoMapIOTest, ResolutionOutsideTheLimitsIsAnError)
{
    for (const double resolution : {1e308, 1e3, 1e-6})
    {
        octomap::OcTree tree(resolution);
        tree.updateNode(octomap::point3d(0.0f, 0.0f, 0.0f), true);
        saveOctoMap(tree, path("odd.bt"));
        expectError(path("odd.bt"), "resolution");
    }
    for (const double resolution : {kMinMapResolution, kMaxMapResolution})
    {
        octomap::OcTree tree(resolution);
        tree.updateNode(octomap::point3d(0.0f, 0.0f, 0.0f), true);
        saveOctoMap(tree, path("edge.bt"));
        EXPECT_DOUBLE_EQ(loadOctoMap(path("edge.bt"))->getResolution(), resolution);
    }
}
