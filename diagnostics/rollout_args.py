"""The command-line arguments of the diagnostics that roll out one setting's checkpoint as ``resnav eval`` does.

Not a test and not part of the package.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from resnav.eval.course_env import EvalConfig


def add_rollout_arguments(parser: argparse.ArgumentParser) -> None:
    """``--setting --envs --robots --seed --checkpoint --course-seed --loco-policy``."""
    parser.add_argument("--setting", default="ours")
    parser.add_argument("--envs", default="Pits-50", help="comma-separated test environments")
    parser.add_argument("--robots", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0, help="training seed of the shipped checkpoint")
    parser.add_argument("--checkpoint", type=Path, default=None, help="default: the shipped one")
    parser.add_argument("--course-seed", type=int, default=0, help="0: the test courses; 1: validation")
    parser.add_argument("--loco-policy", type=Path, default=None, help="TorchScript policy (default: the pairing's)")


def rollout_config(args: argparse.Namespace) -> EvalConfig:
    """The evaluation config those arguments ask for."""
    if args.robots < 1:
        raise SystemExit(f"--robots must be >= 1, got {args.robots}")
    loco = None if args.loco_policy is None else str(args.loco_policy)
    return EvalConfig(num_robots=args.robots, course_seed=args.course_seed, loco_policy=loco)


def env_names(args: argparse.Namespace) -> list[str]:
    """The ``--envs`` list."""
    return [name.strip() for name in args.envs.split(",")]
