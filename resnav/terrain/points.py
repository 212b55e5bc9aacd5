"""Spawn and target points: clear of features, and all in one region the robot can walk through."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from resnav.terrain.grid import HeightGrid

_EIGHT = np.ones((3, 3), dtype=bool)


def clearance(trav: np.ndarray, resolution: float, untraversable_below: float) -> np.ndarray:
    """Distance [m] from each cell to the nearest untraversable cell (inf if there is none)."""
    blocked = trav < untraversable_below
    if not blocked.any():
        return np.full(trav.shape, np.inf, dtype=np.float32)
    return (ndimage.distance_transform_edt(~blocked) * resolution).astype(np.float32)


def largest_free_region(clear: np.ndarray, reach_radius: float) -> np.ndarray:
    """Mask of the largest 8-connected region of robot centres at least ``reach_radius`` clear."""
    labels, n = ndimage.label(clear >= reach_radius, structure=_EIGHT)
    if n == 0:
        return np.zeros(clear.shape, dtype=bool)
    sizes = np.bincount(labels.ravel())[1:]
    return labels == 1 + int(np.argmax(sizes))


def connected(clear: np.ndarray, reach_radius: float, a: tuple[int, int], b: tuple[int, int]) -> bool:
    """Whether cells ``a`` and ``b`` lie in one region of robot centres ``reach_radius`` clear."""
    labels, _ = ndimage.label(clear >= reach_radius, structure=_EIGHT)
    return bool(labels[a] != 0 and labels[a] == labels[b])


def sample_points(
    rng: np.random.Generator, grid: HeightGrid, mask: np.ndarray, offset: tuple[int, int], n: int
) -> np.ndarray:
    """``n`` world points [n, 3] on cells of ``mask`` (a window of ``grid`` starting at ``offset``).

    Drawn without replacement when the mask has enough cells; z is the true ground height.
    """
    cells = np.argwhere(mask)
    if len(cells) == 0:
        raise ValueError(f"no free cell to place points in the window at cell offset {offset}")
    pick = cells[rng.choice(len(cells), size=n, replace=len(cells) < n)] + np.asarray(offset)
    x0, y0 = grid.origin
    xy = np.asarray([x0, y0]) + pick * grid.resolution
    z = grid.heights[pick[:, 0], pick[:, 1]]
    return np.column_stack([xy, z]).astype(np.float32)
