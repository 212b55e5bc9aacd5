"""The ``Navigator`` interface shared by the learned policy and the planner baseline.

Evaluation treats every navigator alike: at each navigation step (10 Hz) it builds
one ``NavBatch`` for all envs and asks ``act`` for velocity commands (vx, vy, wz)
in the base frame; ``reset`` is called for envs that start a new episode.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import torch
from tensordict import TensorDict


@dataclass
class NavBatch:
    """What a navigator may read at one navigation step, batched over N envs.

    A navigator reads only what it needs: the learned policy its observation groups,
    the planner its pose, goal and perceived 8 m map.
    """

    base_pos_w: torch.Tensor  # [N, 3]
    base_yaw: torch.Tensor  # [N]
    base_lin_vel_b: torch.Tensor  # [N, 3]
    base_ang_vel_b: torch.Tensor  # [N, 3]
    target_pos_w: torch.Tensor  # [N, 3]
    target_yaw: torch.Tensor  # [N]
    time_left: torch.Tensor  # [N] seconds
    velocity_limit: torch.Tensor  # [N] m/s
    policy_obs: TensorDict | None = None  # the learned policy's observation groups
    planner_map: torch.Tensor | None = None  # [N, H, W] perceived traversability around the robot (1 = free)
    planner_map_resolution: float = 0.04  # [m] per cell of ``planner_map`` (axis 0 forward, axis 1 left)


@runtime_checkable
class Navigator(Protocol):
    """Maps a ``NavBatch`` to base-frame velocity commands [N, 3] = (vx, vy, wz)."""

    def reset(self, env_ids: torch.Tensor) -> None: ...

    def act(self, batch: NavBatch) -> torch.Tensor: ...
