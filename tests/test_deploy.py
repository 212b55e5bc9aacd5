"""Deployment: ONNX export round-trip, the ONNX navigator in closed loop, the observation assembler,
and clear errors for malformed inputs (no action)."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from resnav.cli import main
from resnav.deploy import ElevationGrid, ObservationAssembler, OnnxNavigator, OnnxPolicy, PolicyMetadata, RobotInputs
from resnav.deploy.latency import fresh_actor, synthetic_inputs
from resnav.deploy.layout import config_metadata, env_metadata
from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.envs.mdp.nav_commands import NavigationGoalCfg, locomotion_command
from resnav.envs.navigation import NavigationEnv
from resnav.navigators.policy import PolicyNavigator
from resnav.rl.presets import get_preset
from resnav.rl.runner import write_loco_command
from resnav.terrain import TerrainConfig
from resnav.terrain.visibility import perceived_grid

SETTING = "ours"
# The env samples the scan in float32 at world coordinates of tens of metres: its point positions are
# rounded to ~5e-6 m, which a feature edge (slope ~10) turns into ~5e-5 m of height, x5 in scan units.
SCAN_ATOL = 5e-4


def loco_policy() -> Path:
    for path in (SHIPPED_POLICY_DIR / "policy.pt",):
        if path.exists():
            return path
    pytest.fail("no shipped locomotion policy at checkpoints/locomotion/policy.pt")


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A freshly initialised Ours actor with a non-trivial normaliser, saved as rsl-rl saves it."""
    torch.manual_seed(0)
    actor = fresh_actor(SETTING)
    with torch.no_grad():
        actor.obs_normalizer._mean.uniform_(-0.5, 0.5)
        actor.obs_normalizer._std.uniform_(0.5, 2.0)
    path = tmp_path_factory.mktemp("nav") / "model_7.pt"
    torch.save({"actor_state_dict": actor.state_dict(), "iter": 7}, path)
    return path


@pytest.fixture(scope="module")
def onnx_path(checkpoint: Path) -> Path:
    out = checkpoint.parent / "nav.onnx"
    args = ["export", "--setting", SETTING, "--out", str(out), "--checkpoint", str(checkpoint)]
    assert main([*args, "--loco-policy", str(loco_policy()), "--steps", "200"]) == 0
    return out


@pytest.fixture(scope="module")
def env() -> NavigationEnv:
    """3 robots of the Ours setting with 1.5 s episodes (resets happen within a test)."""
    cfg, _ = get_preset("nav", SETTING)
    cfg = replace(
        cfg,
        num_envs=3,
        terrain=TerrainConfig(num_rows=2),
        loco_policy=str(loco_policy()),
        goal=NavigationGoalCfg(episode_length_s=(1.5, 1.5)),
        nthread=1,
    )
    return NavigationEnv(cfg, verbose=False)


# ---------------------------------------------------------------------------- export
def test_export_roundtrip_metadata_and_no_overwrite(onnx_path: Path, checkpoint: Path) -> None:
    policy = OnnxPolicy(onnx_path)
    meta = policy.metadata
    assert [i.name for i in policy.session.get_inputs()] == ["scan", "proprio", "map", "nav", "h_in", "c_in"]
    assert [o.name for o in policy.session.get_outputs()] == ["actions", "h_out", "c_out"]
    assert meta.group_dims() == {"scan": 208, "proprio": 144, "map": 625, "nav": 9}
    assert meta.setting == SETTING and meta.iteration == 7 and meta.rates.nav_dt == pytest.approx(0.1)
    assert PolicyMetadata.from_json(meta.to_json()) == meta
    with pytest.raises(SystemExit, match="exists"):
        main(["export", "--setting", SETTING, "--out", str(onnx_path), "--checkpoint", str(checkpoint)])


def test_export_without_checkpoint_says_where(tmp_path: Path) -> None:
    with pytest.raises(SystemExit, match=r"no navigation checkpoint .* --checkpoint PATH"):
        main(["export", "--setting", SETTING, "--out", str(tmp_path / "x.onnx"), "--checkpoint", str(tmp_path)])
    assert not (tmp_path / "x.onnx").exists()


