"""Recovery-state initialisation: locomotion episodes that start on the rim of an unseen pit."""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from resnav.envs.locomotion import LocomotionEnv
from resnav.envs.mdp import rewards as rew
from resnav.envs.mdp import terminations as term
from resnav.envs.mdp.contacts import BASE_ID
from resnav.envs.mdp.pit_starts import PitEdgeStarts, PitStartCfg
from resnav.rl.presets import get_preset
from resnav.robot import CONTACT_BODIES
from tests.terrain_helpers import small_pit_terrain

LEVEL = 2  # the top row of the small terrain: pits on every pit tile


@pytest.fixture(scope="module")
def env() -> LocomotionEnv:
    cfg, _ = get_preset("loco", "recovery")
    terrain = small_pit_terrain(cfg.terrain)
    cfg = replace(
        cfg,
        num_envs=16,
        terrain=terrain,
        fixed_level=LEVEL,
        pit_starts=PitStartCfg(share=1.0),
        push_velocity=0.0,
        nthread=2,
    )
    return LocomotionEnv(cfg, verbose=False)


def pit_tile(env: LocomotionEnv) -> torch.Tensor:
    types = env.curriculum.types
    return torch.tensor([env.training_terrain.config.column_type(int(t)).startswith("pits") for t in types])


def test_rim_points_lie_on_the_rim_of_their_pit(env):
    starts, cfg = env.pit_starts, env.cfg.pit_starts
    features = env.training_terrain.terrain.features
    rows, cols = np.nonzero(starts.available.numpy())
    assert len(rows) > 0
    for row, col in zip(rows, cols, strict=True):
        for (x, y, _), fid in zip(starts.points[row, col].numpy(), starts.pit_ids[row, col].numpy(), strict=True):
            feature = features[fid - 1]
            assert feature.kind == "pit" and feature.group == row * env.training_terrain.config.num_cols + col
            assert -cfg.inner - 1e-6 <= float(feature.shape.sdf(np.array(x), np.array(y))) <= cfg.outer + 1e-6
    for fid, feature in enumerate(features, start=1):  # only pits are rim-start targets
        assert feature.kind == "pit" or not (starts.pit_ids == fid).any()


def test_rim_start_hides_its_pit_and_drops_a_foot_into_it(env):
    on_pits = pit_tile(env)
    assert env.started_on_rim[on_pits].all() and not env.started_on_rim[~on_pits].any()
    features = env.training_terrain.terrain.features
    pits = [fid for fid, f in enumerate(features, start=1) if f.kind == "pit"]
    for env_id in torch.nonzero(on_pits).flatten():
        x, y = env.spawn_xy[env_id].numpy()
        nearest = min(pits, key=lambda fid: float(features[fid - 1].shape.sdf(np.array(x), np.array(y))))
        assert not env.visibility.visible[env_id, nearest], "the pit the robot starts at must be invisible"
    deepest = torch.zeros(env.num_envs)
    with torch.inference_mode():
        for _ in range(25):  # 0.5 s of standing (zero action: the default pose)
            env.step(torch.zeros(env.num_envs, env.num_actions))
            feet = env.state.foot_pos_w
            ground = env.base_ground(feet[..., :2])  # the ground with pits filled
            deepest = torch.maximum(deepest, (ground - feet[..., 2]).amax(dim=1))
    assert (deepest[on_pits] > 0.1).float().mean() >= 0.5, f"feet did not drop into the pits: {deepest[on_pits]}"
    assert (deepest[~on_pits] < 0.1).all(), f"a foot went below the ground away from pits: {deepest[~on_pits]}"


def test_share_must_be_a_probability(env):
    with pytest.raises(ValueError, match="share"):
        PitEdgeStarts(env.training_terrain, PitStartCfg(share=1.5), seed=0, device=torch.device("cpu"))


def test_rim_starts_end_as_navigation_falls_and_pay_for_base_contact() -> None:
    """In the recovery preset a rim start survives touching the rim but not sinking into the pit."""
    force = torch.zeros(3, len(CONTACT_BODIES), 3)
    force[:, BASE_ID, 2] = 50.0  # every base touches something
    stub = SimpleNamespace(
        state=SimpleNamespace(contact_force_w=force, base_pos_w=torch.tensor([[0, 0, 0.5], [0, 0, 0.2], [0, 0, 0.5]])),
        started_on_rim=torch.tensor([False, True, True]),
        base_ground=lambda xy: torch.zeros(xy.shape[:2]),
    )
    cfg, _ = get_preset("loco", "recovery")
    reasons = {
        k: cfg.terminations[k].func(stub, **cfg.terminations[k].params) for k in ("base_contact", "base_below_ground")
    }
    assert reasons["base_contact"].tolist() == [True, False, False]
    assert reasons["base_below_ground"].tolist() == [False, True, False]
    assert term.base_contact(stub).all(), "without the exemption any base contact ends the episode"
    assert rew.base_contact(stub).tolist() == [1.0, 1.0, 1.0] and cfg.rewards["base_contact"].weight < 0
    assert "base_below_ground" not in get_preset("loco", "rough")[0].terminations  # the shipped preset is unchanged


def test_misstep_preset_ends_episodes_only_on_falls():
    cfg, _ = get_preset("loco", "misstep")
    assert set(cfg.terminations) == {"bad_orientation", "physics_unstable", "out_of_terrain", "base_below_ground"}
    assert cfg.rewards["base_contact"].weight < 0 and 0 < cfg.pit_starts.share < 1
