"""``resnav eval loco --rim-starts``: how often the locomotion policy gets out of a misstep into an unseen pit.

Every robot on a pit tile starts on the rim of a pit it cannot see (the ``recovery`` preset's
recovery-state initialisation), walks a commanded velocity of at least 0.5 m/s for a few seconds,
and ends in one of three ways: it falls (the ``recovery`` terminations: base within 0.25 m of the
pit-filled ground, base contact outside rim starts, tipping), it walks away (more than
``walk_away_m`` from its start), or it stays stuck at the pit.

The command's direction is random, or (``command``) points every rim-start robot away from its
pit's centre or toward it, fixed in the world and kept at the drawn speed, without turning: what
a navigator that backs off after the misstep, or one that walks on, asks of the locomotion policy.

``--walk-ins`` measures the misstep itself: every robot on a pit tile starts 0.5-1.2 m short of an
unseen pit, facing it, and is told to walk on toward its centre (``evaluate_walk_ins``); with
``--back-out`` it is told, after 2.5 s, to back away from the pit for 3 s, as a navigator that
sensed the misstep would. ``--climb-outs`` starts every such robot with its front feet already
over the hole (the ``climb_out`` preset's starts) and tells it to back away after 0.4 s.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import torch
from tqdm import trange

from resnav.envs.locomotion import LocomotionEnv, LocomotionEnvCfg
from resnav.envs.mdp.pit_starts import PitWalkInCfg
from resnav.envs.mdp.pits import deepest_foot
from resnav.envs.mdp.terminations import fell as fell_this_step
from resnav.eval.loco import eval_env_cfg
from resnav.rl.presets import get_preset

RIM_COMMANDS = ("random", "away", "toward")  # the command's direction at a rim start
CLIMB_OUT_HOLD_S = 0.4  # [s] a climb-out start walks toward its pit this long before backing away
CLIMB_OUT_DURATION_S = 4.4  # [s] then backs away for 4 s, as the ``climb_out`` preset's starts


def rim_start_env_cfg(num_envs: int = 64, seed: int = 0, level: int = 6, duration_s: float = 5.0) -> LocomotionEnvCfg:
    """``resnav eval loco``'s nominal env on the ``recovery`` terrain: every reset on a pit tile starts
    on a pit's rim; one command per robot, planar speed in [0.5, 1.17] m/s, |wz| <= 0.5 rad/s."""
    recovery, _ = get_preset("loco", "recovery")
    nominal = eval_env_cfg(num_envs, seed, level, duration_s)
    # the tracking eval's commands (no heading mode, no standing robots), one per episode, gentler turns
    commands = replace(nominal.commands, ang_vel_z=(-0.5, 0.5), resample_time_s=duration_s + 1.0)
    return replace(
        nominal,
        terrain=replace(recovery.terrain, seed=nominal.terrain.seed),
        pit_starts=replace(recovery.pit_starts, share=1.0),
        terminations=recovery.terminations,
        commands=commands,
    )


def _slow_commands_raised(env: LocomotionEnv, min_speed: float = 0.5) -> None:
    """Scale planar commands below ``min_speed`` up to it (a robot told to stand cannot walk away)."""
    planar = env.command.value[:, :2]
    speed = planar.norm(dim=1, keepdim=True)
    direction = torch.where(speed > 1e-6, planar / speed.clamp_min(1e-6), torch.tensor([1.0, 0.0]))
    env.command.value[:, :2] = torch.where(speed < min_speed, direction * min_speed, planar)


def away_from_pit(env: LocomotionEnv) -> torch.Tensor:
    """[N, 2] world-frame unit vectors from each rim-start robot's pit centre to its start (zeros elsewhere)."""
    features = env.training_terrain.terrain.features
    away = torch.zeros(env.num_envs, 2)
    for i in torch.nonzero(env.started_on_rim).flatten().tolist():
        shape = features[int(env.rim_pit[i]) - 1].shape
        offset = env.spawn_xy[i] - torch.tensor([shape.cx, shape.cy], dtype=torch.float32)
        away[i] = offset / offset.norm().clamp_min(1e-6)
    return away


