"""The training terrain: a grid of tiles, difficulty levels along x (rows), terrain types along y.

Tile (row, col) covers world ``x in [row * tile, (row + 1) * tile)``, ``y in [col * tile,
(col + 1) * tile)``; a flat border of ``border`` metres surrounds the tiles. Every tile draws
from its own seeded generator, so a tile does not change when another one does.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np

from resnav.terrain.base_terrains import discrete_boxes, hilly, pyramid_stairs
from resnav.terrain.config import TerrainConfig
from resnav.terrain.features import Feature, place_features, sample_obstacle, sample_pit
from resnav.terrain.grid import HeightGrid
from resnav.terrain.points import clearance, largest_free_region, sample_points
from resnav.terrain.terrain import Terrain
from resnav.terrain.traversability import TraversabilityLayers


@dataclass
class TrainingTerrain:
    """The training terrain, its traversability layers and per-tile spawn and target points.

    ``spawn_points`` and ``target_points`` are [rows, cols, P, 3] world points; within a tile,
    every target is reachable from every spawn point.
    """

    config: TerrainConfig
    terrain: Terrain
    layers: TraversabilityLayers
    spawn_points: np.ndarray
    target_points: np.ndarray

    @property
    def tile_cells(self) -> int:
        return round(self.config.tile_size / self.config.resolution)

    def tile_window(self, row: int, col: int) -> tuple[slice, slice]:
        """Grid cell slices of tile (row, col)."""
        n, b = self.tile_cells, round(self.config.border / self.config.resolution)
        return slice(b + row * n, b + (row + 1) * n), slice(b + col * n, b + (col + 1) * n)

    def tile_center(self, row: int, col: int) -> tuple[float, float]:
        s = self.config.tile_size
        return ((row + 0.5) * s, (col + 0.5) * s)


def tile_seed(seed: int, row: int, col: int) -> np.random.Generator:
    return np.random.default_rng([seed, row, col])


def generate_terrain(cfg: TerrainConfig | None = None) -> TrainingTerrain:
    """Build the training terrain of ``cfg`` (deterministic in ``cfg.seed``)."""
    cfg = cfg or TerrainConfig()
    res, n = cfg.resolution, round(cfg.tile_size / cfg.resolution)
    b = round(cfg.border / res)
    shape = (cfg.num_rows * n + 2 * b, cfg.num_cols * n + 2 * b)
    origin = (-b * res, -b * res)
    area = (cfg.tile_size / 8.0) ** 2
    base_terrains = {
        "hilly": (hilly, cfg.hilly),
        "boxes": (discrete_boxes, cfg.boxes),
        "stairs": (pyramid_stairs, cfg.stairs),
    }

    heights = np.zeros(shape, dtype=np.float64)
    for row in range(cfg.num_rows):
        for col in range(cfg.num_cols):
            rng, d = tile_seed(cfg.seed, row, col), cfg.difficulty(row)
            make, params = base_terrains[cfg.column_type(col).split("_", 1)[1]]
            window = (slice(b + row * n, b + (row + 1) * n), slice(b + col * n, b + (col + 1) * n))
            heights[window] = make(rng, n, res, d, params)  # type: ignore[arg-type]
    base = HeightGrid(heights.astype(np.float32), res, origin)

    true = base.heights.copy()
    ids = np.zeros(shape, dtype=np.int32)
    features: list[Feature] = []
    for row in range(cfg.num_rows):
        for col in range(cfg.num_cols):
            rng, d = tile_seed(cfg.seed + 1_000_003, row, col), cfg.difficulty(row)
            m = cfg.tile_margin
            region = (row * cfg.tile_size + m, (row + 1) * cfg.tile_size - m - res)
            region += (col * cfg.tile_size + m, (col + 1) * cfg.tile_size - m - res)
            if cfg.column_type(col).startswith("obstacles"):
                kind, count, sampler = "obstacle", cfg.obstacles.count, partial(sample_obstacle, cfg=cfg.obstacles)
                heights_range = cfg.obstacles.height
            else:
                kind, count, sampler = "pit", cfg.pits.count, partial(sample_pit, cfg=cfg.pits)
                heights_range = cfg.pits.depth
            place_features(
                rng,
                true,
                base,
                ids,
                features,
                region,
                round(count.at(d) * area),
                kind,  # type: ignore[arg-type]
                sampler,
                heights_range,
                cfg.feature_gap,
                group=row * cfg.num_cols + col,
            )
    terrain = Terrain(HeightGrid(true, res, origin), base, ids, tuple(features))
    layers = TraversabilityLayers.build(terrain, cfg.traversability)

    clear = clearance(layers.true, res, cfg.traversability.untraversable_below)
    pts = cfg.points
    spawn = np.zeros((cfg.num_rows, cfg.num_cols, pts.num_points, 3), dtype=np.float32)
    target = np.zeros_like(spawn)
    out = TrainingTerrain(cfg, terrain, layers, spawn, target)
    for row in range(cfg.num_rows):
        for col in range(cfg.num_cols):
            rng = tile_seed(cfg.seed + 2_000_003, row, col)
            sx, sy = out.tile_window(row, col)
            c = clear[sx, sy]
            ok = largest_free_region(c, pts.reach_radius) & (c >= pts.clearance)
            spawn[row, col] = sample_points(rng, terrain.true, ok, (sx.start, sy.start), pts.num_points)
            target[row, col] = sample_points(rng, terrain.true, ok, (sx.start, sy.start), pts.num_points)
    return out
