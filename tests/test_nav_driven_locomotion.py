"""The navigator-driven locomotion fine-tune env: a frozen navigator commands at 10 Hz, the learner acts at 50 Hz."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
import torch

from resnav.envs.nav_driven_locomotion import NavDrivenLocomotionEnv
from resnav.rl.presets import get_preset
from resnav.terrain import TerrainConfig

SHIPPED_LOCO = Path(__file__).resolve().parents[1] / "checkpoints" / "navigation" / "ours" / "seed_0" / "loco_policy.pt"

pytestmark = pytest.mark.usefixtures("one_torch_thread")


@pytest.fixture(scope="module")
def env() -> NavDrivenLocomotionEnv:
    cfg, _ = get_preset("loco", "nav_driven")
    cfg = replace(cfg, num_envs=8, terrain=TerrainConfig(num_rows=2), fixed_level=0, seed=3)
    return NavDrivenLocomotionEnv(cfg, verbose=False)


@pytest.fixture(scope="module")
def walker() -> torch.jit.ScriptModule:
    return torch.jit.load(str(SHIPPED_LOCO)).eval()


def test_the_learner_sees_locomotion_observations_and_sends_joint_actions(env):
    obs = env.get_observations()
    assert env.num_actions == 12
    assert obs["actor"].shape == obs["critic"].shape == (8, 256)  # legged_gym proprioception + 208-point scan
    assert obs["anchor"].shape == (8, 1)
    assert not torch.equal(obs["actor"], obs["critic"])  # the actor's copy is noisy


def test_the_navigator_commands_once_per_navigation_step_and_the_walker_reaches_targets(env, walker):
    """The shipped walker under the frozen Ours on flat tiles: the command changes only every 5th
    locomotion step, and in 6 s (about a third of an episode) the robots close on their targets."""
    with torch.inference_mode():
        env._reset_envs(torch.arange(env.num_envs))
        env.nav_phase = 0
        start = (env.state.base_pos_w[:, :2] - env.target_pos_w[:, :2]).norm(dim=1)
        obs = env.get_observations()
        changed_at = []
        for step in range(300):
            before = env.command.clone()
            obs, _, dones, _ = env.step(walker(obs["actor"]))
            if not torch.equal(before, env.command):
                changed_at.append(step)
            assert not dones.any(), "no robot should fall or time out on a flat tile within 6 s"
        end = (env.state.base_pos_w[:, :2] - env.target_pos_w[:, :2]).norm(dim=1)
    assert changed_at and all(step % 5 == 0 for step in changed_at)
    assert len(changed_at) > 30  # it keeps steering
    assert float((end < start - 0.5).float().mean()) >= 0.75, (start, end)


def test_the_end_of_a_navigation_episode_is_a_time_out_for_the_learner(env, walker):
    with torch.inference_mode():
        env._reset_envs(torch.arange(env.num_envs))
        env.nav_phase = env.cfg.nav_decimation - 1  # the next locomotion step ends a navigation step
        env.episode_length_buf[:2] = env.goal.episode_steps[:2] - 1
        obs = env.get_observations()
        _, _, dones, extras = env.step(walker(obs["actor"]))
    assert dones[:2].all() and not dones[2:].any()
    assert extras["time_outs"][:2].all() and not extras["time_outs"][2:].any()
    assert "Episode/success" in extras["log"] and "Episode_Reward/track_lin_vel_xy" in extras["log"]
    assert int(env.episode_length_buf[0]) == 0  # reset


def test_a_locomotion_runs_curriculum_is_not_restored_but_its_own_is(env):
    """A fine-tune starts from a ``LocomotionEnv`` checkpoint, whose levels belong to another terrain."""
    fresh = env.curriculum.levels.clone()
    own = env.state_dict()
    own["curriculum"] = {**own["curriculum"], "levels": (fresh + 1).clamp(max=1)}
    foreign = {"curriculum": {**own["curriculum"], "levels": torch.zeros_like(fresh) + 1}}
    env.load_state_dict(foreign)
    assert torch.equal(env.curriculum.levels, fresh)
    env.load_state_dict(own)
    assert torch.equal(env.curriculum.levels, (fresh + 1).clamp(max=1))
    env.load_state_dict({**own, "curriculum": {**own["curriculum"], "levels": fresh}})


def test_a_missing_navigator_checkpoint_is_named(tmp_path):
    cfg, _ = get_preset("loco", "nav_driven")
    missing = tmp_path / "model_1.pt"
    cfg = replace(cfg, num_envs=2, terrain=TerrainConfig(num_rows=2), navigator_checkpoint=str(missing))
    with pytest.raises(FileNotFoundError, match=r"model_1\.pt"):
        NavDrivenLocomotionEnv(cfg, verbose=False)
