"""Held commands on level ground: how the locomotion policy answers one command kept for seconds.

``resnav eval loco --creep`` reports the speed it reaches for slow planar commands just above
the training deadband (0.2 m/s). A navigation policy closing the last half metre to its target
asks for such a creep; a locomotion policy that stands instead leaves the robot short of it.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import torch

from resnav.envs.locomotion import LocomotionEnv
from resnav.eval.loco import eval_env_cfg

CREEP_SPEEDS = (0.2, 0.25, 0.3, 0.4)  # [m/s]
CREEP_DIRECTIONS = {"forward": (1.0, 0.0), "left": (0.0, 1.0), "backward": (-1.0, 0.0)}


@torch.inference_mode()
def hold_commands(
    policy: torch.jit.ScriptModule, commands: torch.Tensor, seconds: float, level: int = 0, seed: int = 1
) -> tuple[torch.Tensor, torch.Tensor]:
    """One robot per row of ``commands`` [N, 3] (vx, vy, wz), each held for ``seconds`` on terrain
    row ``level`` (0: level ground). Returns the base-frame twist (vx, vy, wz) [T, N, 3] of every
    step and which robots failed [N]."""
    envs = len(commands)
    cfg = eval_env_cfg(num_envs=envs, seed=seed, level=level, duration_s=seconds)
    cfg = replace(cfg, terrain=replace(cfg.terrain, num_rows=max(level + 1, 2)))
    env = LocomotionEnv(cfg, verbose=False)
    env.command.cfg.resample_time_s = 1e9
    env.command.value[:] = commands  # before the first observation, which holds the command
    obs = env.get_observations()
    velocities, failed = [], torch.zeros(envs, dtype=torch.bool)
    for _ in range(int(seconds / env.step_dt)):
        env.command.value[:] = commands
        obs, _, dones, extras = env.step(policy(obs["actor"]))
        failed |= dones & ~extras["time_outs"]
        velocities.append(torch.cat([env.state.base_lin_vel_b[:, :2], env.state.base_ang_vel_b[:, 2:]], dim=1))
    return torch.stack(velocities), failed


def evaluate_creep(policy_path: Path, robots_per_command: int = 4, seconds: float = 3.0, seed: int = 1) -> dict:
    """Mean speed along the commanded direction over the last 2 s, per slow command
    (``creep_<direction>_<speed>``), and its mean ratio to the commanded speed (``creep_ratio``)."""
    if seconds <= 2.0:
        raise ValueError(f"evaluate_creep: seconds must exceed the 2 s it averages over, got {seconds}")
    policy = torch.jit.load(str(policy_path)).eval()
    keys, rows = [], []
    for name, (x, y) in CREEP_DIRECTIONS.items():
        for speed in CREEP_SPEEDS:
            keys.append((f"creep_{name}_{speed:.2f}", speed, torch.tensor([x, y])))
            rows += [[speed * x, speed * y, 0.0]] * robots_per_command
    velocities, failed = hold_commands(policy, torch.tensor(rows), seconds, seed=seed)
    tail_steps = round(len(velocities) * 2.0 / seconds)
    tail = velocities[-tail_steps:, :, :2].mean(dim=0)  # [N, 2]
    result: dict[str, float | int] = {}
    ratios = []
    for k, (key, speed, direction) in enumerate(keys):
        robots = slice(k * robots_per_command, (k + 1) * robots_per_command)
        along = float((tail[robots] @ direction).mean())
        result[key] = along
        ratios.append(along / speed)
    result["creep_ratio"] = sum(ratios) / len(ratios)
    result["fall_rate"] = float(failed.float().mean())
    result["robots"] = len(rows)
    result["seed"] = seed
    return result
