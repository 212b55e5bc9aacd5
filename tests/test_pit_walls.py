"""Pit walls (``sim/pit_walls.py``): where the boxes stand, and that a fast foot no longer gets
trapped inside the heightfield next to a pit."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from resnav.eval.play import render_world
from resnav.robot.build_mjcf import FOOT_RADIUS, ROBOT_CONAFFINITY, ROBOT_CONTYPE
from resnav.sim import add_world_geom, world_spec
from resnav.sim.pit_walls import PitWallConfig, pit_wall_geoms
from resnav.terrain.shapes import Box, Disc
from tests.terrain_helpers import flat_with

DEPTH = 0.8


def inner_face(geom: dict, points: int = 9) -> np.ndarray:
    """[points, 2] planar points along a wall box's inner face (its local -x face, toward the pit)."""
    hx, hy, _ = geom["size"]
    w, _, _, z = geom["quat"]
    yaw = 2 * math.atan2(z, w)
    c, s = math.cos(yaw), math.sin(yaw)
    x, y = geom["pos"][0] - hx * c, geom["pos"][1] - hx * s
    along = np.linspace(-hy, hy, points)
    return np.stack([x - along * s, y + along * c], axis=1)


def test_walls_line_every_pit_just_inside_its_outline_and_below_the_rim() -> None:
    disc, box = Disc(-1.0, 0.0, 0.5), Box(1.2, 0.2, 0.4, 0.3, yaw=0.6)
    terrain, _ = flat_with([("pit", disc, DEPTH), ("pit", box, DEPTH), ("obstacle", Box(0.0, 2.0, 0.3, 0.3), 0.8)])
    cfg = PitWallConfig()
    walls = pit_wall_geoms(terrain, cfg)
    assert len(walls) == cfg.disc_segments + 4  # a ring per pit, none for the obstacle
    for geom in walls:
        shape = disc if geom["name"].startswith("pit_wall_0_") else box
        face = inner_face(geom)
        gap = shape.sdf(face[:, 0], face[:, 1])
        # the face's middle stands inside the outline, in front of the cliff cell; no part of it
        # reaches further in than the inset (plus the ring's sagitta); its ends may run on into the rim
        assert gap[len(gap) // 2] < 0 and (gap > -terrain.true.resolution - 0.03).all(), (geom["name"], gap)
        top = geom["pos"][2] + geom["size"][2]
        bottom = geom["pos"][2] - geom["size"][2]
        assert -0.01 < top < 0.0 and bottom < -DEPTH  # flush under the rim, down past the floor


def shoot_foot_at_pit_wall(walls: bool, speed: float = 8.0, seconds: float = 1.0) -> np.ndarray:
    """A free foot-sized ball shot at ``speed`` into the wall of a 0.8 m deep pit at mid-depth; its final position."""
    terrain, _ = flat_with([("pit", Box(-0.5, 0.0, 0.5, 0.5), DEPTH)], size=4.0)
    spec = world_spec(terrain.true)
    for geom in pit_wall_geoms(terrain) if walls else []:
        add_world_geom(spec, **geom)
    inertia = 0.4 * FOOT_RADIUS**2  # a solid 1 kg ball (the world's compiler takes no inertia from geoms)
    ball = spec.worldbody.add_body(name="ball", pos=[-0.1, 0.0, -0.4], mass=1.0, inertia=[inertia] * 3)
    ball.add_freejoint()
    sphere = ball.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[FOOT_RADIUS, 0, 0])
    sphere.contype, sphere.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetData(model, data)
    data.qpos[2] = 3.0  # the robot hangs far above, out of the way
    start = model.jnt_qposadr[model.body("ball").jntadr[0]]
    data.qvel[model.jnt_dofadr[model.body("ball").jntadr[0]]] = speed  # toward +x, the wall at x = 0
    for _ in range(round(seconds / model.opt.timestep)):
        data.qvel[:6] = 0.0
        mujoco.mj_step(model, data)
    return data.qpos[start : start + 3].copy()


@pytest.mark.parametrize("walls", [False, True])
def test_a_fast_foot_hitting_a_pit_wall_falls_to_the_floor_only_with_walls(walls: bool) -> None:
    x, _, z = shoot_foot_at_pit_wall(walls)
    if walls:  # it bounced off the box and lies on the pit floor
        assert x < -0.03 and -DEPTH - 0.01 < z < -DEPTH + 2 * FOOT_RADIUS, (x, z)
    else:  # the bare heightfield holds it inside the rim at mid-depth (MuJoCo's deep-penetration contacts;
        # alone the ball needs 7 m/s or more for it, a foot under the robot's weight far less)
        assert x > 0.0 and z > -0.5, (x, z)


@pytest.mark.parametrize("walls", [True, False])
def test_the_renderer_shows_the_walls_of_the_pits_in_its_crop_when_the_sim_has_them(walls: bool) -> None:
    terrain, _ = flat_with([("pit", Box(-2.0, 0.0, 0.4, 0.4), DEPTH), ("pit", Disc(2.5, 0.0, 0.4), DEPTH)])
    model = render_world(terrain, center=(-2.0, 0.0), crop_half_size=1.5, pit_walls=walls)
    names = [model.geom(g).name for g in range(model.ngeom)]
    shown = {name.split("_")[2] for name in names if name.startswith("pit_wall_")}
    assert shown == ({"0"} if walls else set())  # the box pit's walls; the disc lies outside the crop
    assert sum(name.startswith("pit_wall_0_") for name in names) == (4 if walls else 0)
