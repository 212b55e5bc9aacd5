"""The navigation command of an episode: target pose, speed limit and episode length."""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch


@dataclass
class NavigationGoalCfg:
    min_distance: float = 1.5  # target distance range from the spawn point [m]
    max_distance: float = 6.0
    velocity_limit: tuple[float, float] = (0.5, 1.0)  # v_bar range [m/s], sampled per episode
    episode_length_s: tuple[float, float] = (16.0, 20.0)  # around the 18 s test episode


class NavigationGoal:
    """Per-env ``target_pos_w`` [N, 3], ``target_yaw`` [N], ``velocity_limit`` [N] and
    ``episode_steps`` [N], redrawn at reset.

    Targets are drawn among a tile's target points (reachable, clear of features) whose
    planar distance to the spawn lies in [min_distance, max_distance]; if none does, the
    farthest candidate is taken.
    """

    def __init__(
        self, cfg: NavigationGoalCfg, num_envs: int, step_dt: float, generator: torch.Generator, device: torch.device
    ) -> None:
        if not 0 <= cfg.min_distance <= cfg.max_distance:
            raise ValueError(f"need 0 <= min_distance <= max_distance, got {cfg.min_distance}, {cfg.max_distance}")
        if not 0 < cfg.episode_length_s[0] <= cfg.episode_length_s[1]:
            raise ValueError(f"episode_length_s must be an increasing positive range, got {cfg.episode_length_s}")
        self.cfg = cfg
        self.step_dt = step_dt
        self.gen = generator
        self.target_pos_w = torch.zeros(num_envs, 3, device=device)
        self.target_yaw = torch.zeros(num_envs, device=device)
        self.velocity_limit = torch.full((num_envs,), cfg.velocity_limit[1], device=device)
        self.episode_steps = torch.ones(num_envs, dtype=torch.long, device=device)

    @property
    def max_episode_steps(self) -> int:
        return math.ceil(self.cfg.episode_length_s[1] / self.step_dt - 1e-6)

    def _uniform(self, n: int, bounds: tuple[float, float]) -> torch.Tensor:
        low, high = bounds
        return low + (high - low) * torch.rand(n, generator=self.gen, device=self.target_yaw.device)

    def resample(self, env_ids: torch.Tensor, spawn: torch.Tensor, candidates: torch.Tensor) -> None:
        """Draw goals for ``env_ids`` from ``candidates`` [n, P, 3] around ``spawn`` [n, 3]."""
        n = len(env_ids)
        if n == 0:
            return
        dist = (candidates[..., :2] - spawn[:, None, :2]).norm(dim=-1)
        ok = (dist >= self.cfg.min_distance) & (dist <= self.cfg.max_distance)
        none = ~ok.any(dim=1)
        ok[none] = dist[none] == dist[none].max(dim=1, keepdim=True).values
        choice = torch.multinomial(ok.float(), 1, generator=self.gen).squeeze(1)
        self.target_pos_w[env_ids] = candidates[torch.arange(n, device=candidates.device), choice]
        self.target_yaw[env_ids] = self._uniform(n, (-math.pi, math.pi))
        self.velocity_limit[env_ids] = self._uniform(n, self.cfg.velocity_limit)
        steps = torch.round(self._uniform(n, self.cfg.episode_length_s) / self.step_dt).long()
        self.episode_steps[env_ids] = steps.clamp(1, self.max_episode_steps)


def locomotion_command(
    actions: torch.Tensor,
    velocity_limit: torch.Tensor,
    max_yaw_rate: float,
    min_planar_speed: float,
    planar_speed_floor: float = 0.0,
) -> torch.Tensor:
    """The command [N, 3] a locomotion policy gets from raw navigation actions (vx, vy, wz) [N, 3].

    Planar speed is capped at ``velocity_limit`` [N] (v_bar), |wz| at ``max_yaw_rate``; planar speeds
    below ``min_planar_speed`` are zeroed (the locomotion policy's training deadband) and those from
    there up to ``planar_speed_floor`` are raised to it (never above v_bar), direction kept.
    """
    planar = actions[:, :2]
    speed = planar.norm(dim=1, keepdim=True).clamp(min=1e-6)
    target = speed.clamp(min=planar_speed_floor).minimum(velocity_limit[:, None])
    scale = (target / speed) * (speed >= min_planar_speed)
    wz = actions[:, 2:].clamp(-max_yaw_rate, max_yaw_rate)
    return torch.cat([planar * scale, wz], dim=1)
