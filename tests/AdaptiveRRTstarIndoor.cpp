// AdaptiveRRTstar's guide: small indoor worlds built from boxes, where the ellipsoid between
// start and goal is blocked by walls. Success within generous iteration budgets (not timing), paths
// checked by brute force against the true boxes at 1 cm, completeness with the guide off or broken, and
// the distribution of the guide's samples counted by brute force.
#include <ompl_mav/collision/SpaceSetup.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/planners/MultiRRTstar.h>
#include <ompl_mav/sampling/GuidePath.h>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;
using ompl_mav::AdaptiveRRTstar;
using ompl_mav::Box;
using ompl_mav::World;

namespace
{
constexpr double kRadius = 0.3;

class Quiet : public ::testing::Environment
{
public:
    void SetUp() override { ompl::msg::setLogLevel(ompl::msg::LOG_ERROR); }
};
const auto* const kQuiet = ::testing::AddGlobalTestEnvironment(new Quiet);

Box box(double x0, double y0, double z0, double x1, double y1, double z1)
{
    return Box{Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1)};
}

// A room (x in [2, 6], y in [0, 6]) whose only door (y in [2.5, 3.5], z below 2.2) is in the wall behind
// the start, which faces the goal's room (x > 6.2) across a solid wall; a corridor behind (x < 2) and
// along the top (y > 6.2) leads to the goal room's door (x in [10, 11]) in its wall at y = 6.
World doorBehind()
{
    World w;
    w.name = "door-behind";
    w.lower = Eigen::Vector3d(0, 0, 0);
    w.upper = Eigen::Vector3d(12, 8, 3);
    w.start = Eigen::Vector3d(5, 3, 1.2);
    w.goal = Eigen::Vector3d(9, 3, 1.2);
    w.boxes.push_back(box(1.8, 0, 0, 2.0, 2.5, 3));     // back wall, below the door
    w.boxes.push_back(box(1.8, 3.5, 0, 2.0, 6.2, 3));   // back wall, above the door
    w.boxes.push_back(box(1.8, 2.5, 2.2, 2.0, 3.5, 3)); // lintel
    w.boxes.push_back(box(6.0, 0, 0, 6.2, 6.2, 3));     // the solid wall between the rooms
    w.boxes.push_back(box(1.8, 6.0, 0, 10.0, 6.2, 3));  // top wall up to the goal room's door
    w.boxes.push_back(box(11.0, 6.0, 0, 12.0, 6.2, 3)); // top wall after it
    w.tree = ompl_mav::voxelise(w, 0.1);
    return w;
}

// A serpentine maze, 10 x 10 x 2 m: walls at y = 2, 4, 6, 8 leave a 1.5 m gap at alternate ends.
World maze()
{
    World w;
    w.name = "maze";
    w.lower = Eigen::Vector3d(0, 0, 0);
    w.upper = Eigen::Vector3d(10, 10, 2);
    w.start = Eigen::Vector3d(1, 1, 1);
    w.goal = Eigen::Vector3d(1, 9, 1);
    for (int i = 1; i <= 4; ++i)
    {
        const double y = 2.0 * i;
        if (i % 2 == 1)
            w.boxes.push_back(box(0, y - 0.1, 0, 8.5, y + 0.1, 2));
        else
            w.boxes.push_back(box(1.5, y - 0.1, 0, 10, y + 0.1, 2));
    }
    w.tree = ompl_mav::voxelise(w, 0.1);
    return w;
}

// Two rooms (x < 5 and x > 9) joined by a corridor 1.6 m wide and 2 m high between x = 5 and 9.
World twoRooms()
{
    World w;
    w.name = "two-rooms";
    w.lower = Eigen::Vector3d(0, 0, 0);
    w.upper = Eigen::Vector3d(14, 8, 3);
    w.start = Eigen::Vector3d(2, 7, 1.5);
    w.goal = Eigen::Vector3d(12, 1, 1.5);
    w.boxes.push_back(box(5, 0, 0, 9, 3.2, 3));
    w.boxes.push_back(box(5, 4.8, 0, 9, 8, 3));
    w.boxes.push_back(box(5, 3.2, 2.0, 9, 4.8, 3));
    w.tree = ompl_mav::voxelise(w, 0.1);
    return w;
}

