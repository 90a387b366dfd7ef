#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/sampling/AdaptiveEllipsoidSampler.h>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;
using ompl_mav::AdaptiveEllipsoidSampler;
using ompl_mav::EllipsoidLattice;

namespace
{
std::shared_ptr<ob::RealVectorStateSpace> r3(double lo, double hi)
{
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(lo, hi);
    return space;
}

std::tuple<long, long, long> cellOf(const EllipsoidLattice& l, const Eigen::Vector3d& p)
{
    const Eigen::Vector3d q = l.toLocal(p) / l.spacing();
    return {std::lround(q.x()), std::lround(q.y()), std::lround(q.z())};
}

// Rejects every state inside the ellipsoid, accepts the rest.
class OutsideEllipsoidOnly : public ob::StateValidityChecker
{
public:
    OutsideEllipsoidOnly(const ob::SpaceInformationPtr& si, EllipsoidLattice l)
        : ob::StateValidityChecker(si), l_(std::move(l))
    {
    }
    bool isValid(const ob::State* s) const override
    {
        ++calls;
        // A lattice point lies in the ellipsoid and its jitter is at most h/2 per axis (sqrt(3) h/2 < h in
        // all), so every lattice pick lies in the ellipsoid grown by h: call that whole region invalid.
        const double grow = (l_.semiAxes().minCoeff() + l_.spacing()) / l_.semiAxes().minCoeff();
        return !l_.insideEllipsoid(AdaptiveEllipsoidSampler::position(si_->getStateSpace().get(), s),
                                   grow * grow - 1.0);
    }
    mutable int calls{0};

private:
    EllipsoidLattice l_;
};
} // namespace

TEST(AdaptiveEllipsoidSampler, SamplesAreJitteredLatticePointsPickedUniformly)
{
    auto space = r3(-100, 100);
    const auto lattice =
        EllipsoidLattice::between(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 4, 0),
                                  Eigen::Vector3d::Constant(-100), Eigen::Vector3d::Constant(100), 4.0, 2);
    std::map<std::tuple<long, long, long>, int> lattice_cells;
    for (const auto& p : lattice.points())
        lattice_cells[cellOf(lattice, p)] = 0;
    ASSERT_EQ(lattice_cells.size(), lattice.size());

    AdaptiveEllipsoidSampler sampler(space.get(), lattice);
    ob::ScopedState<> s(space);
    const int n = 200 * static_cast<int>(lattice.size());
    const double h = lattice.spacing();
    for (int i = 0; i < n; ++i)
    {
        sampler.sampleUniform(s.get());
        const Eigen::Vector3d p(s[0], s[1], s[2]);
        const Eigen::Vector3d q = lattice.toLocal(p) / h;
        // Within h/2 of a lattice point along each axis of the ellipsoid's frame.
        const auto cell = cellOf(lattice, p);
        ASSERT_TRUE(lattice_cells.count(cell)) << p.transpose();
        EXPECT_LE((q - q.array().round().matrix()).cwiseAbs().maxCoeff(), 0.5 + 1e-9);
        ++lattice_cells[cell];
    }
    EXPECT_EQ(sampler.latticeSamples(), static_cast<std::uint64_t>(n));
    EXPECT_EQ(sampler.fallbackSamples(), 0u);
    // Uniform picks: chi-square against equal frequencies, far below a 6-sigma bound.
    const double expected = static_cast<double>(n) / lattice.size();
    double chi2 = 0.0;
    for (const auto& [cell, count] : lattice_cells)
        chi2 += (count - expected) * (count - expected) / expected;
    const double dof = lattice.size() - 1.0;
    EXPECT_LT(chi2, dof + 6.0 * std::sqrt(2.0 * dof));
}

TEST(AdaptiveEllipsoidSampler, ClampedToTheBounds)
{
    auto space = r3(0, 20);
    const auto lattice = EllipsoidLattice::between(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(19, 19, 19),
                                                   Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(20));
    AdaptiveEllipsoidSampler sampler(space.get(), lattice);
    ob::ScopedState<> s(space);
    for (int i = 0; i < 20000; ++i)
    {
        sampler.sampleUniform(s.get());
        ASSERT_TRUE(space->satisfiesBounds(s.get()));
    }
}

