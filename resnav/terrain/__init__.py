"""Terrain and perception: the generated ground, perception failures, foot height scan and maps.

Build time (numpy): ``generate_terrain`` / ``build_course`` give a ``Terrain`` (true grid,
base grid with features removed, feature id map) and its ``TraversabilityLayers``.
Step time (torch, vectorised over envs): ``FeatureVisibility`` holds which features each env
perceives; ``FootHeightScan`` and ``TraversabilityMap`` read the perceived (or true) terrain.
"""

from resnav.terrain.config import (
    BoxesConfig,
    CourseConfig,
    HillyConfig,
    ObstacleConfig,
    PitConfig,
    PointsConfig,
    Ramp,
    StairsConfig,
    TerrainConfig,
    TraversabilityConfig,
)
from resnav.terrain.courses import TestCourse, build_course
from resnav.terrain.features import Feature
from resnav.terrain.generator import TrainingTerrain, generate_terrain
from resnav.terrain.grid import HeightGrid
from resnav.terrain.height_scan import RING_POINTS, RING_RADII, FootHeightScan, height_layers, ring_pattern
from resnav.terrain.maps import PLANNER_MAP, POLICY_MAP, MapSpec, TraversabilityMap
from resnav.terrain.sampling import LayeredGrid
from resnav.terrain.terrain import Terrain
from resnav.terrain.traversability import TraversabilityLayers, traversability
from resnav.terrain.visibility import FeatureVisibility, draw_visibility, perceived_grid

__all__ = [
    "PLANNER_MAP",
    "POLICY_MAP",
    "RING_POINTS",
    "RING_RADII",
    "BoxesConfig",
    "CourseConfig",
    "Feature",
    "FeatureVisibility",
    "FootHeightScan",
    "HeightGrid",
    "HillyConfig",
    "LayeredGrid",
    "MapSpec",
    "ObstacleConfig",
    "PitConfig",
    "PointsConfig",
    "Ramp",
    "StairsConfig",
    "Terrain",
    "TerrainConfig",
    "TestCourse",
    "TrainingTerrain",
    "TraversabilityConfig",
    "TraversabilityLayers",
    "TraversabilityMap",
    "build_course",
    "draw_visibility",
    "generate_terrain",
    "height_layers",
    "perceived_grid",
    "ring_pattern",
    "traversability",
]
