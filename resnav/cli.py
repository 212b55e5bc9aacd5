"""The ``resnav`` command line: ``resnav <group> <command> [options]``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path


def _bench_sim(args: argparse.Namespace) -> int:
    from resnav.bench.sim_throughput import main as bench_sim_main

    return bench_sim_main(envs=args.envs, threads=args.threads, steps=args.steps, as_json=args.json)


def _terrain_preview(args: argparse.Namespace) -> int:
    from resnav.terrain.pictures import preview_png

    preview_png(Path(args.out), seed=args.seed)
    return 0


def _terrain_sample(args: argparse.Namespace) -> int:
    from resnav.terrain.pictures import sample_png

    sample_png(Path(args.out), seed=args.seed)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="resnav", description="Resilient legged local navigation.")
    groups = parser.add_subparsers(dest="group", required=True)

    bench = groups.add_parser("bench", help="throughput and latency benchmarks").add_subparsers(
        dest="command", required=True
    )
    sim = bench.add_parser("sim", help="batched physics throughput: raw MuJoCo rollout vs the backend")
    sim.add_argument("--envs", type=int, default=256)
    sim.add_argument("--threads", type=int, default=None, help="default: one per CPU core")
    sim.add_argument("--steps", type=int, default=50, help="policy steps (4 physics substeps each) to time")
    sim.add_argument("--json", action="store_true", help="print one JSON object")
    sim.set_defaults(func=_bench_sim)

    terrain = groups.add_parser("terrain", help="terrain pictures").add_subparsers(dest="command", required=True)
    preview = terrain.add_parser("preview", help="PNG of the training terrain and the test courses")
    preview.add_argument("--out", required=True)
    preview.add_argument("--seed", type=int, default=0)
    preview.set_defaults(func=_terrain_preview)
    sample = terrain.add_parser("sample", help="PNG of the true and perceived maps and the scan for one pose")
    sample.add_argument("--out", required=True)
    sample.add_argument("--seed", type=int, default=0)
    sample.set_defaults(func=_terrain_sample)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
