"""The classical traversability filter, and its layers precomputed once per terrain.

Filter (per 4 cm cell, on a height grid ``h``; 1 = flat and free, 0 = untraversable):

1. slope: ``atan |grad(G * h)|`` with ``G`` a Gaussian of sigma ``smoothing`` (0.04 m);
   ``t_slope = clip(1 - slope / slope_crit, 0, 1)`` with ``slope_crit`` 0.6 rad (the Planner's).
2. step height against the local ground: ``step = max_W h - min_W h`` over the square window
   ``W`` of half-width ``step_window`` (0.12 m); ``t_step = clip(1 - step / step_crit, 0, 1)``
   with ``step_crit`` 0.35 m, the step ANYmal cannot climb.
3. ``trav = 0.5 t_slope + 0.5 t_step`` (the Planner's equal weighting), and ``trav = 0`` where
   ``step >= step_crit``: a wall or a pit edge is untraversable however flat it is next to it.
4. Cells enclosed by untraversable cells (``trav < untraversable_below``) are set to 0: the top
   of an obstacle and the floor of a pit are flat, but cannot be reached.

The filter reads ``h`` only within ``support_cells`` of a cell. Features lie farther apart
than twice that, so near each feature the perceived traversability is either that of the
true grid (feature visible) or of the base grid (feature invisible): ``TraversabilityLayers``
stores both and, per cell, the one feature whose visibility decides (``influence``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from resnav.terrain.config import TraversabilityConfig
from resnav.terrain.terrain import Terrain


def support_cells(resolution: float, cfg: TraversabilityConfig) -> int:
    """Radius [cells] of the neighbourhood the filter reads (Gaussian at 2 sigma + gradient)."""
    smooth = math.ceil(2.0 * cfg.smoothing / resolution) + 1
    return max(smooth, round(cfg.step_window / resolution))


def fill_enclosed(blocked: np.ndarray) -> np.ndarray:
    """``blocked`` plus every free region that does not reach the grid edge (8-connected)."""
    labels, _ = ndimage.label(~blocked, structure=np.ones((3, 3), dtype=bool))
    edge = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    outside = np.isin(labels, edge[edge > 0])
    return blocked | ~outside


def traversability(heights: np.ndarray, resolution: float, cfg: TraversabilityConfig) -> np.ndarray:
    """The filter above: float32 traversability in [0, 1], same shape as ``heights``."""
    h = np.asarray(heights, dtype=np.float64)
    smooth = ndimage.gaussian_filter(h, sigma=cfg.smoothing / resolution, truncate=2.0, mode="nearest")
    gx, gy = np.gradient(smooth, resolution)
    slope = np.arctan(np.hypot(gx, gy))
    window = 2 * round(cfg.step_window / resolution) + 1
    step = ndimage.maximum_filter(h, size=window, mode="nearest") - ndimage.minimum_filter(
        h, size=window, mode="nearest"
    )
    trav = 0.5 * np.clip(1.0 - slope / cfg.slope_crit, 0.0, 1.0) + 0.5 * np.clip(1.0 - step / cfg.step_crit, 0.0, 1.0)
    trav[step >= cfg.step_crit] = 0.0
    trav[fill_enclosed(trav < cfg.untraversable_below)] = 0.0
    return trav.astype(np.float32)


def disc_footprint(radius_cells: float) -> np.ndarray:
    """Boolean square array of the cells within ``radius_cells`` of the centre."""
    r = math.floor(radius_cells)
    i = np.arange(-r, r + 1)
    return i[:, None] ** 2 + i[None, :] ** 2 <= radius_cells**2 + 1e-9


@dataclass
class TraversabilityLayers:
    """Traversability of the true and the base grid, and the feature that decides each cell.

    ``influence[i, j]`` is the id of the one feature within the filter's reach (0: none), so the
    perceived traversability is ``true`` where that feature is visible (or none) and ``base``
    where it is invisible. ``pool_cells`` > 0 means all three were min-pooled (``influence``:
    dilated) over a disc of that radius.
    """

    true: np.ndarray
    base: np.ndarray
    influence: np.ndarray
    reach_cells: int
    pool_cells: float = 0.0

    @classmethod
    def build(cls, terrain: Terrain, cfg: TraversabilityConfig) -> TraversabilityLayers:
        res = terrain.true.resolution
        reach = support_cells(res, cfg)
        return cls(
            true=traversability(terrain.true.heights, res, cfg),
            base=traversability(terrain.base.heights, res, cfg),
            influence=dilate_ids(terrain.feature_ids, reach),
            reach_cells=reach,
        )

    def pooled(self, radius_cells: float) -> TraversabilityLayers:
        """Min-pooled copies over a disc of ``radius_cells``: what a pooled map cell sees."""
        if radius_cells <= 0:
            return self
        disc = disc_footprint(radius_cells)
        r = disc.shape[0] // 2
        return TraversabilityLayers(
            true=ndimage.minimum_filter(self.true, footprint=disc, mode="nearest"),
            base=ndimage.minimum_filter(self.base, footprint=disc, mode="nearest"),
            influence=dilate_ids(self.influence, r),
            reach_cells=self.reach_cells + r,
            pool_cells=radius_cells,
        )


def dilate_ids(ids: np.ndarray, radius_cells: int) -> np.ndarray:
    """Grow each nonzero id by a square of ``radius_cells``; raises if two ids would meet."""
    if radius_cells <= 0:
        return ids.astype(np.int32)
    size = 2 * radius_cells + 1
    grown = ndimage.maximum_filter(ids, size=size, mode="constant", cval=0)
    big = np.iinfo(np.int32).max
    low = ndimage.minimum_filter(np.where(ids > 0, ids, big), size=size, mode="constant", cval=big)
    clash = (grown > 0) & (low != grown)
    if clash.any():
        i, j = np.argwhere(clash)[0]
        raise ValueError(
            f"features {low[i, j]} and {grown[i, j]} lie within {size} cells of each other (at cell "
            f"({i}, {j})); keep features farther apart (feature_gap) than the traversability reach"
        )
    return grown.astype(np.int32)
