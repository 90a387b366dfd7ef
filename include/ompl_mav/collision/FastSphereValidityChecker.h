#pragma once

#include <ompl_mav/collision/DistanceField.h>
#include <ompl_mav/collision/OctoMapValidityChecker.h>

#include <memory>

namespace ompl_mav
{

/**
 * The fast path for sphere vehicles: validity from distances, not from FCL. A state is valid when the
 * distance from the sphere's centre to the nearest occupied voxel box exceeds the radius (m). The
 * DistanceField's O(1) lower bound decides almost every query; only states within about one voxel
 * diagonal of the radius ask the field's exact bit-grid search (the OcTree search where that would leave
 * the grid), so answers equal FCL's up to FCL's contact tolerance at the surface. clearance() stays exact
 * (distance minus radius).
 *
 * It is an OctoMapValidityChecker (same constructor data, same unknown-space setting, same counters), so
 * everything that works with the FCL checker works with this one; choose it for the whole pipeline with
 * makeSpaceInformation's CollisionBackend. Thread-safe: queries only read.
 */
class FastSphereValidityChecker : public OctoMapValidityChecker
{
public:
    /** Builds the distance field over the space's bounds grown by radius + 1 m. */
    FastSphereValidityChecker(const ompl::base::SpaceInformationPtr& si,
                              std::shared_ptr<const octomap::OcTree> tree, double robotRadius);

    /** From the field's bounds, exact in the band where they straddle `radius`; with unknown space
     *  counted as occupied (not in the field) the FCL query answers. */
    bool sphereFree(const Eigen::Vector3d& centre, double radius) const override;

    /** Exact clearance: the distance from the centre to the nearest occupied voxel box minus the radius
     *  (m), from the field's bit grid near surfaces and the OcTree search elsewhere. */
    double clearance(const ompl::base::State* state) const override;

    /** The exact distance (m) from p to the nearest occupied voxel box (0 inside, +inf with none): equal to
     *  OctoMapValidityChecker::centreDistance, faster near obstacles. */
    double exactCentreDistance(const Eigen::Vector3d& p) const override;

    /** Clearance (m) of the sphere at p from the field alone: never above the exact clearance. */
    double clearanceLowerBound(const Eigen::Vector3d& p) const
    {
        return field_->lowerBound(p) - robotRadius();
    }

    const DistanceField& field() const { return *field_; }
    std::shared_ptr<const DistanceField> distanceField() const override { return field_; }

private:
    std::shared_ptr<const DistanceField> field_;
};

} // namespace ompl_mav
