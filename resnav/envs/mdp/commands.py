"""Velocity commands (vx, vy, wz) for the locomotion policy, legged_gym style."""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from resnav.utils.rotations import wrap_angle, yaw_frame_xy


@dataclass
class VelocityCommandCfg:
    lin_vel_x: tuple[float, float] = (-1.0, 1.0)
    lin_vel_y: tuple[float, float] = (-1.0, 1.0)
    ang_vel_z: tuple[float, float] = (-1.0, 1.0)
    heading_mode: bool = True  # wz tracks a sampled heading: wz = clip(k * wrap(heading - yaw))
    heading_stiffness: float = 0.5
    heading_share: float = 1.0  # share of (non-standing) envs in heading mode
    standing_share: float = 0.1  # share of envs commanded to stand still
    resample_time_s: float = 10.0
    min_planar_speed: float = 0.2  # planar commands below this are zeroed
    # Share of the (non-standing) resamples whose planar command is slow: speed uniform in
    # [min_planar_speed, slow_speed_max], direction uniform. Uniform (vx, vy) rarely asks for the
    # creep a navigation policy needs near its target.
    slow_share: float = 0.0
    slow_speed_max: float = 0.45

    def __post_init__(self) -> None:
        if not 0.0 <= self.slow_share <= 1.0:
            raise ValueError(f"VelocityCommandCfg.slow_share must be in [0, 1], got {self.slow_share}")
        if self.slow_speed_max < self.min_planar_speed:
            raise ValueError(
                f"VelocityCommandCfg.slow_speed_max ({self.slow_speed_max}) must be >= min_planar_speed "
                f"({self.min_planar_speed})"
            )


class VelocityCommand:
    """Holds ``value`` [N, 3]; resamples per env every ``resample_time_s`` and at reset."""

    def __init__(self, cfg: VelocityCommandCfg, num_envs: int, device: torch.device, generator: torch.Generator):
        self.cfg = cfg
        self.gen = generator
        self.value = torch.zeros(num_envs, 3, device=device)
        self.heading = torch.zeros(num_envs, device=device)
        self.heading_mode = torch.zeros(num_envs, dtype=torch.bool, device=device)
        self.time_left = torch.zeros(num_envs, device=device)

    def _uniform(self, n: int, bounds: tuple[float, float]) -> torch.Tensor:
        low, high = bounds
        return low + (high - low) * torch.rand(n, generator=self.gen, device=self.value.device)

    def resample(self, env_ids: torch.Tensor) -> None:
        n, cfg = len(env_ids), self.cfg
        if n == 0:
            return
        value = torch.stack(
            [self._uniform(n, cfg.lin_vel_x), self._uniform(n, cfg.lin_vel_y), self._uniform(n, cfg.ang_vel_z)], dim=1
        )
        small = value[:, :2].norm(dim=1) < cfg.min_planar_speed
        value[small, :2] = 0.0
        if cfg.slow_share > 0.0:
            slow = torch.rand(n, generator=self.gen, device=value.device) < cfg.slow_share
            speed = self._uniform(n, (cfg.min_planar_speed, cfg.slow_speed_max))
            direction = self._uniform(n, (-math.pi, math.pi))
            creep = torch.stack([speed * torch.cos(direction), speed * torch.sin(direction)], dim=1)
            value[:, :2] = torch.where(slow[:, None], creep, value[:, :2])
        standing = torch.rand(n, generator=self.gen, device=value.device) < cfg.standing_share
        value[standing] = 0.0
        heading = cfg.heading_mode & (torch.rand(n, generator=self.gen, device=value.device) < cfg.heading_share)
        self.heading_mode[env_ids] = heading & ~standing
        self.heading[env_ids] = self._uniform(n, (-math.pi, math.pi))
        self.value[env_ids] = value
        self.time_left[env_ids] = cfg.resample_time_s

    def update(self, dt: float, base_yaw: torch.Tensor) -> None:
        """Advance timers, resample expired commands, and steer wz toward the heading."""
        self.time_left -= dt
        self.resample(torch.nonzero(self.time_left <= 0).flatten())
        wz = self.cfg.heading_stiffness * wrap_angle(self.heading - base_yaw)
        low, high = self.cfg.ang_vel_z
        self.value[:, 2] = torch.where(self.heading_mode, wz.clamp(low, high), self.value[:, 2])

    def point(self, envs: torch.Tensor, direction_w: torch.Tensor, speed: torch.Tensor, base_yaw: torch.Tensor) -> None:
        """Commands of ``envs`` [N] (bool): ``speed`` [N] along world ``direction_w`` [N, 2], no turning.

        Called every step, it keeps the robot on its world direction as it turns."""
        planar_b = yaw_frame_xy(direction_w, base_yaw) * speed[:, None]
        self.value[:, :2] = torch.where(envs[:, None], planar_b, self.value[:, :2])
        self.value[:, 2] = torch.where(envs, torch.zeros_like(self.value[:, 2]), self.value[:, 2])
        self.heading_mode &= ~envs