ob::ScopedState<> stateAt(const ob::SpaceInformationPtr& si, const Eigen::Vector3d& p)
{
    ob::ScopedState<> s(si);
    for (int i = 0; i < 3; ++i)
        s[i] = p[i];
    return s;
}

Eigen::Vector3d pos(const ob::State* s)
{
    const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    return {v[0], v[1], v[2]};
}

ob::ProblemDefinitionPtr problem(const ob::SpaceInformationPtr& si, const World& w)
{
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->setStartAndGoalStates(stateAt(si, w.start), stateAt(si, w.goal));
    auto opt = std::make_shared<ob::PathLengthOptimizationObjective>(si);
    opt->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity())); // stop at the first solution
    pdef->setOptimizationObjective(opt);
    return pdef;
}

ob::PlannerTerminationCondition iterationLimit(const AdaptiveRRTstar& planner, std::uint64_t n)
{
    return ob::PlannerTerminationCondition([&planner, n] { return planner.iterations() >= n; });
}

// Every 1 cm of the path, the sphere against the true boxes; also the ends.
void expectValidPath(const World& w, const ob::ProblemDefinitionPtr& pdef)
{
    ASSERT_TRUE(pdef->hasExactSolution());
    const auto& path = *pdef->getSolutionPath()->as<og::PathGeometric>();
    ASSERT_GE(path.getStateCount(), 2u);
    EXPECT_LT((pos(path.getState(0)) - w.start).norm(), 1e-9);
    EXPECT_LT((pos(path.getState(path.getStateCount() - 1)) - w.goal).norm(), 1e-9);
    for (std::size_t i = 1; i < path.getStateCount(); ++i)
    {
        const Eigen::Vector3d a = pos(path.getState(i - 1)), b = pos(path.getState(i));
        const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
        for (int k = 0; k <= steps; ++k)
        {
            const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(k) / steps);
            ASSERT_FALSE(w.sphereCollides(p, kRadius))
                << w.name << " segment " << i << " at " << p.transpose();
        }
    }
}

struct Outcome
{
    bool solved{false};
    bool guideTried{false};
    std::size_t guideLattices{0};
    std::uint64_t iterations{0};
};

Outcome plan(const World& w, ompl_mav::CollisionBackend backend, std::uint64_t budget,
             const std::vector<std::pair<std::string, std::string>>& params = {})
{
    auto si = ompl_mav::makeSpaceInformation(w, kRadius, 0.05, backend);
    auto pdef = problem(si, w);
    AdaptiveRRTstar planner(si);
    for (const auto& [k, v] : params)
        EXPECT_TRUE(planner.params().setParam(k, v)) << k;
    planner.setProblemDefinition(pdef);
    planner.setup();
    planner.solve(iterationLimit(planner, budget));
    Outcome r;
    r.solved = pdef->hasExactSolution();
    r.guideTried = planner.guideTried();
    r.guideLattices = planner.guideLattices().size();
    r.iterations = planner.iterations();
    if (r.solved)
        expectValidPath(w, pdef);
    return r;
}

const std::vector<World>& worlds()
{
    static const std::vector<World> all{doorBehind(), maze(), twoRooms()};
    return all;
}
} // namespace

TEST(GuidePath, FindsAWayThroughTheDoorBehindTheStart)
{
    const World w = doorBehind();
    auto si = ompl_mav::makeSpaceInformation(w, kRadius);
    const auto start = stateAt(si, w.start);
    std::vector<Eigen::Vector3d> path;
    ompl_mav::GuidePath::Stats stats;
    ASSERT_TRUE(ompl_mav::GuidePath::search(*si, start.get(), w.start, w.goal, 0.4, Eigen::Vector3d::Zero(),
                                            1000000, path, &stats));
    ASSERT_GE(path.size(), 3u);
    EXPECT_EQ(path.front(), w.start);
    EXPECT_EQ(path.back(), w.goal);
    // every waypoint between the ends is a free cell centre (the true boxes, brute force)
    for (std::size_t i = 1; i + 1 < path.size(); ++i)
        EXPECT_FALSE(w.sphereCollides(path[i], kRadius)) << path[i].transpose();
    // it goes out through the door behind (x < 2) and round through the top corridor (y > 6.2)
    bool behind = false, top = false;
    for (const auto& p : path)
    {
        behind = behind || p.x() < 1.8;
        top = top || p.y() > 6.2;
    }
    EXPECT_TRUE(behind);
    EXPECT_TRUE(top);
    EXPECT_GT(ompl_mav::GuidePath::length(path), 1.5 * (w.goal - w.start).norm());
    EXPECT_GT(stats.checked, 0u);
    EXPECT_LE(stats.checked, stats.cells);
    // subdivision keeps the points and bounds the pieces
    const auto pieces = ompl_mav::GuidePath::subdivide(path, 1.0);
    EXPECT_NEAR(ompl_mav::GuidePath::length(pieces), ompl_mav::GuidePath::length(path), 1e-9);
    for (std::size_t i = 1; i < pieces.size(); ++i)
        EXPECT_LE((pieces[i] - pieces[i - 1]).norm(), 1.0 + 1e-9);
}

