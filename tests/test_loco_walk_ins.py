"""Walk-in starts: locomotion episodes that start short of an unseen pit and are told to walk into it."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.envs.locomotion import LocomotionEnv
from resnav.envs.managers import RewardManager, RewTerm
from resnav.envs.mdp import pits
from resnav.envs.mdp import rewards as rew
from resnav.envs.mdp import terminations as term
from resnav.envs.mdp.pit_starts import PitWalkInCfg
from resnav.eval.loco_rim_starts import evaluate_walk_ins, walk_in_env_cfg
from resnav.rl.presets import get_preset
from resnav.terrain.config import Ramp
from resnav.utils.rotations import wrap_angle
from tests.terrain_helpers import small_pit_terrain

LEVEL = 2  # the top row of the small terrain: pits on every pit tile
HOLD_S = 0.2


def small_env(share: float = 1.0, curriculum: bool = False, back_out_s: float = 0.0) -> LocomotionEnv:
    cfg, _ = get_preset("loco", "walk_in")
    cfg = replace(
        cfg,
        num_envs=16,
        terrain=small_pit_terrain(cfg.terrain),
        fixed_level=None if curriculum else LEVEL,
        max_init_level=LEVEL,
        pit_starts=replace(cfg.pit_starts, share=0.0),
        pit_walk_ins=replace(cfg.pit_walk_ins, share=share, hold_s=HOLD_S, back_out_s=back_out_s),
        push_velocity=0.0,
        nthread=2,
    )
    return LocomotionEnv(cfg, verbose=False)


@pytest.fixture(scope="module")
def env() -> LocomotionEnv:
    return small_env()


def world_command(env: LocomotionEnv) -> torch.Tensor:
    """[N, 2] planar commands in the world frame."""
    c, s = torch.cos(env.base_yaw), torch.sin(env.base_yaw)
    vx, vy = env.command.value[:, 0], env.command.value[:, 1]
    return torch.stack([c * vx - s * vy, s * vx + c * vy], dim=1)


def test_walk_ins_start_short_of_an_unseen_pit_facing_it_and_commanded_into_it(env):
    walk, cfg = env.started_walk_in, env.cfg.pit_walk_ins
    types = env.curriculum.types
    on_pits = torch.tensor([env.training_terrain.config.column_type(int(t)).startswith("pits") for t in types])
    assert torch.equal(walk, on_pits), "every reset on a pit tile walks in at share 1, none elsewhere"
    terrain = env.training_terrain.terrain
    for i in torch.nonzero(walk).flatten().tolist():
        fid = int(env.rim_pit[i])
        shape = terrain.features[fid - 1].shape
        x, y = env.spawn_xy[i].numpy()
        assert cfg.distance[0] - 1e-4 <= float(shape.sdf(np.array(x), np.array(y))) <= cfg.distance[1] + 1e-4
        assert terrain.feature_ids[terrain.base.nearest_cell(np.array([x]), np.array([y]))][0] == 0
        assert not env.visibility.visible[i, fid], "the pit it walks to is unseen"
        to_pit = math.atan2(shape.cy - y, shape.cx - x)
        assert abs(float(wrap_angle(torch.tensor(to_pit) - env.base_yaw[i]))) <= cfg.yaw_noise + 0.05
        command = world_command(env)[i]
        direction = torch.tensor([shape.cx - x, shape.cy - y]) / math.hypot(shape.cx - x, shape.cy - y)
        speed = float(command.norm())
        assert cfg.speed[0] - 1e-5 <= speed <= cfg.speed[1] + 1e-5
        assert torch.allclose(command / speed, direction, atol=1e-4) and env.command.value[i, 2] == 0


def test_the_walk_in_command_holds_its_world_direction_then_regular_commands_resume():
    env = small_env()
    walk = env.started_walk_in
    first = world_command(env)[walk].clone()
    hold = round(HOLD_S / env.step_dt)
    with torch.inference_mode():
        for _ in range(hold - 1):
            env.step(torch.zeros(env.num_envs, env.num_actions))
        ongoing = walk & (env.episode_length_buf == hold - 1)  # no reset in between
        assert ongoing.any()
        assert torch.allclose(world_command(env)[ongoing], first[ongoing[walk]], atol=1e-4)
        assert (env.walk_in_steps_left[ongoing] == 1).all()
        env.step(torch.zeros(env.num_envs, env.num_actions))
    assert (env.walk_in_steps_left == 0).all()
    assert not torch.allclose(world_command(env)[ongoing], first[ongoing[walk]], atol=1e-3), "a fresh command"


def test_a_back_out_phase_then_commands_the_opposite_direction_before_regular_commands_resume():
    back_out_s = 0.1
    env = small_env(back_out_s=back_out_s)
    walk = env.started_walk_in
    toward = world_command(env)[walk].clone()
    toward /= toward.norm(dim=1, keepdim=True)
    hold, back = round(HOLD_S / env.step_dt), round(back_out_s / env.step_dt)
    zeros = torch.zeros(env.num_envs, env.num_actions)
    with torch.inference_mode():
        for _ in range(hold):
            env.step(zeros)
        ongoing = walk & (env.episode_length_buf == hold)
        assert ongoing.any() and (env.back_out_steps_left[ongoing] == back).all()
        for _ in range(back - 1):
            env.step(zeros)
            away = world_command(env)[ongoing]
            speed = away.norm(dim=1)
            low, high = env.cfg.pit_walk_ins.back_out_speed
            assert ((speed >= low - 1e-5) & (speed <= high + 1e-5)).all()
            assert torch.allclose(away / speed[:, None], -toward[ongoing[walk]], atol=1e-4), "away from the pit"
        env.step(zeros)
    assert (env.back_out_steps_left == 0).all() and (env.walk_in_steps_left == 0).all()
    fresh = world_command(env)[ongoing]
    assert not torch.allclose(fresh, away, atol=1e-3), "a regular command after the back-out"


def test_walk_in_episodes_leave_the_curriculum_alone():
    env = small_env(curriculum=True)
    before = env.curriculum.levels.clone()
    walk = env.started_walk_in.clone()
    assert walk.any() and (~walk).any()
    env.commanded_distance[:] = 5.0  # every robot was told to walk 5 m and is still at its spawn: a failure
    with torch.inference_mode():
        env._episode_log(torch.arange(env.num_envs))
    assert torch.equal(env.curriculum.levels[walk], before[walk])
    assert (env.curriculum.levels[~walk] == (before[~walk] - 1).clamp(min=0)).all(), "the others are demoted"


class Statue(torch.nn.Module):
    """Holds the default joint pose: zero actions."""

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.zeros(obs.shape[0], 12)


def small_eval_cfg(pits: Ramp | None = None, duration_s: float = 4.0, back_out_s: float = 0.0):
    cfg = walk_in_env_cfg(num_envs=16, seed=3, level=LEVEL, duration_s=duration_s, back_out_s=back_out_s)
    return replace(cfg, terrain=small_pit_terrain(cfg.terrain, pits), nthread=2)


def test_the_walking_policy_steps_into_the_pits_and_a_statue_does_not(tmp_path: Path):
    walker = evaluate_walk_ins(SHIPPED_POLICY_DIR / "policy.pt", small_eval_cfg(), duration_s=2.5, progress=False)
    assert walker["walk_ins"] == 8  # the two pit columns of four
    # at least half step in (6 of 8 before the pit walls, whose tops hold a foot within 4 cm of the rim)
    assert walker["misstep_rate"] >= 0.5, walker
    assert walker["fall_rate"] <= walker["misstep_rate"]
    path = tmp_path / "statue.pt"
    torch.jit.script(Statue()).save(str(path))
    statue = evaluate_walk_ins(path, small_eval_cfg(), duration_s=2.5, progress=False)
    assert statue["misstep_rate"] == 0.0 and statue["fall_rate"] == 0.0 and statue["stuck_rate"] == 0.0, statue


def test_the_back_out_eval_counts_the_robots_left_in_a_pit():
    cfg = small_eval_cfg(duration_s=3.0, back_out_s=1.5)
    assert cfg.pit_walk_ins.hold_s == 1.5 and cfg.pit_walk_ins.back_out_speed == (0.5, 0.5)
    assert small_eval_cfg().pit_walk_ins.back_out_s == 0.0, "no back-out phase unless asked for"
    walker = evaluate_walk_ins(SHIPPED_POLICY_DIR / "policy.pt", cfg, duration_s=3.0, progress=False)
    assert walker["misstep_rate"] >= 0.5, walker
    stepped = walker["misstep_rate"]
    out_of_pit = walker["out_of_pit_after_misstep_rate"] * stepped
    # every robot that stepped in ends fallen, off the terrain, stuck or out of the pit, and only one of them
    accounted = walker["fall_rate"] + walker["stuck_rate"] + out_of_pit
    assert stepped - walker["left_terrain_rate"] - 1e-6 <= accounted <= stepped + 1e-6, walker
    with pytest.raises(ValueError, match=r"back_out_s must be in \[0, duration_s = 3.0\), got 3.0"):
        walk_in_env_cfg(duration_s=3.0, back_out_s=3.0)


def test_walk_ins_need_pits_and_a_valid_share():
    with pytest.raises(ValueError, match="no env walks into a pit"):
        evaluate_walk_ins(SHIPPED_POLICY_DIR / "policy.pt", small_eval_cfg(Ramp(0, 0)), duration_s=0.1, progress=False)
    with pytest.raises(ValueError, match=r"PitWalkInCfg.share must be in \[0, 1\], got 1.5"):
        PitWalkInCfg(share=1.5)
    with pytest.raises(ValueError, match=r"PitWalkInCfg\.distance"):
        PitWalkInCfg(distance=(1.0, 0.3))
    with pytest.raises(ValueError, match=r"PitWalkInCfg\.back_out_s must be >= 0, got -1"):
        PitWalkInCfg(back_out_s=-1.0)
    with pytest.raises(ValueError, match=r"PitWalkInCfg\.back_out_speed"):
        PitWalkInCfg(back_out_speed=(0.0, 0.5))


def test_the_fall_penalty_survives_the_clipping_of_negative_totals():
    terminated = torch.tensor([True, True, False])
    env = SimpleNamespace(
        num_envs=3,
        device=torch.device("cpu"),
        step_dt=0.02,
        terminated=terminated,
        termination_reasons={
            "bad_orientation": torch.tensor([True, False, False]),
            "out_of_terrain": torch.tensor([False, True, False]),
        },
    )
    terms = {
        "bonus": RewTerm(lambda e: torch.full((3,), 10.0), 1.0),
        "cost": RewTerm(lambda e: torch.full((3,), 30.0), -1.0),
        "fall": RewTerm(rew.fall, -5.0, after_clip=True),
    }
    total = RewardManager(terms, env, env.step_dt, clip_negative_total=True).compute(env)
    # 0.2 - 0.6 clips to 0; the fall adds -5 to the robot that fell, not to the one that left the terrain
    assert torch.allclose(total, torch.tensor([-5.0, 0.0, 0.0]))
    unclipped = RewardManager({**terms, "fall": RewTerm(rew.fall, -5.0)}, env, env.step_dt, True).compute(env)
    assert torch.allclose(unclipped, torch.zeros(3)), "clipped with the rest, the penalty would vanish"


def test_walk_in_eval_episodes_end_as_navigation_episodes():
    terms = small_eval_cfg().terminations
    assert "base_contact" not in terms, "a belly on the rim is no fall in the navigation env either"
    assert {"base_below_ground", "bad_orientation"} <= set(terms)


def test_the_back_out_preset_backs_walk_ins_out_and_charges_a_hanging_foot_after_the_clipping():
    cfg, _ = get_preset("loco", "back_out")
    assert cfg.pit_walk_ins.back_out_s > 0 and cfg.pit_walk_ins.share > 0
    foot = cfg.rewards["foot_in_pit"]
    assert foot.weight < 0 and foot.after_clip, "clipped with the rest, a stuck robot would not feel it"
    assert "foot_in_pit" not in get_preset("loco", "walk_in_shallow")[0].rewards


def pit_tile_env(preset: str, **walk_in_overrides) -> LocomotionEnv:
    """A walk-in preset's env on the small pit terrain at its top row, every pit-tile reset a walk-in."""
    cfg, _ = get_preset("loco", preset)
    cfg = replace(
        cfg,
        num_envs=16,
        terrain=small_pit_terrain(cfg.terrain),
        fixed_level=LEVEL,
        max_init_level=LEVEL,
        pit_starts=replace(cfg.pit_starts, share=0.0),
        pit_walk_ins=replace(cfg.pit_walk_ins, share=1.0, **walk_in_overrides),
        push_velocity=0.0,
        nthread=2,
    )
    return LocomotionEnv(cfg, verbose=False)


