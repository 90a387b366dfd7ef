#pragma once

#include <ompl/base/StateValidityChecker.h>

#include <Eigen/Geometry>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

namespace octomap
{
class OcTree;
}
namespace fcl
{
template <typename S> class CollisionGeometry;
using CollisionGeometryd = CollisionGeometry<double>;
} // namespace fcl

namespace ompl_mav
{
class DistanceField;

/**
 * State validity against an OctoMap through FCL: a state is valid when it is inside the space's bounds,
 * every value is finite, and the vehicle geometry (a sphere of `robotRadius` m by default, or any FCL
 * geometry, placed at the state's position and, in SE3, orientation) touches no occupied voxel.
 * Unknown space is free by default (setUnknownIsOccupied changes that).
 *
 * Works on RealVectorStateSpace(3) and SE3StateSpace. Thread-safe: isValid and clearance only read
 * shared data, so any number of planners may call them at once.
 *
 * clearance() is the distance (m) from the vehicle's surface to the nearest occupied voxel box, <= 0 in
 * collision. For a sphere it is computed exactly by a branch-and-bound search over the OcTree (point to
 * voxel box, minus the radius): FCL distance costs ~260 us a call and is wrong for some shape pairs
 * against OcTrees in FCL 0.7 (fcl #639, #640). Other geometries use FCL distance.
 *
 * Motion checks: installed in a SpaceInformation of one's own, the checker leaves OMPL's motion validator
 * alone. OMPL's default DiscreteMotionValidator samples motions every state validity checking resolution
 * x the space's maximum extent (1 % by default: 0.35 m in a 20 m cube), far enough apart for the vehicle to
 * pass into an obstacle between two samples. The first isValid call therefore checks the space's motion
 * validator and, when it is OMPL's discrete one sampling farther apart than kSafeMotionSpacing (m) or the
 * radius, logs an OMPL warning naming the spacing, the depth the sphere can reach into an obstacle and the
 * largest safe resolution. makeSpaceInformation installs ConservativeMotionValidator (or, with the distance
 * field, ClearanceMotionValidator), which have no such gap.
 */
class OctoMapValidityChecker : public ompl::base::StateValidityChecker
{
public:
    OctoMapValidityChecker(const ompl::base::SpaceInformationPtr& si,
                           std::shared_ptr<const octomap::OcTree> tree, double robotRadius);
    OctoMapValidityChecker(const ompl::base::SpaceInformationPtr& si,
                           std::shared_ptr<const octomap::OcTree> tree,
                           std::shared_ptr<fcl::CollisionGeometryd> geometry);
    ~OctoMapValidityChecker() override;

    bool isValid(const ompl::base::State* state) const override;
    double clearance(const ompl::base::State* state) const override;

    /** isValid with the sphere grown by `inflation` (m); for sphere vehicles only (throws otherwise).
     *  Motion checking and safety checks use it to stay conservative between samples. */
    bool isValidInflated(const ompl::base::State* state, double inflation) const;

    /** Whether a sphere of `radius` (m) at `centre` touches no occupied voxel (nor unknown space, when that
     *  counts as occupied); bounds are not checked. The one query every sphere check goes through, so a
     *  subclass answers it from other data (FastSphereValidityChecker). Counts as a collision check. */
    virtual bool sphereFree(const Eigen::Vector3d& centre, double radius) const;

    /** The vehicle's position (m) in a state of this space. */
    Eigen::Vector3d position(const ompl::base::State* state) const;

    /** Whether unknown (never observed) space counts as occupied. Default false. Not thread-safe to change
     *  while planners run. */
    void setUnknownIsOccupied(bool occupied) { unknownIsOccupied_ = occupied; }
    bool unknownIsOccupied() const { return unknownIsOccupied_; }

    /** Sphere radius (m) for sphere vehicles; the radius of a bounding sphere otherwise. */
    double robotRadius() const { return radius_; }
    bool isSphere() const { return isSphere_; }
    const octomap::OcTree& tree() const { return *tree_; }
    std::shared_ptr<const octomap::OcTree> treePtr() const { return tree_; }

    /** Number of collision queries (isValid, isValidInflated) answered since construction or reset. */
    std::uint64_t collisionChecks() const;
    void resetCounters();

    /** Exact distance (m) from the vehicle's centre to the nearest occupied voxel box (+inf if none):
     *  an OcTree branch-and-bound search, ~5 us at 0.1 m. */
    double centreDistance(const Eigen::Vector3d& p) const;

    /** The same distance as centreDistance (m), by what is fastest for this checker: the OcTree search
     *  here, the distance field's bit grid near surfaces in FastSphereValidityChecker. */
    virtual double exactCentreDistance(const Eigen::Vector3d& p) const { return centreDistance(p); }

    /** The distance field behind the sphere queries, null when the checker has none (this class). Users
     *  that can work from a field (ClearanceObjective, GuidePath) ask for it instead of the checker's class.
     */
    virtual std::shared_ptr<const DistanceField> distanceField() const { return nullptr; }

    /** Largest spacing (m) of OMPL's discrete motion samples that the first isValid call accepts without a
     *  warning (also capped by the radius): the default step of ConservativeMotionValidator. */
    static constexpr double kSafeMotionSpacing = 0.05;

    /** The warning the first isValid call logs for `si`'s motion validator, or empty when it needs none
     *  (not OMPL's DiscreteMotionValidator, or sampling within kSafeMotionSpacing and the radius). */
    std::string motionResolutionWarning() const;

    /** The space's validity checker as an OctoMapValidityChecker; null when it is another class (or none). */
    static const OctoMapValidityChecker* of(const ompl::base::SpaceInformation& si);

protected:
    bool inBoundsAndFinite(const ompl::base::State* state) const;
    /** Counts one collision query in the calling thread's shard of the counter, so that up to 16 threads
     *  sharing one checker (ParallelPlan's instances) write different cache lines. With one shared
     *  counter a second thread added no distance-field isValid throughput (docs/collision.md). */
    void countCheck() const { checks_[counterShard()].value.fetch_add(1, std::memory_order_relaxed); }

private:
    Eigen::Isometry3d pose(const ompl::base::State* state) const;
    bool collides(const fcl::CollisionGeometryd& geometry, const Eigen::Isometry3d& pose) const;
    bool touchesUnknown(const Eigen::Vector3d& centre, double radius) const;
    void init();

    std::shared_ptr<const octomap::OcTree> tree_;
    std::shared_ptr<fcl::CollisionGeometryd> geometry_;
    std::shared_ptr<fcl::CollisionGeometryd> fclTree_;
    double radius_{0.0};
    bool isSphere_{false};
    bool isSE3_{false};
    bool unknownIsOccupied_{false};
    // Per-thread shards of the collision-query counter, one cache line each (see countCheck).
    struct alignas(64) CounterShard
    {
        std::atomic<std::uint64_t> value{0};
    };
    static constexpr std::size_t kCounterShards = 16;
    /** The calling thread's shard: threads are given shards round-robin when they first count. */
    static std::size_t counterShard()
    {
        static std::atomic<std::size_t> next{0};
        thread_local const std::size_t shard = next.fetch_add(1, std::memory_order_relaxed) % kCounterShards;
        return shard;
    }
    mutable std::array<CounterShard, kCounterShards> checks_{};
    mutable std::once_flag motionResolutionChecked_;
};

} // namespace ompl_mav
