"""The locomotion env: shapes, MDP terms, resets, curriculum, and the training entry point."""

from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from resnav.envs.locomotion import LocomotionEnv
from resnav.envs.mdp import rewards as rew
from resnav.envs.mdp.commands import VelocityCommand, VelocityCommandCfg
from resnav.envs.mdp.curriculum import TerrainCurriculum
from resnav.rl.presets import get_preset
from resnav.terrain import generate_terrain
from resnav.terrain.config import Ramp
from tests.terrain_helpers import distance_to_level_spawns


@pytest.fixture(scope="module")
def env() -> LocomotionEnv:
    cfg, _ = get_preset("loco", "tiny")
    small_terrain = replace(cfg.terrain, num_rows=3, tile_size=4.0)
    return LocomotionEnv(replace(cfg, num_envs=6, terrain=small_terrain, max_init_level=2), verbose=False)


def test_observations_rewards_and_dones_have_rsl_rl_shapes(env):
    obs = env.get_observations()
    assert obs["actor"].shape == (6, 256) and obs["critic"].shape == (6, 256)
    gen = torch.Generator().manual_seed(0)
    for _ in range(10):
        obs, rewards, dones, extras = env.step(0.3 * torch.randn(6, 12, generator=gen))
        assert rewards.shape == (6,) and dones.shape == (6,) and dones.dtype == torch.bool
        assert extras["time_outs"].shape == (6,)
        assert torch.isfinite(obs["actor"]).all() and torch.isfinite(obs["critic"]).all()
        assert torch.isfinite(rewards).all() and (rewards >= 0).all()  # negative totals clipped


def test_actor_scan_is_perceived_and_critic_scan_is_true(env):
    # With every feature invisible, the actor's scan equals the base terrain, the critic's the true one.
    # Env 0's feet are moved onto the first feature, so that the two must differ there.
    saved, state = env.visibility.visible.clone(), env.state
    feature = env.training_terrain.terrain.features[0].shape
    feet = state.foot_pos_w.clone()
    feet[0, :, :2] += torch.tensor([feature.cx, feature.cy]) - feet[0, :, :2].mean(dim=0)
    try:
        env.state = replace(state, foot_pos_w=feet)
        env.visibility.visible[:] = False
        env.visibility.visible[:, 0] = True
        env.actor_obs.add_noise = False
        actor = env.actor_obs.compute(env)[:, -208:]
        critic = env.critic_obs.compute(env)[:, -208:]
        hidden = env.visibility.visible.clone()
    finally:
        env.visibility.visible[:] = saved
        env.actor_obs.add_noise = True
        env.state = state
    assert actor.shape == critic.shape == (6, 208)
    yaw = env.base_yaw
    assert torch.allclose(critic, 5.0 * env.scan(feet, yaw, None).clamp(-1, 1))
    assert torch.allclose(actor, 5.0 * env.scan(feet, yaw, hidden).clamp(-1, 1))
    assert (actor[0] - critic[0]).abs().max() > 0.5  # the critic scans the feature, the actor does not
    assert torch.equal(actor[1:], critic[1:])  # elsewhere no feature is near


def test_fallen_robot_terminates_and_is_reset(env):
    upside_down = torch.tensor([[0.0, 1.0, 0.0, 0.0]])
    spawn = env.spawn_points[0, 0, 0].clone()
    spawn[2] += 0.3
    env.sim.reset(torch.tensor([2]), spawn[None], upside_down, env.default_joint_pos[None])
    env.state = env.sim.state
    env.episode_length_buf[2] = 50
    _, _, dones, extras = env.step(torch.zeros(6, 12))
    assert dones[2] and not extras["time_outs"][2]
    assert env.episode_length_buf[2] == 0
    assert env.state.projected_gravity_b[2, 2] < -0.9  # upright again after the reset


def _stub(command, lin_vel_b, ang_vel_b):
    state = SimpleNamespace(base_lin_vel_b=lin_vel_b, base_ang_vel_b=ang_vel_b)
    return SimpleNamespace(command=SimpleNamespace(value=command), state=state)


def test_tracking_rewards_peak_at_the_command():
    command = torch.tensor([[0.8, -0.3, 0.5]])
    exact = _stub(command, torch.tensor([[0.8, -0.3, 0.0]]), torch.tensor([[0.0, 0.0, 0.5]]))
    off = _stub(command, torch.tensor([[0.0, 0.0, 0.0]]), torch.tensor([[0.0, 0.0, -0.5]]))
    assert rew.track_lin_vel_xy_exp(exact) == pytest.approx(1.0)
    assert rew.track_ang_vel_z_exp(exact) == pytest.approx(1.0)
    assert rew.track_lin_vel_xy_exp(off) == pytest.approx(math.exp(-(0.64 + 0.09) / 0.25))
    assert rew.track_ang_vel_z_exp(off) == pytest.approx(math.exp(-1.0 / 0.25))


