"""Build the MuJoCo world: one ANYmal C on a ground plane or a heightfield.

The N simulated robots share this one ``MjModel``; each env is its own
``MjData`` state, so robots never collide with each other (as in legged_gym).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from resnav.robot import RobotConfig, robot_spec
from resnav.robot.build_mjcf import WORLD_CONAFFINITY, WORLD_CONTYPE
from resnav.sim.pit_walls import pit_wall_geoms
from resnav.terrain.grid import HeightGrid
from resnav.terrain.terrain import Terrain

_INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}
_SOLVERS = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG, "pgs": mujoco.mjtSolver.mjSOL_PGS}
_CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}

HFIELD_BASE_DEPTH = 1.0  # thickness [m] of the solid below the lowest heightfield point


@dataclass
class PhysicsConfig:
    """Solver settings of the world (see ``benchmarks/sim_options.py`` for their cost)."""

    timestep: float = 0.005
    integrator: str = "implicitfast"
    solver: str = "newton"
    iterations: int = 10
    ls_iterations: int = 6
    # MuJoCo's soft contacts let the feet creep apart under the standing load (0.3 m in 10 s,
    # and the robot folds); 3 noslip iterations cut that to < 2 mm. On a heightfield (several
    # contacts per foot) elliptic cones are 20 % cheaper than pyramidal ones with noslip.
    # impratio stays 1: elliptic cones with impratio 10 diverge here with implicitfast.
    cone: str = "elliptic"
    impratio: float = 1.0
    noslip_iterations: int = 3
    # MuJoCo's default. It ran out once in an evaluation on the lined pits ("EPA: out of memory for
    # horizon edges ..., set ccd_iterations to at least 36"); 50 moved Ours' test Pits-50 from 79 to
    # 76 % (the rollouts are chaotic), so the physics the policies were trained and measured on stays.
    ccd_iterations: int = 35
    ground_friction: float = 1.0
    # Box geoms line every pit wall: a robot geom that hits a heightfield cliff fast gets trapped
    # inside the solid ground (``sim/pit_walls.py``). False: the bare heightfield, as before.
    pit_walls: bool = True

    def __post_init__(self) -> None:
        for name, table in (("integrator", _INTEGRATORS), ("solver", _SOLVERS), ("cone", _CONES)):
            if getattr(self, name) not in table:
                raise ValueError(f"PhysicsConfig.{name}={getattr(self, name)!r}; expected one of {sorted(table)}")
        if not 0 < self.timestep <= 0.02:
            raise ValueError(f"PhysicsConfig.timestep must be in (0, 0.02] s, got {self.timestep}")
        if self.iterations < 1 or self.ls_iterations < 1 or self.ccd_iterations < 1 or self.noslip_iterations < 0:
            raise ValueError(
                "PhysicsConfig: iterations, ls_iterations and ccd_iterations must be >= 1 and noslip_iterations >= 0"
            )


def world_spec(
    terrain: HeightGrid | None = None,
    robot: RobotConfig | None = None,
    physics: PhysicsConfig | None = None,
    props: Sequence[dict] = (),
) -> mujoco.MjSpec:
    """The world as an editable spec (see ``build_world``)."""
    physics = physics or PhysicsConfig()
    spec = robot_spec(robot)
    opt = spec.option
    opt.timestep = physics.timestep
    opt.integrator = _INTEGRATORS[physics.integrator]
    opt.solver = _SOLVERS[physics.solver]
    opt.iterations = physics.iterations
    opt.ls_iterations = physics.ls_iterations
    opt.cone = _CONES[physics.cone]
    opt.impratio = physics.impratio
    opt.noslip_iterations = physics.noslip_iterations
    opt.ccd_iterations = physics.ccd_iterations
    if terrain is None:
        _add_ground_plane(spec, physics.ground_friction)
    else:
        _add_heightfield(spec, terrain, physics.ground_friction)
    for prop in props:
        add_world_geom(spec, **prop)
    return spec


def build_world(
    terrain: HeightGrid | None = None,
    robot: RobotConfig | None = None,
    physics: PhysicsConfig | None = None,
    props: Sequence[dict] = (),
) -> mujoco.MjModel:
    """Compile the world: ANYmal C on a flat plane (``terrain=None``) or on ``terrain``.

    ``props`` are extra static geoms (``MjsGeom`` attributes, e.g.
    ``dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=[...], pos=[...])``) that collide with the robot.
    """
    return world_spec(terrain, robot, physics, props).compile()


def terrain_world(
    terrain: Terrain, robot: RobotConfig | None = None, physics: PhysicsConfig | None = None
) -> mujoco.MjModel:
    """The world on ``terrain.true``, with its pits lined by boxes if ``physics.pit_walls``."""
    physics = physics or PhysicsConfig()
    friction = [physics.ground_friction, 0.005, 0.0001]  # the heightfield's
    walls = [wall | {"friction": friction} for wall in pit_wall_geoms(terrain)] if physics.pit_walls else []
    return build_world(terrain.true, robot, physics, walls)


def add_world_geom(spec: mujoco.MjSpec, **attributes) -> mujoco.MjsGeom:
    """Add a static geom to the world that collides with the robot (walls, boxes, props)."""
    geom = spec.worldbody.add_geom(**attributes)
    geom.contype, geom.conaffinity = WORLD_CONTYPE, WORLD_CONAFFINITY
    return geom


GROUND_RGBA = [0.55, 0.6, 0.65, 1.0]


def _add_ground_plane(spec: mujoco.MjSpec, friction: float) -> None:
    add_world_geom(
        spec,
        name="ground",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0, 0, 1],
        friction=[friction, 0.005, 0.0001],
        rgba=GROUND_RGBA,
    )


def _add_heightfield(spec: mujoco.MjSpec, terrain: HeightGrid, friction: float) -> None:
    """Write ``terrain`` as a MuJoCo hfield whose vertices sit on the grid's cell centres.

    MuJoCo stores elevation row-major with rows along y and columns along x,
    normalised to [0, 1] and scaled by ``size[2]`` above the geom's z.
    """
    low, elevation = _elevation_range(terrain)
    nx, ny = terrain.shape
    half_x, half_y = terrain.size[0] / 2, terrain.size[1] / 2
    hfield = spec.add_hfield(name="terrain", size=[half_x, half_y, elevation, HFIELD_BASE_DEPTH], nrow=ny, ncol=nx)
    hfield.userdata = _normalised_elevation(terrain).ravel()
    cx, cy = terrain.center
    add_world_geom(
        spec,
        name="ground",
        type=mujoco.mjtGeom.mjGEOM_HFIELD,
        hfieldname="terrain",
        pos=[cx, cy, low],
        friction=[friction, 0.005, 0.0001],
        rgba=GROUND_RGBA,
    )


def _elevation_range(terrain: HeightGrid) -> tuple[float, float]:
    low, high = float(terrain.heights.min()), float(terrain.heights.max())
    return low, max(high - low, 1e-3)


def _normalised_elevation(terrain: HeightGrid) -> np.ndarray:
    """Heights as MuJoCo hfield data: [0, 1], rows along y (hence the transpose)."""
    low, elevation = _elevation_range(terrain)
    return ((terrain.heights.T - low) / elevation).astype(np.float32)
