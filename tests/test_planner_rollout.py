"""Planner in closed loop: kinematic rollouts on real terrain maps (physics: ``test_closed_loop_planner.py``).

A kinematic rollout integrates the commanded twist exactly (perfect velocity tracking) at 10 Hz;
each step the planner reads the perceived 8 m map from ``TraversabilityMap`` like in the envs.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from resnav.navigators import NavBatch
from resnav.planner import RmpPlanner
from resnav.terrain import CourseConfig, MapSpec, Terrain, TraversabilityMap, build_course
from resnav.terrain.shapes import Box
from resnav.terrain.traversability import TraversabilityLayers
from tests.terrain_helpers import flat_with

SPEC = MapSpec(100, 0.08, 2)  # the planner map of the benchmark: 8 m at 8 cm, min-pooled from 4 cm
DT = 0.1
STEPS = 180  # 18 s, the evaluation episode
REACH = 0.5  # success radius [m]
BODY = 0.5, 0.25  # half length and half width of the facts' 1.0 x 0.5 m footprint


def body_points() -> torch.Tensor:
    """[B, 2] points every 5 cm over the footprint, base frame."""
    x = torch.linspace(-BODY[0], BODY[0], 21)
    y = torch.linspace(-BODY[1], BODY[1], 11)
    return torch.stack(torch.meshgrid(x, y, indexing="ij"), dim=-1).reshape(-1, 2)


def blocked_under_body(terrain: Terrain, layers: TraversabilityLayers, pos: torch.Tensor, yaw: torch.Tensor):
    """[N] True where the footprint covers a truly untraversable cell (trav < 0.1)."""
    pts = body_points()
    c, s = torch.cos(yaw)[:, None], torch.sin(yaw)[:, None]
    wx = pos[:, :1] + c * pts[:, 0] - s * pts[:, 1]
    wy = pos[:, 1:2] + s * pts[:, 0] + c * pts[:, 1]
    grid = terrain.true
    ix = ((wx - grid.origin[0]) / grid.resolution).round().long().clamp(0, grid.shape[0] - 1)
    iy = ((wy - grid.origin[1]) / grid.resolution).round().long().clamp(0, grid.shape[1] - 1)
    return torch.as_tensor(layers.true)[ix, iy].lt(0.1).any(dim=1)


def rollout(
    terrain: Terrain,
    layers: TraversabilityLayers,
    start: torch.Tensor,
    yaw: torch.Tensor,
    target: torch.Tensor,
    visible: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Positions [T, N, 2], the step each env first reached its target (or -1), collisions [T, N]."""
    maps = TraversabilityMap(terrain, layers, SPEC)
    planner = RmpPlanner()
    n = len(start)
    pos, yaw, vel = start.clone().float(), yaw.clone().float(), torch.zeros(n, 3)
    reached = torch.full((n,), -1)
    path, hits = [], []
    for t in range(STEPS):
        batch = NavBatch(
            base_pos_w=pos,
            base_yaw=yaw,
            base_lin_vel_b=torch.cat([vel[:, :2], torch.zeros(n, 1)], dim=1),
            base_ang_vel_b=torch.cat([torch.zeros(n, 2), vel[:, 2:]], dim=1),
            target_pos_w=target,
            target_yaw=torch.zeros(n),
            time_left=torch.full((n,), (STEPS - t) * DT),
            velocity_limit=torch.ones(n),
            planner_map=maps(pos, yaw, visible),
            planner_map_resolution=SPEC.cell_size,
        )
        vel = planner.act(batch)
        c, s = torch.cos(yaw), torch.sin(yaw)
        pos = pos.clone()
        pos[:, 0] += (c * vel[:, 0] - s * vel[:, 1]) * DT
        pos[:, 1] += (s * vel[:, 0] + c * vel[:, 1]) * DT
        yaw = yaw + vel[:, 2] * DT
        near = (pos[:, :2] - target[:, :2]).norm(dim=1) < REACH
        reached = torch.where((reached < 0) & near, torch.full_like(reached, t), reached)
        path.append(pos[:, :2].clone())
        hits.append(blocked_under_body(terrain, layers, pos, yaw))
    return torch.stack(path), reached, torch.stack(hits)


def wall_scene() -> tuple[Terrain, TraversabilityLayers, torch.Tensor, torch.Tensor]:
    """A 3 m wall across the straight line from the start (-3, 0.2) to the target (3, 0)."""
    terrain, layers = flat_with([("obstacle", Box(0.0, 0.0, 0.15, 1.5), 1.0)], size=12.0)
    return terrain, layers, torch.tensor([[-3.0, 0.2, 0.6]]), torch.tensor([[3.0, 0.0, 0.6]])


def test_visible_wall_the_planner_goes_around_without_touching_it() -> None:
    terrain, layers, start, target = wall_scene()
    path, reached, hits = rollout(terrain, layers, start, torch.zeros(1), target, torch.ones(1, 2, dtype=torch.bool))
    assert reached[0] >= 0, f"did not reach the target; ended at {path[-1, 0].tolist()}"
    assert path[:, 0, 1].abs().max() > 1.5  # passed beside the wall's end
    assert not hits.any(), f"footprint on the wall at steps {hits[:, 0].nonzero().flatten().tolist()}"


def test_invisible_wall_the_planner_drives_into_it() -> None:
    """The perception failure the paper is about: the map shows nothing, so the path runs into the wall."""
    terrain, layers, start, target = wall_scene()
    visible = torch.tensor([[True, False]])  # column 0 is "no feature"
    path, _, hits = rollout(terrain, layers, start, torch.zeros(1), target, visible)
    assert hits.any()
    assert path[:, 0, 1].abs().max() < 0.5  # straight at it


def test_obstacle_course_fully_visible_reaches_most_targets() -> None:
    """Regression guard, not the paper's figure (its Planner reaches 100 %): 9 of these 10 lanes
    succeed today (7 while the geodesic direction came from central differences, which in the
    narrow corridors the clearance leaves flipped from step to step: lanes 1 and 7 dithered on the
    spot). Lane 3 still runs out of time, switching between two routes around a marginal gap."""
    course = build_course(CourseConfig(num_lanes=10, seed=1))
    n = len(course.starts)
    visible = torch.ones(n, course.terrain.num_features + 1, dtype=torch.bool)
    start, target = torch.as_tensor(course.starts).float(), torch.as_tensor(course.targets).float()
    _, reached, hits = rollout(course.terrain, course.layers, start, torch.as_tensor(course.start_yaw), target, visible)
    assert (reached >= 0).float().mean() >= 0.9, f"reached: {reached.tolist()}"
    assert hits.float().mean() < 0.01, f"collision steps per lane: {hits.sum(0).tolist()}"


def test_wall_scene_is_what_the_tests_assume() -> None:
    terrain, layers, start, target = wall_scene()
    on_line = blocked_under_body(terrain, layers, torch.tensor([[0.0, 0.0]]), torch.zeros(1))
    assert on_line.all() and math.isclose(float(target[0, 0] - start[0, 0]), 6.0)
    np.testing.assert_array_equal(blocked_under_body(terrain, layers, start, torch.zeros(1)).numpy(), [False])
