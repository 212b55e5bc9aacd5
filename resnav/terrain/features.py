"""Features on top of the base terrain: untraversable obstacles and pits, each with an id and a mask.

A feature is stamped into the true height grid as a flat-topped block (obstacle) or a
flat-floored hole (pit) and into an id map (``ids[i, j] = k`` for feature ``k``, 0 for none).
Features keep at least ``gap`` from each other, so that masks (and the traversability filter's
neighbourhoods around them) never overlap.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from resnav.terrain.config import ObstacleConfig, PitConfig
from resnav.terrain.grid import HeightGrid
from resnav.terrain.shapes import Box, Disc, Shape

FeatureKind = Literal["obstacle", "pit"]
KIND_CODE: dict[str, int] = {"none": 0, "obstacle": 1, "pit": 2}


@dataclass(frozen=True)
class Feature:
    """One obstacle or pit. ``level`` is the absolute height [m] of its top (obstacle) or floor (pit);
    ``group`` is the tile (``row * num_cols + col``) or the course lane it belongs to."""

    kind: FeatureKind
    name: str
    shape: Shape
    level: float
    group: int


Sampler = Callable[[np.random.Generator, float, float], tuple[str, Shape]]


def sample_obstacle(rng: np.random.Generator, cx: float, cy: float, cfg: ObstacleConfig) -> tuple[str, Shape]:
    """A box, a wall or a round pillar centred at (cx, cy), of random size and yaw."""
    name = rng.choice(["box", "wall", "pillar"], p=np.asarray(cfg.shape_weights) / sum(cfg.shape_weights))
    yaw = rng.uniform(-np.pi, np.pi)
    if name == "box":
        hx, hy = rng.uniform(*cfg.box_side, size=2) / 2
        return "box", Box(cx, cy, hx, hy, yaw)
    if name == "wall":
        return "wall", Box(cx, cy, rng.uniform(*cfg.wall_length) / 2, rng.uniform(*cfg.wall_thickness) / 2, yaw)
    return "pillar", Disc(cx, cy, rng.uniform(*cfg.pillar_radius))


def sample_pit(rng: np.random.Generator, cx: float, cy: float, cfg: PitConfig) -> tuple[str, Shape]:
    """A square-ish pit of random yaw or a round pit centred at (cx, cy)."""
    if rng.random() < cfg.round_weight:
        return "round_pit", Disc(cx, cy, rng.uniform(*cfg.radius))
    hx, hy = rng.uniform(*cfg.side, size=2) / 2
    return "square_pit", Box(cx, cy, hx, hy, rng.uniform(-np.pi, np.pi))


def footprint(grid: HeightGrid, shape: Shape, inflate: float = 0.0) -> tuple[slice, slice, np.ndarray]:
    """Cells of ``grid`` within ``inflate`` of ``shape``, as a bounding-box slice and a mask over it."""
    (x0, y0), res, (nx, ny) = grid.origin, grid.resolution, grid.shape
    reach = shape.radius + inflate + res
    cx, cy = shape.cx, shape.cy
    i0, i1 = max(int(np.floor((cx - reach - x0) / res)), 0), min(int(np.ceil((cx + reach - x0) / res)) + 1, nx)
    j0, j1 = max(int(np.floor((cy - reach - y0) / res)), 0), min(int(np.ceil((cy + reach - y0) / res)) + 1, ny)
    x = x0 + np.arange(i0, i1)[:, None] * res
    y = y0 + np.arange(j0, j1)[None, :] * res
    return slice(i0, i1), slice(j0, j1), shape.sdf(x, y) <= inflate


def stamp(
    true: np.ndarray,
    base: HeightGrid,
    ids: np.ndarray,
    kind: FeatureKind,
    name: str,
    shape: Shape,
    height: float,
    group: int,
    new_id: int,
) -> Feature:
    """Write one feature into ``true`` and ``ids`` (in place); ``height`` is above/below the ground."""
    sx, sy, mask = footprint(base, shape)
    if not mask.any():
        raise ValueError(f"feature {name} at ({shape.cx:.2f}, {shape.cy:.2f}) covers no grid cell")
    ground = base.heights[sx, sy][mask]
    level = float(ground.max() + height) if kind == "obstacle" else float(ground.min() - height)
    true[sx, sy][mask] = level
    ids[sx, sy][mask] = new_id
    return Feature(kind, name, shape, level, group)


def place_features(
    rng: np.random.Generator,
    true: np.ndarray,
    base: HeightGrid,
    ids: np.ndarray,
    features: list[Feature],
    region: tuple[float, float, float, float],
    count: int,
    kind: FeatureKind,
    sampler: Sampler,
    height_range: tuple[float, float],
    gap: float,
    group: int,
    max_tries: int = 60,
) -> int:
    """Place up to ``count`` features inside ``region = (x_lo, x_hi, y_lo, y_hi)`` by rejection.

    A candidate is rejected when it comes within ``gap`` of a feature already placed or when it
    does not fit in the region. Appends to ``features``; returns how many were placed.
    """
    x_lo, x_hi, y_lo, y_hi = region
    placed = 0
    for _ in range(count):
        for _ in range(max_tries):
            name, shape = sampler(rng, rng.uniform(x_lo, x_hi), rng.uniform(y_lo, y_hi))
            r = shape.radius
            if not (x_lo + r <= shape.cx <= x_hi - r and y_lo + r <= shape.cy <= y_hi - r):
                continue
            sx, sy, near = footprint(base, shape, inflate=gap)
            if (ids[sx, sy][near] != 0).any():
                continue
            height = rng.uniform(*height_range)
            features.append(stamp(true, base, ids, kind, name, shape, height, group, len(features) + 1))
            placed += 1
            break
    return placed
