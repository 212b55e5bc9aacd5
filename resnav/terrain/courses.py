"""Evaluation courses: one lane per robot, each with its own start, target and features to pass.

Lane ``l`` sits in row ``l // lanes_per_row`` (along x) and slot ``l % lanes_per_row`` (along y)
on flat ground. Its robot starts on the lane centre line facing +x; the target lies
``goal_distance`` ahead. The first feature stands across the straight line between them; the
others are staggered alternately to +y and -y, starting with +y. A lane is redrawn until its
target is reachable from its start inside the lane. A ``mirror`` course then reflects every lane
across its centre line (its grid is symmetric about it), so that the same lanes stagger to -y
first. With ``lane_walls`` > 0 a wall of that height runs along every lane boundary.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from resnav.terrain.config import CourseConfig
from resnav.terrain.features import Feature, footprint, sample_obstacle, sample_pit, stamp
from resnav.terrain.grid import HeightGrid
from resnav.terrain.points import clearance, connected
from resnav.terrain.shapes import Box
from resnav.terrain.terrain import Terrain
from resnav.terrain.traversability import TraversabilityLayers, traversability


@dataclass
class TestCourse:
    """A built course: the terrain, its traversability layers, and per-lane start and target.

    ``starts`` and ``targets`` are [L, 3] world points; ``start_yaw`` [L] is 0 (facing +x).
    A feature's ``group`` is its lane.
    """

    __test__ = False  # not a pytest class

    config: CourseConfig
    terrain: Terrain
    layers: TraversabilityLayers
    starts: np.ndarray
    targets: np.ndarray
    start_yaw: np.ndarray

    def lane_feature_ids(self, lane: int) -> np.ndarray:
        """Ids of the features in ``lane``."""
        return np.flatnonzero(self.terrain.feature_group == lane)


def _lane_features(
    rng: np.random.Generator, lane: HeightGrid, cfg: CourseConfig, y_mid: float, x_start: float, group: int
) -> tuple[np.ndarray, np.ndarray, list[Feature]] | None:
    """One try at a lane's features; None if one does not fit."""
    true, ids, feats = lane.heights.copy(), np.zeros(lane.shape, dtype=np.int32), []
    x_a, x_b = x_start + 1.3, x_start + cfg.goal_distance - 1.3
    n = cfg.features_per_lane
    xs = np.linspace(x_a, x_b, n) if n > 1 else np.array([(x_a + x_b) / 2])
    half = cfg.lane_width / 2 - 0.3
    line_x = np.linspace(x_start, x_start + cfg.goal_distance, 200)
    for k, x in enumerate(xs):
        side = 0.0 if k == 0 else (1 if k % 2 else -1) * rng.uniform(0.3, 0.7)
        cx, cy = x + rng.uniform(-0.2, 0.2), y_mid + side + (rng.uniform(-0.1, 0.1) if k == 0 else 0.0)
        if cfg.kind == "obstacles":
            name, shape = sample_obstacle(rng, cx, cy, cfg.obstacles)
            height_range = cfg.obstacles.height
        else:
            name, shape = sample_pit(rng, cx, cy, cfg.pits)
            height_range = cfg.pits.depth
        if abs(cy - y_mid) + shape.radius > half or not (x_start + 0.8 <= cx - shape.radius):
            return None
        if cx + shape.radius > x_start + cfg.goal_distance - 0.8:
            return None
        if k == 0 and not (shape.sdf(line_x, np.full_like(line_x, y_mid)) <= 0).any():
            return None
        sx, sy, near = footprint(lane, shape, inflate=cfg.feature_gap)
        if (ids[sx, sy][near] != 0).any():
            return None
        kind = "obstacle" if cfg.kind == "obstacles" else "pit"
        feats.append(stamp(true, lane, ids, kind, name, shape, rng.uniform(*height_range), group, len(feats) + 1))
    return true, ids, feats


def mirror_lane(
    heights: np.ndarray, ids: np.ndarray, features: list[Feature], y_mid: float
) -> tuple[np.ndarray, np.ndarray, list[Feature]]:
    """A lane's arrays and features reflected across its centre line ``y = y_mid``.

    Lane cell ``j`` lies at ``j * resolution`` from the lane's edge, so the centre line maps cell
    ``j`` to ``lane_ny - j``; cell 0, on the boundary and flat, stays where it is.
    """

    def flip(a: np.ndarray) -> np.ndarray:
        out = a.copy()
        out[:, 1:] = a[:, :0:-1]
        return out

    def reflect(f: Feature) -> Feature:
        shape = replace(f.shape, cy=2 * y_mid - f.shape.cy)
        return replace(f, shape=replace(shape, yaw=-shape.yaw) if isinstance(shape, Box) else shape)

    return flip(heights), flip(ids), [reflect(f) for f in features]


