"""Distance fields on the robot-centred traversability map: signed distance and geodesic distance.

A map is [H, W] with ``map[i, j]`` at ``((i - ci) * res, (j - cj) * res)`` in the robot's yaw
frame, ``c = (shape - 1) / 2``: axis 0 forward, axis 1 left, the robot at the centre. Non-finite
cells are unknown; they count as free, at an extra geodesic cost.

- Signed distance field (SDF) of untraversable space (``trav < obstacle_below``): the Euclidean
  distance transforms of the free and the blocked mask, so that the boundary half a cell from
  either side is zero; positive in free space, in metres; then a box blur.
- Geodesic distance to the goal: Fast Marching (scikit-fmm) on the cost
  ``cost_untraversable (1 - trav) + 1 + cost_unknown [unknown]``, where cells within
  ``geodesic_clearance`` of untraversable space count as untraversable (so the path avoids gaps
  the body's obstacle terms will not let it through), on blocks of ``geodesic_pool`` x
  ``geodesic_pool`` cells that keep their highest cost (a pool of 2 makes the march 4 x cheaper;
  the SDF keeps the full resolution). Unknown space is added around the map, up to
  ``geodesic_margin``, until it holds the goal; the march starts from a small circle around the
  goal, or, for a goal still beyond, from the arc of the circle around it that reaches one cell
  into the domain. ``Fields.geodesic`` covers that grown domain, on the map's centre.

``Fields.sample`` reads a field and its normalised gradient (ascending) at body points, so no
full gradient image is ever built: for the SDF by bilinear interpolation of central differences;
for the geodesic field by bilinear interpolation of the cells' unit upwind differences (see
``sample_upwind_direction``). The clearance leaves corridors only a few 16 cm cells wide between
cells of 21 x the cost, whose arrival times are far higher; central differences there read those
walls and point across the corridor, or back, depending on where in the cell the robot stands,
so the commanded direction flipped from step to step and the robot dithered on the spot.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np
import skfmm
from scipy import ndimage

from resnav.planner.config import FieldConfig

FieldName = Literal["sdf", "geodesic"]


@lru_cache(maxsize=8)
def map_coordinates(shape: tuple[int, int], resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """Coordinates x [H, 1] and y [1, W] [m] of the cell centres of a robot-centred map."""
    x = (np.arange(shape[0]) - (shape[0] - 1) / 2) * resolution
    y = (np.arange(shape[1]) - (shape[1] - 1) / 2) * resolution
    return x[:, None], y[None, :]


def signed_distance(blocked: np.ndarray, resolution: float, blur_cells: int = 1) -> np.ndarray:
    """SDF [m] of ``blocked`` cells: > 0 in free space, < 0 inside, 0 half a cell off the boundary."""
    if not blocked.any():
        return np.full(blocked.shape, float(np.hypot(*blocked.shape)) * resolution)
    if blocked.all():
        return np.full(blocked.shape, -float(np.hypot(*blocked.shape)) * resolution)
    outside = ndimage.distance_transform_edt(~blocked)
    inside = ndimage.distance_transform_edt(blocked)
    sdf = np.where(blocked, 0.5 - inside, outside - 0.5) * resolution
    if blur_cells > 1:
        sdf = ndimage.uniform_filter(sdf, size=blur_cells, mode="nearest")
    return sdf


def clip_to_map(goal_xy: np.ndarray, shape: tuple[int, int], resolution: float, margin_cells: float = 1) -> np.ndarray:
    """``goal_xy`` [2], moved along the ray from the robot to ``margin_cells`` inside the map edge."""
    half = (np.asarray(shape, dtype=np.float64) - 1) / 2 - margin_cells
    scale = np.abs(goal_xy) / (half * resolution)
    return goal_xy / max(1.0, float(scale.max()))


def pool_blocks(values: np.ndarray, pool: int, reduce: Callable[..., np.ndarray] = np.max) -> np.ndarray:
    """``reduce`` over each ``pool`` x ``pool`` block of ``values`` [H, W] (both divisible by ``pool``)."""
    if pool == 1:
        return values
    h, w = values.shape
    if h % pool or w % pool:
        raise ValueError(f"map shape {values.shape} must be divisible by the pool {pool}")
    return reduce(values.reshape(h // pool, pool, w // pool, pool), axis=(1, 3))


def geodesic_distance(
    cost: np.ndarray, resolution: float, goal_xy: np.ndarray, seed_radius: float, order: int = 1
) -> np.ndarray:
    """Cost-weighted distance [m] from every cell of ``cost`` to the circle of ``seed_radius`` around ``goal_xy``."""
    x, y = map_coordinates(cost.shape, resolution)
    phi = np.hypot(x - goal_xy[0], y - goal_xy[1]) - seed_radius
    return np.ma.getdata(skfmm.travel_time(phi, 1.0 / cost, dx=resolution, order=order))


def pad_for_goal(cost: np.ndarray, resolution: float, goal_xy: np.ndarray, cfg: FieldConfig) -> np.ndarray:
    """``cost`` grown on every side by unknown space, up to ``cfg.geodesic_margin``, until it holds the goal."""
    half = (min(cost.shape) - 1) / 2 * resolution
    beyond = float(np.abs(goal_xy).max()) + 2 * resolution - half
    cells = min(int(np.ceil(beyond / resolution)), int(cfg.geodesic_margin / resolution))
    if cells <= 0:
        return cost
    return np.pad(cost, cells, constant_values=1.0 + cfg.cost_unknown)


def seed_radius(goal_xy: np.ndarray, shape: tuple[int, int], resolution: float) -> float:
    """Radius [m] of the geodesic seed around the goal: one cell, or, for a goal beyond the map, the
    circle through the point where the ray to the goal is one cell short of the map edge."""
    beyond = float(np.hypot(*goal_xy) - np.hypot(*clip_to_map(goal_xy, shape, resolution)))
    return beyond + resolution


_PATCH = np.arange(-1, 3)


def _patches(field: np.ndarray, resolution: float, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The 4 x 4 cells [P, 4, 4] around map points [P, 2] and the bilinear weights [P, 2, 2] of their
    middle 2 x 2 cells. Points outside the map read its edge."""
    shape = np.asarray(field.shape)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"points must be [P, 2], got {points.shape}")
    if (shape < 4).any():
        raise ValueError(f"field must be at least 4 x 4 cells, got {field.shape}")
    f = points / resolution + (shape - 1) / 2
    base = np.clip(np.floor(f).astype(np.int64), 1, shape - 3)
    t = np.clip(f - base, 0.0, 1.0)
    offsets = (_PATCH[:, None] * shape[1] + _PATCH).ravel()
    patch = field.ravel()[(base[:, 0] * shape[1] + base[:, 1])[:, None] + offsets].reshape(-1, 4, 4)
    wt = np.stack([1.0 - t, t], axis=-1)  # [P, axis, 2]
    return patch, wt[:, 0, :, None] * wt[:, 1, None, :]


