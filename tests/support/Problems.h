#pragma once
// A planning problem from one start position to one goal position (RealVectorStateSpace(3), m).

#include "States.h"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>

#include <Eigen/Core>

#include <memory>

namespace ompl_mav::test
{

inline ompl::base::ProblemDefinitionPtr pointProblem(const ompl::base::SpaceInformationPtr& si,
                                                     const Eigen::Vector3d& start,
                                                     const Eigen::Vector3d& goal, double threshold = 0.05)
{
    auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
    ompl::base::State* s = si->allocState();
    setPosition(s, start);
    pdef->addStartState(s);
    setPosition(s, goal);
    pdef->setGoalState(s, threshold);
    si->freeState(s);
    return pdef;
}

} // namespace ompl_mav::test