def lane_walls(shape: tuple[int, int], cfg: CourseConfig, rows: int) -> np.ndarray:
    """Mask of the cells within ``lane_wall_width / 2`` of a lane boundary (y = k * lane_width), along
    the rows of lanes."""
    res, b = cfg.resolution, round(cfg.border / cfg.resolution)
    y = (np.arange(shape[1]) - b) * res  # cell centres (HeightGrid), lane 0 starting at y = 0
    boundary = np.round(y / cfg.lane_width) * cfg.lane_width
    near = (np.abs(y - boundary) < cfg.lane_wall_width / 2) & (boundary >= 0)
    near &= boundary <= cfg.lanes_per_row * cfg.lane_width
    along = np.zeros(shape[0], dtype=bool)
    along[b : b + rows * round(cfg.lane_length / res)] = True
    return along[:, None] & near[None, :]


def build_course(cfg: CourseConfig | None = None, max_tries: int = 200) -> TestCourse:
    """Build the course of ``cfg`` (deterministic in ``cfg.seed``)."""
    cfg = cfg or CourseConfig()
    res = cfg.resolution
    rows = -(-cfg.num_lanes // cfg.lanes_per_row)
    lane_nx, lane_ny, b = round(cfg.lane_length / res), round(cfg.lane_width / res), round(cfg.border / res)
    shape = (rows * lane_nx + 2 * b, cfg.lanes_per_row * lane_ny + 2 * b)
    origin = (-b * res, -b * res)
    base = HeightGrid(np.zeros(shape, dtype=np.float32), res, origin)
    true, ids = base.heights.copy(), np.zeros(shape, dtype=np.int32)
    features: list[Feature] = []
    starts, targets = np.zeros((cfg.num_lanes, 3), np.float32), np.zeros((cfg.num_lanes, 3), np.float32)
    tcfg = cfg.traversability
    for lane in range(cfg.num_lanes):
        row, slot = divmod(lane, cfg.lanes_per_row)
        wx = slice(b + row * lane_nx, b + (row + 1) * lane_nx)
        wy = slice(b + slot * lane_ny, b + (slot + 1) * lane_ny)
        sub = HeightGrid(base.heights[wx, wy], res, (row * cfg.lane_length, slot * cfg.lane_width))
        y_mid, x_start = (slot + 0.5) * cfg.lane_width, row * cfg.lane_length + cfg.start_x
        a = (round((x_start - sub.origin[0]) / res), round((y_mid - sub.origin[1]) / res))
        goal = (a[0] + round(cfg.goal_distance / res), a[1])
        rng = np.random.default_rng([cfg.seed, lane])
        for _ in range(max_tries):
            drawn = _lane_features(rng, sub, cfg, y_mid, x_start, lane)
            if drawn is None:
                continue
            clear = clearance(traversability(drawn[0], res, tcfg), res, tcfg.untraversable_below)
            if min(clear[a], clear[goal]) >= cfg.points.clearance and connected(
                clear, cfg.points.reach_radius, a, goal
            ):
                break
        else:
            raise RuntimeError(f"course lane {lane}: no reachable layout in {max_tries} tries (seed {cfg.seed})")
        lane_true, lane_ids, lane_feats = drawn
        if cfg.mirror:
            lane_true, lane_ids, lane_feats = mirror_lane(lane_true, lane_ids, lane_feats, y_mid)
        true[wx, wy] = lane_true
        ids[wx, wy] = np.where(lane_ids > 0, lane_ids + len(features), 0)
        features.extend(lane_feats)
        starts[lane] = (x_start, y_mid, 0.0)
        targets[lane] = (x_start + cfg.goal_distance, y_mid, 0.0)
    if cfg.lane_walls > 0:
        walls = lane_walls(shape, cfg, rows)
        base.heights[walls] = true[walls] = cfg.lane_walls
    terrain = Terrain(HeightGrid(true, res, origin), base, ids, tuple(features))
    layers = TraversabilityLayers.build(terrain, tcfg)
    return TestCourse(cfg, terrain, layers, starts, targets, np.zeros(cfg.num_lanes, np.float32))
