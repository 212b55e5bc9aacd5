"""The batched sim: standing, contact sensing, determinism and instability handling."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
import torch

from resnav.robot import CONTACT_BODIES, DEFAULT_JOINT_POS, TOTAL_MASS
from resnav.sim import MujocoCpuBackend, PhysicsConfig, build_world
from resnav.terrain.grid import HeightGrid
from resnav.utils.rotations import tilt_angle
from tests.conftest import STAND_BASE_HEIGHT, place_standing

GRAVITY = 9.81
BASE, THIGHS, SHANKS, FEET = 0, slice(1, 5), slice(5, 9), slice(9, 13)


def test_robot_stands_for_five_seconds(flat_model, stand_targets):
    sim = MujocoCpuBackend(flat_model, num_envs=2)
    place_standing(sim)
    heights, tilts = [], []
    for _ in range(250):  # 5 s at 50 Hz
        state = sim.step(stand_targets.repeat(2, 1), substeps=4)
        heights.append(state.base_pos_w[:, 2])
        tilts.append(tilt_angle(state.projected_gravity_b))
    heights, tilts = torch.stack(heights[10:]), torch.stack(tilts)
    assert heights.min() >= 0.50 and heights.max() <= 0.60
    assert math.degrees(tilts.max()) < 2.0
    assert not state.unstable.any()
    # Settled: feet carry the weight, no other body touches the ground.
    assert state.contact_force_w[:, :9].abs().max() == 0
    foot_fz = state.contact_force_w[:, FEET, 2].sum(dim=1)
    np.testing.assert_allclose(foot_fz, TOTAL_MASS * GRAVITY, rtol=0.05)


def test_default_pose_without_feedforward_sags(flat_model):
    """kp = 80 alone cannot carry 52 kg in the default pose (27 N m at the knees): it sinks 6 cm."""
    sim = MujocoCpuBackend(flat_model, num_envs=1)
    place_standing(sim)
    for _ in range(250):
        state = sim.step(torch.tensor(DEFAULT_JOINT_POS, dtype=torch.float32)[None], substeps=4)
    assert state.base_pos_w[0, 2] < 0.50


def test_state_tensors_have_documented_shapes(flat_model, stand_targets):
    sim = MujocoCpuBackend(flat_model, num_envs=3)
    place_standing(sim)
    state = sim.step(stand_targets.repeat(3, 1), substeps=4)
    assert state.base_pos_w.shape == (3, 3) and state.base_quat_w.shape == (3, 4)
    assert state.joint_torque.shape == (3, 4, 12) and state.imu_acc.shape == (3, 4, 3)
    assert state.foot_pos_w.shape == (3, 4, 3) and state.contact_force_w.shape == (3, len(CONTACT_BODIES), 3)
    assert state.unstable.dtype == torch.bool
    # At rest the accelerometer reads +g along base z, and gravity projects to -z.
    for _ in range(50):
        state = sim.step(stand_targets.repeat(3, 1), substeps=4)
    np.testing.assert_allclose(state.imu_acc[:, -1], [[0, 0, GRAVITY]] * 3, atol=0.3)
    np.testing.assert_allclose(state.projected_gravity_b, [[0, 0, -1]] * 3, atol=0.02)


def test_contact_peak_is_the_largest_force_over_the_substeps(flat_model, stand_targets):
    """One 4-substep step reports the peak that four 1-substep steps see one by one (a robot
    dropped from 10 cm, so the feet hit the ground between the 20 ms samples)."""
    whole, single = MujocoCpuBackend(flat_model, num_envs=1), MujocoCpuBackend(flat_model, num_envs=1)
    dropped = torch.tensor([[0.0, 0.0, STAND_BASE_HEIGHT + 0.1]], dtype=torch.float64)
    upright = torch.tensor([[1.0, 0.0, 0.0, 0.0]], dtype=torch.float64)
    for sim in (whole, single):
        sim.reset(torch.arange(1), dropped, upright, torch.tensor(DEFAULT_JOINT_POS)[None])
    peaks, last = [], []
    for _ in range(10):
        state = whole.step(stand_targets[None], substeps=4)
        peaks.append(state.contact_peak[0])
        last.append(state.contact_force_w[0].norm(dim=-1))
        substeps = [single.step(stand_targets[None], substeps=1).contact_force_w[0].norm(dim=-1) for _ in range(4)]
        torch.testing.assert_close(state.contact_peak[0], torch.stack(substeps).amax(dim=0))
    peaks, last = torch.stack(peaks), torch.stack(last)
    assert (peaks >= last - 1e-4 * last).all()  # equal but for the rounding of the norm
    assert (peaks[:, FEET] > last[:, FEET] + 1.0).any()


def _contact_after_touch(prop: dict, stand_targets) -> torch.Tensor:
    model = build_world(props=[prop])
    sim = MujocoCpuBackend(model, num_envs=1)
    place_standing(sim)
    forces = []
    for _ in range(25):
        forces.append(sim.step(stand_targets[None], substeps=4).contact_force_w[0])
    return torch.stack(forces)


def test_box_against_base_side_gives_base_force(stand_targets):
    # The base side cylinders (x in [0.145, 0.29]) reach y = -0.16; a box reaching y = -0.15 pushes from the right.
    box = dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.05, 0.1, 0.05], pos=[0.2, -0.25, 0.55])
    forces = _contact_after_touch(box, stand_targets)
    base_force = forces[:, BASE]
    assert base_force[:, 1].max() > 5.0  # pushed toward +y, away from the box
    assert forces[:, THIGHS].abs().max() == 0


def test_box_against_thigh_gives_thigh_force(stand_targets):
    # A slim post just outside the LF thigh link (y = 0.104 + 0.0838 + 0.03 + 0.03 = 0.248).
    post = dict(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.03, 0.02, 0.06], pos=[0.30, 0.27, 0.37])
    forces = _contact_after_touch(post, stand_targets)
    lf_thigh = forces[:, 1]
    assert lf_thigh.norm(dim=-1).max() > 1.0
    assert lf_thigh[:, 1].min() < -1.0  # pushed toward -y
    assert forces[:, BASE].abs().max() == 0


def _random_resets(n: int, seed: int) -> tuple[torch.Tensor, ...]:
    gen = torch.Generator().manual_seed(seed)
    pos = torch.zeros(n, 3, dtype=torch.float64)
    pos[:, :2] = torch.rand(n, 2, generator=gen, dtype=torch.float64) * 4 - 2
    pos[:, 2] = 0.56 + 0.1 * torch.rand(n, generator=gen, dtype=torch.float64)
    yaw = torch.rand(n, generator=gen, dtype=torch.float64) * 2 * math.pi
    quat = torch.stack([torch.cos(yaw / 2), 0 * yaw, 0 * yaw, torch.sin(yaw / 2)], dim=1)
    joints = torch.tensor(DEFAULT_JOINT_POS).repeat(n, 1) + 0.2 * torch.randn(n, 12, generator=gen, dtype=torch.float64)
    lin = 0.5 * torch.randn(n, 3, generator=gen, dtype=torch.float64)
    targets = [
        torch.tensor(DEFAULT_JOINT_POS, dtype=torch.float32) + 0.3 * torch.randn(n, 12, generator=gen)
        for _ in range(10)
    ]
    return pos, quat, joints, lin, targets


def _run(model, pos, quat, joints, lin, targets, nthread=None):
    n = pos.shape[0]
    sim = MujocoCpuBackend(model, num_envs=n, nthread=nthread)
    sim.reset(torch.arange(n), pos, quat, joints, root_lin_vel=lin)
    trace = []
    for t in targets:
        state = sim.step(t, substeps=4)
        trace.append(torch.cat([state.base_pos_w, state.joint_pos, state.joint_torque.flatten(1)], dim=1))
    return torch.stack(trace, dim=1)


def test_batch_equals_each_env_alone_and_is_deterministic():
    hilly = np.fromfunction(lambda i, j: 0.05 * np.sin(i / 9.0) * np.cos(j / 7.0), (201, 201))
    model = build_world(terrain=HeightGrid(hilly, 0.04, (-4.0, -4.0)))
    pos, quat, joints, lin, targets = _random_resets(64, seed=3)
    batch = _run(model, pos, quat, joints, lin, targets)
    assert torch.equal(batch, _run(model, pos, quat, joints, lin, targets)), "same seed, different numbers"
    assert torch.equal(batch, _run(model, pos, quat, joints, lin, targets, nthread=1)), "threads change results"
    for env in (0, 17, 63):
        alone = _run(
            model,
            pos[env : env + 1],
            quat[env : env + 1],
            joints[env : env + 1],
            lin[env : env + 1],
            [t[env : env + 1] for t in targets],
        )
        assert torch.equal(batch[env : env + 1], alone), f"env {env} differs when stepped alone"
    # Different resets really give different trajectories.
    assert not torch.allclose(batch[0], batch[1])


def test_unstable_env_is_flagged_and_others_are_unaffected(flat_model, stand_targets):
    n = 8
    sim = MujocoCpuBackend(flat_model, num_envs=n)
    place_standing(sim)
    reference = MujocoCpuBackend(flat_model, num_envs=n)
    place_standing(reference)
    # Env 3 gets an absurd joint velocity: it explodes.
    bad = torch.tensor([3])
    joint_vel = torch.full((1, 12), 1e6, dtype=torch.float64)
    sim.reset(
        bad,
        torch.tensor([[0.0, 0.0, 0.56]]),
        torch.tensor([[1.0, 0, 0, 0]]),
        torch.tensor(DEFAULT_JOINT_POS)[None],
        joint_vel=joint_vel,
    )
    for _ in range(5):
        state = sim.step(stand_targets.repeat(n, 1), substeps=4)
        expected = reference.step(stand_targets.repeat(n, 1), substeps=4)
    assert state.unstable.tolist() == [i == 3 for i in range(n)]
    good = torch.arange(n) != 3
    assert torch.equal(state.base_pos_w[good], expected.base_pos_w[good])
    assert torch.equal(state.joint_torque[good], expected.joint_torque[good])
    for name in ("base_pos_w", "joint_pos", "joint_vel", "contact_force_w", "imu_acc", "projected_gravity_b"):
        assert torch.isfinite(getattr(state, name)).all(), f"{name} leaks NaN/inf"
    # Resetting the env clears the flag, and it stands again.
    place_standing(sim)
    for _ in range(10):
        state = sim.step(stand_targets.repeat(n, 1), substeps=4)
    assert not state.unstable.any()


def test_nan_state_is_flagged(flat_model, stand_targets):
    sim = MujocoCpuBackend(flat_model, num_envs=4)
    place_standing(sim)
    sim._state0[1, 5] = np.nan  # corrupt env 1's state vector directly (qpos)
    state = sim.step(stand_targets.repeat(4, 1), substeps=4)
    assert state.unstable.tolist() == [False, True, False, False]
    assert torch.isfinite(state.base_pos_w).all()


def test_push_changes_base_velocity(flat_model, stand_targets):
    sim = MujocoCpuBackend(flat_model, num_envs=2)
    place_standing(sim)
    sim.write_root_velocity(torch.tensor([1]), torch.tensor([[1.0, 0.0, 0.0]]), torch.zeros(1, 3))
    state = sim.step(stand_targets.repeat(2, 1), substeps=1)
    assert state.base_lin_vel_w[1, 0] > 0.8 and abs(state.base_lin_vel_w[0, 0]) < 0.05


def test_bad_inputs_are_rejected_with_names(flat_model):
    sim = MujocoCpuBackend(flat_model, num_envs=2)
    with pytest.raises(ValueError, match="joint_targets"):
        sim.step(torch.zeros(3, 12), substeps=4)
    with pytest.raises(ValueError, match="NaN"):
        sim.step(torch.full((2, 12), float("nan")), substeps=4)
    with pytest.raises(ValueError, match="env_ids"):
        sim.reset(torch.tensor([5]), torch.zeros(1, 3), torch.tensor([[1.0, 0, 0, 0]]), torch.zeros(1, 12))
    with pytest.raises(ValueError, match="root_quat"):
        sim.reset(torch.tensor([0]), torch.zeros(1, 3), torch.zeros(1, 4), torch.zeros(1, 12))


def test_physics_options_reach_the_model_and_bad_ones_are_named():
    model = build_world(physics=PhysicsConfig(ccd_iterations=64, iterations=7))
    assert model.opt.ccd_iterations == 64 and model.opt.iterations == 7
    assert build_world().opt.ccd_iterations == PhysicsConfig().ccd_iterations
    with pytest.raises(ValueError, match="ccd_iterations"):
        PhysicsConfig(ccd_iterations=0)
    with pytest.raises(ValueError, match="cone"):
        PhysicsConfig(cone="round")
