"""Shared fixtures of the ompl_mav module's tests: small worlds and the brute-force collision check."""
import numpy as np
import pytest

import ompl_mav

RADIUS = 0.3


@pytest.fixture(scope="session")
def boxes():
    """paper-boxes seed 0 at 0.1 m (the default world of mav_plan)."""
    return ompl_mav.World.generate("paper-boxes", seed=0, resolution=0.1)


@pytest.fixture(scope="session")
def forest():
    """forest seed 1 at 0.2 m: a second kind of world, cheap to check by brute force."""
    return ompl_mav.World.generate("forest", seed=1, resolution=0.2)


def densify(path, step=0.01):
    """The polyline `path` (N, 3) sampled at most `step` m apart, its waypoints included."""
    points = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        s = np.arange(1, n + 1)[:, None] / n
        points.append(a + s * (b - a))
    return np.concatenate(points)


def voxel_distance(points, voxels, edge):
    """Least distance (m) from each point to any of the voxel cubes (centres `voxels`, edge `edge`),
    by brute force over the voxels near the points' bounding box."""
    reach = RADIUS + edge
    near = np.all((voxels >= points.min(0) - reach) & (voxels <= points.max(0) + reach), axis=1)
    cubes = voxels[near]
    if len(cubes) == 0:
        return np.full(len(points), np.inf)
    out = np.empty(len(points))
    for i in range(0, len(points), 256):
        d = np.abs(points[i : i + 256, None, :] - cubes[None, :, :]) - edge / 2
        out[i : i + 256] = np.linalg.norm(np.maximum(d, 0.0), axis=2).min(1)
    return out


def assert_collision_free(world, path, radius=RADIUS, step=0.01):
    """Every point of `path` (N, 3) at `step` m keeps at least `radius` from every occupied voxel."""
    voxels = world.occupied_voxels()
    dense = densify(np.asarray(path), step)
    for i in range(0, len(dense), 200):
        chunk = dense[i : i + 200]
        d = voxel_distance(chunk, voxels, world.resolution)
        worst = int(np.argmin(d))
        assert d[worst] >= radius - 1e-9, f"point {chunk[worst]} is {d[worst]:.4f} m from a voxel"