def climb_out_env() -> LocomotionEnv:
    """The ``climb_out`` preset's starts on the small pit terrain, every pit-tile reset a climb-out."""
    return pit_tile_env("climb_out")


def test_climb_out_starts_drop_the_front_feet_into_the_pit_and_then_back_away():
    env = climb_out_env()
    walk = env.started_walk_in.clone()
    toward = world_command(env)[walk].clone()
    toward /= toward.norm(dim=1, keepdim=True)
    hold = round(env.cfg.pit_walk_ins.hold_s / env.step_dt)
    deepest = torch.zeros(env.num_envs)
    with torch.inference_mode():
        for _ in range(hold):  # the statue lands where it was dropped
            env.step(torch.zeros(env.num_envs, env.num_actions))
            deepest = torch.maximum(deepest, pits.deepest_foot(env))
    ongoing = walk & (env.episode_length_buf == hold)
    assert ongoing.sum() >= 6
    assert (deepest[ongoing] > 0.1).float().mean() >= 0.75, f"a foot drops into the hole on landing: {deepest}"
    assert (deepest[~walk] < 0.05).all(), "robots on obstacle tiles start on flat ground"
    away = world_command(env)[ongoing]
    assert torch.allclose(away / away.norm(dim=1, keepdim=True), -toward[ongoing[walk]], atol=1e-4)
    cfg = env.cfg
    assert cfg.rewards["foot_in_pit"].weight < 0 and cfg.rewards["foot_in_pit"].after_clip
    assert cfg.rewards["foot_lift"].weight > 0 and cfg.rewards["foot_lift"].after_clip


