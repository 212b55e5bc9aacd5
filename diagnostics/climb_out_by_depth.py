"""Climb-outs by pit depth and size: where does a blind robot with its front feet in a hole get out?

    .venv/bin/python diagnostics/climb_out_by_depth.py [--checkpoint POLICY.pt] [--seeds 0,1]
        [--pit-depth 0.1,0.6] [--envs 128]

The ``resnav eval loco --climb-outs`` starts (front feet over an unseen pit, 0.4 s toward it, then
4 s backing away at 0.5 m/s) on row 6, with the pits' depth range replaced by ``--pit-depth``
(the ``climb_out`` preset trains on 0.1-0.6 m; the eval's ``recovery`` terrain has 0.3-0.6 m).
Prints fall, stuck and out-of-pit shares per bin of pit depth (below the ground at the start) and
of pit radius. Not a test.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace
from pathlib import Path

import torch

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.envs.mdp.pits import deepest_foot
from resnav.envs.mdp.terminations import fell as fell_this_step
from resnav.eval.loco_rim_starts import CLIMB_OUT_DURATION_S, _policy_and_env, climb_out_env_cfg

DEPTH_BINS = ((0.0, 0.15), (0.15, 0.25), (0.25, 0.4), (0.4, 1.0))
RADIUS_BINS = ((0.0, 0.4), (0.4, 0.6), (0.6, 2.0))


@torch.inference_mode()
def climb_outs(policy_path: Path, seed: int, depth: tuple[float, float], num_envs: int) -> list[tuple]:
    """One row (pit depth, pit radius, fell, stuck, out) per climb-out robot."""
    cfg = climb_out_env_cfg(num_envs, seed, 6)
    cfg = replace(cfg, terrain=replace(cfg.terrain, pits=replace(cfg.terrain.pits, depth=depth)))
    policy, env = _policy_and_env(policy_path, cfg)
    walk = env.started_walk_in.clone()
    ended = torch.zeros(env.num_envs, dtype=torch.bool)
    fell = torch.zeros_like(ended)
    obs = env.get_observations()
    for _ in range(math.ceil(CLIMB_OUT_DURATION_S / env.step_dt)):
        obs, _, dones, _ = env.step(policy(obs["actor"]))
        fell |= dones & fell_this_step(env) & ~ended
        ended |= dones
    deep = deepest_foot(env) > 0.1
    ground = env.base_ground(env.spawn_xy[:, None])[:, 0]
    features = env.training_terrain.terrain.features
    rows = []
    for i in torch.nonzero(walk).flatten().tolist():
        pit = features[int(env.rim_pit[i]) - 1]
        stuck, out = bool(~ended[i] & deep[i]), bool(~ended[i] & ~deep[i])
        rows.append((float(ground[i]) - pit.level, pit.shape.radius, bool(fell[i]), stuck, out))
    return rows


def print_bins(rows: list[tuple], column: int, bins: tuple, name: str) -> None:
    for low, high in bins:
        chosen = [r for r in rows if low <= r[column] < high]
        if chosen:
            n = len(chosen)
            fell, stuck, out = (sum(r[k] for r in chosen) / n for k in (2, 3, 4))
            print(f"{name} {low:.2f}-{high:.2f} m  n={n:3d}  fell {fell:.2f}  stuck {stuck:.2f}  out {out:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", type=Path, default=SHIPPED_POLICY_DIR / "policy.pt")
    parser.add_argument("--seeds", default="0,1")
    parser.add_argument("--pit-depth", default="0.1,0.6", help="low,high [m]")
    parser.add_argument("--envs", type=int, default=128)
    args = parser.parse_args()
    low, high = (float(v) for v in args.pit_depth.split(","))
    rows = [r for s in args.seeds.split(",") for r in climb_outs(args.checkpoint, int(s), (low, high), args.envs)]
    print(f"{args.checkpoint}: {len(rows)} climb-outs")
    print_bins(rows, 0, DEPTH_BINS, "depth ")
    print_bins(rows, 1, RADIUS_BINS, "radius")


if __name__ == "__main__":
    main()
