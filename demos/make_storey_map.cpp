// make_storey_map: writes demos/problems/storey.bt, a hand-designed office storey that none of the
// generators makes: an L-shaped floor (a 30 x 10 m south wing and a 12 x 14 m west wing, 3 m high) with
// an open-plan area (pillars, desk clusters, a screen, a duct under the ceiling), a stairwell core (stair
// flight, landing, lift shaft), corridors and irregular rooms (one sealed: its only door is closed),
// furniture, voxelised at 0.1 m and degraded by 2 % scan noise (applyScanNoise, seed 2026).
// demos/problems/storey-bt.cfg plans on it.
//
//   make_storey_map [--out output.bt]      (default demos/problems/storey.bt, run from the repository root)
#include <ompl_mav/environment/OctoMapIO.h>
#include <ompl_mav/environment/WorldGenerators.h>

#include <octomap/OcTree.h>

#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "common/CommandLine.h"

namespace
{
using ompl_mav::Box;
using ompl_mav::Cylinder;

constexpr double kFloor = 0.2;   // floor slab top (m)
constexpr double kCeiling = 2.9; // ceiling slab bottom (m)
constexpr double kDoor = 2.1;    // door height above the floor (m)

Box box(double x0, double y0, double z0, double x1, double y1, double z1)
{
    return Box{Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1)};
}

// A wall from floor to ceiling over [x0, x1] x [y0, y1], with open doors (ranges along its length, m)
// that leave a lintel above kDoor.
void wall(std::vector<Box>& out, double x0, double y0, double x1, double y1,
          const std::vector<std::pair<double, double>>& doors = {})
{
    const bool alongX = x1 - x0 > y1 - y0;
    const auto piece = [&](double u0, double u1, double z0, double z1)
    {
        if (u1 > u0)
            out.push_back(alongX ? box(u0, y0, z0, u1, y1, z1) : box(x0, u0, z0, x1, u1, z1));
    };
    double u = alongX ? x0 : y0;
    for (const auto& [d0, d1] : doors)
    {
        piece(u, d0, kFloor, kCeiling);
        piece(d0, d1, kFloor + kDoor, kCeiling);
        u = d1;
    }
    piece(u, alongX ? x1 : y1, kFloor, kCeiling);
}

