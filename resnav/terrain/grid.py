"""A regular height grid: the one terrain representation shared by physics and perception."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class HeightGrid:
    """Heights on a regular xy grid.

    ``heights[i, j]`` is the ground height [m] at world
    ``x = origin[0] + i * resolution``, ``y = origin[1] + j * resolution``
    (cell centres; axis 0 is x, axis 1 is y).
    """

    heights: np.ndarray
    resolution: float
    origin: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if self.heights.ndim != 2 or min(self.heights.shape) < 2:
            raise ValueError(f"HeightGrid.heights must be 2-D with at least 2x2 cells, got {self.heights.shape}")
        if not self.resolution > 0:
            raise ValueError(f"HeightGrid.resolution must be positive, got {self.resolution}")
        if not np.isfinite(self.heights).all():
            raise ValueError("HeightGrid.heights contains NaN or inf")
        self.heights = np.ascontiguousarray(self.heights, dtype=np.float32)

    @property
    def shape(self) -> tuple[int, int]:
        return self.heights.shape  # type: ignore[return-value]

    @property
    def size(self) -> tuple[float, float]:
        """Extent [m] from the first to the last cell centre along x and y."""
        return ((self.shape[0] - 1) * self.resolution, (self.shape[1] - 1) * self.resolution)

    @property
    def center(self) -> tuple[float, float]:
        sx, sy = self.size
        return (self.origin[0] + sx / 2, self.origin[1] + sy / 2)

    def nearest_cell(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Indices (i, j) of the cells nearest to world points (``x``, ``y``), clamped to the grid."""
        i = np.clip(np.rint((np.asarray(x) - self.origin[0]) / self.resolution), 0, self.shape[0] - 1)
        j = np.clip(np.rint((np.asarray(y) - self.origin[1]) / self.resolution), 0, self.shape[1] - 1)
        return i.astype(int), j.astype(int)

    @classmethod
    def flat(cls, size_x: float, size_y: float, resolution: float = 0.04, height: float = 0.0) -> HeightGrid:
        """A flat grid centred on the world origin."""
        nx, ny = round(size_x / resolution) + 1, round(size_y / resolution) + 1
        origin = (-(nx - 1) * resolution / 2, -(ny - 1) * resolution / 2)
        return cls(np.full((nx, ny), height, dtype=np.float32), resolution, origin)

    def crop(self, center: tuple[float, float], half_size: float) -> HeightGrid:
        """The square sub-grid of about ``2 * half_size`` metres around world ``center`` (clamped to the grid)."""
        res, (x0, y0) = self.resolution, self.origin
        i0 = max(int((center[0] - half_size - x0) / res), 0)
        j0 = max(int((center[1] - half_size - y0) / res), 0)
        i1 = min(int((center[0] + half_size - x0) / res) + 1, self.shape[0])
        j1 = min(int((center[1] + half_size - y0) / res) + 1, self.shape[1])
        if i1 - i0 < 2 or j1 - j0 < 2:
            raise ValueError(f"crop around {center} with half size {half_size} m lies outside the grid")
        return HeightGrid(self.heights[i0:i1, j0:j1], res, (x0 + i0 * res, y0 + j0 * res))
