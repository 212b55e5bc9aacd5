"""Per-robot cost of one Planner step (fields + RMP) on the 8 m perceived map, and of extracting it.

    taskset -c 1 python benchmarks/bench_planner.py [--robots 100] [--repeats 5]

Robots stand at random points between start and target of an obstacle test course (one robot
per lane, 50 % of the features visible). For each map spec the script extracts the maps of all
robots at once (``TraversabilityMap``, reported per robot), then times each robot's step alone:
``build_fields`` (SDF + geodesic field, the latter at full and at half resolution) and the
controller (motion policies + least squares). Prints p50 / p99 over robots x repeats of wall
and thread CPU time, in milliseconds, and the machine's load average.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
import torch

from resnav.planner import FieldConfig, RmpController, build_fields
from resnav.terrain import PLANNER_MAP, CourseConfig, MapSpec, TraversabilityMap, build_course, draw_visibility

SPECS = {
    "200 x 4 cm": PLANNER_MAP,
    "100 x 8 cm, pool 1": MapSpec(100, 0.08, 1),
    "100 x 8 cm, pool 2": MapSpec(100, 0.08, 2),
}


def percentiles(wall: list[float], cpu: list[float]) -> str:
    """``p50 w (c)  p99 w (c)`` in ms, wall and CPU time."""
    w, c = np.asarray(wall) * 1e3, np.asarray(cpu) * 1e3
    return " ".join(f"p{q} {np.percentile(w, q):.3f} ({np.percentile(c, q):.3f})" for q in (50, 99))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    torch.set_num_threads(1)

    course = build_course(CourseConfig(num_lanes=args.robots))
    gen = torch.Generator().manual_seed(0)
    starts, targets = torch.as_tensor(course.starts).float(), torch.as_tensor(course.targets).float()
    progress = torch.rand(args.robots, 1, generator=gen) * 0.8
    pos = starts + progress * (targets - starts)
    yaw = (torch.rand(args.robots, generator=gen) - 0.5) * 1.0
    visible = draw_visibility(args.robots, course.terrain.num_features, 0.5, generator=gen)
    d = (targets - pos)[:, :2].double().numpy()
    c, s = np.cos(yaw.double().numpy()), np.sin(yaw.double().numpy())
    goals = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=-1)

    controller = RmpController()
    twist = np.array([0.5, 0.0, 0.1])
    load = os.getloadavg()
    print(f"{args.robots} robots x {args.repeats} repeats, torch threads 1, load average {load[0]:.2f} (1 min)")
    print("per robot [ms]: wall time (CPU time of this thread)")
    for name, spec in SPECS.items():
        extractor = TraversabilityMap(course.terrain, course.layers, spec)
        extractor(pos, yaw, visible)
        t_map = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            maps = extractor(pos, yaw, visible).numpy()
            t_map.append((time.perf_counter() - t0) / args.robots)
        print(f"{name:>20} | map extraction {np.median(t_map) * 1e3:.3f} ms per robot (batched over {args.robots})")
        for pool in (1, 2):
            fields_cfg = FieldConfig(geodesic_pool=pool)
            wall: dict[str, list[float]] = {"fields": [], "rmp": [], "step": []}
            cpu: dict[str, list[float]] = {"fields": [], "rmp": [], "step": []}
            for _ in range(args.repeats):
                for i in range(args.robots):
                    t0, c0 = time.perf_counter(), time.thread_time()
                    fields = build_fields(maps[i], spec.cell_size, goals[i], fields_cfg)
                    t1, c1 = time.perf_counter(), time.thread_time()
                    controller(fields, goals[i], 0.0, twist)
                    t2, c2 = time.perf_counter(), time.thread_time()
                    for out, a, b, c in ((wall, t0, t1, t2), (cpu, c0, c1, c2)):
                        out["fields"].append(b - a)
                        out["rmp"].append(c - b)
                        out["step"].append(c - a)
            row = " | ".join(f"{k} {percentiles(wall[k], cpu[k])}" for k in wall)
            print(f"{'geodesic pool ' + str(pool):>20} | {row}")
    print(f"load average after: {os.getloadavg()[0]:.2f} (1 min), cores {os.cpu_count()}")


if __name__ == "__main__":
    main()
