#pragma once
// Reading and writing the position of a RealVectorStateSpace(3) state, for the tests.

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <Eigen/Core>

namespace ompl_mav::test
{

inline void setPosition(ompl::base::State* s, const Eigen::Vector3d& p)
{
    double* v = s->as<ompl::base::RealVectorStateSpace::StateType>()->values;
    v[0] = p.x();
    v[1] = p.y();
    v[2] = p.z();
}

inline Eigen::Vector3d positionOf(const ompl::base::State* s)
{
    const double* v = s->as<ompl::base::RealVectorStateSpace::StateType>()->values;
    return {v[0], v[1], v[2]};
}

} // namespace ompl_mav::test
