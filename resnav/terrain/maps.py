"""Yaw-aligned local traversability maps around each robot, for many envs at once.

A map is [N, cells, cells]; ``map[n, i, j]`` lies at ``((i - c) * cell, (j - c) * cell)`` in the
yaw frame of env ``n``'s base, ``c = (cells - 1) / 2``: axis 0 points forward, axis 1 left.
Cells are sampled at their nearest grid cell.

Pooling keeps the least traversable value (min-pool), so a wall one grid cell thin survives.
Two ways to get there, equal in what they mark blocked up to one fine cell:

- ``"pooled"`` (default, fast): the true and base layers were min-pooled once, over the disc
  that circumscribes a map cell at any yaw, widened by the half-diagonal of a grid cell for
  the nearest-cell lookup (5 x 5 fine cells for the 12 cm map); a step then gathers one value
  per map cell. Every blocked fine cell lies in the pooled window of the map cell over it.
- ``"fine"``: gather the ``pool x pool`` fine cells of every map cell, then min-pool them
  (its rotated nearest-cell lattice can skip a lone blocked grid cell; real features are
  far wider once the filter's step window has grown them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import torch

from resnav.terrain.sampling import LayeredGrid
from resnav.terrain.terrain import Terrain
from resnav.terrain.traversability import TraversabilityLayers

Method = Literal["pooled", "fine"]


@dataclass(frozen=True)
class MapSpec:
    """A square map of ``cells`` x ``cells`` cells of ``cell_size`` metres, each pooled from
    ``pool`` x ``pool`` fine cells (the fine resolution is ``cell_size / pool``)."""

    cells: int = 25
    cell_size: float = 0.12
    pool: int = 3

    @property
    def size(self) -> float:
        return self.cells * self.cell_size


POLICY_MAP = MapSpec(25, 0.12, 3)  # 3 m at 4 cm, pooled to 12 cm: the paper's m_t (625 values)
PLANNER_MAP = MapSpec(200, 0.04, 1)  # 8 m at 4 cm: the Planner baseline's map


def cell_offsets(cells: int, step: float) -> torch.Tensor:
    """[cells * cells, 2] centres of a square lattice around the origin, axis 0 first."""
    k = (torch.arange(cells, dtype=torch.float32) - (cells - 1) / 2) * step
    return torch.stack(torch.meshgrid(k, k, indexing="ij"), dim=-1).reshape(-1, 2)


class TraversabilityMap:
    """Local maps of ``spec`` from precomputed ``layers`` (true / base / feature influence)."""

    def __init__(
        self,
        terrain: Terrain,
        layers: TraversabilityLayers,
        spec: MapSpec = POLICY_MAP,
        method: Method = "pooled",
        device: torch.device | str = "cpu",
    ) -> None:
        if method not in ("pooled", "fine"):
            raise ValueError(f"method must be 'pooled' or 'fine', got {method!r}")
        if spec.cells < 1 or spec.pool < 1 or not spec.cell_size > 0:
            raise ValueError(f"MapSpec needs cells >= 1, pool >= 1 and cell_size > 0, got {spec}")
        self.spec, self.method = spec, method
        res = terrain.true.resolution
        if method == "pooled":
            if spec.pool > 1:  # disc around the nearest grid cell that holds any yaw of the map cell
                layers = layers.pooled((spec.cell_size + res) * math.sqrt(0.5) / res)
            self.offsets = cell_offsets(spec.cells, spec.cell_size).to(device)
        else:
            self.offsets = cell_offsets(spec.cells * spec.pool, spec.cell_size / spec.pool).to(device)
        self.grid = LayeredGrid(layers.true, layers.base, layers.influence, res, terrain.true.origin, device)

    def points(self, base_pos_w: torch.Tensor, base_yaw: torch.Tensor) -> torch.Tensor:
        """World xy [N, M, 2] of the sampled points (map cells, or fine cells for ``"fine"``)."""
        if base_pos_w.ndim != 2 or base_pos_w.shape[1] not in (2, 3):
            raise ValueError(f"base_pos_w must be [N, 2] or [N, 3], got {tuple(base_pos_w.shape)}")
        if base_yaw.shape != base_pos_w.shape[:1]:
            raise ValueError(f"base_yaw must be [N] = [{base_pos_w.shape[0]}], got {tuple(base_yaw.shape)}")
        c, s = torch.cos(base_yaw)[:, None], torch.sin(base_yaw)[:, None]
        ox, oy = self.offsets[:, 0], self.offsets[:, 1]
        return torch.stack([base_pos_w[:, :1] + c * ox - s * oy, base_pos_w[:, 1:2] + s * ox + c * oy], dim=-1)

    def __call__(
        self, base_pos_w: torch.Tensor, base_yaw: torch.Tensor, visible: torch.Tensor | None = None
    ) -> torch.Tensor:
        """Traversability [N, cells, cells] in [0, 1]: perceived per ``visible``, privileged if None."""
        v = self.grid.sample(self.points(base_pos_w, base_yaw), visible, "nearest")
        c, p = self.spec.cells, self.spec.pool
        if self.method == "fine" and p > 1:
            return v.view(-1, c, p, c, p).amin(dim=(2, 4))
        return v.view(-1, c, c)