def test_feet_air_time_pays_at_touchdown_after_long_swings():
    contact = torch.zeros(1, 13, 3)
    stub = SimpleNamespace(
        num_envs=1,
        device="cpu",
        step_dt=0.1,
        command=SimpleNamespace(value=torch.tensor([[1.0, 0.0, 0.0]])),
        state=SimpleNamespace(contact_force_w=contact),
    )
    term = rew.FeetAirTime(stub, target=0.5)
    for _ in range(7):  # all feet in the air for 0.7 s
        assert term(stub) == 0
    contact[0, 9:, 2] = 100.0  # touchdown of all four feet
    assert term(stub).item() == pytest.approx(4 * (0.8 - 0.5))
    assert term(stub) == 0  # only the first touchdown counts


def test_heading_commands_steer_toward_the_heading_and_standing_envs_stand():
    gen = torch.Generator().manual_seed(0)
    cmd = VelocityCommand(VelocityCommandCfg(standing_share=0.3), 400, torch.device("cpu"), gen)
    cmd.resample(torch.arange(400))
    standing = cmd.value.abs().sum(dim=1) == 0
    assert 0.2 < standing.float().mean() < 0.4
    yaw = torch.zeros(400)
    cmd.update(0.02, yaw)
    moving = cmd.heading_mode
    expected = (0.5 * torch.remainder(cmd.heading + math.pi, 2 * math.pi) - 0.5 * math.pi).clamp(-1, 1)
    assert torch.allclose(cmd.value[moving, 2], expected[moving], atol=1e-5)


def test_slow_share_asks_for_creeps_above_the_deadband_in_every_direction():
    def planar_speeds(**kwargs) -> torch.Tensor:
        """Planar commands of 4000 fresh resamples."""
        cmd = VelocityCommand(VelocityCommandCfg(standing_share=0.0, **kwargs), 4000, torch.device("cpu"), gen)
        cmd.resample(torch.arange(4000))
        return cmd.value[:, :2]

    gen = torch.Generator().manual_seed(0)
    uniform, slow = planar_speeds(), planar_speeds(slow_share=0.5)
    creep_share = {}
    for name, planar in (("uniform", uniform), ("slow", slow)):
        speed = planar.norm(dim=1)
        assert speed[speed > 0].min() >= 0.2, "nothing below the deadband but zero"
        creep_share[name] = float(((speed >= 0.2) & (speed <= 0.45)).float().mean())
    assert creep_share["uniform"] < 0.15 and creep_share["slow"] > 0.5, creep_share
    angles = torch.atan2(slow[:, 1], slow[:, 0])
    assert np.histogram(angles.numpy(), bins=4, range=(-math.pi, math.pi))[0].min() > 700
    with pytest.raises(ValueError, match="slow_share"):
        VelocityCommandCfg(slow_share=1.5)
    with pytest.raises(ValueError, match="slow_speed_max"):
        VelocityCommandCfg(slow_speed_max=0.1)


def test_curriculum_promotes_walkers_and_demotes_idlers():
    gen = torch.Generator().manual_seed(0)
    cur = TerrainCurriculum(3, num_levels=5, num_types=2, tile_size=8.0, max_init_level=0, generator=gen, device="cpu")
    cur.levels[:] = torch.tensor([2, 2, 4])
    cur.update(
        torch.arange(3), distance=torch.tensor([5.0, 1.0, 6.0]), commanded_distance=torch.tensor([8.0, 8.0, 8.0])
    )
    assert cur.levels[0] == 3 and cur.levels[1] == 1
    assert 0 <= cur.levels[2] < 5
    # Past the top level: a random level, not the top one for all.
    top = TerrainCurriculum(
        200, num_levels=5, num_types=2, tile_size=8.0, max_init_level=0, generator=gen, device="cpu"
    )
    top.levels[:] = 4
    top.update(torch.arange(200), distance=torch.full((200,), 6.0), commanded_distance=torch.full((200,), 8.0))
    assert set(top.levels.tolist()) == {0, 1, 2, 3, 4}


def test_pits_and_obstacles_only_appear_at_higher_levels():
    cfg, _ = get_preset("loco", "rough")
    assert cfg.terrain.obstacles.count == Ramp(0, 4) and cfg.terrain.pits.count == Ramp(0, 4)
    assert 0 < cfg.visibility < 1  # some features are invisible to the policy
    terrain = generate_terrain(cfg.terrain).terrain
    cols = len(cfg.terrain.types) * cfg.terrain.repeats
    per_tile = np.bincount([f.group for f in terrain.features], minlength=cfg.terrain.num_rows * cols)
    per_row = per_tile.reshape(cfg.terrain.num_rows, cols).sum(axis=1)
    assert per_row[0] == 0 and per_row[-1] == 4 * cols  # none on the easiest row, 4 a tile on the hardest
    assert (np.diff(per_row) >= 0).all()


