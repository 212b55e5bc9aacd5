"""Dataclass configs of the terrain generator, the test courses and the perception filters.

Lengths are in metres, angles in radians. A ``(lo, hi)`` pair is a uniform range; a
``Ramp`` is a value that grows linearly with the difficulty ``d`` in [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

TerrainType = Literal[
    "obstacles_hilly", "obstacles_boxes", "pits_hilly", "pits_boxes", "obstacles_stairs", "pits_stairs"
]
# The paper's four training types (navigation); a type is "<features>_<base terrain>".
TRAINING_TYPES: tuple[TerrainType, ...] = ("obstacles_hilly", "obstacles_boxes", "pits_hilly", "pits_boxes")
# Also legged_gym's pyramid stairs, for locomotion training.
TERRAIN_TYPES: tuple[TerrainType, ...] = (*TRAINING_TYPES, "obstacles_stairs", "pits_stairs")


@dataclass(frozen=True)
class Ramp:
    """A value that goes from ``easy`` at difficulty 0 to ``hard`` at difficulty 1."""

    easy: float
    hard: float

    def at(self, difficulty: float) -> float:
        return self.easy + (self.hard - self.easy) * difficulty


@dataclass(frozen=True)
class HillyConfig:
    """Fractal Perlin noise: ``octaves`` layers, each half the wavelength of the one before."""

    amplitude: Ramp = Ramp(0.04, 0.30)  # peak height [m] of the noise
    wavelength: float = 4.0  # of the first octave [m]
    octaves: int = 4
    persistence: Ramp = Ramp(0.30, 0.50)  # amplitude ratio between octaves: the roughness


@dataclass(frozen=True)
class BoxesConfig:
    """legged_gym's discrete obstacles: axis-aligned rectangles of height in [-h, h]."""

    step_height: Ramp = Ramp(0.03, 0.16)  # h [m]
    num_boxes: int = 40  # per 8 m x 8 m tile; scaled with the tile area
    size: tuple[float, float] = (0.6, 2.0)  # side length range [m]


@dataclass(frozen=True)
class StairsConfig:
    """legged_gym's pyramid stairs: square rings of ``step_width`` rising (or, in ``down_share`` of the
    tiles, falling) by ``step_height`` each toward a flat central platform; 0 at the tile edge."""

    step_height: Ramp = Ramp(0.05, 0.23)  # legged_gym's 0.05 + 0.18 d [m]
    step_width: float = 0.31  # [m]
    platform: float = 3.0  # side of the central platform [m]
    down_share: float = 0.5  # share of the tiles whose stairs go down

    def __post_init__(self) -> None:
        if self.step_width <= 0 or self.platform <= 0:
            raise ValueError(
                f"StairsConfig.step_width and platform must be > 0, got {self.step_width} and {self.platform}"
            )
        if not 0.0 <= self.down_share <= 1.0:
            raise ValueError(f"StairsConfig.down_share must be in [0, 1], got {self.down_share}")


@dataclass(frozen=True)
class ObstacleConfig:
    """Untraversable obstacles: boxes and walls of random size and yaw, and round pillars."""

    count: Ramp = Ramp(3, 12)  # per 8 m x 8 m tile; scaled with the tile area
    shape_weights: tuple[float, float, float] = (0.4, 0.35, 0.25)  # box, wall, pillar
    height: tuple[float, float] = (0.6, 1.2)  # above the highest ground under the obstacle [m]
    box_side: tuple[float, float] = (0.3, 1.4)
    wall_length: tuple[float, float] = (0.8, 2.4)
    wall_thickness: tuple[float, float] = (0.1, 0.3)
    pillar_radius: tuple[float, float] = (0.1, 0.35)


@dataclass(frozen=True)
class PitConfig:
    """Pits: square (random yaw) or round holes with a flat floor, deep enough to trap a leg."""

    count: Ramp = Ramp(3, 10)  # per 8 m x 8 m tile; scaled with the tile area
    round_weight: float = 0.4  # probability of a round pit
    depth: tuple[float, float] = (0.5, 1.0)  # below the lowest ground around the pit [m]
    side: tuple[float, float] = (0.4, 1.4)
    radius: tuple[float, float] = (0.25, 0.7)


@dataclass(frozen=True)
class PointsConfig:
    """Spawn and target points: reachable, clear of features, in one connected free region."""

    num_points: int = 64  # spawn points and target points per tile
    reach_radius: float = 0.3  # a robot centre is free if no untraversable cell is this close [m]
    clearance: float = 0.6  # spawn/target points keep this far from untraversable cells [m]


@dataclass(frozen=True)
class TraversabilityConfig:
    """The classical traversability filter (see ``resnav.terrain.traversability``)."""

    smoothing: float = 0.04  # Gaussian sigma before the slope [m]
    step_window: float = 0.12  # half-width of the square window of the step height [m]
    slope_crit: float = 0.6  # slope [rad] at which the slope term reaches 0 (the Planner's)
    step_crit: float = 0.35  # step height [m] at which a cell is untraversable
    untraversable_below: float = 0.1  # traversability under which a cell counts as blocked


