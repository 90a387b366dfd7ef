// SvgWriter: the picture of a small world with a polyline and a point, in the top and the side view.
#include <ompl_mav/environment/World.h>
#include <ompl_mav/visualization/SvgWriter.h>

#include "support/SmallForest.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

using namespace ompl_mav;

namespace
{
/** A 12 x 6 x 3 m world with three pillars between start (1, 0, 1) and goal (11, 0, 1). */
std::size_t count(const std::string& text, const std::string& what)
{
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size()))
        ++n;
    return n;
}
} // namespace

TEST(SvgWriter, DrawsObstaclesAndPolylinesInBothViews)
{
    const World w = test::smallForestShapes();
    SvgWriter svg(w, 800.0);
    svg.addPolyline({w.start, w.goal}, "#ff0000", 2.0, "line");
    svg.addPoint(w.goal, "#00ff00", 4.0, "goal");
    const std::string text = svg.str();
    EXPECT_EQ(text.rfind("<svg", 0), 0u);
    EXPECT_EQ(count(text, "<polyline"), 2u);                   // top and side view
    EXPECT_EQ(count(text, "<circle"), w.cylinders.size() + 2); // pillars in the top view, the point twice
    EXPECT_NE(text.find(">line<"), std::string::npos);
    EXPECT_THROW(svg.write("/nonexistent-dir/x.svg"), std::runtime_error);
}

// The top view's height band: a floor slab, a ceiling slab and a wall; with the band at the flight's
// height only the wall is in the top view, while the side view keeps all three (counted as rectangles of
// the obstacle class).
TEST(SvgWriter, TopBandLeavesFloorsAndCeilingsOutOfTheTopView)
{
    World w;
    w.lower = Eigen::Vector3d(0, 0, 0);
    w.upper = Eigen::Vector3d(10, 5, 3);
    w.boxes.push_back({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 5, 0.2)});    // floor
    w.boxes.push_back({Eigen::Vector3d(0, 0, 2.8), Eigen::Vector3d(10, 5, 3)});    // ceiling
    w.boxes.push_back({Eigen::Vector3d(5, 0, 0.2), Eigen::Vector3d(5.2, 4, 2.8)}); // wall
    SvgWriter all(w, 800.0);
    EXPECT_EQ(count(all.str(), "class=\"obs\""), 6u);
    SvgWriter banded(w, 800.0);
    banded.setTopBand(0.9, 1.5);
    EXPECT_EQ(count(banded.str(), "class=\"obs\""), 4u); // the wall twice, floor and ceiling in the side view
    EXPECT_THROW(banded.setTopBand(2.0, 1.0), std::invalid_argument);
    EXPECT_THROW(banded.setTopBand(NAN, 1.0), std::invalid_argument);
    EXPECT_NO_THROW(banded.setTopBand(-INFINITY, INFINITY));
    EXPECT_EQ(count(banded.str(), "class=\"obs\""), 6u);
}

TEST(SvgWriter, ABandedPictureLeavesOutPlatesFacingAView)
{
    // Two storeys: floor, the slab between them and roof (0.2-0.3 m thick, 10 x 5 m), a partition along y
    // (thin in x), a wall along x (thin in y) and a table. Banded over both storeys, the top view shows
    // the partition, the wall and the table, not the three slabs; the side view all but the wall along x.
    World w;
    w.lower = Eigen::Vector3d(0, 0, 0);
    w.upper = Eigen::Vector3d(10, 5, 6);
    w.boxes.push_back({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 5, 0.2)});     // floor
    w.boxes.push_back({Eigen::Vector3d(0, 0, 2.9), Eigen::Vector3d(10, 5, 3.2)});   // slab
    w.boxes.push_back({Eigen::Vector3d(0, 0, 5.8), Eigen::Vector3d(10, 5, 6)});     // roof
    w.boxes.push_back({Eigen::Vector3d(5, 0, 0.2), Eigen::Vector3d(5.2, 4, 2.9)});  // partition
    w.boxes.push_back({Eigen::Vector3d(0, 4.8, 0), Eigen::Vector3d(10, 5, 6)});     // wall along x
    w.boxes.push_back({Eigen::Vector3d(2, 1, 0.2), Eigen::Vector3d(3.5, 2, 0.95)}); // table
    SvgWriter all(w, 800.0);
    EXPECT_EQ(count(all.str(), "class=\"obs\""), 12u);
    SvgWriter banded(w, 800.0);
    banded.setTopBand(0.9, 4.5);
    // top: partition, wall, table; side: floor, slab, roof, partition, table
    EXPECT_EQ(count(banded.str(), "class=\"obs\""), 8u);
}