def _policy_and_env(policy_path: Path, cfg: LocomotionEnvCfg) -> tuple[torch.jit.ScriptModule, LocomotionEnv]:
    """The TorchScript policy and a fresh env, seeded with ``cfg.seed``."""
    torch.manual_seed(cfg.seed)
    return torch.jit.load(str(policy_path)).eval(), LocomotionEnv(cfg, verbose=False)


@torch.inference_mode()
def evaluate_rim_starts(
    policy_path: Path,
    cfg: LocomotionEnvCfg,
    duration_s: float = 5.0,
    walk_away_m: float = 1.0,
    progress: bool = True,
    command: str = "random",
) -> dict:
    """Roll out the first episode of every env for ``duration_s``; shares are over rim starts only.

    ``command``: one of ``RIM_COMMANDS`` (see the module doc)."""
    if command not in RIM_COMMANDS:
        raise ValueError(f"unknown rim-start command {command!r}; expected one of {RIM_COMMANDS}")
    policy, env = _policy_and_env(policy_path, cfg)
    rim = env.started_on_rim.clone()
    if not rim.any():
        raise ValueError(f"no env started on a pit rim: terrain row {cfg.fixed_level} has no pit tiles")
    _slow_commands_raised(env)
    pointed = command != "random"
    direction = away_from_pit(env) * (1.0 if command == "away" else -1.0)
    speed = env.command.value[:, :2].norm(dim=1)
    start = env.spawn_xy.clone()
    ended = torch.zeros(env.num_envs, dtype=torch.bool)
    fell = torch.zeros(env.num_envs, dtype=torch.bool)
    obs = env.get_observations()
    for _ in trange(math.ceil(duration_s / env.step_dt), desc="eval rim starts", disable=not progress):
        if pointed:  # re-expressed each step, so the robot keeps its world direction as it turns
            env.command.point(rim & ~ended, direction, speed, env.base_yaw)
        obs, _, dones, _ = env.step(policy(obs["actor"]))
        failed = fell_this_step(env)
        fell |= dones & failed & ~ended
        ended |= dones
    distance = (env.state.base_pos_w[:, :2] - start).norm(dim=1)
    walked = ~ended & (distance > walk_away_m)
    stuck = ~ended & ~walked
    count = int(rim.sum())
    return {
        "rim_starts": count,
        "command": command,
        "fall_rate": float(fell[rim].float().mean()),
        "walked_away_rate": float(walked[rim].float().mean()),
        "stuck_rate": float(stuck[rim].float().mean()),
        "left_terrain_rate": float((ended & ~fell)[rim].float().mean()),
        "envs": env.num_envs,
        "level": cfg.fixed_level,
        "duration_s": duration_s,
        "seed": cfg.seed,
    }


def walk_in_env_cfg(
    num_envs: int = 64, seed: int = 0, level: int = 6, duration_s: float = 4.0, back_out_s: float = 0.0
) -> LocomotionEnvCfg:
    """``rim_start_env_cfg`` with walk-in starts instead: every reset on a pit tile starts 0.5-1.2 m
    outside the rim of an unseen pit (all four feet clear of it), facing it, commanded toward it for
    the whole episode or, with ``back_out_s``, for all but its last ``back_out_s``, which command
    0.5 m/s away from the pit. It ends as a navigation episode does (the ``misstep`` preset's
    terminations: no base contact, a base within 0.25 m of the pit-filled ground, tipping over)."""
    if not 0.0 <= back_out_s < duration_s:
        raise ValueError(f"back_out_s must be in [0, duration_s = {duration_s}), got {back_out_s}")
    cfg = rim_start_env_cfg(num_envs, seed, level, duration_s)
    misstep, _ = get_preset("loco", "misstep")
    if back_out_s > 0:  # toward the pit, then away from it past the end of the episode
        hold_s, back_out_s = duration_s - back_out_s, back_out_s + 1.0
    else:
        hold_s = duration_s + 1.0
    walk_ins = PitWalkInCfg(
        share=1.0, distance=(0.5, 1.2), hold_s=hold_s, back_out_s=back_out_s, back_out_speed=(0.5, 0.5)
    )
    return replace(
        cfg, pit_starts=replace(cfg.pit_starts, share=0.0), pit_walk_ins=walk_ins, terminations=misstep.terminations
    )