def test_export_carries_the_recorded_floor_to_the_runtime_command(checkpoint: Path, tmp_path: Path) -> None:
    folder = tmp_path / "seed_0"
    folder.mkdir()
    shutil.copy2(checkpoint, folder / checkpoint.name)
    write_loco_command(folder, 0.45)
    out = tmp_path / "nav.onnx"
    args = ["export", "--setting", "ours", "--out", str(out), "--checkpoint", str(folder)]
    assert main([*args, "--loco-policy", str(loco_policy()), "--steps", "5"]) == 0
    policy = OnnxPolicy(out)
    assert (policy.metadata.planar_speed_floor, policy.metadata.min_planar_speed) == (0.45, 0.2)
    actions = torch.tensor([[0.18, 0.24, 0.3], [0.1, 0.1, -2.0], [3.0, 0.0, 0.0]])
    expected = locomotion_command(actions, torch.full((3,), 0.8), 1.0, 0.2, 0.45)
    for action, command in zip(actions.numpy(), expected.numpy(), strict=True):
        assert policy.locomotion_command(action, velocity_limit=0.8) == pytest.approx(command)
    assert policy.locomotion_command(actions[0].numpy(), 0.8) == pytest.approx([0.27, 0.36, 0.3])  # raised to 0.45
    assert policy.locomotion_command(actions[1].numpy(), 0.8) == pytest.approx([0.0, 0.0, -1.0])  # deadband, yaw clip
    assert policy.locomotion_command(actions[2].numpy(), 0.8) == pytest.approx([0.8, 0.0, 0.0])  # v_bar


def test_config_metadata_matches_the_env(env: NavigationEnv) -> None:
    cfg, _ = get_preset("nav", SETTING)
    assert config_metadata(SETTING, cfg, (1, 1, 256), True) == env_metadata(env, SETTING, (1, 1, 256), True)


# ---------------------------------------------------------------------------- closed loop
def test_onnx_navigator_reproduces_torch_in_closed_loop(onnx_path: Path, checkpoint: Path, env) -> None:
    _, train_cfg = get_preset("nav", SETTING)
    reference = PolicyNavigator.from_checkpoint(checkpoint, train_cfg, env.get_observations())
    navigator = OnnxNavigator(onnx_path, env.num_envs)
    all_envs = torch.arange(env.num_envs)
    reference.reset(all_envs), navigator.reset(all_envs)
    resets = 0
    for _ in range(30):  # 3 s, two episodes per robot
        batch = env.nav_batch()
        actions = navigator.act(batch)
        torch.testing.assert_close(actions, reference.act(batch), atol=1e-5, rtol=0)
        _, _, dones, _ = env.step(actions)
        done_ids = torch.nonzero(dones).flatten()
        reference.reset(done_ids), navigator.reset(done_ids)
        resets += len(done_ids)
    assert resets >= env.num_envs


def test_malformed_inputs_raise_and_give_no_action(onnx_path: Path, env) -> None:
    policy = OnnxPolicy(onnx_path)
    obs = {g: env.get_observations()[g][0].numpy() for g in policy.group_dims}
    state = policy.initial_state()
    with pytest.raises(ValueError, match=r"'map' must be \[625\] or \[1, 625\], got \[624\]"):
        policy.step({**obs, "map": obs["map"][:-1]}, state)
    nan_scan = obs["scan"].copy()
    nan_scan[3] = np.nan
    with pytest.raises(ValueError, match=r"'scan' has non-finite values at indices \[3\]"):
        policy.step({**obs, "scan": nan_scan}, state)
    with pytest.raises(ValueError, match="lacks groups \\['nav'\\]"):
        policy.step({g: v for g, v in obs.items() if g != "nav"}, state)
    with pytest.raises(ValueError, match="h_in must be"):
        policy.step(obs, (state[0][:, :, :10], state[1]))

    navigator = OnnxNavigator(policy, env.num_envs)
    navigator.act(env.nav_batch())
    before = [tuple(s.copy() for s in st) for st in navigator.states]
    batch = env.nav_batch()
    batch.policy_obs = batch.policy_obs.clone()
    batch.policy_obs["proprio"][2, 5] = float("nan")
    with pytest.raises(ValueError, match=r"env 2: observation group 'proprio' has non-finite values at indices \[5\]"):
        navigator.act(batch)
    for old, new in zip(before, navigator.states, strict=True):  # no env advanced
        assert all(np.array_equal(a, b) for a, b in zip(old, new, strict=True))


