"""The Planner in closed loop with physics: RmpPlanner -> shipped locomotion policy -> MuJoCo.

Both tests run ``CourseEnv`` (the evaluation's navigation env on a course) with nominal physics,
driving the Planner through the same ``run_episode`` as ``resnav eval``.
"""

from __future__ import annotations

import numpy as np
import pytest

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.eval.course_env import CourseEnv, EvalConfig, TestEnvSpec, course_env_cfg
from resnav.eval.metrics import robot_metrics
from resnav.eval.runner import run_episode
from resnav.eval.settings import env_config
from resnav.planner import RmpPlanner
from resnav.terrain import CourseConfig, TestCourse, build_course
from resnav.terrain.shapes import Box
from tests.terrain_helpers import flat_course

LOCO_POLICY = SHIPPED_POLICY_DIR / "policy.pt"


@pytest.fixture(scope="module")
def loco_policy() -> str:
    if not LOCO_POLICY.exists():
        pytest.fail(f"no shipped locomotion policy at {LOCO_POLICY}")
    return str(LOCO_POLICY)


def planner_episode(course: TestCourse, visibility: float, policy: str, seconds: float = 18.0):
    """One episode of one robot per lane under the Planner; returns (trajectories, metrics)."""
    cfg = EvalConfig(num_robots=len(course.starts), episode_s=seconds, loco_policy=policy, nthread=2)
    spec = TestEnvSpec(course.config.kind, visibility)
    env = CourseEnv(course, course_env_cfg(env_config("planner"), spec, seed=0, cfg=cfg))
    traj = run_episode(env, RmpPlanner(), planner_map=True)
    return traj, robot_metrics(traj)


def small_obstacle_course() -> TestCourse:
    """Ten lanes of the test course's kind with one obstacle across each straight line."""
    return build_course(CourseConfig(num_lanes=10, features_per_lane=1, seed=1))


def test_fully_visible_small_course_reaches_90_percent(loco_policy: str) -> None:
    _, metrics = planner_episode(small_obstacle_course(), 1.0, loco_policy)
    success = metrics["success"]  # a fall before arriving is a failure
    assert success.mean() >= 0.9, f"success per lane {success.astype(int).tolist()}"
    # Brushes, not pushes: at most one lane in ten touches an obstacle with the base, for at most 1 s
    # (0.1 s intervals). The rollouts differ between CPUs: on a Xeon the ten lanes had at most 2
    # intervals in all, on an AMD EPYC one lane has 5.
    collisions = metrics["collisions"]
    assert (collisions > 0).sum() <= 1 and collisions.max() <= 10, f"base collisions per lane {collisions.tolist()}"


def invisible_wall_course() -> TestCourse:
    """A 3 m wide, 1 m tall wall across the straight line from (-3, 0.2) to (3, 0), as one lane."""
    return flat_course([("obstacle", Box(0.0, 0.0, 0.15, 1.5), 1.0)], "obstacles", [(-3.0, 0.2)], [(3.0, 0.0)], 12.0)


def test_invisible_wall_presses_against_it_or_stalls(loco_policy: str) -> None:
    """The paper's known Planner failure: the map shows nothing, so it walks into the wall and stays
    there (never around: the wall's ends are 1.5 m off the line). This is what the learned policy beats."""
    traj, metrics = planner_episode(invisible_wall_course(), 0.0, loco_policy, seconds=12.0)
    assert not metrics["success"][0]
    x, y = traj.pos[:, 0, 0], traj.pos[:, 0, 1]
    assert x.max() < 0.0, "got past the wall"
    assert np.abs(y).max() < 1.0, "went around the wall"
    assert x[-1] > -1.2, f"stalled far from the wall at x = {x[-1]:.2f}"  # the wall's face is at x = -0.15
    assert traj.base_contact.any() or np.ptp(x[-30:]) < 0.2, "neither pressing on the wall nor stalled"