// The OcTree pass judges the cells as the relaxed sphere test does, so both searches find the same way
// (up to cells right at the radius); the relaxed test finds the door on every grid offset.
TEST(GuidePath, OccupancyPassAgreesWithTheRelaxedSphereTest)
{
    const World w = doorBehind();
    {
        auto si = ompl_mav::makeSpaceInformation(w, kRadius, 0.05, ompl_mav::CollisionBackend::Fcl);
        EXPECT_EQ(
            ompl_mav::GuidePath::relaxedOccupancy(
                *ompl_mav::makeSpaceInformation(w, kRadius, 0.05, ompl_mav::CollisionBackend::DistanceField),
                0.3)
                .tree,
            nullptr);
        const auto start = stateAt(si, w.start);
        for (double o : {0.0, 0.1, 0.2})
        {
            const Eigen::Vector3d offset = Eigen::Vector3d::Constant(o);
            const auto test = ompl_mav::GuidePath::relaxedSphereTest(*si, 0.3);
            const auto occupancy = ompl_mav::GuidePath::relaxedOccupancy(*si, 0.3);
            ASSERT_TRUE(test);
            ASSERT_NE(occupancy.tree, nullptr);
            EXPECT_DOUBLE_EQ(occupancy.radius, kRadius - 0.15);
            std::vector<Eigen::Vector3d> a, b;
            ompl_mav::GuidePath::Stats sa, sb;
            ASSERT_TRUE(ompl_mav::GuidePath::search(*si, start.get(), w.start, w.goal, 0.3, offset, 1000000,
                                                    a, &sa, {}, test));
            ASSERT_TRUE(ompl_mav::GuidePath::search(*si, start.get(), w.start, w.goal, 0.3, offset, 1000000,
                                                    b, &sb, {}, test, &occupancy));
            // the same cells but for those right at the radius (FCL's sphere against float leaf boxes)
            EXPECT_NEAR(ompl_mav::GuidePath::length(a), ompl_mav::GuidePath::length(b),
                        0.05 * ompl_mav::GuidePath::length(a))
                << "offset " << o;
            EXPECT_EQ(sb.checked, 0u);
            EXPECT_GT(sa.checked, 0u);
        }
    }
}

TEST(GuidePath, FailsWhenTheGoalIsEnclosedAndWithinItsBudget)
{
    World w = twoRooms();
    w.boxes.push_back(box(5, 3.2, 0, 9, 4.8, 3)); // the corridor walled up
    w.tree = ompl_mav::voxelise(w, 0.1);
    auto si = ompl_mav::makeSpaceInformation(w, kRadius);
    const auto start = stateAt(si, w.start);
    std::vector<Eigen::Vector3d> path;
    ompl_mav::GuidePath::Stats stats;
    EXPECT_FALSE(ompl_mav::GuidePath::search(*si, start.get(), w.start, w.goal, 0.4, Eigen::Vector3d::Zero(),
                                             1000000, path, &stats));
    EXPECT_TRUE(path.empty());
    EXPECT_FALSE(ompl_mav::GuidePath::search(*si, start.get(), w.start, w.goal, 0.4, Eigen::Vector3d::Zero(),
                                             50, path, &stats));
    EXPECT_LE(stats.checked, 50u);
}

