"""``resnav eval loco``: velocity tracking of the locomotion policy on mid-difficulty terrain."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import torch
from tqdm import trange

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.envs.locomotion import LocomotionEnv, LocomotionEnvCfg, default_observations
from resnav.envs.mdp.commands import VelocityCommandCfg
from resnav.rl.presets import get_preset
from resnav.terrain.config import Ramp


def eval_env_cfg(num_envs: int = 256, seed: int = 0, level: int = 5, duration_s: float = 20.0) -> LocomotionEnvCfg:
    """Hills and boxes at one mid difficulty row, no features, no pushes, nominal physics.

    Commands are uniform in |vx| <= 1 m/s, |vy| <= 0.6 m/s, |wz| <= 1 rad/s, resampled every 5 s
    (no heading mode, no standing envs, no zeroing of small commands).
    """
    train_cfg, _ = get_preset("loco", "rough")
    terrain = train_cfg.terrain
    terrain = replace(
        terrain,
        obstacles=replace(terrain.obstacles, count=Ramp(0, 0)),
        pits=replace(terrain.pits, count=Ramp(0, 0)),
        seed=seed + 1000,
    )
    commands = VelocityCommandCfg(
        lin_vel_x=(-1.0, 1.0),
        lin_vel_y=(-0.6, 0.6),
        ang_vel_z=(-1.0, 1.0),
        heading_mode=False,
        standing_share=0.0,
        resample_time_s=5.0,
        min_planar_speed=0.0,
    )
    return replace(
        train_cfg,
        num_envs=num_envs,
        seed=seed,
        episode_length_s=duration_s + 1.0,  # no timeouts inside the evaluation window
        terrain=terrain,
        commands=commands,
        actor_obs=default_observations(perceived=True, noise=False),
        curriculum=False,
        fixed_level=level,
        visibility=1.0,
        frictions=(1.0,),
        added_base_masses=(0.0,),
        push_velocity=0.0,
        reset_joint_scale=(1.0, 1.0),
        reset_base_velocity=0.0,
    )


@torch.inference_mode()
def evaluate(policy_path: Path, cfg: LocomotionEnvCfg, duration_s: float = 20.0, progress: bool = True) -> dict:
    """Run ``duration_s`` of tracking; errors are taken over all env steps of robots still upright."""
    policy = torch.jit.load(str(policy_path)).eval()
    env = LocomotionEnv(cfg, verbose=False)
    obs = env.get_observations()
    fell = torch.zeros(env.num_envs, dtype=torch.bool)
    left = torch.zeros(env.num_envs, dtype=torch.bool)  # walked off the terrain grid: not a fall, not counted
    lin_sq, yaw_sq, count = 0.0, 0.0, 0
    steps = math.ceil(duration_s / env.step_dt)
    for _ in trange(steps, desc="eval loco", disable=not progress):
        command = env.command.value.clone()
        obs, _, dones, _ = env.step(policy(obs["actor"]))
        reasons = env.termination_reasons
        failed = torch.stack([v for k, v in reasons.items() if k != "out_of_terrain"]).any(dim=0)
        upright = ~fell & ~left & ~dones
        state = env.state
        # The state of reset envs is their fresh spawn: measure only envs that did not end this step.
        lin_sq += float(((command[:, :2] - state.base_lin_vel_b[:, :2]).square().sum(dim=1) * upright).sum())
        yaw_sq += float(((command[:, 2] - state.base_ang_vel_b[:, 2]).square() * upright).sum())
        count += int(upright.sum())
        fell |= failed & ~left
        left |= reasons["out_of_terrain"] & ~fell
    return {
        "lin_vel_rmse": math.sqrt(lin_sq / max(count, 1)),
        "yaw_rate_rmse": math.sqrt(yaw_sq / max(count, 1)),
        "fall_rate": float(fell.float().mean()),
        "left_terrain_rate": float(left.float().mean()),
        "terrain_level_mean": float(env.curriculum.levels.float().mean()),
        "envs": env.num_envs,
        "duration_s": duration_s,
        "seed": cfg.seed,
    }


def main(
    checkpoint: Path | None = None,
    num_envs: int = 256,
    seed: int = 0,
    level: int | None = None,
    as_json: bool = False,
    rim_starts: bool = False,
    rim_command: str = "random",
    walk_ins: bool = False,
    back_out: bool = False,
    climb_outs: bool = False,
    creep: bool = False,
) -> int:
    """Velocity tracking (row 5 by default) or, with ``rim_starts``, recovery from pit rims (row 6),
    commanded in a random direction or away from / toward the pit (``rim_command``), or, with
    ``walk_ins``, walking into unseen pits (row 6), and with ``back_out`` backing out of them, or,
    with ``climb_outs``, backing out from the front feet already over an unseen pit (row 6), or,
    with ``creep``, the speed reached for slow commands held on level ground."""
    path = Path(checkpoint) if checkpoint else SHIPPED_POLICY_DIR / "policy.pt"
    if not path.exists():
        raise SystemExit(f"no locomotion policy at {path}; train one (`resnav train loco`) or pass --checkpoint")
    if rim_starts + walk_ins + climb_outs + creep > 1:
        raise SystemExit("--rim-starts, --walk-ins, --climb-outs and --creep: choose one")
    if back_out and not walk_ins:
        raise SystemExit("--back-out: only with --walk-ins")
    if creep:
        from resnav.eval.loco_creep import evaluate_creep

        result = evaluate_creep(path, seed=seed)
    elif climb_outs:
        from resnav.eval.loco_rim_starts import CLIMB_OUT_DURATION_S, climb_out_env_cfg, evaluate_walk_ins

        cfg = climb_out_env_cfg(num_envs, seed, 6 if level is None else level)
        result = evaluate_walk_ins(path, cfg, CLIMB_OUT_DURATION_S, progress=not as_json)
    elif walk_ins:
        from resnav.eval.loco_rim_starts import evaluate_walk_ins, walk_in_env_cfg

        duration_s, back_out_s = (5.5, 3.0) if back_out else (4.0, 0.0)
        cfg = walk_in_env_cfg(num_envs, seed, 6 if level is None else level, duration_s, back_out_s)
        result = evaluate_walk_ins(path, cfg, duration_s, progress=not as_json)
        result["back_out_s"] = back_out_s
    elif rim_starts:
        from resnav.eval.loco_rim_starts import evaluate_rim_starts, rim_start_env_cfg

        cfg = rim_start_env_cfg(num_envs, seed, 6 if level is None else level)
        result = evaluate_rim_starts(path, cfg, progress=not as_json, command=rim_command)
    else:
        result = evaluate(path, eval_env_cfg(num_envs, seed, 5 if level is None else level), progress=not as_json)
    if as_json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key:24s} {value:.4f}" if isinstance(value, float) else f"{key:24s} {value}")
    return 0
