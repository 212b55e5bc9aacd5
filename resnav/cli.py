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


def _train(args: argparse.Namespace) -> int:
    from resnav.rl.train import train

    train(args.task, args.preset, run_dir=args.run_dir, resume=args.resume, iterations=args.iterations, seed=args.seed)
    return 0


def _eval_loco(args: argparse.Namespace) -> int:
    from resnav.eval.loco import main as eval_loco_main

    return eval_loco_main(args.checkpoint, args.envs, args.seed, args.level, args.json)


def _play_loco(args: argparse.Namespace) -> int:
    from resnav.eval.play import main as play_main

    return play_main(args.video, args.checkpoint, args.seconds, args.seed, args.level)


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

    train = groups.add_parser("train", help="train a policy with PPO (rsl-rl-lib)")
    train.add_argument("task", choices=["loco", "nav"])
    train.add_argument("--preset", default="rough")
    train.add_argument("--resume", action="store_true", help="continue from the run's latest checkpoint")
    train.add_argument("--run-dir", type=Path, default=None, help="default: logs/<task>_<preset>")
    train.add_argument("--iterations", type=int, default=None, help="total iterations (default: the preset's)")
    train.add_argument("--seed", type=int, default=None)
    train.set_defaults(func=_train)

    evaluate = groups.add_parser("eval", help="evaluate policies").add_subparsers(dest="command", required=True)
    eval_loco = evaluate.add_parser("loco", help="velocity tracking of the locomotion policy")
    eval_loco.add_argument("--checkpoint", type=Path, default=None, help="TorchScript policy (default: shipped)")
    eval_loco.add_argument("--envs", type=int, default=256)
    eval_loco.add_argument("--seed", type=int, default=0)
    eval_loco.add_argument("--level", type=int, default=5, help="terrain difficulty row (0-9)")
    eval_loco.add_argument("--json", action="store_true", help="print one JSON object")
    eval_loco.set_defaults(func=_eval_loco)

    play = groups.add_parser("play", help="render a policy to video").add_subparsers(dest="command", required=True)
    play_loco = play.add_parser("loco", help="the locomotion policy walking on rough terrain")
    play_loco.add_argument("--video", type=Path, required=True, help="output .mp4")
    play_loco.add_argument("--checkpoint", type=Path, default=None)
    play_loco.add_argument("--seconds", type=float, default=12.0)
    play_loco.add_argument("--seed", type=int, default=0)
    play_loco.add_argument("--level", type=int, default=5)
    play_loco.set_defaults(func=_play_loco)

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
