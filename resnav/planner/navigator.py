"""``RmpPlanner``: the Planner baseline behind the ``Navigator`` interface.

Per env and navigation step it builds the fields of the perceived map (``batch.planner_map``,
yaw-aligned and centred on the robot; min-pooled to ``PlannerConfig.map_resolution`` if finer)
for the target, and runs the controller on them. It keeps
no state between steps, so ``reset`` does nothing. Envs are planned one after another on the CPU;
the per-env cost is in ``benchmarks/bench_planner.py``.
"""

from __future__ import annotations

import numpy as np
import torch

from resnav.navigators.base import NavBatch
from resnav.planner.config import PlannerConfig
from resnav.planner.controller import RmpController
from resnav.planner.fields import Fields, build_fields, pool_blocks


def goal_in_yaw_frame(batch: NavBatch) -> tuple[torch.Tensor, torch.Tensor]:
    """Target position [N, 2] in each robot's yaw frame and the heading error [N] in (-pi, pi]."""
    d = (batch.target_pos_w[:, :2] - batch.base_pos_w[:, :2]).double()
    yaw = batch.base_yaw.double()
    c, s = torch.cos(yaw), torch.sin(yaw)
    goal = torch.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], dim=-1)
    err = batch.target_yaw.double() - yaw
    return goal, torch.atan2(torch.sin(err), torch.cos(err))


class RmpPlanner:
    """Locally reactive controller (SDF + geodesic field + RMPs) on the perceived planner map."""

    def __init__(self, cfg: PlannerConfig | None = None) -> None:
        self.cfg = cfg or PlannerConfig()
        self.controller = RmpController(self.cfg.rmp)

    def reset(self, env_ids: torch.Tensor) -> None:
        """Nothing to reset: the planner is memoryless."""

    def input_pool(self, shape: tuple[int, ...], resolution: float) -> int:
        """Block size that min-pools a map of ``shape`` at ``resolution`` to ``cfg.map_resolution`` (1: none)."""
        if self.cfg.map_resolution is None or resolution >= self.cfg.map_resolution:
            return 1
        pool = round(self.cfg.map_resolution / resolution)
        return pool if pool > 1 and all(k % pool == 0 for k in shape) else 1

    def plan(
        self,
        trav: np.ndarray,
        resolution: float,
        goal_xy: np.ndarray,
        yaw_error: float,
        twist: np.ndarray,
        max_lin_vel: float | None = None,
    ) -> tuple[np.ndarray, Fields]:
        """Command [3] and fields for one robot: map [H, W], goal [2] in its yaw frame, twist [3]."""
        pool = self.input_pool(trav.shape, resolution)
        if pool > 1:
            trav, resolution = pool_blocks(trav, pool, np.min), resolution * pool
        fields = build_fields(trav, resolution, goal_xy, self.cfg.fields)
        return self.controller(fields, goal_xy, yaw_error, twist, max_lin_vel), fields

    def act(self, batch: NavBatch) -> torch.Tensor:
        """Commands [N, 3] = (vx, vy, wz) in the base frame."""
        if batch.planner_map is None:
            raise ValueError("RmpPlanner needs batch.planner_map [N, H, W]; got None")
        n = batch.base_pos_w.shape[0]
        if batch.planner_map.ndim != 3 or batch.planner_map.shape[0] != n:
            raise ValueError(f"planner_map must be [N={n}, H, W], got {tuple(batch.planner_map.shape)}")
        goal, yaw_error = goal_in_yaw_frame(batch)
        twist = torch.cat([batch.base_lin_vel_b[:, :2], batch.base_ang_vel_b[:, 2:]], dim=-1).double()
        maps = batch.planner_map.detach().cpu().numpy()
        goal, yaw_error, twist = goal.cpu().numpy(), yaw_error.cpu().numpy(), twist.cpu().numpy()
        limit = batch.velocity_limit.detach().cpu().numpy()
        res = float(batch.planner_map_resolution)
        cmd = np.stack(
            [self.plan(maps[i], res, goal[i], float(yaw_error[i]), twist[i], float(limit[i]))[0] for i in range(n)]
        )
        return torch.as_tensor(cmd, dtype=torch.float32, device=batch.base_pos_w.device)
