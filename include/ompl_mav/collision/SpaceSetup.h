#pragma once

#include <ompl_mav/environment/World.h>

#include <ompl/base/SpaceInformation.h>

namespace ompl_mav
{

/**
 * Builds the SpaceInformation every planner, benchmark and demo of the project plans in: a
 * RealVectorStateSpace(3) over the world's bounds (m), an OctoMapValidityChecker for a sphere of
 * `robotRadius` (m) on the world's OcTree, and a ConservativeMotionValidator sampling every
 * `motionStep` (m). setup() has been called.
 */
ompl::base::SpaceInformationPtr makeSpaceInformation(const World& world, double robotRadius = 0.3,
                                                     double motionStep = 0.05);

}  // namespace ompl_mav
