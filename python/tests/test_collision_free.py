"""Every path the module returns is collision-free by brute force over the voxel array at 1 cm."""
import numpy as np
import pytest

import ompl_mav
from conftest import RADIUS, assert_collision_free


@pytest.mark.parametrize("checker", ["fcl", "distance-field"])
def test_multirrtstar_path_and_candidates(boxes, checker):
    result = ompl_mav.plan(boxes, planner="MultiRRTstar", time=1.0, checker=checker, instances=2)
    assert result.solved and result.path.shape[1] == 3
    assert np.allclose(result.path[0], boxes.start) and len(result.candidates) == 2
    assert sum(c.selected for c in result.candidates) == 1
    for candidate in result.candidates:
        assert_collision_free(boxes, candidate.path)
    assert_collision_free(boxes, result.path)


# Seeded and stopped after a number of iterations: the same plan whatever the machine's load.
@pytest.mark.parametrize("planner,iterations", [("AdaptiveRRTstar", 1000), ("rrtstar", 1000), ("bitstar", 3000)])
def test_single_planners(forest, planner, iterations):
    result = ompl_mav.plan(forest, planner=planner, time=60.0, iterations=iterations, seed=5, objective="length")
    assert result.exact, result.status
    assert np.allclose(result.path[0], forest.start) and np.allclose(result.path[-1], forest.goal)
    assert_collision_free(forest, result.path)


def test_smoothed_path_and_trajectory(boxes):
    result = ompl_mav.plan(boxes, planner="MultiRRTstar", time=1.0, instances=2, seed=3)
    assert result.solved, result.status
    smoothed = ompl_mav.smooth(boxes, result.path, safety=0.1, time=1.0)
    assert smoothed.path.shape[1] == 3 and len(smoothed.states) == len(smoothed.controls)
    for states, controls in zip(smoothed.states, smoothed.controls):
        assert states.shape == (len(controls) + 1, 12) and controls.shape[1] == 4
    assert_collision_free(boxes, smoothed.path)
    trajectory = ompl_mav.Trajectory(smoothed.path, v_max=2.0, a_max=3.0, world=boxes, safety=0.1)
    t, p, v, a = trajectory.sample(250.0)  # at most 2 m/s: samples 8 mm apart
    assert t.shape == (len(p),) and p.shape == v.shape == a.shape == (len(t), 3)
    assert np.linalg.norm(v, axis=1).max() <= trajectory.bounds["velocity"] + 1e-9 <= 2.0 + 1e-9
    assert np.linalg.norm(a, axis=1).max() <= trajectory.bounds["acceleration"] + 1e-9 <= 3.0 + 1e-9
    assert_collision_free(boxes, p, step=1.0)  # the samples themselves