def test_the_foot_lift_pays_for_the_rise_out_of_the_pit_and_sums_to_the_depth_change():
    depths = [0.4, 0.4, 0.25, 0.05, 0.3, 0.0]  # lowest foot below the filled ground, step by step
    feet = torch.zeros(1, 4, 3)
    fake = SimpleNamespace(
        num_envs=1,
        device=torch.device("cpu"),
        step_dt=0.02,
        state=SimpleNamespace(foot_pos_w=feet),
        base_ground=lambda xy: torch.zeros(xy.shape[:-1]),
    )
    lift = pits.FootLiftProgress(fake)
    paid = []
    for depth in depths:
        feet[0, 3, 2] = -depth
        paid.append(float(lift(fake)) * fake.step_dt)
    # beyond the 0.1 m tolerance: 0.3, 0.3, 0.15, 0, 0.2, 0
    assert paid == pytest.approx([0.0, 0.0, 0.15, 0.15, -0.2, 0.2])
    assert sum(paid) == pytest.approx(0.3), "the depth it started at minus the depth it ends at"
    lift.reset(torch.tensor([0]))
    feet[0, 3, 2] = -0.5
    assert float(lift(fake)) == 0.0, "the first step after a reset pays nothing"


def test_the_climb_out_eval_starts_over_the_hole_and_counts_a_statue_as_stuck(tmp_path: Path):
    from resnav.eval.loco_rim_starts import climb_out_env_cfg

    cfg = climb_out_env_cfg(num_envs=16, seed=3, level=LEVEL, duration_s=1.0)
    walk = cfg.pit_walk_ins
    assert walk.distance == (0.0, 0.25) and walk.hold_s == pytest.approx(0.4) and walk.back_out_s > 0.6
    cfg = replace(cfg, terrain=small_pit_terrain(cfg.terrain), nthread=2)
    path = tmp_path / "statue.pt"
    torch.jit.script(Statue()).save(str(path))
    statue = evaluate_walk_ins(path, cfg, duration_s=1.0, progress=False)
    assert statue["misstep_rate"] >= 0.5, statue  # the front feet of most drop in (not those on a pit wall's top)
    assert statue["out_of_pit_after_misstep_rate"] <= 0.25, statue
    assert statue["stuck_rate"] >= 0.4, statue  # upright, a foot still in the hole, at the end


