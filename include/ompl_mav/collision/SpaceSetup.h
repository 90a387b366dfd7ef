#pragma once

#include <ompl_mav/environment/World.h>

#include <ompl/base/SpaceInformation.h>

#include <string>

namespace ompl_mav
{

/** Which collision checking the whole pipeline uses. */
enum class CollisionBackend
{
    /** OctoMapValidityChecker (FCL, any vehicle shape) + ConservativeMotionValidator (fixed steps). */
    Fcl,
    /** FastSphereValidityChecker (distance field, spheres) + ClearanceMotionValidator (sphere tracing). */
    DistanceField,
};

/** "fcl" or "distance-field"; parseCollisionBackend throws std::invalid_argument naming other text. */
const char* toString(CollisionBackend backend);
CollisionBackend parseCollisionBackend(const std::string& name);

/** Longest side (m) of the box makeSpaceInformation accepts: 100 km, far beyond any map a MAV plans in
 *  (an OcTree's 65,536 keys per axis span 13 km at 0.2 m). A larger box is an error, not a slow plan. */
constexpr double kMaxWorldExtent = 1e5;

/**
 * Builds the SpaceInformation every planner, benchmark and demo of the project plans in: a
 * RealVectorStateSpace(3) over the world's bounds (m) and, for a sphere of `robotRadius` (m) on the
 * world's OcTree, the validity checker and motion validator of `backend`. `motionStep` (m) is the
 * ConservativeMotionValidator's sampling step; the ClearanceMotionValidator's minimum step is half of it,
 * so both report false collisions only within motionStep/2 of a surface. setup() has been called.
 * Throws std::invalid_argument for bounds that are not finite, not ordered or longer than kMaxWorldExtent.
 */
ompl::base::SpaceInformationPtr makeSpaceInformation(const World& world, double robotRadius = 0.3,
                                                     double motionStep = 0.05,
                                                     CollisionBackend backend = CollisionBackend::Fcl);

} // namespace ompl_mav
