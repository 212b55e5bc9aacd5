"""Perception failures in the physics: invisible pits and walls exist in the MuJoCo heightfield."""

from __future__ import annotations

import numpy as np
import torch

from resnav.sim import MujocoCpuBackend, build_world, terrain_world
from resnav.terrain import FootHeightScan, TraversabilityMap, height_layers
from resnav.terrain.shapes import Box
from resnav.utils.rotations import yaw_from_quat
from tests.conftest import place_standing
from tests.terrain_helpers import flat_with

LF, BASE = 0, 0  # foot index; contact body index
HIDDEN = torch.tensor([[True, False]])  # the one feature is a perception failure


def test_foot_over_invisible_pit_sinks_below_the_perceived_surface(stand_targets):
    # a 50 cm square pit, 0.6 m deep, under the LF foot of a robot standing at the origin;
    # the foot drops in and the robot tips toward it (the pit lined with walls, as in the envs)
    terrain, _ = flat_with([("pit", Box(0.46, 0.30, 0.25, 0.25), 0.6)], size=4.0)
    sim = MujocoCpuBackend(terrain_world(terrain), num_envs=1)
    place_standing(sim)
    for _ in range(50):  # 1 s of standing targets
        state = sim.step(stand_targets[None], substeps=4)
    foot_z = state.foot_pos_w[0, LF, 2]
    assert foot_z < -0.1  # below the perceived (flat) surface at z = 0
    scan = FootHeightScan(height_layers(terrain))
    yaw = yaw_from_quat(state.base_quat_w.float())
    perceived = scan(state.foot_pos_w.float(), yaw, HIDDEN)[0, :52]
    true = scan(state.foot_pos_w.float(), yaw)[0, :52]
    assert (perceived > 0.1).all()  # the perceived scan puts all ground above the foot ...
    assert true[:14].min() < -0.3  # ... the true one sees the pit floor under it


def test_robot_pushed_into_invisible_wall_collides_with_it(stand_targets):
    # a 1 m tall, 20 cm thick wall whose face is 0.85 m ahead of the standing robot
    face = 0.85
    terrain, layers = flat_with([("obstacle", Box(face + 0.1, 0.0, 0.1, 1.0), 1.0)], size=6.0)
    tmap = TraversabilityMap(terrain, layers)
    here, ahead = torch.zeros(1, 3), torch.zeros(1)
    assert tmap(here, ahead, HIDDEN).min() == 1.0  # the perceived map shows free ground ...
    assert tmap(here, ahead)[0, 12 + 7, 12] == 0.0  # ... the privileged one shows the wall

    sim = MujocoCpuBackend(build_world(terrain=terrain.true), num_envs=1)
    place_standing(sim)
    push_x = []
    for _ in range(75):  # drag the base toward the wall at 0.8 m/s for 1.5 s
        sim.write_root_velocity(torch.arange(1), torch.tensor([[0.8, 0.0, 0.0]]), torch.zeros(1, 3))
        state = sim.step(stand_targets[None], substeps=4)
        push_x.append(float(state.contact_force_w[0, BASE, 0]))
    assert not state.unstable.any()
    assert max(push_x[:10]) == 0.0  # free at first (the feet drag on the floor) ...
    assert min(push_x) < -200.0  # ... then the wall pushes the base back (toward -x): a base collision
    front = state.foot_pos_w[0, :, 0].max()
    assert state.base_pos_w[0, 0] < face and front < face + 0.05  # it stopped at the wall
    assert np.isfinite(state.base_pos_w.numpy()).all()
