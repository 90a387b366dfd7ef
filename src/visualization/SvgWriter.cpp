#include <ompl_mav/visualization/SvgWriter.h>

#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace ompl_mav
{

namespace
{
std::string escape(const std::string& s)
{
    std::string out;
    for (char c : s)
    {
        if (c == '<')
            out += "&lt;";
        else if (c == '>')
            out += "&gt;";
        else if (c == '&')
            out += "&amp;";
        else if (c == '"')
            out += "&quot;";
        else
            out += c;
    }
    return out;
}

std::string f(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", v);
    return buf;
}
} // namespace

SvgWriter::SvgWriter(const World& world, double width)
    : lower_(world.lower), upper_(world.upper), width_(width), boxes_(world.boxes),
      cylinders_(world.cylinders), bandLo_(-std::numeric_limits<double>::infinity()),
      bandHi_(std::numeric_limits<double>::infinity())
{
    const Eigen::Vector3d extent = upper_ - lower_;
    if (!(width > 2.0 * margin_) || !(extent.array() > 0.0).all() || !extent.allFinite())
        throw std::invalid_argument("SvgWriter: needs a width > " + std::to_string(2.0 * margin_) +
                                    " px and a world with positive finite extent");
    scale_ = (width - 2.0 * margin_) / extent.x();
    topHeight_ = extent.y() * scale_;
    sideHeight_ = extent.z() * scale_;
}

void SvgWriter::setTopBand(double zMin, double zMax)
{
    if (std::isnan(zMin) || std::isnan(zMax) || zMin > zMax)
        throw std::invalid_argument("SvgWriter: the top view's height band needs zMin <= zMax, got [" +
                                    std::to_string(zMin) + ", " + std::to_string(zMax) + "]");
    bandLo_ = zMin;
    bandHi_ = zMax;
}

namespace
{
// Whether the box is a plate facing the view along `axis`: at most 0.5 m thick along it and at least five
// times as wide along both others (a floor or ceiling slab seen from above, a wall seen from its side).
bool facing(const Box& b, int axis)
{
    const Eigen::Vector3d e = b.max - b.min;
    const double thick = e[axis];
    return thick <= 0.5 && e[(axis + 1) % 3] >= 5.0 * thick && e[(axis + 2) % 3] >= 5.0 * thick;
}
} // namespace

std::string SvgWriter::shapes() const
{
    std::ostringstream o;
    const bool banded = std::isfinite(bandLo_) || std::isfinite(bandHi_);
    for (const Box& b : boxes_)
    {
        const Eigen::Vector2d t0 = top(b.min), t1 = top(b.max), s0 = side(b.min), s1 = side(b.max);
        if (inBand(b.min.z(), b.max.z()) && !(banded && facing(b, 2)))
            o << "<rect x=\"" << f(t0.x()) << "\" y=\"" << f(t1.y()) << "\" width=\"" << f(t1.x() - t0.x())
              << "\" height=\"" << f(t0.y() - t1.y()) << "\" class=\"obs\"/>\n";
        if (!(banded && facing(b, 1)))
            o << "<rect x=\"" << f(s0.x()) << "\" y=\"" << f(s1.y()) << "\" width=\"" << f(s1.x() - s0.x())
              << "\" height=\"" << f(s0.y() - s1.y()) << "\" class=\"obs\"/>\n";
    }
    for (const Cylinder& c : cylinders_)
    {
        const Eigen::Vector3d centre(c.centre.x(), c.centre.y(), 0.0);
        const Eigen::Vector2d t = top(centre);
        if (inBand(c.zMin, c.zMax))
            o << "<circle cx=\"" << f(t.x()) << "\" cy=\"" << f(t.y()) << "\" r=\"" << f(c.radius * scale_)
              << "\" class=\"obs\"/>\n";
        const Eigen::Vector2d s0 = side({c.centre.x() - c.radius, 0.0, c.zMin});
        const Eigen::Vector2d s1 = side({c.centre.x() + c.radius, 0.0, c.zMax});
        o << "<rect x=\"" << f(s0.x()) << "\" y=\"" << f(s1.y()) << "\" width=\"" << f(s1.x() - s0.x())
          << "\" height=\"" << f(s0.y() - s1.y()) << "\" class=\"obs\" opacity=\"0.35\"/>\n";
    }
    return o.str();
}

Eigen::Vector2d SvgWriter::top(const Eigen::Vector3d& p) const
{
    return {margin_ + (p.x() - lower_.x()) * scale_, margin_ + (upper_.y() - p.y()) * scale_};
}

Eigen::Vector2d SvgWriter::side(const Eigen::Vector3d& p) const
{
    return {margin_ + (p.x() - lower_.x()) * scale_,
            2.0 * margin_ + topHeight_ + (upper_.z() - p.z()) * scale_};
}

void SvgWriter::addVoxels(const octomap::OcTree& tree, const std::string& colour)
{
    std::set<std::pair<long, long>> topCells, sideCells;
    std::ostringstream o;
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    {
        if (!tree.isNodeOccupied(*it))
            continue;
        const double h = 0.5 * it.getSize();
        const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
        const Eigen::Vector3d lo = c.array() - h, hi = c.array() + h;
        const Eigen::Vector2d t0 = top(lo), t1 = top(hi), s0 = side(lo), s1 = side(hi);
        const double w = std::max(1.0, t1.x() - t0.x());
        if (inBand(lo.z(), hi.z()) && topCells.insert({std::lround(t0.x()), std::lround(t1.y())}).second)
            o << "<rect x=\"" << f(t0.x()) << "\" y=\"" << f(t1.y()) << "\" width=\"" << f(w)
              << "\" height=\"" << f(std::max(1.0, t0.y() - t1.y())) << "\" fill=\"" << colour << "\"/>\n";
        if (sideCells.insert({std::lround(s0.x()), std::lround(s1.y())}).second)
            o << "<rect x=\"" << f(s0.x()) << "\" y=\"" << f(s1.y()) << "\" width=\"" << f(w)
              << "\" height=\"" << f(std::max(1.0, s0.y() - s1.y())) << "\" fill=\"" << colour
              << "\" opacity=\"0.5\"/>\n";
    }
    obstacles_ += o.str();
}

void SvgWriter::addPolyline(const std::vector<Eigen::Vector3d>& points, const std::string& colour,
                            double strokeWidth, const std::string& label, double opacity, bool dashed)
{
    if (points.empty())
        return;
    std::ostringstream o;
    for (int view = 0; view < 2; ++view)
    {
        o << "<polyline fill=\"none\" stroke=\"" << escape(colour) << "\" stroke-width=\"" << strokeWidth
          << "\" stroke-opacity=\"" << opacity << "\"" << (dashed ? " stroke-dasharray=\"6,4\"" : "")
          << " points=\"";
        for (const auto& p : points)
        {
            const Eigen::Vector2d q = view == 0 ? top(p) : side(p);
            o << f(q.x()) << ',' << f(q.y()) << ' ';
        }
        o << "\"/>\n";
    }
    overlays_ += o.str();
    if (!label.empty())
        legend_.emplace_back(colour, label);
}

void SvgWriter::addPoint(const Eigen::Vector3d& p, const std::string& colour, double radius,
                         const std::string& label)
{
    std::ostringstream o;
    for (const Eigen::Vector2d& q : {top(p), side(p)})
        o << "<circle cx=\"" << f(q.x()) << "\" cy=\"" << f(q.y()) << "\" r=\"" << radius << "\" fill=\""
          << escape(colour) << "\"/>\n";
    overlays_ += o.str();
    if (!label.empty())
        legend_.emplace_back(colour, label);
}

std::string SvgWriter::str() const
{
    const double legendHeight = 18.0 * static_cast<double>(legend_.size()) + 10.0;
    const double height = 3.0 * margin_ + topHeight_ + sideHeight_ + legendHeight;
    std::ostringstream o;
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << f(width_) << "\" height=\"" << f(height)
      << "\" viewBox=\"0 0 " << f(width_) << ' ' << f(height)
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
    o << "<style>.obs{fill:#8c8c8c;stroke:none}</style>\n";
    o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    const Eigen::Vector2d t0 = top(lower_), t1 = top(upper_), s0 = side(lower_), s1 = side(upper_);
    o << "<rect x=\"" << f(t0.x()) << "\" y=\"" << f(t1.y()) << "\" width=\"" << f(t1.x() - t0.x())
      << "\" height=\"" << f(t0.y() - t1.y()) << "\" fill=\"#f7f7f7\" stroke=\"#444\"/>\n";
    o << "<rect x=\"" << f(s0.x()) << "\" y=\"" << f(s1.y()) << "\" width=\"" << f(s1.x() - s0.x())
      << "\" height=\"" << f(s0.y() - s1.y()) << "\" fill=\"#f7f7f7\" stroke=\"#444\"/>\n";
    o << "<text x=\"" << f(margin_) << "\" y=\"" << f(margin_ - 8.0) << "\">"
      << escape(title_.empty() ? std::string("top view (x, y)") : title_ + " - top view (x, y)")
      << "</text>\n";
    o << "<text x=\"" << f(margin_) << "\" y=\"" << f(s1.y() - 8.0) << "\">side view (x, z)</text>\n";
    o << shapes() << obstacles_ << overlays_;
    double y = 3.0 * margin_ + topHeight_ + sideHeight_;
    for (const auto& [colour, label] : legend_)
    {
        o << "<rect x=\"" << f(margin_) << "\" y=\"" << f(y - 10.0) << "\" width=\"18\" height=\"4\" fill=\""
          << escape(colour) << "\"/><text x=\"" << f(margin_ + 26.0) << "\" y=\"" << f(y - 5.0) << "\">"
          << escape(label) << "</text>\n";
        y += 18.0;
    }
    o << "</svg>\n";
    return o.str();
}

void SvgWriter::write(const std::string& filename) const
{
    std::ofstream out(filename);
    if (!out)
        throw std::runtime_error("SvgWriter: cannot open '" + filename + "' for writing");
    out << str();
    if (!out)
        throw std::runtime_error("SvgWriter: error while writing '" + filename + "'");
}

} // namespace ompl_mav