def test_eval_loco_takes_one_pit_scenario_at_a_time():
    from resnav.eval.loco import main

    with pytest.raises(SystemExit, match="--rim-starts, --walk-ins, --climb-outs and --creep: choose one"):
        main(walk_ins=True, climb_outs=True)
    with pytest.raises(SystemExit, match="choose one"):
        main(creep=True, rim_starts=True)
    with pytest.raises(SystemExit, match="--back-out: only with --walk-ins"):
        main(climb_outs=True, back_out=True)


def test_a_fall_that_also_leaves_the_terrain_is_a_fall():
    reasons = {
        "bad_orientation": torch.tensor([True, True, False, False]),
        "out_of_terrain": torch.tensor([False, True, True, False]),
    }
    env = SimpleNamespace(num_envs=4, device=torch.device("cpu"), step_dt=0.02, termination_reasons=reasons)
    assert term.fell(env).tolist() == [True, True, False, False]
    assert (rew.fall(env) * env.step_dt).tolist() == [1.0, 1.0, 0.0, 0.0]
    env.termination_reasons = {}
    assert not term.fell(env).any(), "no termination terms: nobody fell"


def anchored_env(episode_s: float) -> LocomotionEnv:
    """The ``anchored_back_out`` preset's env on the small pit terrain, every pit-tile reset a walk-in."""
    return pit_tile_env("anchored_back_out", hold_s=HOLD_S, back_out_s=HOLD_S, episode_s=episode_s)


