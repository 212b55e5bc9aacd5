"""How lethal is a blind misstep on the pit course? Walk straight at the target at a fixed speed.

    .venv/bin/python diagnostics/straight_walk_in.py [--speeds 0.3,0.5,0.8] [--envs Pits-0] [--course-seed 1]
        [--pit-depth 0.15,0.3] [--noslip-iterations 3,0]

A navigator that ignores everything but the target walks each robot straight into its lane's
first pit (it lies across the straight line) at ``speed``, with the shipped (or ``--loco-policy``)
locomotion policy. Prints success, fall, in-pit and misstep rates per speed, and the fall share by
the size of the first pit (quartiles of its circumscribed radius). ``--pit-depth`` redraws the
course's pit depths in that range (same seed and draws): how deep a pit has to be to trap a blind
walker. ``--noslip-iterations`` repeats each speed with those MuJoCo noslip iterations (3: the
navigation env's physics; 0: the physics the locomotion policy was trained on). Not a test and
not part of Table I.
"""

from __future__ import annotations

import argparse
import itertools
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch

from resnav.eval.course_env import CourseEnv, EvalConfig, course_env_cfg, load_course, parse_test_envs
from resnav.eval.metrics import NEVER, first_fall, robot_metrics, summarize
from resnav.eval.runner import run_episode
from resnav.eval.settings import env_config, find_checkpoint
from resnav.navigators.base import NavBatch
from resnav.terrain.config import CourseConfig, PitConfig
from resnav.terrain.courses import build_course


class StraightAtTarget:
    """Commands ``speed`` along the straight line to the target, in the base frame, without turning."""

    def __init__(self, speed: float) -> None:
        self.speed = speed

    def reset(self, env_ids: torch.Tensor) -> None:
        pass

    def act(self, batch: NavBatch) -> torch.Tensor:
        offset = batch.target_pos_w[:, :2] - batch.base_pos_w[:, :2]
        c, s = torch.cos(batch.base_yaw), torch.sin(batch.base_yaw)
        offset_b = torch.stack([c * offset[:, 0] + s * offset[:, 1], -s * offset[:, 0] + c * offset[:, 1]], dim=1)
        distance = offset_b.norm(dim=1, keepdim=True)
        planar = offset_b / distance.clamp_min(1e-3) * distance.clamp(max=self.speed)
        return torch.cat([planar, torch.zeros_like(planar[:, :1])], dim=1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", default="0.3,0.5,0.8", help="[m/s], comma-separated")
    parser.add_argument("--envs", default="Pits-0")
    parser.add_argument("--course-seed", type=int, default=1, help="1: the validation courses")
    parser.add_argument("--robots", type=int, default=100)
    parser.add_argument("--pit-depth", default=None, help="[m] low,high: pit depths other than the course's")
    parser.add_argument("--loco-policy", type=Path, default=None, help="TorchScript policy (default: shipped)")
    parser.add_argument("--noslip-iterations", default=None, help="comma-separated (default: the env's)")
    args = parser.parse_args()
    cfg = EvalConfig(num_robots=args.robots, course_seed=args.course_seed)
    ours = find_checkpoint("ours", 0).parent
    speeds = [float(v) for v in args.speeds.split(",")]
    noslips = [None] if args.noslip_iterations is None else [int(v) for v in args.noslip_iterations.split(",")]
    for spec in parse_test_envs(args.envs):
        course = load_course(spec.kind, cfg.lanes, cfg.course_seed)
        if args.pit_depth is not None:
            low, high = (float(v) for v in args.pit_depth.split(","))
            pits = replace(PitConfig(), depth=(low, high))
            course = build_course(CourseConfig(kind=spec.kind, num_lanes=cfg.lanes, seed=cfg.course_seed, pits=pits))
        first_pit = [course.lane_feature_ids(lane)[0] for lane in range(args.robots)]
        radius = np.array([course.terrain.features[f - 1].shape.radius for f in first_pit])
        for speed, noslip in itertools.product(speeds, noslips):
            env_cfg = course_env_cfg(env_config("ours", ours), spec, 0, cfg)
            if args.loco_policy is not None:
                env_cfg = replace(env_cfg, loco_policy=str(args.loco_policy))
            if noslip is not None:
                env_cfg = replace(env_cfg, physics=replace(env_cfg.physics, noslip_iterations=noslip))
            torch.manual_seed(0)
            traj = run_episode(CourseEnv(course, env_cfg), StraightAtTarget(speed), planner_map=False)
            s = summarize(robot_metrics(traj))
            rates = ", ".join(f"{k} {100 * s[k]:.0f} %" for k in ("success", "fell", "in_pit", "misstep"))
            physics = "" if noslip is None else f", noslip iterations {noslip}"
            print(f"{spec.name} at {speed} m/s{physics}: {rates}", flush=True)
            fell = first_fall(traj) != NEVER
            edges = np.quantile(radius, [0, 0.25, 0.5, 0.75, 1])
            for low, high in itertools.pairwise(edges):
                size = (radius >= low) & (radius <= high)
                print(f"  first pit radius {low:.2f}-{high:.2f} m: fell {100 * fell[size].mean():.0f} %", flush=True)


if __name__ == "__main__":
    main()
