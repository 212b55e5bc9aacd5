"""Evaluation end to end on a few robots and short episodes: the course env, determinism, every
output file of ``resnav eval`` and ``resnav demo``, and the refusals (missing checkpoints, old results)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from resnav.cli import build_parser, main
from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.eval.course_env import CourseEnv, EvalConfig, course_env_cfg, eval_course, load_course, parse_test_envs
from resnav.eval.nav import parse_seeds
from resnav.eval.runner import RunKey, run_one
from resnav.eval.settings import env_config, parse_settings

ENVS = "Obstacles-50,Pits-0"


@pytest.fixture(scope="module")
def loco_policy() -> str:
    """The shipped locomotion policy (the nav stack drives it)."""
    for path in (SHIPPED_POLICY_DIR / "policy.pt",):
        if path.exists():
            return str(path)
    pytest.fail("no shipped locomotion policy at checkpoints/locomotion/policy.pt")


def small_cfg(policy: str, robots: int = 4, seconds: float = 2.0) -> EvalConfig:
    return EvalConfig(num_robots=robots, episode_s=seconds, loco_policy=policy, nthread=2)


def test_course_env_starts_targets_and_exact_lane_visibility(loco_policy: str) -> None:
    cfg = small_cfg(loco_policy)
    course = load_course("obstacles", cfg.lanes)
    for spec in parse_test_envs("Obstacles-100,Obstacles-50,Obstacles-0"):
        env = CourseEnv(course, course_env_cfg(env_config("ours"), spec, seed=3, cfg=cfg))
        assert env.episode_steps == 20 and env.time_left[0] == pytest.approx(2.0)
        np.testing.assert_allclose(env.target_pos_w.numpy(), course.targets[: cfg.lanes])
        np.testing.assert_allclose(env.state.base_pos_w[:, :2].numpy(), course.starts[: cfg.lanes, :2], atol=1e-3)
        seen = [int(env.visibility.visible[robot, course.lane_feature_ids(robot)].sum()) for robot in range(cfg.lanes)]
        # 3 features a lane: all, none, or at 50 % 2, 1, 2, 1 (half the robots each)
        assert seen == {100: [3, 3, 3, 3], 50: [2, 1, 2, 1], 0: [0, 0, 0, 0]}[round(100 * spec.visibility)]
    # one episode per robot: no reset after the start, even at the end of the episode
    for _ in range(env.episode_steps):
        env.step(torch.zeros(env.num_envs, 3))
    assert (env.episode_length_buf == env.episode_steps).all()


def test_blind_robots_walking_into_the_first_obstacle_pay_the_base_collision_penalty(loco_policy: str) -> None:
    """On Obstacles-0 the first obstacle stands across the straight line: driven straight at it, the
    base touches it and ``base_collision`` fires. Counting every physics step finds at least the
    collisions that the 20 ms samples of training find (the same rollout: contacts do not act back)."""
    cfg = small_cfg(loco_policy, seconds=4.0)
    course = load_course("obstacles", cfg.lanes)
    spec = parse_test_envs("Obstacles-0")[0]
    counts = {}
    for every_substep in (False, True):
        env_cfg = replace(
            course_env_cfg(env_config("ours"), spec, seed=0, cfg=cfg), contact_every_substep=every_substep
        )
        env = CourseEnv(course, env_cfg)
        term = env.cfg.rewards["base_collision"]
        paid = []
        for _ in range(env.episode_steps):
            env.step(torch.tensor([[0.8, 0.0, 0.0]]).expand(env.num_envs, 3))
            paid.append(term.func(env, **term.params) * env.step_dt)
        counts[every_substep] = torch.stack(paid)
    sampled, every = counts[False], counts[True]
    assert (sampled[:5] == 0).all(), "a collision before reaching the obstacle"
    assert (every.sum(dim=0) > 0).sum() >= 3, f"base collisions per robot: {every.sum(dim=0).tolist()}"
    assert (every >= sampled).all()


def test_same_seed_same_numbers(loco_policy: str) -> None:
    cfg = small_cfg(loco_policy, robots=2)
    env = parse_test_envs("Obstacles-50")[0]
    for setting in ("planner", "tiny"):
        a, b = (run_one(RunKey(setting, 1, env), cfg, allow_untrained=True) for _ in range(2))
        np.testing.assert_array_equal(a.traj.pos, b.traj.pos)
        np.testing.assert_array_equal(a.visible, b.visible)
        assert a.summary == b.summary


def cli(args: list[str], capsys: pytest.CaptureFixture) -> str:
    assert main(args) == 0
    return capsys.readouterr().out


def test_eval_writes_every_file_and_refuses_old_results(
    loco_policy: str, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    out = tmp_path / "results"
    args = ["eval", "--settings", "planner,tiny", "--seeds", "0", "--robots", "3", "--episode-s", "2"]
    args += ["--envs", ENVS, "--allow-untrained", "--loco-policy", loco_policy]
    printed = json.loads(cli([*args, "--json", "--out", str(out)], capsys))
    assert set(printed["envs"]) == {"Obstacles-50", "Pits-0"}
    row = printed["envs"]["Obstacles-50"]["tiny"]
    assert set(row) == {"success", "collisions", "time"} and len(row["success"]) == 1
    expected = ["results.json", "runs.csv", "robots.csv", "table1.md", "ablation.png", "trajectories.npz"]
    expected += [f"trajectories_{e}.png" for e in ENVS.split(",")]
    for name in expected:
        assert (out / name).stat().st_size > 0, name
    saved = json.loads((out / "results.json").read_text())
    assert saved["envs"] == printed["envs"] and len(saved["runs"]) == 4
    for run in saved["runs"]:  # each robot's own lane: 1 or 2 of 3 features seen at 50 %, none at 0 %
        seen = sorted(sum(lane) for lane in run["robots"]["lane_features_visible"])
        assert seen == ([1, 2, 2] if run["env"] == "Obstacles-50" else [0, 0, 0]), run["env"]
        assert run["loco_policy"] == loco_policy
    assert len((out / "robots.csv").read_text().splitlines()) == 1 + 4 * 3
    table1 = (out / "table1.md").read_text()
    assert "Table I" in table1
    outcome_rows = [
        line for line in table1.splitlines() if line.startswith(("| Obstacles-50 | tiny |", "| Pits-0 | tiny |"))
    ]
    assert len(outcome_rows) == 4, "expected the tiny rows of 'All settings' and of the outcomes table"
    for row in outcome_rows[-2:]:  # the outcomes table comes last; its six shares cover every robot
        robots, reached, *cells = [c.strip() for c in row.strip("|").split("|")[2:]]
        assert robots == "3", row
        share, low, high = (float(x) for x in re.fullmatch(r"(\d+) \[(\d+), (\d+)\]", reached).groups())
        assert low <= share <= high and high > low, row  # the Wilson interval of 3 robots is wide
        *shares, unseen, misstep = (float(c) for c in [share, *cells[:-1]])
        assert len(shares) == 6 and sum(shares) == pytest.approx(100.0, abs=1.5), row
        assert unseen <= shares[1] + shares[2] + 0.5, row  # a part of the falls and pit stalls
        # recovered after a misstep: a share of the misstepped robots, none of whom reached without one
        assert (cells[-1] == "–") == (misstep == 0) and (cells[-1] == "–" or 0 <= float(cells[-1]) <= 100), row
    with pytest.raises(SystemExit, match="not empty"):
        main([*args, "--out", str(out)])


def test_seeds_for_runs_one_setting_on_its_own_seeds(loco_policy: str, tmp_path: Path, capsys) -> None:
    args = ["eval", "--settings", "planner,tiny", "--seeds", "0,1", "--seeds-for", "tiny=1", "--robots", "2"]
    args += ["--episode-s", "1", "--envs", "Pits-0", "--allow-untrained", "--loco-policy", loco_policy]
    printed = json.loads(cli([*args, "--json", "--out", str(tmp_path / "r")], capsys))
    row = printed["envs"]["Pits-0"]
    assert len(row["planner"]["success"]) == 2 and len(row["tiny"]["success"]) == 1
    saved = json.loads((tmp_path / "r" / "results.json").read_text())
    assert sorted((r["setting"], r["seed"]) for r in saved["runs"]) == [("planner", 0), ("planner", 1), ("tiny", 1)]
    for bad, message in (("nope=1", "SETTING=SEEDS"), ("tiny", "SETTING=SEEDS"), ("tiny=x", "comma-separated")):
        with pytest.raises(SystemExit, match=message):
            main([*args, "--seeds-for", bad])
    with pytest.raises(SystemExit, match="twice"):
        main([*args, "--seeds-for", "tiny=0"])


def test_missing_checkpoint_names_the_setting_and_path(tmp_path: Path) -> None:
    with pytest.raises(SystemExit, match=r"setting 'oracle', training seed 2: expected .*oracle/seed_2/model_"):
        main(["eval", "--settings", "oracle,planner", "--seeds", "2", "--checkpoints", str(tmp_path)])
    with pytest.raises(SystemExit, match=r"setting 'oracle', training seed 3: expected .*oracle/seed_3/model_"):
        main(
            [
                "eval",
                "--settings",
                "oracle,planner",
                "--seeds",
                "0",
                "--seeds-for",
                "oracle=3",
                "--checkpoints",
                str(tmp_path),
            ]
        )
    with pytest.raises(SystemExit, match="--allow-untrained"):
        main(["demo", "--checkpoints", str(tmp_path), "--out", str(tmp_path / "demo")])
    assert not (tmp_path / "demo").exists()


def test_demo_untrained_writes_table_png_and_video(loco_policy: str, tmp_path: Path) -> None:
    """In a fresh process: MuJoCo picks its GL backend (MUJOCO_GL=egl) when first imported."""
    out = tmp_path / "demo"
    args = ["demo", "--allow-untrained", "--robots", "2", "--episode-s", "1", "--loco-policy", loco_policy]
    args += ["--checkpoints", str(tmp_path / "none"), "--out", str(out)]
    env = {**os.environ, "MUJOCO_GL": "egl"}
    done = subprocess.run(
        [sys.executable, "-m", "resnav.cli", *args], env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert "Obstacles-0" in done.stdout and "Pits-0" in done.stdout and "untrained" in done.stdout
    for name in ("demo.mp4", "trajectories_Obstacles-0.png", "trajectories_Pits-0.png", "table1.md"):
        assert (out / name).stat().st_size > 0, name


def test_parsers_name_what_is_wrong() -> None:
    assert [e.name for e in parse_test_envs("obstacles-100, Pits-50")] == ["Obstacles-100", "Pits-50"]
    assert len(parse_test_envs(None)) == 6
    with pytest.raises(ValueError, match="Pits-25"):
        parse_test_envs("Pits-25")
    assert parse_settings("Ours,planner,ours") == ("ours", "planner")
    with pytest.raises(ValueError, match="'nope'"):
        parse_settings("ours,nope")
    assert parse_seeds("0,1,2") == (0, 1, 2)
    with pytest.raises(ValueError, match="comma-separated"):
        parse_seeds("0;1")


def test_velocity_limit_reaches_every_robot_and_a_bad_one_is_refused(loco_policy: str) -> None:
    cfg = replace(small_cfg(loco_policy, robots=3), velocity_limit=0.6)
    spec = parse_test_envs("Pits-50")[0]
    env = CourseEnv(load_course("pits", cfg.lanes), course_env_cfg(env_config("ours"), spec, seed=0, cfg=cfg))
    assert env.velocity_limit.tolist() == pytest.approx([0.6] * 3)
    command = env.locomotion_command(torch.tensor([[2.0, 1.0, 0.0]] * 3))  # clipped to the limit for locomotion
    assert command[:, :2].norm(dim=1).tolist() == pytest.approx([0.6] * 3, abs=1e-5)
    with pytest.raises(SystemExit, match="--velocity-limit must be > 0"):
        main(["eval", "--settings", "planner", "--seeds", "0", "--velocity-limit", "0"])


def test_lane_walls_stop_a_robot_walking_off_its_lane_and_a_bad_height_is_refused(loco_policy: str) -> None:
    """Lane 0 runs along y in [0, 3] m; commanded to -y, its robot walks off the lane onto the flat
    border without walls, and stays on the lane with them."""
    spec = parse_test_envs("Obstacles-100")[0]
    lowest_y = {}
    for walls in (0.0, 0.8):
        cfg = replace(small_cfg(loco_policy, robots=1, seconds=4.0), lane_walls=walls)
        course = load_course("obstacles", cfg.lanes, cfg.course_seed, cfg.lane_walls)
        env = CourseEnv(course, course_env_cfg(env_config("ours"), spec, seed=0, cfg=cfg))
        y = []
        for _ in range(env.episode_steps):
            env.step(torch.tensor([[0.0, -0.6, 0.0]]))
            y.append(float(env.state.base_pos_w[0, 1]))
        lowest_y[walls] = min(y)
    assert lowest_y[0.0] < -0.2, lowest_y  # off the lane, past where the wall would be
    assert lowest_y[0.8] > 0.15, lowest_y  # held by the wall at y = 0 (base half width about 0.27 m)
    with pytest.raises(SystemExit, match="--lane-walls must be >= 0"):
        main(["eval", "--settings", "planner", "--seeds", "0", "--lane-walls", "-1"])


def test_mirror_courses_flag_reaches_the_course() -> None:
    """``--mirror-courses`` sets ``EvalConfig.mirror``, whose course puts lane 0's second pit at -y."""
    assert build_parser().parse_args(["eval", "--mirror-courses"]).mirror_courses
    assert not build_parser().parse_args(["eval"]).mirror_courses
    plain, mirrored = (eval_course("pits", EvalConfig(num_robots=1, mirror=m)) for m in (False, True))
    y_mid = plain.starts[0, 1]
    assert mirrored.config.mirror and not plain.config.mirror
    assert plain.terrain.features[1].shape.cy > y_mid > mirrored.terrain.features[1].shape.cy


def test_the_speed_floor_reaches_the_test_env_only_when_asked_for() -> None:
    base, spec = env_config("ours"), parse_test_envs("Pits-50")[0]
    assert course_env_cfg(base, spec, 0, EvalConfig()).planar_speed_floor == base.planar_speed_floor == 0.0
    assert course_env_cfg(base, spec, 0, EvalConfig(planar_speed_floor=0.45)).planar_speed_floor == 0.45
    with pytest.raises(ValueError, match="--speed-floor must be >= 0"):
        EvalConfig(planar_speed_floor=-0.1)