TEST(AdaptiveEllipsoidSampler, NearAndGaussianAsOmplDocuments)
{
    auto space = r3(0, 10);
    AdaptiveEllipsoidSampler sampler(
        space.get(), EllipsoidLattice::between(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(9, 9, 9),
                                               Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(10)));
    ob::ScopedState<> near(space), s(space);
    near[0] = 5;
    near[1] = 0.2;
    near[2] = 7;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero(), var = Eigen::Vector3d::Zero();
    const int n = 20000;
    for (int i = 0; i < n; ++i)
    {
        sampler.sampleUniformNear(s.get(), near.get(), 0.5);
        ASSERT_TRUE(space->satisfiesBounds(s.get()));
        for (int a = 0; a < 3; ++a)
            ASSERT_LE(std::abs(s[a] - near[a]), 0.5 + 1e-12); // the L_inf box of RealVectorStateSampler
        sampler.sampleGaussian(s.get(), near.get(), 0.3);
        if (std::abs(s[1] - near[1]) < 1e-12)
            continue;
        for (int a = 0; a < 3; ++a)
        {
            mean[a] += s[a] / n;
            var[a] += (s[a] - near[a]) * (s[a] - near[a]) / n;
        }
    }
    // Away from the bounds (x, z) the Gaussian has the given mean and standard deviation.
    EXPECT_NEAR(mean[0], 5.0, 0.02);
    EXPECT_NEAR(mean[2], 7.0, 0.02);
    EXPECT_NEAR(std::sqrt(var[0]), 0.3, 0.02);
    EXPECT_NEAR(std::sqrt(var[2]), 0.3, 0.02);
}

TEST(AdaptiveEllipsoidSampler, SE3PositionFromTheLatticeOrientationUniform)
{
    auto space = std::make_shared<ob::SE3StateSpace>();
    ob::RealVectorBounds b(3);
    b.setLow(-50);
    b.setHigh(50);
    space->setBounds(b);
    const auto lattice =
        EllipsoidLattice::between(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 10, 0),
                                  Eigen::Vector3d::Constant(-50), Eigen::Vector3d::Constant(50));
    AdaptiveEllipsoidSampler sampler(space.get(), lattice);
    ob::ScopedState<ob::SE3StateSpace> s(space);
    const int n = 20000;
    Eigen::Vector4d meanSq = Eigen::Vector4d::Zero();
    for (int i = 0; i < n; ++i)
    {
        sampler.sampleUniform(s.get());
        const auto& q = s->rotation();
        const Eigen::Vector4d v(q.x, q.y, q.z, q.w);
        ASSERT_NEAR(v.norm(), 1.0, 1e-9);
        meanSq += v.cwiseProduct(v) / n;
        const Eigen::Vector3d p(s->getX(), s->getY(), s->getZ());
        const Eigen::Vector3d local = lattice.toLocal(p) / lattice.spacing();
        ASSERT_LE((local - local.array().round().matrix()).cwiseAbs().maxCoeff(), 0.5 + 1e-9);
        ASSERT_TRUE(lattice.insideEllipsoid(p, 0.6));
    }
    // A uniform rotation has E[q_i^2] = 1/4 for every quaternion component.
    for (int i = 0; i < 4; ++i)
        EXPECT_NEAR(meanSq[i], 0.25, 0.01);
}