def climb_out_env_cfg(
    num_envs: int = 64, seed: int = 0, level: int = 6, duration_s: float = CLIMB_OUT_DURATION_S
) -> LocomotionEnvCfg:
    """``walk_in_env_cfg`` with the ``climb_out`` preset's starts: the base centre 0-0.25 m outside the
    rim of an unseen pit, facing it, so the front feet drop into it on landing; 0.4 s toward the
    pit at 0.2-0.5 m/s, then backing away from it at 0.5 m/s to the end of the episode."""
    cfg = walk_in_env_cfg(num_envs, seed, level, duration_s, back_out_s=duration_s - CLIMB_OUT_HOLD_S)
    return replace(cfg, pit_walk_ins=replace(cfg.pit_walk_ins, distance=(0.0, 0.25), speed=(0.2, 0.5)))


@torch.inference_mode()
def evaluate_walk_ins(
    policy_path: Path, cfg: LocomotionEnvCfg, duration_s: float = 4.0, misstep_depth: float = 0.1, progress: bool = True
) -> dict:
    """Roll out the first episode of every env for ``duration_s``; shares are over walk-in starts.

    A walk-in robot *missteps* when a foot goes more than ``misstep_depth`` below the pit-filled
    ground; it *falls* as a navigation robot does (base within 0.25 m of that ground, or tipped);
    it is *stuck* when it is upright at the end with a foot still that deep, and *out of the pit*
    after a misstep when it is upright at the end with every foot above that depth."""
    policy, env = _policy_and_env(policy_path, cfg)
    walk_in = env.started_walk_in.clone()
    if not walk_in.any():
        raise ValueError(f"no env walks into a pit: terrain row {cfg.fixed_level} has no pit tiles")
    ended = torch.zeros(env.num_envs, dtype=torch.bool)
    fell = torch.zeros(env.num_envs, dtype=torch.bool)
    misstep = torch.zeros(env.num_envs, dtype=torch.bool)
    obs = env.get_observations()
    for _ in trange(math.ceil(duration_s / env.step_dt), desc="eval walk-ins", disable=not progress):
        obs, _, dones, _ = env.step(policy(obs["actor"]))
        misstep |= ~ended & (deepest_foot(env) > misstep_depth)
        failed = fell_this_step(env)
        fell |= dones & failed & ~ended
        misstep |= fell  # a robot that fell into the pit stepped into it
        ended |= dones
    deep_at_end = deepest_foot(env) > misstep_depth
    upright = ~ended
    count = int(walk_in.sum())
    stepped = misstep & walk_in
    return {
        "walk_ins": count,
        "misstep_rate": float(stepped.sum() / count),
        "fall_rate": float(fell[walk_in].float().mean()),
        "fall_after_misstep_rate": float(fell[stepped].float().mean()) if stepped.any() else float("nan"),
        "stuck_rate": float((upright & deep_at_end)[walk_in].float().mean()),
        "out_of_pit_after_misstep_rate": (
            float((upright & ~deep_at_end)[stepped].float().mean()) if stepped.any() else float("nan")
        ),
        "left_terrain_rate": float((ended & ~fell)[walk_in].float().mean()),
        "envs": env.num_envs,
        "level": cfg.fixed_level,
        "duration_s": duration_s,
        "seed": cfg.seed,
    }