# ---------------------------------------------------------------------------- assembler
def _robot_inputs(env: NavigationEnv, i: int, half_size: float = 2.0) -> RobotInputs:
    """Env ``i``'s state as a robot node would report it; elevation: its perceived grid, cropped."""
    s = env.state
    grid = perceived_grid(env.training_terrain.terrain, env.visibility.visible[i])
    res, (x0, y0) = grid.resolution, grid.origin
    base = s.base_pos_w[i].double().numpy()
    lo = np.floor((base[:2] - half_size - (x0, y0)) / res).astype(int)
    hi = lo + round(2 * half_size / res)
    heights = grid.heights[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1]
    traversability = env.policy_map(s.base_pos_w[i : i + 1], env.base_yaw[i : i + 1], env.visibility.visible[i : i + 1])
    return RobotInputs(
        base_pos=base,
        base_quat=s.base_quat_w[i].numpy(),
        base_lin_vel=s.base_lin_vel_b[i].numpy(),
        base_ang_vel=s.base_ang_vel_b[i].numpy(),
        joint_pos=s.joint_pos[i].numpy(),
        joint_vel=s.joint_vel[i].numpy(),
        foot_pos=s.foot_pos_w[i].numpy(),
        elevation=ElevationGrid(heights, res, (x0 + lo[0] * res, y0 + lo[1] * res)),
        traversability=traversability[0].numpy(),
        target_pos=env.target_pos_w[i].numpy(),
        target_yaw=float(env.target_yaw[i]),
        time_left=float(env.time_left[i]),
        velocity_limit=float(env.velocity_limit[i]),
    )


def test_assembler_reproduces_the_env_actor_observation(env: NavigationEnv) -> None:
    meta = env_metadata(env, SETTING, (1, 1, 256), True)
    assemblers = [ObservationAssembler(meta) for _ in range(env.num_envs)]
    groups = {g: env.obs_groups[g] for g in meta.groups}
    record = env._record_locomotion_step

    def record_and_push() -> None:  # the robot's 200 Hz torque and 50 Hz IMU callbacks
        record()
        for i, a in enumerate(assemblers):
            for tau in env.state.joint_torque[i]:
                a.push_joint_torques(tau.numpy())
            a.push_imu(env.state.imu_acc[i, -1].numpy())

    def start(i: int) -> None:
        assemblers[i].reset()
        assemblers[i].push_imu(env.state.imu_acc[i, -1].numpy())

    env._record_locomotion_step = record_and_push
    try:
        with torch.inference_mode():  # a clean start for every robot (the env's buffers are inference tensors)
            env._reset_envs(torch.arange(env.num_envs))
        for i in range(env.num_envs):
            start(i)
        for step in range(14):  # crosses an episode end (1.5 s)
            for g, group in groups.items():
                group.add_noise = False
                expected = group.compute(env)
                group.add_noise = True
                for i, a in enumerate(assemblers):
                    got = a.assemble(_robot_inputs(env, i))[g]
                    atol = SCAN_ATOL if g == "scan" else 2e-5
                    np.testing.assert_allclose(got, expected[i].numpy(), atol=atol, err_msg=f"{g}, step {step}")
            actions = torch.tensor([[0.6, 0.1, 0.3], [7.0, -0.2, -0.5], [0.0, 0.3, 0.0]])
            _, _, dones, _ = env.step(actions)
            for i, a in enumerate(assemblers):
                a.record_action(actions[i].numpy())
                if dones[i]:
                    start(i)
    finally:
        del env._record_locomotion_step


def test_assembler_rejects_malformed_inputs() -> None:
    meta = config_metadata(SETTING, get_preset("nav", SETTING)[0], (1, 1, 256), True)
    assembler = ObservationAssembler(meta)
    inputs = synthetic_inputs(meta)
    with pytest.raises(ValueError, match="no IMU sample"):
        assembler.assemble(inputs)
    assembler.push_imu(np.array([0.0, 0.0, 9.81]))
    assert {g: v.shape[0] for g, v in assembler.assemble(inputs).items()} == meta.group_dims()
    with pytest.raises(ValueError, match=r"joint_vel must have shape \[12\], got \[11\]"):
        assembler.assemble(replace(inputs, joint_vel=inputs.joint_vel[:11]))
    with pytest.raises(ValueError, match="base_lin_vel has non-finite"):
        assembler.assemble(replace(inputs, base_lin_vel=np.array([0.0, np.nan, 0.0])))
    heights = inputs.elevation.heights.copy()
    heights[58:62, 53:57] = np.nan  # under the LF foot at (0.35, 0.2)
    with pytest.raises(ValueError, match="unknown \\(NaN\\) under the scan around LF_foot"):
        assembler.assemble(replace(inputs, elevation=replace(inputs.elevation, heights=heights)))
    with pytest.raises(ValueError, match="around RF_foot leaves the elevation grid"):
        assembler.assemble(replace(inputs, elevation=replace(inputs.elevation, origin=(-1.0, -0.5))))
    with pytest.raises(ValueError, match="unit quaternion"):
        assembler.assemble(replace(inputs, base_quat=np.array([2.0, 0.0, 0.0, 0.0])))
