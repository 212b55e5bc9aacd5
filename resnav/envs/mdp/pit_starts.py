"""Recovery-state initialisation: episodes that start with the robot on the edge of an unseen pit.

A blind misstep into a pit is rare in plain rollouts, so the policy hardly ever practises getting a
leg back out. ``PitEdgeStarts`` precomputes, per terrain tile, base positions whose centre lies
within ``inner`` inside to ``outer`` outside a pit's rim; a robot dropped there with a random yaw
has one or two legs over the hole, and they fall in as it lands. The pit is made invisible to that
robot, so its foot scan shows flat ground over the hole.

Walk-in starts (``PitWalkInCfg``) are the misstep a navigator causes: the robot starts
``distance`` outside the rim of an unseen pit, facing it, and is commanded toward it for
``hold_s``, so it walks into the hole at speed. With ``back_out_s`` the command then points away
from the pit: what a navigator asks after it has sensed the misstep, and the only way out of a
hole that is too deep to cross.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from resnav.terrain.generator import TrainingTerrain
from resnav.terrain.shapes import Shape
from resnav.terrain.terrain import Terrain


@dataclass(frozen=True)
class PitStartCfg:
    share: float = 0.0  # share of the resets on a tile with pits that start on a pit's rim
    inner: float = 0.15  # [m] the base centre may lie this far inside the rim
    outer: float = 0.25  # [m] ... or this far outside
    per_tile: int = 64  # candidate positions per tile


@dataclass(frozen=True)
class PitWalkInCfg:
    share: float = 0.0  # share of the resets on a tile with pits (not on a rim) that walk into a pit
    distance: tuple[float, float] = (0.3, 1.0)  # [m] the base centre starts this far outside the rim
    speed: tuple[float, float] = (0.4, 1.0)  # [m/s] planar command toward the pit's centre
    hold_s: float = 3.0  # the command points at the pit this long; then the regular commands resume
    yaw_noise: float = 0.3  # [rad] start yaw about facing the pit's centre
    back_out_s: float = 0.0  # after hold_s the command points away from the pit this long (0: off)
    back_out_speed: tuple[float, float] = (0.3, 0.8)  # [m/s] planar command away from the pit's centre
    # A walk-in episode times out after this long (None: the env's episode length), so that the
    # resets, and with them the missteps practised, come more often than once per 20 s episode.
    episode_s: float | None = None

    def __post_init__(self) -> None:
        if not 0.0 <= self.share <= 1.0:
            raise ValueError(f"PitWalkInCfg.share must be in [0, 1], got {self.share}")
        if not 0.0 <= self.distance[0] < self.distance[1]:
            raise ValueError(f"PitWalkInCfg.distance must be (near, far) with 0 <= near < far, got {self.distance}")
        if self.episode_s is not None and self.episode_s <= 0.0:
            raise ValueError(f"PitWalkInCfg.episode_s must be > 0 or None, got {self.episode_s}")
        if self.back_out_s < 0.0:
            raise ValueError(f"PitWalkInCfg.back_out_s must be >= 0, got {self.back_out_s}")
        if not 0.0 < self.back_out_speed[0] <= self.back_out_speed[1]:
            raise ValueError(
                f"PitWalkInCfg.back_out_speed must be (low, high) with 0 < low <= high, got {self.back_out_speed}"
            )

    def candidates(self) -> PitStartCfg:
        """The start band as rim-start candidates: signed distance in [distance[0], distance[1]]."""
        return PitStartCfg(share=self.share, inner=-self.distance[0], outer=self.distance[1])


class PitEdgeStarts:
    """Per-tile candidate starts on pit rims: ``points`` [rows, cols, K, 3] (ground height in z),
    ``pit_ids`` [rows, cols, K] (the pit's feature id), ``available`` [rows, cols] and ``pit_centres``
    [F + 1, 2] (indexed by feature id; 0 for obstacles). A point never lies on another feature."""

    def __init__(self, training: TrainingTerrain, cfg: PitStartCfg, seed: int, device: torch.device) -> None:
        if not 0.0 <= cfg.share <= 1.0:
            raise ValueError(f"PitStartCfg.share must be in [0, 1], got {cfg.share}")
        self.cfg = cfg
        tc, terrain = training.config, training.terrain
        rows, cols, k = tc.num_rows, tc.num_cols, cfg.per_tile
        points = np.zeros((rows, cols, k, 3), dtype=np.float32)
        ids = np.zeros((rows, cols, k), dtype=np.int64)
        available = np.zeros((rows, cols), dtype=bool)
        rng = np.random.default_rng([seed, 7_000_003])
        pits_by_tile: dict[int, list[int]] = {}
        for fid, feature in enumerate(terrain.features, start=1):
            if feature.kind == "pit":
                pits_by_tile.setdefault(feature.group, []).append(fid)
        base = terrain.base
        for group, fids in pits_by_tile.items():
            row, col = divmod(group, cols)
            chosen = rng.choice(fids, size=k)
            for slot, fid in enumerate(chosen):
                points[row, col, slot, :2] = self._rim_point(rng, terrain, int(fid))
            points[row, col, :, 2] = base.heights[base.nearest_cell(points[row, col, :, 0], points[row, col, :, 1])]
            ids[row, col] = chosen
            available[row, col] = True
        self.points = torch.as_tensor(points, device=device)
        self.pit_ids = torch.as_tensor(ids, device=device)
        self.available = torch.as_tensor(available, device=device)
        centres = [(f.shape.cx, f.shape.cy) if f.kind == "pit" else (0.0, 0.0) for f in terrain.features]
        self.pit_centres = torch.tensor([(0.0, 0.0), *centres], dtype=torch.float32, device=device).view(-1, 2)

    def _rim_point(self, rng: np.random.Generator, terrain: Terrain, fid: int) -> np.ndarray:
        """A point whose signed distance to pit ``fid`` lies in [-inner, outer] and that is on no other
        feature (rejection sampling)."""
        shape: Shape = terrain.features[fid - 1].shape
        reach = shape.radius + self.cfg.outer
        for _ in range(1000):
            angle, rho = rng.uniform(-np.pi, np.pi), reach * np.sqrt(rng.uniform())
            x, y = shape.cx + rho * np.cos(angle), shape.cy + rho * np.sin(angle)
            if not -self.cfg.inner <= float(shape.sdf(np.array(x), np.array(y))) <= self.cfg.outer:
                continue
            cell = terrain.base.nearest_cell(np.array([x]), np.array([y]))
            if int(terrain.feature_ids[cell][0]) in (0, fid):
                return np.array([x, y])
        raise RuntimeError(f"no rim point found around {shape}")

    def draw(
        self, levels: torch.Tensor, types: torch.Tensor, generator: torch.Generator
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """For envs on tiles (``levels``, ``types``) [n]: which start on a rim [n] (bool), where [n, 3]
        and on which pit [n] (undefined where not chosen)."""
        n = len(levels)
        dev = levels.device
        chosen = self.available[levels, types] & (torch.rand(n, generator=generator, device=dev) < self.cfg.share)
        slot = torch.randint(0, self.points.shape[2], (n,), generator=generator, device=dev)
        return chosen, self.points[levels, types, slot], self.pit_ids[levels, types, slot]
