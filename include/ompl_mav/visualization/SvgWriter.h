#pragma once

#include <ompl_mav/environment/World.h>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace octomap
{
class OcTree;
}

namespace ompl_mav
{

/**
 * A small SVG picture of a World, like the paper's Fig. 1 and Fig. 7: a top view (x right, y up) above a
 * side view (x right, z up), both at the same scale, with the obstacles in grey and any number of
 * polylines and points drawn over them in both views, and a legend. The obstacles are the world's true
 * shapes (boxes, cylinders); a world without shapes (a loaded .bt map) can show its occupied voxels with
 * addVoxels(). Coordinates are metres in the world frame.
 */
class SvgWriter
{
public:
    /** `width` is the picture's width in pixels (> 0); the scale follows from the world's x extent. */
    explicit SvgWriter(const World& world, double width = 1000.0);

    void setTitle(const std::string& title) { title_ = title; }
    /** Restricts the top view's obstacles to the height band [zMin, zMax] (m): a shape or voxel is drawn
     *  there only when it overlaps the band, so an indoor map's floors and ceilings do not hide the storey
     *  a flight is on. A banded picture also leaves out the world's boxes that are plates facing a view
     *  (at most 0.5 m thick towards it, at least five times as wide across): slabs from the top view, so
     *  that a flight from storey to storey shows the walls of the storeys it crossed, and walls along x
     *  from the side view, which is then a section through the building. Applies to the world's shapes,
     *  and the band also to voxels added after the call. Throws std::invalid_argument unless
     *  zMin <= zMax (both may be infinite; both infinite is no band). */
    void setTopBand(double zMin, double zMax);
    /** Projects every occupied leaf of `tree` into both views (deduplicated per pixel cell). */
    void addVoxels(const octomap::OcTree& tree, const std::string& colour = "#9a9a9a");
    /** A polyline in both views; `label` (optional) goes into the legend. */
    void addPolyline(const std::vector<Eigen::Vector3d>& points, const std::string& colour,
                     double strokeWidth = 1.5, const std::string& label = "", double opacity = 1.0,
                     bool dashed = false);
    /** A filled circle of `radius` pixels in both views. */
    void addPoint(const Eigen::Vector3d& p, const std::string& colour, double radius = 4.0,
                  const std::string& label = "");

    std::string str() const;
    /** Throws std::runtime_error naming the file when it cannot be written. */
    void write(const std::string& filename) const;

private:
    Eigen::Vector2d top(const Eigen::Vector3d& p) const;
    Eigen::Vector2d side(const Eigen::Vector3d& p) const;

    Eigen::Vector3d lower_;
    Eigen::Vector3d upper_;
    double scale_;
    double margin_{30.0};
    double topHeight_;
    double sideHeight_;
    double width_;
    /** The world's shapes in both views (top view within the band). */
    std::string shapes() const;
    bool inBand(double zMin, double zMax) const { return zMax >= bandLo_ && zMin <= bandHi_; }

    std::vector<Box> boxes_;
    std::vector<Cylinder> cylinders_;
    double bandLo_;
    double bandHi_;
    std::string title_;
    std::string obstacles_; ///< voxels
    std::string overlays_;
    std::vector<std::pair<std::string, std::string>> legend_;
};

} // namespace ompl_mav