TEST(AdaptiveEllipsoidSampler, OtherSpacesAreRejectedOrGetTheDefaultSampler)
{
    auto so2 = std::make_shared<ob::SO2StateSpace>();
    auto r2 = std::make_shared<ob::RealVectorStateSpace>(2);
    r2->setBounds(0, 1);
    EXPECT_FALSE(AdaptiveEllipsoidSampler::supports(so2.get()));
    EXPECT_FALSE(AdaptiveEllipsoidSampler::supports(r2.get()));
    EXPECT_TRUE(AdaptiveEllipsoidSampler::supports(r3(0, 1).get()));
    EXPECT_THROW(AdaptiveEllipsoidSampler(r2.get(), EllipsoidLattice()), std::invalid_argument);
    auto alloc = AdaptiveEllipsoidSampler::allocator(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
    auto sampler = alloc(r2.get());
    ASSERT_TRUE(sampler);
    EXPECT_EQ(std::dynamic_pointer_cast<AdaptiveEllipsoidSampler>(sampler), nullptr);
    ob::ScopedState<> s(r2);
    sampler->sampleUniform(s.get());
    EXPECT_TRUE(r2->satisfiesBounds(s.get()));
}

TEST(AdaptiveEllipsoidSampler, FallsBackToUniformAfterTheThresholdOfInvalidPicks)
{
    auto space = r3(0, 40);
    const auto lattice =
        EllipsoidLattice::between(Eigen::Vector3d(10, 10, 10), Eigen::Vector3d(12, 10, 10),
                                  Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(40), 4.0, 3);
    // Feedback mode: reportInvalid() `threshold` times makes exactly the next sample uniform.
    AdaptiveEllipsoidSampler sampler(space.get(), lattice, 5);
    ob::ScopedState<> s(space);
    for (int round = 0; round < 3; ++round)
    {
        for (int i = 0; i < 4; ++i)
        {
            sampler.sampleUniform(s.get());
            sampler.reportInvalid();
        }
        EXPECT_EQ(sampler.fallbackSamples(), static_cast<std::uint64_t>(round));
        sampler.sampleUniform(s.get());
        sampler.reportInvalid();
        sampler.sampleUniform(s.get()); // the sixth pick after five invalid ones
        EXPECT_EQ(sampler.fallbackSamples(), static_cast<std::uint64_t>(round + 1));
    }
    sampler.reportValid();
    sampler.sampleUniform(s.get());
    EXPECT_EQ(sampler.fallbackSamples(), 3u);

    // Checker mode: every lattice pick is invalid, so each sample tries `threshold` picks, then is uniform.
    auto si = std::make_shared<ob::SpaceInformation>(space);
    auto checker = std::make_shared<OutsideEllipsoidOnly>(si, lattice);
    si->setStateValidityChecker(checker);
    si->setup();
    AdaptiveEllipsoidSampler checked(space.get(), lattice, 7);
    checked.setValidityChecker(checker);
    int outside = 0;
    for (int i = 0; i < 100; ++i)
    {
        checker->calls = 0;
        checked.sampleUniform(s.get());
        EXPECT_EQ(checker->calls, 7);
        outside += checker->isValid(s.get()) ? 1 : 0;
    }
    EXPECT_EQ(checked.fallbackSamples(), 100u);
    EXPECT_GT(outside, 90); // uniform over a 40 m cube: the ellipsoid is a small part of it
}

TEST(AdaptiveEllipsoidSampler, WorksInsideOmplRRTstar)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    for (std::uint64_t seed : {0u, 1u})
    {
        const auto world = ompl_mav::makeWorld("paper-boxes", seed, 0.2);
        auto si = ompl_mav::makeSpaceInformation(world);
        // Record every sampler the allocator makes, to show that RRTstar really sampled from the lattice.
        auto made = std::make_shared<std::vector<std::shared_ptr<AdaptiveEllipsoidSampler>>>();
        auto inner = AdaptiveEllipsoidSampler::allocator(world.start, world.goal, 4.0, 4, 10, si);
        si->getStateSpace()->setStateSamplerAllocator(
            [inner, made](const ob::StateSpace* space)
            {
                auto s = inner(space);
                made->push_back(std::dynamic_pointer_cast<AdaptiveEllipsoidSampler>(s));
                return s;
            });
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        ob::ScopedState<> start(si), goal(si);
        for (int i = 0; i < 3; ++i)
        {
            start[i] = world.start[i];
            goal[i] = world.goal[i];
        }
        pdef->setStartAndGoalStates(start, goal);
        auto opt = std::make_shared<ob::PathLengthOptimizationObjective>(si);
        opt->setCostThreshold(opt->infiniteCost()); // stop at the first solution
        pdef->setOptimizationObjective(opt);
        auto planner = std::make_shared<og::RRTstar>(si);
        planner->setProblemDefinition(pdef);
        planner->setup();
        ASSERT_EQ(planner->solve(ob::timedPlannerTerminationCondition(30.0)),
                  ob::PlannerStatus::EXACT_SOLUTION);
        ASSERT_FALSE(made->empty());
        ASSERT_NE(made->front(), nullptr);
        EXPECT_GT(made->front()->latticeSamples(), 0u);
        auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
        EXPECT_TRUE(path->check());
        for (std::size_t i = 0; i + 1 < path->getStateCount(); ++i)
            EXPECT_TRUE(si->checkMotion(path->getState(i), path->getState(i + 1)));
        EXPECT_GE(path->length(), (world.goal - world.start).norm() - 1e-9);
        si->getStateSpace()->clearStateSamplerAllocator();
    }
}
