"""Batched physics: the backend interface and its MuJoCo CPU implementation."""

from resnav.sim.backend import SimBackend, SimState
from resnav.sim.mujoco_cpu import MujocoCpuBackend
from resnav.sim.world import PhysicsConfig, add_world_geom, build_world, terrain_world, world_spec

__all__ = [
    "MujocoCpuBackend",
    "PhysicsConfig",
    "SimBackend",
    "SimState",
    "add_world_geom",
    "build_world",
    "terrain_world",
    "world_spec",
]