TEST(AdaptiveRRTstarIndoor, SolvesIndoorWorldsWithTheGuideFcl)
{
    for (const World& w : worlds())
        for (unsigned seed : {1u, 2u})
        {
            ompl::RNG::setSeed(seed);
            const Outcome r = plan(w, ompl_mav::CollisionBackend::Fcl, 20000);
            EXPECT_TRUE(r.solved) << w.name << " seed " << seed;
            if (w.name != "two-rooms") // there the tree often finds the corridor before it stalls
            {
                EXPECT_TRUE(r.guideTried) << w.name;
                EXPECT_GT(r.guideLattices, 0u) << w.name;
            }
        }
}

TEST(AdaptiveRRTstarIndoor, SolvesIndoorWorldsWithTheGuideDistanceField)
{
    for (const World& w : worlds())
        for (unsigned seed : {3u, 4u, 5u})
        {
            ompl::RNG::setSeed(seed);
            const Outcome r = plan(w, ompl_mav::CollisionBackend::DistanceField, 20000);
            EXPECT_TRUE(r.solved) << w.name << " seed " << seed;
        }
}

TEST(AdaptiveRRTstarIndoor, GuideAtOnceAlsoSolves)
{
    for (const World& w : worlds())
    {
        ompl::RNG::setSeed(6);
        const Outcome r =
            plan(w, ompl_mav::CollisionBackend::DistanceField, 20000, {{"guide_stall_iterations", "0"}});
        EXPECT_TRUE(r.solved) << w.name;
        EXPECT_TRUE(r.guideTried) << w.name;
    }
}

// A guide the caller already has (the Replanner's route) is laid from the first iteration, with no search of
// the planner's own (its stall count is never reached here), and the tree follows it out of the door behind.
TEST(AdaptiveRRTstarIndoor, GivenGuideIsUsedFromTheFirstIteration)
{
    const World w = doorBehind();
    const std::vector<Eigen::Vector3d> given{
        {3.0, 3.0, 1.2}, {1.0, 3.0, 1.2}, {1.0, 7.0, 1.2}, {10.5, 7.0, 1.2}, {10.5, 4.5, 1.2}};
    for (unsigned seed : {7u, 8u, 9u})
    {
        ompl::RNG::setSeed(seed);
        auto si = ompl_mav::makeSpaceInformation(w, kRadius, 0.05, ompl_mav::CollisionBackend::DistanceField);
        auto pdef = problem(si, w);
        AdaptiveRRTstar planner(si);
        planner.setGuideStallIterations(100000);
        planner.setGuidePath(given);
        planner.setProblemDefinition(pdef);
        planner.setup();
        planner.solve(iterationLimit(planner, 20000));
        EXPECT_TRUE(pdef->hasExactSolution()) << "seed " << seed;
        if (pdef->hasExactSolution())
            expectValidPath(w, pdef);
        EXPECT_TRUE(planner.guideTried());
        EXPECT_EQ(planner.guideChecks(), 0u) << "the given guide needs no search";
        ASSERT_EQ(planner.guidePath().size(), given.size() + 2);
        EXPECT_EQ(planner.guidePath().front(), w.start);
        EXPECT_EQ(planner.guidePath()[1], given.front());
        EXPECT_EQ(planner.guidePath().back(), w.goal);
        EXPECT_GT(planner.guideSamples(), 0u);
        // kept by clear(), dropped when set empty
        planner.clear();
        EXPECT_EQ(planner.givenGuidePath().size(), given.size());
        planner.setGuidePath({});
        EXPECT_TRUE(planner.givenGuidePath().empty());
    }
    AdaptiveRRTstar planner(ompl_mav::makeSpaceInformation(w, kRadius));
    EXPECT_THROW(planner.setGuidePath({Eigen::Vector3d(NAN, 0, 0)}), std::invalid_argument);
}

// Probabilistic completeness does not rest on the guide: without it, or with a guide too coarse to find
// anything (a 10 m grid: every cell centre is in a wall or the search fails), the uniform share solves.
TEST(AdaptiveRRTstarIndoor, CompleteWithoutOrWithABrokenGuide)
{
    for (const World& w : worlds())
    {
        ompl::RNG::setSeed(7);
        const Outcome off = plan(w, ompl_mav::CollisionBackend::DistanceField, 200000, {{"guide", "0"}});
        EXPECT_TRUE(off.solved) << w.name;
        EXPECT_FALSE(off.guideTried) << w.name;
        ompl::RNG::setSeed(8);
        const Outcome broken =
            plan(w, ompl_mav::CollisionBackend::DistanceField, 200000,
                 {{"guide_resolution", "10"}, {"guide_radius", "0.1"}, {"guide_stall_iterations", "0"}});
        EXPECT_TRUE(broken.solved) << w.name;
        EXPECT_TRUE(broken.guideTried) << w.name;
    }
}