def test_the_anchor_group_frees_walk_ins_and_feet_in_pits_and_walk_in_episodes_time_out():
    episode_s = 0.2
    env = anchored_env(episode_s)
    walk = env.started_walk_in.clone()
    assert walk.any() and (~walk).any()
    obs = env.get_observations()
    assert set(obs.keys()) == {"actor", "critic", "anchor"} and obs["actor"].shape[1] == 256, "the actor sees no more"
    assert torch.equal(obs["anchor"][:, 0], (~walk).float()), "walk-ins are left free, plain walking is anchored"
    with torch.inference_mode():
        env.state.foot_pos_w[0, 2, 2] -= 0.5  # sink one foot of a plain walker half a metre below its ground
        env.started_walk_in[0] = False
        assert float(env.get_observations()["anchor"][0, 0]) == 0.0, "a foot hanging in a pit is left free"
    env = anchored_env(episode_s)
    walk = env.started_walk_in.clone()
    steps = round(episode_s / env.step_dt)
    zeros = torch.zeros(env.num_envs, env.num_actions)
    with torch.inference_mode():
        for _ in range(steps - 1):
            _, _, dones, extras = env.step(zeros)
            assert not (dones & walk & extras["time_outs"]).any()
        _, _, dones, extras = env.step(zeros)
    ended = walk & (env.episode_length_buf == 0)
    assert ended.any() and extras["time_outs"][ended].all(), "walk-ins time out after episode_s"
    assert not extras["time_outs"][~walk].any(), "plain episodes keep their 20 s"
    with pytest.raises(ValueError, match=r"PitWalkInCfg\.episode_s must be > 0 or None, got 0"):
        PitWalkInCfg(episode_s=0.0)


def test_the_held_creep_anchor_weighs_slow_commands_three_times_and_still_frees_walk_ins():
    env = pit_tile_env("anchored_back_out_held_creep", hold_s=HOLD_S, back_out_s=HOLD_S)
    walk = env.started_walk_in.clone()
    assert walk.any() and (~walk).any()
    speeds = torch.tensor([0.0, 0.3, 0.44, 0.8]).repeat(env.num_envs // 4)
    with torch.inference_mode():
        env.command.value[:, 0] = speeds * 0.6
        env.command.value[:, 1] = speeds * 0.8
        weight = env.get_observations()["anchor"][:, 0]
    expected = torch.where((speeds > 0) & (speeds < 0.45), 3.0, 1.0) * (~walk).float()
    assert torch.allclose(weight, expected), f"speeds {speeds.tolist()}: weights {weight.tolist()}"


def walk_in_pit_depths(env: LocomotionEnv) -> torch.Tensor:
    """Depth below the start's ground of the pit each walk-in robot faces [m]."""
    walk = torch.nonzero(env.started_walk_in).flatten()
    ground = env.base_ground(env.spawn_xy[:, None])[:, 0]
    features = env.training_terrain.terrain.features
    return torch.tensor([float(ground[i]) - features[int(env.rim_pit[i]) - 1].level for i in walk.tolist()])


def test_the_deep_preset_walks_into_pits_as_deep_as_the_test_courses():
    shallow = walk_in_pit_depths(pit_tile_env("anchored_back_out"))
    deep = walk_in_pit_depths(pit_tile_env("anchored_back_out_deep"))
    assert len(shallow) and len(deep)
    # Depths are drawn below the lowest ground around a pit; a start on rough ground sits up to ~0.1 m off it.
    assert float(shallow.max()) < 0.7, f"anchored_back_out draws 0.1-0.6 m: {shallow.tolist()}"
    assert float(deep.min()) > 0.25 and float(deep.max()) < 1.1, f"the deep preset draws 0.4-1.0 m: {deep.tolist()}"
    assert float(deep.median()) > float(shallow.median()) + 0.2, f"{deep.tolist()} against {shallow.tolist()}"
