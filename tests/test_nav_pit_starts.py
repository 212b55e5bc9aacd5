"""Recovery practice in the navigation env: rim starts on unseen pits and the foot-in-pit penalty."""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from resnav.envs.mdp import pits as r
from resnav.envs.mdp.pit_starts import PitStartCfg
from resnav.envs.navigation import NavigationEnv
from resnav.rl.presets import get_preset, nav_recovery_practice
from tests.terrain_helpers import small_pit_terrain
from tests.test_nav_env import loco_policy

TOP_LEVEL = 2  # the top row of the small terrain: pits on every pit tile


@pytest.fixture(scope="module")
def env() -> NavigationEnv:
    cfg, train = get_preset("nav", "ours_recovery")
    assert cfg == nav_recovery_practice(get_preset("nav", "ours")[0]) and train["save_interval"] == 5
    assert cfg.pit_starts.share > 0 and cfg.rewards["foot_in_pit"].weight < 0
    terrain = small_pit_terrain(cfg.terrain)
    cfg = replace(
        cfg,
        num_envs=16,
        terrain=terrain,
        max_init_level=TOP_LEVEL,
        pit_starts=PitStartCfg(share=1.0),
        loco_policy=loco_policy(),
        nthread=2,
    )
    env = NavigationEnv(cfg, verbose=False)
    env.curriculum.levels[:] = TOP_LEVEL
    env._reset_envs(torch.arange(env.num_envs))
    return env


def on_pit_tile(env: NavigationEnv) -> torch.Tensor:
    config = env.training_terrain.config
    return torch.tensor([config.column_type(int(t)).startswith("pits") for t in env.curriculum.types])


def test_rim_starts_only_on_pit_tiles_and_their_pit_is_unseen(env):
    pits = on_pit_tile(env)
    assert pits.any() and (~pits).any(), "the fixture should hold both pit and other tiles"
    assert env.started_on_rim[pits].all() and not env.started_on_rim[~pits].any()
    rim = torch.nonzero(env.started_on_rim).flatten()
    assert not env.visibility.visible[rim, env.rim_pit[rim]].any(), "the pit a robot starts at must be invisible"
    features, inner, outer = env.training_terrain.terrain.features, env.cfg.pit_starts.inner, env.cfg.pit_starts.outer
    for env_id in rim:
        x, y = env.state.base_pos_w[env_id, :2].numpy()
        gap = float(features[int(env.rim_pit[env_id]) - 1].shape.sdf(np.array(x), np.array(y)))
        assert -inner - 0.05 <= gap <= outer + 0.05, f"env {int(env_id)} starts {gap:.2f} m from its pit's rim"


def test_foot_in_pit_penalty_fires_at_rim_starts_only(env):
    worst = torch.zeros(env.num_envs)
    for _ in range(5):  # 0.5 s of zero command: rim-start robots settle with a leg in the hole
        env.step(torch.zeros(env.num_envs, 3))
        worst = torch.maximum(worst, r.foot_in_pit(env))
    rim = env.started_on_rim
    assert (worst[rim] > 0.05).float().mean() >= 0.5, f"no foot hung in a pit: {worst[rim]}"
    assert (worst[~on_pit_tile(env)] == 0).all(), f"a foot counted as in a pit on a tile without pits: {worst}"


def test_rim_starts_neither_promote_nor_demote_the_curriculum(env):
    env.curriculum.levels[:] = 1
    with torch.inference_mode():  # the env's buffers are inference tensors (it steps in inference mode)
        env.terminated[:] = True  # every episode failed
        log = env._end_episodes(torch.arange(env.num_envs))
        env.terminated[:] = False
    rim = env.started_on_rim
    assert (env.curriculum.levels[rim] == 1).all() and (env.curriculum.levels[~rim] == 0).all()
    assert log["Episode_Termination/fall_after_rim_start"] == 1.0 and log["Episode/success_after_rim_start"] == 0.0


def test_ours_trains_without_recovery_practice():
    """The shipped recipe: no rim starts and no foot-in-pit term (the fine-tune with them was not shipped)."""
    cfg, _ = get_preset("nav", "ours")
    assert cfg.pit_starts.share == 0 and "foot_in_pit" not in cfg.rewards


def test_foot_in_pit_reads_the_lowest_foot_below_the_filled_ground():
    feet = torch.tensor(
        [[[0.0, 0, 0.0], [0, 0, 0.0], [0, 0, 0.0], [0, 0, 0.0]], [[0.0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, -0.3]]]
    )
    feet[:, :, 2] += torch.tensor([[0.02], [0.0]])  # robot 0: every foot 2 cm above the ground
    fake = SimpleNamespace(state=SimpleNamespace(foot_pos_w=feet), base_ground=lambda xy: torch.zeros(xy.shape[:-1]))
    assert torch.allclose(r.deepest_foot(fake), torch.tensor([-0.02, 0.3]))
    assert torch.allclose(r.foot_in_pit(fake, tolerance=0.05), torch.tensor([0.0, 0.25]))
    assert torch.allclose(r.foot_in_pit(fake, tolerance=0.05, max_depth=0.2), torch.tensor([0.0, 0.15]))