def test_train_writes_checkpoints_refuses_to_overwrite_and_resumes(tmp_path):
    from resnav.rl.runner import latest_checkpoint
    from resnav.rl.train import train

    run = tmp_path / "run"
    train("loco", "tiny", run_dir=run)
    assert latest_checkpoint(run).name == "model_1.pt"
    assert (run / "config.yaml").read_text().startswith("task: loco")
    with pytest.raises(SystemExit, match="--resume"):
        train("loco", "tiny", run_dir=run)
    train("loco", "tiny", run_dir=run, resume=True, iterations=3)
    assert latest_checkpoint(run).name == "model_2.pt"
    saved = torch.load(run / "model_2.pt", weights_only=False)
    assert saved["iter"] == 2 and saved["infos"]["env_state"]["curriculum"]["levels"].shape == (16,)


@pytest.mark.parametrize(("save_every_s", "saved"), [(None, [0, 3]), (0.0, [0, 1, 2, 3])])
def test_the_runner_also_saves_by_time_between_interval_saves(tmp_path, save_every_s, saved):
    from resnav.rl.runner import ResnavRunner, checkpoints_in
    from resnav.rl.train import make_env

    env_cfg, train_cfg = get_preset("loco", "tiny")
    train_cfg["save_interval"] = 100
    runner = ResnavRunner(make_env("loco", env_cfg), train_cfg, str(tmp_path), save_every_s=save_every_s)
    runner.learn(4)
    assert [it for it, _ in checkpoints_in(tmp_path)] == saved
    with pytest.raises(ValueError, match="save_every_s"):
        ResnavRunner(runner.env, train_cfg, None, save_every_s=-1.0)


def test_locomotion_training_starts_the_episode_clocks_spread_out(tmp_path, monkeypatch):
    import resnav.rl.train as training

    built = []
    make_env = training.make_env
    monkeypatch.setattr(
        training, "make_env", lambda *args, **kwargs: built.append(make_env(*args, **kwargs)) or built[0]
    )
    training.train("loco", "tiny", run_dir=tmp_path / "run")
    env = built[0]
    clocks = env.episode_length_buf
    assert len(torch.unique(clocks)) > env.num_envs // 2, f"the episode clocks run in lockstep: {clocks}"
    assert (clocks <= env.max_episode_length).all()


def test_the_stairs_preset_puts_robots_on_the_steps_of_legged_gym_pyramids():
    cfg, _ = get_preset("loco", "stairs")
    assert cfg.terrain.types[-2:] == ("obstacles_stairs", "pits_stairs")
    terrain = replace(cfg.terrain, num_rows=2, pits=replace(cfg.terrain.pits, count=Ramp(0, 0)))
    env = LocomotionEnv(
        replace(cfg, num_envs=24, terrain=terrain, fixed_level=1, push_velocity=0.0, nthread=2), verbose=False
    )
    on_stairs = torch.tensor(
        [env.training_terrain.config.column_type(int(t)).endswith("stairs") for t in env.curriculum.types]
    )
    assert on_stairs.sum() >= 4
    with torch.inference_mode():
        for _ in range(75):  # 1.5 s holding the default pose
            env.step(torch.zeros(env.num_envs, env.num_actions))
    ground = env.base_ground(env.state.base_pos_w[:, None, :2])[:, 0]
    height = env.state.base_pos_w[:, 2] - ground
    stood = on_stairs & (env.episode_length_buf == 75)
    assert stood.sum() >= 3, "robots dropped on the steps stay up"
    assert ((height[stood] > 0.35) & (height[stood] < 0.75)).all(), f"standing on the step under it: {height[stood]}"
    assert (ground[stood].abs() > 0.2).any(), f"on raised or sunken steps, not only the outer ring: {ground[stood]}"


def test_a_run_resumed_on_more_terrain_types_deals_its_envs_over_all_columns():
    gen = torch.Generator().manual_seed(0)
    old = TerrainCurriculum(12, num_levels=5, num_types=4, tile_size=8.0, max_init_level=4, generator=gen, device="cpu")
    saved = old.state_dict()
    del saved["num_types"]  # as checkpoints written before the count was saved
    new = TerrainCurriculum(12, num_levels=5, num_types=6, tile_size=8.0, max_init_level=0, generator=gen, device="cpu")
    new.load_state_dict(saved)
    assert torch.equal(new.levels, old.levels), "the levels carry over"
    assert set(new.types.tolist()) == set(range(6)), "the new columns get envs too"
    same = TerrainCurriculum(
        12, num_levels=5, num_types=4, tile_size=8.0, max_init_level=0, generator=gen, device="cpu"
    )
    old.types[:] = old.types.flip(0)
    same.load_state_dict(old.state_dict())
    assert torch.equal(same.types, old.types), "on the same terrain the columns carry over"


def test_a_restored_curriculum_respawns_every_robot_on_its_restored_tile():
    cfg, _ = get_preset("loco", "tiny")
    small_terrain = replace(cfg.terrain, num_rows=3, tile_size=4.0)
    env = LocomotionEnv(replace(cfg, num_envs=6, terrain=small_terrain, max_init_level=0), verbose=False)
    saved = env.state_dict()
    saved["curriculum"]["levels"][:] = 2
    env.load_state_dict(saved)
    offset = distance_to_level_spawns(env, 2)
    assert (offset < 1e-3).all(), f"robots not on their level-2 tiles: {offset}"