// Where the start-goal ellipsoid is open the tree keeps approaching the goal and the guide is not built
// (then the run draws exactly what it drew without the guide: the stall counter draws nothing).
TEST(AdaptiveRRTstarIndoor, OpenWorldsRarelyBuildTheGuide)
{
    for (const char* name : {"paper-boxes", "forest"})
    {
        int tried = 0;
        for (unsigned seed = 0; seed < 10; ++seed)
        {
            const World w = ompl_mav::makeWorld(name, seed, 0.2);
            auto si =
                ompl_mav::makeSpaceInformation(w, kRadius, 0.05, ompl_mav::CollisionBackend::DistanceField);
            auto pdef = problem(si, w);
            AdaptiveRRTstar planner(si);
            planner.setProblemDefinition(pdef);
            planner.setup();
            planner.solve(iterationLimit(planner, 20000));
            ASSERT_TRUE(pdef->hasExactSolution());
            tried += planner.guideTried() ? 1 : 0;
        }
        std::printf("%s: guide built in %d of 10 runs\n", name, tried);
        // paper-boxes' tree reaches the goal within a few hundred iterations; forest's stalls more often
        // among the trunks (then the guide is built and the run must still solve, asserted above)
        if (std::string(name) == "paper-boxes")
        {
            EXPECT_LE(tried, 2) << name;
        }
    }
}

// The samples once the guide is built: 95 % from the chain of ellipsoids (each sample within one of them,
// up to the lattice's jitter), 5 % uniform over the bounds; counted by brute force.
TEST(AdaptiveRRTstarIndoor, GuideSamplesFallInTheChainAndTheUniformShareStays)
{
    const World w = doorBehind();
    auto si = ompl_mav::makeSpaceInformation(w, kRadius, 0.05, ompl_mav::CollisionBackend::DistanceField);
    auto pdef = problem(si, w);
    ompl::RNG::setSeed(21);
    AdaptiveRRTstar planner(si);
    planner.setGuideStallIterations(0);
    planner.setProblemDefinition(pdef);
    planner.setup();
    planner.solve(iterationLimit(planner, 50)); // the guide is built in the first iteration
    const auto& chain = planner.guideLattices();
    ASSERT_FALSE(chain.empty());
    const auto inChain = [&](const Eigen::Vector3d& p)
    {
        for (const auto& e : chain)
        {
            const Eigen::Vector3d q = e.toLocal(p);
            const Eigen::Vector3d r = e.semiAxes().array() + e.spacing();
            if ((q.array() / r.array()).matrix().squaredNorm() <= 1.0)
                return true;
        }
        return false;
    };
    // the share of the bounds' volume outside the chain, by brute-force uniform points
    ompl::RNG rng(5);
    const int kVolume = 40000;
    int outsideVolume = 0;
    for (int i = 0; i < kVolume; ++i)
    {
        const Eigen::Vector3d p(rng.uniformReal(w.lower.x(), w.upper.x()),
                                rng.uniformReal(w.lower.y(), w.upper.y()),
                                rng.uniformReal(w.lower.z(), w.upper.z()));
        outsideVolume += inChain(p) ? 0 : 1;
    }
    const double outsideShare = static_cast<double>(outsideVolume) / kVolume;
    ASSERT_GT(outsideShare, 0.2); // the chain is a tube, not the whole space

    ob::State* s = si->allocState();
    const int kSamples = 40000;
    int outside = 0;
    const std::uint64_t before = planner.guideSamples();
    for (int i = 0; i < kSamples; ++i)
    {
        planner.sampleSearchSpace(s);
        EXPECT_TRUE(si->satisfiesBounds(s));
        outside += inChain(pos(s)) ? 0 : 1;
    }
    si->freeState(s);
    // guide samples: 95 % of the draws (binomial, 5 sigma)
    const double n = kSamples;
    const double guideShare = static_cast<double>(planner.guideSamples() - before) / n;
    EXPECT_NEAR(guideShare, 0.95, 5.0 * std::sqrt(0.95 * 0.05 / n));
    // outside the chain: only uniform samples, 5 % x the outside volume share
    const double expected = 0.05 * outsideShare;
    EXPECT_NEAR(outside / n, expected, 5.0 * std::sqrt(expected * (1 - expected) / n) + 0.002);
    // the chain covers the guide path, from start to goal
    for (const auto& p : planner.guidePath())
        EXPECT_TRUE(inChain(p)) << p.transpose();
}