ompl_mav::World storey()
{
    ompl_mav::World w;
    w.name = "storey";
    w.lower = Eigen::Vector3d(0, 0, 0);
    w.upper = Eigen::Vector3d(30, 24, 3);
    w.start = Eigen::Vector3d(2.0, 17.0, 1.2); // room B, west wing
    w.goal = Eigen::Vector3d(28.3, 8.0, 1.3);  // east end of the open-plan area
    auto& b = w.boxes;

    // slabs and exterior walls of the L (the north-east quadrant is outside the building)
    b.push_back(box(0, 0, 0, 30, 10, kFloor));
    b.push_back(box(0, 10, 0, 12, 24, kFloor));
    b.push_back(box(0, 0, kCeiling, 30, 10, 3));
    b.push_back(box(0, 10, kCeiling, 12, 24, 3));
    b.push_back(box(0, 0, 0, 30, 0.3, 3));
    b.push_back(box(29.7, 0, 0, 30, 10, 3));
    b.push_back(box(12, 9.7, 0, 30, 10, 3));
    b.push_back(box(11.7, 10, 0, 12, 24, 3));
    b.push_back(box(0, 23.7, 0, 12, 24, 3));
    b.push_back(box(0, 0, 0, 0.3, 24, 3));

    // east-west corridor y in [3.0, 4.6] from the west wall into the open plan; rooms F, G south of it
    wall(b, 0.3, 2.85, 12.0, 3.0, {{2.0, 2.9}, {8.0, 8.9}}); // G's second door, at 10.5, is closed
    wall(b, 6.0, 0.3, 6.15, 2.85);                           // F | G
    wall(b, 0.3, 4.6, 5.0, 4.75, {{1.5, 2.4}});              // room H
    wall(b, 6.6, 4.6, 12.15, 4.75);                          // stairwell core, south
    // north-south corridor x in [5.0, 6.6] from the east-west corridor to the north wall
    wall(b, 4.85, 4.75, 5.0, 23.7, {{8.0, 8.9}, {11.0, 11.9}, {15.5, 16.4}}); // H, A, B; C's door closed
    wall(b, 0.3, 10.0, 4.85, 10.15);                                          // H | A
    wall(b, 0.3, 14.5, 4.85, 14.65);                                          // A | B
    wall(b, 0.3, 19.8, 4.85, 19.95);                                          // B | C (C is sealed)
    wall(b, 6.6, 4.75, 6.75, 23.7, {{5.5, 6.4}, {12.5, 13.4}, {14.8, 15.7}, {19.0, 19.9}}); // core, D, D, E
    wall(b, 6.75, 9.7, 11.7, 10.0);                                                         // core | D
    wall(b, 6.75, 16.0, 11.7, 16.15);                                                       // D | E
    // the open plan's west wall, open over the corridor's width
    b.push_back(box(12.0, 0.3, kFloor, 12.15, 3.0, kCeiling));
    b.push_back(box(12.0, 4.6, kFloor, 12.15, 9.7, kCeiling));

    // stairwell core [6.75, 12.0] x [4.75, 9.7]: a flight of 8 steps along the north wall, a landing,
    // a lift shaft (closed, as a scan sees it)
    for (int i = 0; i < 8; ++i)
        b.push_back(box(7.2 + 0.3 * i, 7.6, kFloor, 7.5 + 0.3 * i, 9.7, kFloor + 0.17 * (i + 1)));
    b.push_back(box(9.6, 7.6, kFloor, 12.0, 9.7, kFloor + 1.36));
    b.push_back(box(10.2, 4.75, kFloor, 12.0, 6.6, kCeiling));

    // furniture of the rooms
    b.push_back(box(0.3, 0.3, kFloor, 2.1, 0.7, 2.2));         // F: shelf on the south wall
    b.push_back(box(3.5, 1.0, kFloor, 5.1, 1.8, 0.95));        // F: desk
    b.push_back(box(6.15, 0.3, kFloor, 7.4, 0.9, 1.1));        // G: cabinet
    b.push_back(box(10.9, 0.3, kFloor, 11.85, 0.8, kCeiling)); // G: cabinet to the ceiling
    b.push_back(box(0.3, 6.0, kFloor, 0.8, 9.5, 2.0));         // H: shelves on the west wall
    b.push_back(box(2.0, 6.5, kFloor, 3.6, 7.3, 0.95));        // H: desk
    b.push_back(box(0.3, 12.5, kFloor, 1.9, 13.3, 0.95));      // A: desk
    b.push_back(box(0.3, 10.15, kFloor, 2.3, 10.55, 2.3));     // A: shelf
    b.push_back(box(0.3, 15.0, kFloor, 0.75, 16.6, 2.1));      // B: shelf (start at (2.0, 17.0, 1.2))
    b.push_back(box(2.9, 18.9, kFloor, 4.7, 19.8, 0.95));      // B: desk
    b.push_back(box(0.3, 22.9, kFloor, 3.0, 23.7, 1.8));       // C: shelves
    b.push_back(box(7.8, 11.9, kFloor, 10.6, 14.0, 0.95));     // D: meeting table
    b.push_back(box(11.1, 17.0, kFloor, 11.7, 23.0, 1.1));     // E: kitchen counter
    b.push_back(box(10.9, 16.15, kFloor, 11.7, 16.9, 2.0));    // E: fridge
    b.push_back(box(7.5, 21.0, kFloor, 8.7, 22.2, 0.95));      // E: table

    // open plan [12.15, 29.7] x [0.3, 9.7]: pillars, desk clusters, a screen, storage, a duct
    for (double x : {15.0, 21.0, 27.0})
        for (double y : {3.3, 6.7})
            w.cylinders.push_back(Cylinder{Eigen::Vector2d(x, y), 0.25, kFloor, kCeiling});
    for (const Box& desk : {box(13.5, 1.0, kFloor, 14.7, 2.6, 0.95), box(17.0, 1.2, kFloor, 19.8, 2.4, 0.95),
                            box(17.0, 7.4, kFloor, 19.8, 8.6, 0.95), box(23.0, 1.2, kFloor, 25.8, 2.4, 0.95),
                            box(23.0, 5.0, kFloor, 25.8, 6.2, 0.95)})
        b.push_back(desk);
    b.push_back(box(16.5, 5.0, kFloor, 16.6, 8.8, 1.7));      // screen
    b.push_back(box(22.0, 9.2, kFloor, 26.0, 9.7, kCeiling)); // storage wall
    b.push_back(box(29.0, 0.3, kFloor, 29.7, 1.5, 1.3));      // printer cabinet
    b.push_back(box(12.15, 4.8, 2.5, 29.7, 5.2, kCeiling));   // ventilation duct
    return w;
}

/** Parses the command line (--out); an exit status when the program should stop (help, a bad option). */
std::optional<int> parse(int argc, char** argv, std::string& out)
{
    namespace cli = ompl_mav::cli;
    cli::CommandLine commandLine("make_storey_map",
                                 "usage: make_storey_map [--out FILE.bt]\n"
                                 "Writes the hand-designed office storey as an OctoMap.\n");
    cli::addOut(commandLine.group("Options"), out,
                "map to write (default demos/problems/storey.bt, from the repository root)");
    return commandLine.parseOrExit(argc, argv);
}
} // namespace

int main(int argc, char** argv)
{
    std::string out = "demos/problems/storey.bt";
    if (const auto exit = parse(argc, argv, out))
        return *exit;
    try
    {
        ompl_mav::World w = storey();
        for (const Eigen::Vector3d& p : {w.start, w.goal})
            if (w.sphereCollides(p, 0.5))
                throw std::runtime_error("start or goal within 0.5 m of a shape");
        w.tree = ompl_mav::voxelise(w, 0.1);
        const ompl_mav::ScanNoiseStats noise = ompl_mav::applyScanNoise(w, 0.02, 2026, 0.3);
        ompl_mav::saveOctoMap(*w.tree, out);
        std::printf(
            "%s: %zu boxes, %zu pillars, %zu leaves; noise removed %zu of %zu surface voxels, added %zu "
            "speckles\nbounds (0 0 0) - (30 24 3), start (%.1f %.1f %.1f), goal (%.1f %.1f %.1f)\n",
            out.c_str(), w.boxes.size(), w.cylinders.size(), w.tree->getNumLeafNodes(), noise.removed,
            noise.surfaceVoxels, noise.speckles, w.start.x(), w.start.y(), w.start.z(), w.goal.x(),
            w.goal.y(), w.goal.z());
    }
    catch (const std::exception& e)
    {
        std::fprintf(stderr, "make_storey_map: %s\n", e.what());
        return 1;
    }
    return 0;
}
