"""What the cheap physics options buy: raw rollout cost of ANYmal C per variant.

    python benchmarks/sim_options.py [--envs 256] [--steps 40]

Every variant runs the same standing-with-noisy-targets workload through the
batched C rollout (``MujocoCpuBackend.rollout_raw``). Cost is reported per
physics step and per simulated second (which is what dt changes).
"""

from __future__ import annotations

import argparse

import numpy as np

from resnav.bench.sim_throughput import SUBSTEPS, measure
from resnav.robot import RobotConfig
from resnav.sim import PhysicsConfig, build_world
from resnav.terrain.grid import HeightGrid

VARIANTS: dict[str, tuple[RobotConfig, PhysicsConfig]] = {
    "default (implicitfast, Newton 10/6, elliptic, noslip 3)": (RobotConfig(), PhysicsConfig()),
    "noslip 0 (feet creep)": (RobotConfig(), PhysicsConfig(noslip_iterations=0)),
    "Newton 4/4 iterations": (RobotConfig(), PhysicsConfig(iterations=4, ls_iterations=4)),
    "CG solver": (RobotConfig(), PhysicsConfig(solver="cg")),
    "PGS solver": (RobotConfig(), PhysicsConfig(solver="pgs")),
    "Euler integrator": (RobotConfig(), PhysicsConfig(integrator="euler")),
    "pyramidal cone": (RobotConfig(), PhysicsConfig(cone="pyramidal")),
    "self-collision on": (RobotConfig(self_collision=True), PhysicsConfig()),
    "dt 0.0025": (RobotConfig(), PhysicsConfig(timestep=0.0025)),
}


def rough_grid(size: float = 40.0, resolution: float = 0.04) -> HeightGrid:
    """Smooth hills (a product of sines, 8 cm amplitude) for the heightfield variant."""
    n = round(size / resolution) + 1
    x = np.linspace(0, size, n)
    heights = 0.08 * np.sin(x[:, None] / 1.3) * np.cos(x[None, :] / 1.7)
    return HeightGrid(heights, resolution, (-size / 2, -size / 2))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=256)
    parser.add_argument("--steps", type=int, default=40)
    args = parser.parse_args()

    rows = []
    for name, (robot, physics) in VARIANTS.items():
        raw, _, threads = measure(build_world(robot=robot, physics=physics), args.envs, None, args.steps)
        rows.append((name, raw, threads, physics.timestep))
    grid = rough_grid()
    for name, physics in (("", PhysicsConfig()), (", pyramidal", PhysicsConfig(cone="pyramidal"))):
        raw, _, threads = measure(build_world(terrain=grid, physics=physics), args.envs, None, args.steps)
        rows.append((f"heightfield {grid.shape[0]}x{grid.shape[1]} at 4 cm (smooth hills){name}", raw, threads, 0.005))

    base_us = 1e6 * rows[0][2] / rows[0][1]
    print(f"ANYmal C, {args.envs} envs x {SUBSTEPS} substeps x {args.steps} steps, raw rollout, best of 3")
    print("| variant | physics steps/s | us/step/core | us per simulated s per env | vs default |")
    print("|---|---:|---:|---:|---:|")
    for name, raw, threads, dt in rows:
        us = 1e6 * threads / raw
        print(f"| {name} | {raw:,.0f} | {us:.1f} | {us / dt:,.0f} | {us / base_us:.2f}x |")


if __name__ == "__main__":
    main()
