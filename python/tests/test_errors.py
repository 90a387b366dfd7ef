"""Bad inputs raise the right Python exception with the library's message, never a crash."""
import math

import numpy as np
import pytest

import ompl_mav


@pytest.mark.parametrize("start,message", [
    ([1.0, 1.0], r"start: expected shape \(3,\), got \(2,\)"),
    (np.zeros((2, 3)), r"start: expected shape \(3,\), got \(2, 3\)"),
    ([1.0, math.nan, 1.0], r"start: every coordinate must be finite"),
    ([1.0, math.inf, 1.0], r"start: every coordinate must be finite"),
    (np.array(["a", "b", "c"]), r"start: expected a numeric array .* got dtype <U1"),
    (np.array([1 + 2j, 1, 1]), r"start: expected a numeric array .* got dtype complex128"),
    ("abc", r"start: expected a numeric array"),
])
def test_bad_points(boxes, start, message):
    with pytest.raises(ValueError, match=message):
        ompl_mav.plan(boxes, start, planner="AdaptiveRRTstar", time=0.05)


def test_start_or_goal_in_collision_or_outside(boxes):
    inside = boxes.occupied_voxels()[0]
    with pytest.raises(ValueError, match=r"plan: start .* is inside an obstacle"):
        ompl_mav.plan(boxes, inside, time=0.05)
    with pytest.raises(ValueError, match=r"plan: goal .* is outside the world's bounds"):
        ompl_mav.plan(boxes, goal=[25.0, 1.0, 1.0], time=0.05)


@pytest.mark.parametrize("kwargs,message", [
    ({"planner": "nosuch"}, r"unknown planner 'nosuch' \(known: rrtstar"),
    ({"checker": "lidar"}, r"lidar"),
    ({"time": -1.0}, r"time must be finite and > 0"),
    ({"time": math.nan}, r"time must be finite and > 0"),
    ({"radius": 0.0}, r"radius must be finite and > 0"),
    ({"objective": "speed"}, r"speed"),
    ({"seed": 0}, r"seed must be > 0"),
    ({"planner": "AdaptiveRRTstar", "no_such_param": 1}, r"key 'no_such_param'"),
])
def test_bad_plan_arguments(boxes, kwargs, message):
    with pytest.raises(ValueError, match=message):
        ompl_mav.plan(boxes, **{"time": 0.05, **kwargs})


@pytest.mark.parametrize("path,message", [
    (np.zeros((1, 3)), r"path: expected shape \(N, 3\) with N >= 2, got \(1, 3\)"),
    (np.zeros((4, 2)), r"path: expected shape \(N, 3\) with N >= 2, got \(4, 2\)"),
    (np.zeros(3), r"path: expected shape \(N, 3\) with N >= 2, got \(3,\)"),
    ([[1, 1, 1], [2, math.nan, 2]], r"path: every coordinate must be finite"),
])
def test_bad_paths(boxes, path, message):
    with pytest.raises(ValueError, match=message):
        ompl_mav.smooth(boxes, path)
    with pytest.raises(ValueError, match=message):
        ompl_mav.Trajectory(path)


def test_bad_trajectory_limits_and_unfittable_path(boxes):
    with pytest.raises(ValueError, match=r"v_max must be finite and > 0"):
        ompl_mav.Trajectory([[0, 0, 0], [1, 0, 0]], v_max=0.0)
    with pytest.raises(ValueError, match=r"j_max"):
        ompl_mav.Trajectory([[0, 0, 0], [1, 0, 0]], j_max=-1.0)
    through_a_box = np.array([boxes.start, boxes.goal])  # the straight line hits boxes
    with pytest.raises(RuntimeError):
        ompl_mav.Trajectory(through_a_box, world=boxes)


def test_worlds_and_maps(tmp_path):
    with pytest.raises(ValueError, match=r"unknown world|nowhere"):
        ompl_mav.World.generate("nowhere")
    with pytest.raises(FileNotFoundError, match=r"no such file: '.*missing.bt'"):
        ompl_mav.World.load(str(tmp_path / "missing.bt"))
    corrupt = tmp_path / "corrupt.bt"
    corrupt.write_bytes(b"# Octomap OcTree binary file\nthis is not a tree\n")
    with pytest.raises(OSError, match=r"corrupt.bt") as error:
        ompl_mav.World.load(str(corrupt))
    assert not isinstance(error.value, FileNotFoundError)
    loaded_without_start = None
    with pytest.raises(OSError):
        loaded_without_start = ompl_mav.World.load(str(tmp_path))  # a directory
    assert loaded_without_start is None


def test_fly_and_benchmark_arguments(boxes, tmp_path):
    with pytest.raises(ValueError, match=r"faults: unknown key 'wind'"):
        ompl_mav.fly(boxes, faults={"wind": 1.0})
    with pytest.raises(ValueError, match=r"must be given together"):
        ompl_mav.fly(boxes, faults={"dropout_length": 1.0})
    with pytest.raises(FileNotFoundError):
        ompl_mav.benchmark(str(tmp_path / "none.cfg"))
    bad = tmp_path / "bad.cfg"
    bad.write_text("[problem]\nworld = nowhere\n")
    with pytest.raises(ValueError, match=r"bad.cfg:\d+"):
        ompl_mav.benchmark(str(bad))
