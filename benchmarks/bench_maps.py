"""Cost per env per call of the perception hot paths on the default training terrain.

    python benchmarks/bench_maps.py [--envs 256 1024 4096] [--repeats 20] [--threads N]

Prints, for each batch size: the 25 x 25 policy map (pooled and fine), the 208-point foot
height scan (bilinear), both perceived under a 50 % visibility draw, and the 8 m planner map
for 100 envs (the evaluation batch).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import torch

from resnav.terrain import (
    PLANNER_MAP,
    FootHeightScan,
    TraversabilityMap,
    draw_visibility,
    generate_terrain,
    height_layers,
)


def time_per_env(fn: Callable[..., torch.Tensor], inputs: tuple, repeats: int) -> float:
    """Median wall time [us] of ``fn(*inputs)`` divided by the batch size (``len(inputs[0])``)."""
    fn(*inputs)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(*inputs)
        times.append(time.perf_counter() - t0)
    return sorted(times)[len(times) // 2] * 1e6 / len(inputs[0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, nargs="+", default=[256, 1024, 4096])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--threads", type=int, default=None, help="torch threads (default: torch's choice)")
    args = parser.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)

    t0 = time.perf_counter()
    train = generate_terrain()
    build_s = time.perf_counter() - t0
    t = train.terrain
    t0 = time.perf_counter()
    maps = {
        "map 25x25 pooled": TraversabilityMap(t, train.layers),
        "map 25x25 fine": TraversabilityMap(t, train.layers, method="fine"),
    }
    planner = TraversabilityMap(t, train.layers, PLANNER_MAP)
    scan = FootHeightScan(height_layers(t))
    setup_s = time.perf_counter() - t0
    nx, ny = t.true.shape
    print(
        f"terrain {nx} x {ny} cells ({t.true.heights.nbytes / 1e6:.1f} MB float32 per grid), "
        f"{t.num_features} features; build {build_s:.2f} s, map/scan setup {setup_s:.2f} s; "
        f"torch threads {torch.get_num_threads()}"
    )
    print(f"{'envs':>6} | " + " | ".join(f"{k:>18}" for k in [*maps, "scan 208 bilinear"]) + "   [us per env per call]")
    gen = torch.Generator().manual_seed(0)
    cfg = train.config
    extent = torch.tensor([cfg.num_rows * cfg.tile_size, cfg.num_cols * cfg.tile_size, 0.0])
    for n in args.envs:
        pos = torch.rand(n, 3, generator=gen) * extent
        yaw = torch.rand(n, generator=gen) * 6.2832
        feet = pos[:, None, :] + torch.randn(n, 4, 3, generator=gen) * 0.3
        vis = draw_visibility(n, t.num_features, 0.5, generator=gen)
        cells = [time_per_env(m, (pos, yaw, vis), args.repeats) for m in maps.values()]
        cells.append(time_per_env(scan, (feet, yaw, vis), args.repeats))
        print(f"{n:>6} | " + " | ".join(f"{c:>18.2f}" for c in cells))
    n = 100
    pos, yaw = pos[:n], yaw[:n]
    vis = draw_visibility(n, t.num_features, 0.5, generator=gen)
    cost = time_per_env(planner, (pos, yaw, vis), max(3, args.repeats // 4))
    print(
        f"planner map {PLANNER_MAP.cells}x{PLANNER_MAP.cells} (8 m at 4 cm), {n} envs: {cost:.1f} us per env per call"
    )


if __name__ == "__main__":
    main()