def sample_with_gradient(field: np.ndarray, resolution: float, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear value [P] and gradient [P, 2] (central differences) of ``field`` at map points [P, 2].

    Points outside the map read its edge (the gradient there is that of the nearest interior cell).
    """
    patch, w = _patches(field, resolution, points)
    diff = np.stack([patch[:, 2:, 1:3] - patch[:, :2, 1:3], patch[:, 1:3, 2:] - patch[:, 1:3, :2]], axis=1)
    value = (patch[:, 1:3, 1:3] * w).sum((1, 2))
    return value, (diff * w[:, None]).sum((2, 3)) / (2 * resolution)


def sample_upwind_direction(field: np.ndarray, resolution: float, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear value [P] and ascending direction [P, 2] of an arrival-time ``field`` at map points [P, 2].

    Each of the 2 x 2 cells around a point takes the upwind (Godunov) difference along each axis:
    the one-sided difference towards its lower neighbour, or none where both neighbours are
    higher, as in first-order Fast Marching's own update. The cells' unit directions are then
    blended bilinearly. Unlike central differences, this does not read across a cost wall: in a
    corridor of cheap cells between expensive ones, the expensive cells' far higher arrival times
    do not enter a cheap cell's gradient, and an expensive cell's steep gradient weighs no more
    than a cheap one's. Points outside the map read its edge.
    """
    patch, w = _patches(field, resolution, points)
    centre = patch[:, 1:3, 1:3]
    before = np.stack([patch[:, :2, 1:3], patch[:, 1:3, :2]], axis=1)  # [P, axis, 2, 2] neighbours at -1
    after = np.stack([patch[:, 2:, 1:3], patch[:, 1:3, 2:]], axis=1)  # and at +1
    mid = centre[:, None]
    grad = np.where(before <= after, np.maximum(mid - before, 0.0), np.minimum(after - mid, 0.0))
    unit = grad / np.maximum(np.sqrt((grad * grad).sum(1, keepdims=True)), 1e-300)
    return (centre * w).sum((1, 2)), (unit * w[:, None]).sum((2, 3))


@dataclass
class Fields:
    """The fields of one map, for ``goal`` [2] in the map frame.

    ``sdf`` has the map's ``resolution``; ``geodesic`` is coarser by ``geodesic_pool``, on the
    same centre, and measures the cost to the circle of ``seed_radius`` around the goal.
    """

    traversability: np.ndarray
    sdf: np.ndarray
    geodesic: np.ndarray
    resolution: float
    geodesic_resolution: float
    goal: np.ndarray
    seed_radius: float

    def sample(self, name: FieldName, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Value [P] and unit ascending gradient [P, 2] (zero where flat) of field ``name`` at ``points`` [P, 2]."""
        points = np.asarray(points, dtype=np.float64)
        if name == "sdf":
            value, grad = sample_with_gradient(self.sdf, self.resolution, points)
        elif name == "geodesic":
            value, grad = sample_upwind_direction(self.geodesic, self.geodesic_resolution, points)
        else:
            raise ValueError(f"field name must be 'sdf' or 'geodesic', got {name!r}")
        norm = np.sqrt((grad * grad).sum(-1, keepdims=True))
        return value, np.divide(grad, norm, out=np.zeros_like(grad), where=norm > 1e-9)


def build_fields(trav: np.ndarray, resolution: float, goal_xy: np.ndarray, cfg: FieldConfig | None = None) -> Fields:
    """Fields of the traversability map ``trav`` [H, W] for a goal at ``goal_xy`` [2] in the map frame."""
    cfg = cfg or FieldConfig()
    trav = np.asarray(trav, dtype=np.float64)
    if trav.ndim != 2 or min(trav.shape) < 4 * cfg.geodesic_pool:
        need = 4 * cfg.geodesic_pool
        raise ValueError(f"traversability map must be 2-D and at least {need} x {need} cells, got {trav.shape}")
    if not resolution > 0:
        raise ValueError(f"map resolution must be > 0, got {resolution}")
    goal = np.asarray(goal_xy, dtype=np.float64).reshape(-1)
    if goal.shape != (2,) or not np.isfinite(goal).all():
        raise ValueError(f"goal_xy must be 2 finite numbers, got {goal_xy}")
    unknown = ~np.isfinite(trav)
    trav = np.clip(np.where(unknown, 1.0, trav), 0.0, 1.0)
    sdf = signed_distance(trav < cfg.obstacle_below, resolution, cfg.sdf_blur_cells)
    passable = np.where(sdf < cfg.geodesic_clearance, 0.0, trav)  # the body's centre cannot get closer
    cost = cfg.cost_untraversable * (1.0 - passable) + 1.0
    if cfg.cost_unknown:
        cost += cfg.cost_unknown * unknown
    coarse_res = resolution * cfg.geodesic_pool
    coarse = pad_for_goal(pool_blocks(cost, cfg.geodesic_pool, np.max), coarse_res, goal, cfg)
    radius = seed_radius(goal, coarse.shape, coarse_res)
    geodesic = geodesic_distance(coarse, coarse_res, goal, radius, cfg.fmm_order)
    return Fields(trav, sdf, geodesic, resolution, coarse_res, goal, radius)
