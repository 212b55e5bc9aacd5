"""Per-env lookups into a grid that has a true layer, a base layer and a feature-id layer.

The value an env perceives at a cell is ``true`` if the cell's feature is visible to that env
(or the cell has none) and ``base`` otherwise. The three layers are packed into one
[cells, 3] float32 tensor so that a lookup is a single row gather plus a visibility gather:
no per-env grid is ever built.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import torch

Interp = Literal["nearest", "bilinear"]


class LayeredGrid:
    """``true``, ``base`` and ``ids`` on one regular grid (axis 0 = x), sampled in torch.

    Points outside the grid read the nearest edge cell.
    """

    def __init__(
        self,
        true: np.ndarray,
        base: np.ndarray,
        ids: np.ndarray,
        resolution: float,
        origin: tuple[float, float],
        device: torch.device | str = "cpu",
    ) -> None:
        if not (true.shape == base.shape == ids.shape) or true.ndim != 2:
            raise ValueError(f"layers must be 2-D and equal in shape, got {true.shape}, {base.shape}, {ids.shape}")
        if int(ids.max(initial=0)) >= 2**24:
            raise ValueError(f"feature ids up to {int(ids.max())} do not fit exactly in float32 (< 2**24)")
        self.shape = true.shape
        self.resolution = float(resolution)
        self.origin = (float(origin[0]), float(origin[1]))
        self.device = torch.device(device)
        packed = np.stack([true, base, ids.astype(np.float32)], axis=-1).reshape(-1, 3)
        self.packed = torch.as_tensor(packed, dtype=torch.float32, device=self.device).contiguous()

    def _cells(self, xy: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        fx = (xy[..., 0] - self.origin[0]) / self.resolution
        fy = (xy[..., 1] - self.origin[1]) / self.resolution
        return fx, fy

    def _nearest_rows(self, xy: torch.Tensor) -> torch.Tensor:
        """Flat index [...] of the cell nearest to each world point ``xy`` [..., 2] (clamped to the grid)."""
        nx, ny = self.shape
        fx, fy = self._cells(xy)
        return fx.round().clamp_(0, nx - 1).long() * ny + fy.round().clamp_(0, ny - 1).long()

    def sample_base(self, xy: torch.Tensor) -> torch.Tensor:
        """Base layer (every feature removed: pits filled, obstacles flattened) at the cells nearest to ``xy``."""
        return self.packed[self._nearest_rows(xy), 1]

    def _perceive(self, rows: torch.Tensor, visible: torch.Tensor | None) -> torch.Tensor:
        """Values at flat cell indices ``rows`` [N, M] for each env's ``visible`` [N, F + 1]."""
        n = rows.shape[0]
        layers = self.packed.index_select(0, rows.reshape(-1)).view(n, -1, 3)
        if visible is None:
            return layers[..., 0]
        seen = visible.gather(1, layers[..., 2].long())
        return torch.where(seen, layers[..., 0], layers[..., 1])

    def sample(self, xy: torch.Tensor, visible: torch.Tensor | None = None, interp: Interp = "nearest") -> torch.Tensor:
        """Values at world points ``xy`` [N, M, 2]: perceived by each env, or true if ``visible`` is None."""
        if xy.ndim != 3 or xy.shape[-1] != 2:
            raise ValueError(f"xy must be [N, M, 2], got {tuple(xy.shape)}")
        if visible is not None and visible.shape[0] != xy.shape[0]:
            raise ValueError(f"visible has {visible.shape[0]} envs but xy has {xy.shape[0]}")
        if interp == "nearest":
            return self._perceive(self._nearest_rows(xy), visible)
        nx, ny = self.shape
        fx, fy = self._cells(xy)
        if interp != "bilinear":
            raise ValueError(f"interp must be 'nearest' or 'bilinear', got {interp!r}")
        fx, fy = fx.clamp(0, nx - 1), fy.clamp(0, ny - 1)
        ix, iy = fx.floor().clamp_(max=nx - 2), fy.floor().clamp_(max=ny - 2)
        tx, ty = fx - ix, fy - iy
        corner = (ix.long() * ny + iy.long()).unsqueeze(-1) + torch.tensor([0, 1, ny, ny + 1], device=xy.device)
        v = self._perceive(corner.flatten(1), visible).view(*corner.shape)
        lo = v[..., 0] + ty * (v[..., 1] - v[..., 0])
        hi = v[..., 2] + ty * (v[..., 3] - v[..., 2])
        return lo + tx * (hi - lo)