@dataclass(frozen=True)
class TerrainConfig:
    """The training terrain: ``num_rows`` difficulty levels (along x) by type columns (along y)."""

    resolution: float = 0.04
    tile_size: float = 8.0
    num_rows: int = 10
    types: tuple[TerrainType, ...] = TRAINING_TYPES
    repeats: int = 1  # columns = len(types) * repeats
    border: float = 3.0  # flat margin around the tiles [m]
    tile_margin: float = 0.4  # features keep this far from the tile edge [m]
    feature_gap: float = 0.7  # minimum distance between two features [m] (> 2 x filter reach + pool)
    seed: int = 0
    hilly: HillyConfig = field(default_factory=HillyConfig)
    boxes: BoxesConfig = field(default_factory=BoxesConfig)
    stairs: StairsConfig = field(default_factory=StairsConfig)
    obstacles: ObstacleConfig = field(default_factory=ObstacleConfig)
    pits: PitConfig = field(default_factory=PitConfig)
    points: PointsConfig = field(default_factory=PointsConfig)
    traversability: TraversabilityConfig = field(default_factory=TraversabilityConfig)

    def __post_init__(self) -> None:
        for t in self.types:
            if t not in TERRAIN_TYPES:
                raise ValueError(f"TerrainConfig.types: unknown type {t!r}, expected one of {TERRAIN_TYPES}")
        if self.num_rows < 1 or self.repeats < 1 or not self.types:
            raise ValueError(
                f"TerrainConfig needs num_rows >= 1, repeats >= 1 and types, got "
                f"num_rows={self.num_rows}, repeats={self.repeats}, types={self.types}"
            )
        cells = self.tile_size / self.resolution
        if abs(cells - round(cells)) > 1e-6:
            raise ValueError(
                f"TerrainConfig.tile_size {self.tile_size} must be a multiple of resolution {self.resolution}"
            )

    @property
    def num_cols(self) -> int:
        return len(self.types) * self.repeats

    def column_type(self, col: int) -> TerrainType:
        return self.types[col % len(self.types)]

    def difficulty(self, row: int) -> float:
        return row / (self.num_rows - 1) if self.num_rows > 1 else 1.0


CourseKind = Literal["obstacles", "pits"]


@dataclass(frozen=True)
class CourseConfig:
    """An evaluation course: ``num_lanes`` lanes side by side, ``lanes_per_row`` to a row.

    A lane runs along +x; its robot starts at ``start_x`` on the lane centre line, facing +x,
    and its target lies ``goal_distance`` further on. ``features_per_lane`` obstacles or pits
    stand between them, the first one across the straight line.
    """

    kind: CourseKind = "obstacles"
    num_lanes: int = 100
    lanes_per_row: int = 10
    lane_width: float = 3.0
    lane_length: float = 10.0
    start_x: float = 2.0
    goal_distance: float = 6.0
    features_per_lane: int = 3
    resolution: float = 0.04
    border: float = 3.0
    feature_gap: float = 0.7
    seed: int = 0
    # A wall this high [m] along every lane boundary, in the true and the perceived map (0: none).
    # The features keep 0.3 m off the boundaries, so without walls a robot can pass them all on a
    # free strip along the lane edge; the walls close it. They are drawn after the features, so a
    # seed lays out the same features with and without them.
    lane_walls: float = 0.0
    lane_wall_width: float = 0.12
    # Reflect every lane across its centre line after it is drawn, so that the staggered features
    # swap sides: a course and its mirror are exact mirror images, lane by lane.
    mirror: bool = False
    obstacles: ObstacleConfig = field(default_factory=ObstacleConfig)
    pits: PitConfig = field(default_factory=PitConfig)
    points: PointsConfig = field(default_factory=PointsConfig)
    traversability: TraversabilityConfig = field(default_factory=TraversabilityConfig)

    def __post_init__(self) -> None:
        if self.kind not in ("obstacles", "pits"):
            raise ValueError(f"CourseConfig.kind must be 'obstacles' or 'pits', got {self.kind!r}")
        if self.lane_walls < 0 or not 0 < self.lane_wall_width < 0.6:
            raise ValueError(
                f"CourseConfig: lane_walls must be >= 0 m and lane_wall_width in (0, 0.6) m, got "
                f"{self.lane_walls} and {self.lane_wall_width}"
            )
        if self.start_x + self.goal_distance > self.lane_length - 0.5:
            raise ValueError(
                f"CourseConfig: the target at x = {self.start_x + self.goal_distance} m lies past the "
                f"lane end {self.lane_length} m minus 0.5 m"
            )
