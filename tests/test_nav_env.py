"""Navigation env: observation groups, rates, command clipping, auto-reset and the NavBatch."""

from __future__ import annotations

from dataclasses import replace

import pytest
import torch

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.envs.managers import DoneTerm
from resnav.envs.mdp.nav_commands import NavigationGoalCfg
from resnav.envs.navigation import NavigationEnv, NavigationEnvCfg, navigation_observations
from resnav.terrain import TerrainConfig
from tests.terrain_helpers import distance_to_level_spawns


def loco_policy() -> str:
    """The shipped locomotion policy (the nav stack drives it)."""
    for path in (SHIPPED_POLICY_DIR / "policy.pt",):
        if path.exists():
            return str(path)
    pytest.fail("no shipped locomotion policy at checkpoints/locomotion/policy.pt")


def small_cfg(**kwargs) -> NavigationEnvCfg:
    cfg = NavigationEnvCfg(num_envs=4, terrain=TerrainConfig(num_rows=2), loco_policy=loco_policy(), nthread=2)
    return replace(cfg, **kwargs)


@pytest.fixture(scope="module")
def env() -> NavigationEnv:
    # 0.5 s episodes: every env finishes an episode within the test
    return NavigationEnv(small_cfg(goal=NavigationGoalCfg(episode_length_s=(0.5, 0.5))), verbose=False)


EXPECTED_DIMS = {
    "scan": 208,
    "proprio": 3 + 3 + 15 + 3 + 12 + 12 + 96,
    "map": 625,
    "nav": 3 + 2 + 2 + 1 + 1,
    "priv_proprio": 3 + 3 + 15 + 3 + 12 + 12,
    "ext_force": 10,
    "priv_map": 625,
}


def test_observation_groups_shapes_and_finite(env: NavigationEnv) -> None:
    for _ in range(2):
        obs = env.get_observations()
        assert {k: v.shape[-1] for k, v in obs.items()} == EXPECTED_DIMS
        for name, value in obs.items():
            assert value.shape[0] == env.num_envs
            assert torch.isfinite(value).all(), f"group {name} has non-finite values"
        env.step(torch.tensor([0.5, 0.0, 0.2]).expand(env.num_envs, 3))


def test_ablation_zeroes_reach_the_actor_only_and_the_critic_map_keeps_hidden_features() -> None:
    """NoPro and NoExt zero their actor terms in the env; at 0 % visibility only the critic's map shows features."""
    observations = navigation_observations(zero_proprio=True, zero_scan=True)
    env = NavigationEnv(small_cfg(num_envs=8, observations=observations, visibility=0.0), verbose=False)
    env.step(torch.tensor([0.5, 0.0, 0.2]).expand(env.num_envs, 3))
    obs = env.get_observations()
    assert (obs["scan"] == 0).all(), "NoExt: the foot scan reaches the actor"
    kept = 3 + 3  # base linear and angular velocity
    assert (obs["proprio"][:, kept:] == 0).all(), "NoPro: acceleration, gravity or joint states reach the actor"
    assert (obs["proprio"][:, :kept] != 0).any(dim=1).all(), "NoPro zeroed the base velocities too"
    assert (obs["priv_proprio"][:, kept:] != 0).any(dim=1).all(), "the critic lost the proprioception"
    hidden = obs["map"] - obs["priv_map"]  # traversability: 1 free, 0 blocked
    assert (hidden >= 0).all(), "the perceived map blocks a cell that the true map leaves free"
    assert (hidden.amax(dim=1) > 0.5).sum() >= env.num_envs // 2, "too few robots have a hidden feature in view"


def test_rates_and_histories(env: NavigationEnv, monkeypatch: pytest.MonkeyPatch) -> None:
    assert env.step_dt == pytest.approx(0.1)
    assert env.acc_history.shape == (env.num_envs, 5, 3)
    assert env.torque_history.shape == (env.num_envs, 8, 12)
    seen = []  # each locomotion step's substeps: (imu acceleration, joint torques)
    record = env._record_locomotion_step

    def spy() -> None:
        seen.append((env.state.imu_acc.clone(), env.state.joint_torque.clone()))
        record()

    monkeypatch.setattr(env, "_record_locomotion_step", spy)
    _, _, dones, _ = env.step(torch.tensor([0.5, 0.0, 0.2]).expand(env.num_envs, 3))
    assert len(seen) == 5  # 10 Hz over 50 Hz
    assert all(acc.shape[1] == torque.shape[1] == 4 for acc, torque in seen)  # 50 Hz over 200 Hz
    kept = ~dones  # a reset clears its env's histories
    assert (seen[-1][1][kept] != 0).any()
    # base acceleration: the last substep of each of the 5 locomotion steps, oldest first
    assert torch.equal(env.acc_history[kept], torch.stack([acc[kept, -1] for acc, _ in seen], dim=1))
    # joint torques: the last 8 physics steps, oldest first
    assert torch.equal(env.torque_history[kept], torch.cat([seen[-2][1], seen[-1][1]], dim=1)[kept])


def test_command_clipped_to_velocity_limit_and_deadband(env: NavigationEnv) -> None:
    actions = torch.tensor([[3.0, 4.0, 2.0], [0.3, 0.0, -0.5], [0.0, -2.0, -3.0], [0.1, 0.1, 0.4]])
    cmd = env.locomotion_command(actions)
    speed = cmd[:, :2].norm(dim=1)
    assert (speed <= env.velocity_limit + 1e-6).all()
    assert cmd[1].tolist() == pytest.approx([0.3, 0.0, -0.5])
    assert cmd[3].tolist() == pytest.approx([0.0, 0.0, 0.4])  # 0.14 m/s: below the deadband, wz kept
    assert cmd[:, 2].abs().max() <= env.cfg.max_yaw_rate
    # direction kept when clipped
    assert cmd[0, 1] / cmd[0, 0] == pytest.approx(4.0 / 3.0)


