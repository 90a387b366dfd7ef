"""The module's results equal the C++ API's on the same seed: python_reference (python/tests/reference.cpp)
makes the same calls through the library and prints the path, its cost and the trajectory's samples."""
import os
import subprocess

import numpy as np
import pytest

import ompl_mav

REFERENCE = os.environ.get("OMPL_MAV_REFERENCE", "")


def reference(world, seed, resolution, iterations, rng_seed, rate):
    args = [REFERENCE, world, str(seed), str(resolution), str(iterations), str(rng_seed), str(rate)]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout.splitlines()
    rows = {"cost": [], "waypoint": [], "sample": []}
    for line in out:
        key, *values = line.split()
        rows[key].append([float(v) for v in values])
    return rows["cost"][0][0], np.array(rows["waypoint"]), np.array(rows["sample"])


@pytest.mark.skipif(not os.path.exists(REFERENCE), reason="python_reference not built (OMPL_MAV_REFERENCE)")
@pytest.mark.parametrize("name,seed,resolution", [("paper-boxes", 0, 0.1), ("forest", 2, 0.2)])
def test_plan_and_trajectory_equal_the_cpp_api(name, seed, resolution):
    cost, waypoints, samples = reference(name, seed, resolution, 300, 7, 20.0)
    world = ompl_mav.World.generate(name, seed=seed, resolution=resolution)
    result = ompl_mav.plan(world, planner="AdaptiveRRTstar", iterations=300, seed=7,
                           objective="clearance", safety=0.1, clearance_weight=10.0)
    assert result.path.shape == waypoints.shape
    np.testing.assert_array_equal(result.path, waypoints)
    assert result.cost == cost
    t, p, v, _ = ompl_mav.Trajectory(result.path, world=world).sample(20.0)
    np.testing.assert_array_equal(np.column_stack([t, p, v]), samples)
