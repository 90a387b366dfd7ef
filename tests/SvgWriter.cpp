// SvgWriter: the picture of a small world with a polyline and a point, in the top and the side view.
#include <ompl_mav/environment/World.h>
#include <ompl_mav/visualization/SvgWriter.h>

#include "support/SmallForest.h"

#include <gtest/gtest.h>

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