TEST(AdaptiveRRTstarIndoor, ParametersAreDeclaredAndForwarded)
{
    const World w = twoRooms();
    auto si = ompl_mav::makeSpaceInformation(w, kRadius);
    AdaptiveRRTstar planner(si);
    std::string v;
    ASSERT_TRUE(planner.params().getParam("guide", v));
    EXPECT_EQ(v, "1");
    ASSERT_TRUE(planner.params().getParam("guide_resolution", v));
    ASSERT_TRUE(planner.params().getParam("guide_radius", v));
    ASSERT_TRUE(planner.params().getParam("guide_stall_iterations", v));
    EXPECT_EQ(v, "1024");
    EXPECT_FALSE(planner.params().setParam("guide_resolution", "0"));
    EXPECT_FALSE(planner.params().setParam("guide_radius", "-1"));
    ompl_mav::MultiRRTstar multi(si, 2);
    multi.params().setParam("guide_resolution", "0.25");
    multi.setProblemDefinition(problem(si, w));
    multi.setup();
    for (const auto& inst : multi.instances())
        EXPECT_DOUBLE_EQ(inst->as<AdaptiveRRTstar>()->getGuideResolution(), 0.25);
}

// Extreme bounds, cell sizes and points (a fuzz finding: a float-to-int overflow laying out the grid):
// the search stays bounded and defined (UBSan checks the casts in the sanitizer build), and the guide's
// subdivision caps its pieces.
TEST(GuidePath, ExtremeBoundsAndResolutionsStayBounded)
{
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds bounds(3);
    bounds.setLow(-1e300);
    bounds.setHigh(1e300);
    space->setBounds(bounds);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([](const ob::State*) { return true; });
    si->setup();
    const auto start = stateAt(si, Eigen::Vector3d(0, 0, 0));
    std::vector<Eigen::Vector3d> path;
    const Eigen::Vector3d far(1e299, -1e299, 5e298);
    for (const double res : {1e-300, 1.0, 1e299})
        ompl_mav::GuidePath::search(*si, start.get(), Eigen::Vector3d::Zero(), far, res,
                                    Eigen::Vector3d::Zero(), 200, path);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(ompl_mav::GuidePath::search(*si, start.get(), Eigen::Vector3d(nan, 0, 0), far, 1.0,
                                             Eigen::Vector3d::Zero(), 200, path));
    EXPECT_TRUE(path.empty());
    bounds.setLow(-1.7e308);
    bounds.setHigh(1.7e308); // the extent overflows to infinity
    space->setBounds(bounds);
    EXPECT_FALSE(ompl_mav::GuidePath::search(*si, start.get(), Eigen::Vector3d::Zero(), far, 1.0,
                                             Eigen::Vector3d::Zero(), 200, path));
    // With an OcTree's occupancy: the bounds grown by the radius must not overflow OctoMap's keys.
    bounds.setLow(-1e300);
    bounds.setHigh(1e300);
    space->setBounds(bounds);
    World w = doorBehind();
    w.tree = ompl_mav::voxelise(w, 0.2);
    ompl_mav::GuidePath::Occupancy occupancy{w.tree.get(), 0.3};
    occupancy.avoid.emplace_back(Eigen::Vector3d(1e300, 0, 0), 1e300);
    ompl_mav::GuidePath::search(*si, start.get(), Eigen::Vector3d::Zero(), far, 1.0, Eigen::Vector3d::Zero(),
                                200, path, nullptr, {}, {}, &occupancy);
    const auto pieces = ompl_mav::GuidePath::subdivide({Eigen::Vector3d::Zero(), far}, 1e-300);
    EXPECT_EQ(pieces.size(), std::size_t{1} + (1u << 20));
}
