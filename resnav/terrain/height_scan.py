"""The foot height scan h_t (Miki et al. 2022): rings of points around each foot, 4 x 52 = 208.

The rings turn with the base yaw (not with roll or pitch). Each value is the terrain height at
the point minus the foot height, so it is about 0 under a standing foot, positive for ground
above the foot and negative over a drop. Heights are bilinearly interpolated by default.
"""

from __future__ import annotations

import math

import torch

from resnav.terrain.sampling import Interp, LayeredGrid
from resnav.terrain.terrain import Terrain

RING_POINTS: tuple[int, ...] = (6, 8, 10, 12, 16)
RING_RADII: tuple[float, ...] = (0.08, 0.16, 0.26, 0.36, 0.48)


def ring_pattern(points: tuple[int, ...] = RING_POINTS, radii: tuple[float, ...] = RING_RADII) -> torch.Tensor:
    """[sum(points), 2] offsets in the yaw frame: ring by ring, counter-clockwise from +x."""
    if len(points) != len(radii):
        raise ValueError(f"ring points {points} and radii {radii} differ in length")
    rings = []
    for n, r in zip(points, radii, strict=True):
        a = torch.arange(n, dtype=torch.float32) * (2.0 * math.pi / n)
        rings.append(torch.stack([r * torch.cos(a), r * torch.sin(a)], dim=-1))
    return torch.cat(rings)


def height_layers(terrain: Terrain, device: torch.device | str = "cpu") -> LayeredGrid:
    """The terrain's true/base heights and feature ids as a ``LayeredGrid``."""
    t = terrain.true
    return LayeredGrid(t.heights, terrain.base.heights, terrain.feature_ids, t.resolution, t.origin, device)


class FootHeightScan:
    """Scan around each of the 4 feet: [N, 4, 3] foot positions and [N] yaw -> [N, 4 * 52]."""

    def __init__(self, heights: LayeredGrid, interp: Interp = "bilinear") -> None:
        self.heights = heights
        self.interp = interp
        self.pattern = ring_pattern().to(heights.device)

    @property
    def num_points(self) -> int:
        return 4 * self.pattern.shape[0]

    def points(self, foot_pos_w: torch.Tensor, base_yaw: torch.Tensor) -> torch.Tensor:
        """World xy [N, 208, 2] of the scan points, foot by foot (the order of ``foot_pos_w``)."""
        if foot_pos_w.ndim != 3 or foot_pos_w.shape[1:] != (4, 3):
            raise ValueError(f"foot_pos_w must be [N, 4, 3], got {tuple(foot_pos_w.shape)}")
        if base_yaw.shape != foot_pos_w.shape[:1]:
            raise ValueError(f"base_yaw must be [N] = [{foot_pos_w.shape[0]}], got {tuple(base_yaw.shape)}")
        c, s = torch.cos(base_yaw)[:, None], torch.sin(base_yaw)[:, None]
        px, py = self.pattern[:, 0], self.pattern[:, 1]
        offset = torch.stack([c * px - s * py, s * px + c * py], dim=-1)  # [N, 52, 2]
        return (foot_pos_w[:, :, None, :2] + offset[:, None]).flatten(1, 2)

    def __call__(
        self, foot_pos_w: torch.Tensor, base_yaw: torch.Tensor, visible: torch.Tensor | None = None
    ) -> torch.Tensor:
        """Terrain height minus foot height [N, 208]: perceived per ``visible``, true if None."""
        h = self.heights.sample(self.points(foot_pos_w, base_yaw), visible, self.interp)
        foot_z = foot_pos_w[..., 2].repeat_interleave(self.pattern.shape[0], dim=1)
        return h - foot_z
