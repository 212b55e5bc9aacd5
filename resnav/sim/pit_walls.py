"""Box geoms that line the walls of pits, so that no robot geom gets trapped in the heightfield.

MuJoCo collides a geom with a heightfield as with a union of triangular prisms, one pair per
cell. A pit wall is a cliff across one cell, so its prisms are thin wedges. A foot or shank that
hits such a wall fast (a robot falling into the pit) passes the wedge's mid-plane within a step or
two; from there the prisms' side faces push it in every horizontal direction at once, with
hundreds of newtons, and hold it inside the solid ground for good (the maintainers call the
contacts of deep heightfield penetrations "nonsense"; `google-deepmind/mujoco_warp#831`). On the
validation Pits-50 course 10 of the 17 robots that ended stuck in a pit had their deepest foot
0.1-0.3 m inside the solid rim, not in the pit.

A box has exact contacts. Each pit gets a ring of boxes whose inner faces stand ``inset`` inside
its outline, in front of the heightfield's cliff cell, from just below the pit floor up to just
below the lowest ground around that segment, ``thickness`` deep into the rim. A robot that steps
into the pit meets the box face; one that stands on the edge stands on the box top. The heightfield,
the maps and the scans stay as they are: the pit is one cell narrower to the feet, nothing more.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from resnav.terrain.features import Feature
from resnav.terrain.shapes import Box, Disc
from resnav.terrain.terrain import Terrain


@dataclass(frozen=True)
class PitWallConfig:
    inset: float | None = None  # inner face inside the pit outline [m]; None: one grid cell, the cliff's width
    thickness: float = 0.12  # into the rim [m]
    disc_segments: int = 12  # boxes around a round pit (16 cost 20 % of the physics at row 9, 12 cost 7 %)
    below_floor: float = 0.05  # the box reaches this far below the pit floor [m]
    below_rim: float = 0.005  # its top stays this far below the lowest ground along its outer side [m]

    def __post_init__(self) -> None:
        if (self.inset is not None and self.inset < 0) or self.thickness <= 0 or self.disc_segments < 3:
            raise ValueError(
                f"PitWallConfig needs inset >= 0, thickness > 0 and disc_segments >= 3, got {self.inset}, "
                f"{self.thickness}, {self.disc_segments}"
            )


def _segments(shape: Box | Disc, inset: float, cfg: PitWallConfig) -> list[tuple[float, float, float, float]]:
    """(x, y, yaw, half-length) of each wall segment's inner-face centre; yaw points out of the pit."""
    if isinstance(shape, Disc):
        n = cfg.disc_segments
        apothem = shape.r - inset
        half = (apothem + cfg.thickness) * math.tan(math.pi / n)  # closes the gaps at the outer corners
        angles = 2 * math.pi * np.arange(n) / n
        return [(shape.cx + apothem * math.cos(a), shape.cy + apothem * math.sin(a), float(a), half) for a in angles]
    sides = []
    for normal, half_across, half_along in (
        (0.0, shape.half_x, shape.half_y),
        (0.5 * math.pi, shape.half_y, shape.half_x),
    ):
        for flip in (0.0, math.pi):
            yaw, d = shape.yaw + normal + flip, half_across - inset
            sides.append((shape.cx + d * math.cos(yaw), shape.cy + d * math.sin(yaw), yaw, half_along + cfg.thickness))
    return sides


def pit_wall_geoms(terrain: Terrain, cfg: PitWallConfig | None = None) -> list[dict]:
    """Static box geoms (``MjsGeom`` attributes for ``world.add_world_geom``) lining every pit of ``terrain``."""
    cfg = cfg or PitWallConfig()
    geoms: list[dict] = []
    for index, feature in enumerate(terrain.features):
        if feature.kind == "pit":
            geoms += _pit_walls(terrain, feature, index, cfg)
    return geoms


def _pit_walls(terrain: Terrain, pit: Feature, index: int, cfg: PitWallConfig) -> list[dict]:
    walls, inset = [], terrain.true.resolution if cfg.inset is None else cfg.inset
    for k, (x, y, yaw, half_length) in enumerate(_segments(pit.shape, inset, cfg)):
        c, s = math.cos(yaw), math.sin(yaw)
        mid = np.array([x + 0.5 * cfg.thickness * c, y + 0.5 * cfg.thickness * s])
        # the ground along the segment's outer side, beyond the pit's cliff cell
        along = np.linspace(-half_length, half_length, 5)
        reach = inset + terrain.true.resolution + 0.02
        px = x + reach * c - along * s
        py = y + reach * s + along * c
        i, j = terrain.base.nearest_cell(px, py)
        top = float(terrain.base.heights[i, j].min()) - cfg.below_rim
        bottom = pit.level - cfg.below_floor
        if top <= bottom:
            continue
        walls.append(
            {
                "name": f"pit_wall_{index}_{k}",
                "type": mujoco.mjtGeom.mjGEOM_BOX,
                "size": [0.5 * cfg.thickness, half_length, 0.5 * (top - bottom)],
                "pos": [float(mid[0]), float(mid[1]), 0.5 * (top + bottom)],
                "quat": [math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)],
                "rgba": [0.45, 0.5, 0.55, 1.0],
            }
        )
    return walls
