#!/usr/bin/python3
"""Flies the closed loop (depth camera, OctoMap, receding-horizon replanner, PD regulator) in a generated
world with the ompl_mav module and plots the vehicle's speed and clearance over time to a PNG.

    PYTHONPATH=build/python examples/python/fly_and_plot.py [--world forest] [--seed 0] [--output flight.png]
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ompl_mav  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="forest", choices=["forest", "paper-boxes"])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--goal", type=float, nargs=3, help="goal (m; default the world's)")
    parser.add_argument("--odometry-noise", type=float, default=0.0, help="odometry noise std dev (m)")
    parser.add_argument("--output", default="flight.png")
    args = parser.parse_args()

    world = ompl_mav.World.generate(args.world, seed=args.seed)
    summary, samples = ompl_mav.fly(world, goal=args.goal, faults={"odometry_noise": args.odometry_noise})
    print(f"{world.name} seed {world.seed}: reached {summary['reached']}, {summary['collisions']} collisions, "
          f"min clearance {summary['min_clearance']:.2f} m, {summary['flight_time']:.1f} s, "
          f"{summary['replans']} replans")

    t = samples["t"]
    speed = np.linalg.norm(samples["velocity"], axis=1)
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 5), dpi=100)
    top.plot(t, speed, color="#1f77b4")
    top.set_ylabel("speed (m/s)")
    top.set_title(f"{world.name} seed {world.seed}: " + ("reached" if summary["reached"] else "not reached"))
    bottom.plot(t, samples["clearance"], color="#d62728", label="vehicle to the true obstacles")
    bottom.plot(t, samples["desired_clearance"], color="#ff7f0e", linewidth=0.8, label="desired position")
    bottom.axhline(0.0, color="black", linewidth=0.8)
    bottom.set(xlabel="time (s)", ylabel="clearance (m)")
    bottom.legend(fontsize=8)
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.output)
    print(f"picture: {args.output}")


if __name__ == "__main__":
    main()
