#!/usr/bin/python3
"""Plans, smooths and fits a trajectory on a generated world with the ompl_mav module, and draws a 3-D
matplotlib figure to a PNG: the obstacles, MultiRRTstar's candidate paths, the iLQR-smoothed path and
the B-spline trajectory coloured by speed.

    PYTHONPATH=build/python examples/python/plan_and_plot.py [--world paper-boxes] [--seed 0] [--output plan.png]
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402

import ompl_mav  # noqa: E402


def box_faces(lo, hi):
    """The six faces of the box [lo, hi] as polygons."""
    x = [[lo[0], hi[0]][i] for i in (0, 1, 1, 0)]
    y = [[lo[1], hi[1]][i] for i in (0, 0, 1, 1)]
    faces = [[(x[i], y[i], z) for i in range(4)] for z in (lo[2], hi[2])]
    for i in range(4):
        j = (i + 1) % 4
        faces.append([(x[i], y[i], lo[2]), (x[j], y[j], lo[2]), (x[j], y[j], hi[2]), (x[i], y[i], hi[2])])
    return faces


def draw_obstacles(ax, world):
    """Boxes as translucent solids, pillars as lines on their axes, a loaded map's voxels as points."""
    faces = [f for lo, hi in world.boxes for f in box_faces(lo, hi)]
    if faces:
        ax.add_collection3d(Poly3DCollection(faces, facecolor="0.6", edgecolor="0.45", linewidth=0.2, alpha=0.18))
    for cx, cy, r, z0, z1 in world.cylinders:
        ax.plot([cx, cx], [cy, cy], [z0, z1], color="0.5", linewidth=max(1.0, 8 * r), alpha=0.5)
    if not faces and len(world.cylinders) == 0:
        voxels = world.occupied_voxels()[:: 20]
        ax.scatter(*voxels.T, s=1, color="0.5", alpha=0.3)


def draw_trajectory(fig, ax, p, v):
    """The trajectory's samples as a line coloured by speed, with a colour bar."""
    speed = np.linalg.norm(v, axis=1)
    segments = np.stack([p[:-1], p[1:]], axis=1)
    line = Line3DCollection(segments, cmap="viridis", linewidth=1.8)
    line.set_array(0.5 * (speed[:-1] + speed[1:]))
    ax.add_collection3d(line)
    fig.colorbar(line, ax=ax, shrink=0.6, pad=0.08, label="trajectory speed (m/s)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="paper-boxes")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--time", type=float, default=0.5, help="planning time (s)")
    parser.add_argument("--output", default="plan.png")
    args = parser.parse_args()

    world = ompl_mav.World.generate(args.world, seed=args.seed)
    result = ompl_mav.plan(world, planner="MultiRRTstar", time=args.time, instances=2, seed=1)
    smoothed = ompl_mav.smooth(world, result.path, safety=0.1)
    trajectory = ompl_mav.Trajectory(smoothed.path, v_max=2.0, a_max=3.0, world=world, safety=0.1)
    t, p, v, a = trajectory.sample(20.0)
    print(f"{result.planner}: {result.status}, cost {result.cost:.2f}, clearance {result.clearance:.3f} m; "
          f"trajectory {trajectory.duration:.1f} s, |v| <= {trajectory.bounds['velocity']:.2f} m/s")

    fig = plt.figure(figsize=(6.4, 5.2), dpi=90)
    ax = fig.add_subplot(projection="3d")
    draw_obstacles(ax, world)
    for c in result.candidates:
        ax.plot(*c.path.T, color="#4c72b0", linewidth=1, alpha=0.6, linestyle="-" if c.selected else "--",
                label=f"candidate {c.instance}" + (" (selected)" if c.selected else ""))
    ax.plot(*smoothed.path.T, color="#ff7f0e", linewidth=4, alpha=0.5, label="iLQR smoothed")
    draw_trajectory(fig, ax, p, v)
    ax.scatter(*world.start, color="black", s=30, label="start")
    ax.scatter(*world.goal, color="#d62728", s=40, label="goal")
    lower, upper = world.bounds
    ax.set(xlim=(lower[0], upper[0]), ylim=(lower[1], upper[1]), zlim=(lower[2], upper[2]),
           xlabel="x (m)", ylabel="y (m)", zlabel="z (m)")
    ax.set_box_aspect(upper - lower)
    ax.set_title(f"{world.name} seed {world.seed}: {result.planner}, {len(result.candidates)} candidates")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.output)
    print(f"picture: {args.output}")


if __name__ == "__main__":
    main()