def test_speed_floor_lifts_slow_commands_but_not_the_deadband_or_past_the_limit(env: NavigationEnv) -> None:
    actions = torch.tensor([[0.18, 0.24, 0.3], [0.1, 0.1, 0.4], [3.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    floor = replace(env.cfg, planar_speed_floor=0.45)
    with torch.inference_mode():
        limit = env.goal.velocity_limit.clone()
        env.goal.velocity_limit[:] = torch.tensor([1.0, 1.0, 1.0, 0.4])
        plain = env.locomotion_command(actions)
        env.cfg, cfg = floor, env.cfg
        lifted = env.locomotion_command(actions)
        env.cfg = cfg
        env.goal.velocity_limit[:] = limit
    assert plain[0].tolist() == pytest.approx([0.18, 0.24, 0.3])  # 0.3 m/s passes unchanged without a floor
    assert lifted[0].tolist() == pytest.approx([0.27, 0.36, 0.3])  # raised to 0.45 m/s, direction and wz kept
    assert lifted[1].tolist() == pytest.approx([0.0, 0.0, 0.4])  # below the 0.2 m/s deadband: still zero
    assert lifted[2].tolist() == pytest.approx([1.0, 0.0, 0.0])  # fast commands are clipped as before
    assert lifted[3].tolist() == pytest.approx([0.4, 0.0, 0.0])  # never above the episode's limit
    with pytest.raises(ValueError, match="planar_speed_floor must be >= 0"):
        NavigationEnv(replace(env.cfg, planar_speed_floor=-0.1), verbose=False)


def test_auto_reset_logs_every_reward_term(env: NavigationEnv) -> None:
    logs = {}
    for _ in range(6):
        _, rewards, _, extras = env.step(torch.zeros(env.num_envs, 3))
        assert torch.isfinite(rewards).all()
        assert not extras["time_outs"].any(), "time is observed: episode ends are true terminals"
        logs.update(extras["log"])
    for name in env.rewards.cfgs:
        assert f"Episode_Reward/{name}" in logs
    assert "Episode/success" in logs and "Curriculum/terrain_level" in logs
    for name in env.cfg.terrain.types:  # 4 envs, one per type column
        assert 0 <= logs[f"Curriculum/level_{name}"] <= env.cfg.terrain.num_rows - 1
    for name in env.cfg.terminations:
        assert f"Episode_Termination/{name}" in logs
    assert (env.time_left > 0).all()


def test_each_env_keeps_whether_its_last_episode_reached_the_target(env: NavigationEnv) -> None:
    """``episode_reached``: within the success radius at the end and not fallen (a fall at the target fails)."""
    with torch.inference_mode():  # the env's buffers are inference tensors
        target = env.target_pos_w.clone()
        env.target_pos_w[:] = env.state.base_pos_w
        env.target_pos_w[1, 0] += 2.0  # env 1 ends 2 m short
        env.terminated[:] = False
        env.terminated[2] = True  # env 2 falls at its target
        env._end_episodes(torch.arange(env.num_envs))
        reached = env.episode_reached.clone()
        env.terminated[:] = False
        env.target_pos_w[:] = target
    assert reached.tolist() == [True, False, False, True]


def test_terminations_are_config_terms(env: NavigationEnv) -> None:
    """The env ends episodes where its configured terms fire, and logs which term ended them."""
    standing = env.cfg.terminations
    try:
        env.cfg.terminations = {"left_half": DoneTerm(lambda e: torch.arange(e.num_envs) < e.num_envs // 2)}
        _, _, dones, extras = env.step(torch.zeros(env.num_envs, 3))
    finally:
        env.cfg.terminations = standing
    half = torch.arange(env.num_envs) < env.num_envs // 2
    assert dones[half].all() and env.terminated[half].all() and not env.terminated[~half].any()
    # shared among all episodes that ended (some of the other half may have timed out)
    assert extras["log"]["Episode_Termination/left_half"] == float(half[dones].float().mean())


def test_nav_batch(env: NavigationEnv) -> None:
    batch = env.nav_batch()
    assert batch.planner_map is None and batch.policy_obs is env.get_observations()
    assert torch.equal(batch.base_pos_w, env.state.base_pos_w) and torch.equal(batch.time_left, env.time_left)
    batch = env.nav_batch(planner_map=True)
    assert batch.planner_map.shape == (4, 200, 200)
    assert batch.planner_map_resolution == pytest.approx(0.04)
    assert ((batch.planner_map >= 0) & (batch.planner_map <= 1)).all()


def test_a_restored_curriculum_respawns_every_robot_on_its_restored_tile() -> None:
    env = NavigationEnv(small_cfg(max_init_level=0), verbose=False)
    assert (env.curriculum.levels == 0).all()
    saved = env.state_dict()
    saved["curriculum"]["levels"][:] = 1
    env.load_state_dict(saved)
    offset = distance_to_level_spawns(env, 1)
    assert (offset < 1e-3).all(), f"robots not on their level-1 tiles: {offset}"
    fresh = env._compute_observations()
    for group in ("map", "nav", "priv_map"):  # the groups without observation noise
        assert torch.equal(env.get_observations()[group], fresh[group]), f"{group} is from before the respawn"
