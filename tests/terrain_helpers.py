"""Small hand-made terrains for the terrain tests: flat ground with chosen features."""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
import torch

from resnav.terrain.config import CourseConfig, CourseKind, Ramp, TerrainConfig, TraversabilityConfig
from resnav.terrain.courses import TestCourse
from resnav.terrain.features import Feature, stamp
from resnav.terrain.grid import HeightGrid
from resnav.terrain.shapes import Shape
from resnav.terrain.terrain import Terrain
from resnav.terrain.traversability import TraversabilityLayers

if TYPE_CHECKING:
    from resnav.envs.locomotion import LocomotionEnv
    from resnav.envs.navigation import NavigationEnv

SMALL = TerrainConfig(num_rows=3, border=1.0, seed=3)


def small_pit_terrain(terrain: TerrainConfig, pits: Ramp | None = None) -> TerrainConfig:
    """``terrain`` cut to 3 rows of 4 m tiles with ``pits`` (default 2 to 8) pits per pit tile."""
    return replace(terrain, num_rows=3, tile_size=4.0, pits=replace(terrain.pits, count=pits or Ramp(2, 8)))


def flat_with(
    items: list[tuple[str, Shape, float]], size: float = 8.0, res: float = 0.04
) -> tuple[Terrain, TraversabilityLayers]:
    """A flat ``size`` x ``size`` grid centred on the origin with ``(kind, shape, height)`` features."""
    base = HeightGrid.flat(size, size, res)
    true, ids = base.heights.copy(), np.zeros(base.shape, dtype=np.int32)
    feats: list[Feature] = []
    for kind, shape, height in items:
        feats.append(stamp(true, base, ids, kind, kind, shape, height, 0, len(feats) + 1))  # type: ignore[arg-type]
    terrain = Terrain(HeightGrid(true, res, base.origin), base, ids, tuple(feats))
    return terrain, TraversabilityLayers.build(terrain, TraversabilityConfig())


def flat_course(
    items: list[tuple[str, Shape, float]],
    kind: CourseKind,
    starts: list[tuple[float, float]],
    targets: list[tuple[float, float]],
    size: float = 8.0,
) -> TestCourse:
    """A test course on ``flat_with(items, size)``: one lane per start (x, y) facing +x, with its target."""
    terrain, layers = flat_with(items, size=size)
    return TestCourse(
        config=CourseConfig(kind=kind, num_lanes=len(starts)),
        terrain=terrain,
        layers=layers,
        starts=np.array([[x, y, 0.0] for x, y in starts]),
        targets=np.array([[x, y, 0.0] for x, y in targets]),
        start_yaw=np.zeros(len(starts)),
    )


def distance_to_level_spawns(env: LocomotionEnv | NavigationEnv, level: int) -> torch.Tensor:
    """Each robot's planar distance [n] to the nearest spawn point of its column's tile at ``level``."""
    points = env.spawn_points[level, env.curriculum.types, :, :2]  # [n, P, 2]
    return (points - env.state.base_pos_w[:, None, :2]).norm(dim=-1).min(dim=1).values
