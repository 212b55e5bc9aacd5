"""The shipped locomotion policy meets what its height scan does not show (issue: resilience).

Each scene is one lane per robot on flat ground with one invisible feature across the way; the
navigation env (``CourseEnv``, visibility 0) drives the frozen locomotion policy with a constant
forward command, so its height scan sees flat ground where the feature is.
"""

from __future__ import annotations

import pytest
import torch

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.envs.mdp.contacts import BASE_ID, LEG_COLLISION_IDS
from resnav.envs.mdp.pits import deepest_foot
from resnav.eval.course_env import CourseEnv, EvalConfig, TestEnvSpec, course_env_cfg
from resnav.eval.settings import env_config
from resnav.terrain import TestCourse
from resnav.terrain.shapes import Box
from tests.terrain_helpers import flat_course

LOCO_POLICY = SHIPPED_POLICY_DIR / "policy.pt"
LANES_Y = (-0.9, -0.3, 0.3, 0.9)  # robots side by side (each in its own world), facing +x
START_X = -1.6


def scene(kind: str, shape: Box, height: float) -> TestCourse:
    starts = [(START_X, y) for y in LANES_Y]
    course_kind = "obstacles" if kind == "obstacle" else "pits"
    return flat_course([(kind, shape, height)], course_kind, starts, [(x + 6.0, y) for x, y in starts])


def walk_blind(course: TestCourse, command: tuple[float, float, float], seconds: float):
    """Base positions [T + 1, N, 3], fallen [N], base/thigh/shank contact [N] and the deepest any foot
    went below the pit-filled ground [N] (the eval's ``deepest_foot``) under a constant command."""
    if not LOCO_POLICY.exists():
        pytest.fail(f"no shipped locomotion policy at {LOCO_POLICY}")
    cfg = EvalConfig(num_robots=len(course.starts), episode_s=seconds, loco_policy=str(LOCO_POLICY), nthread=2)
    spec = TestEnvSpec(course.config.kind, 0.0)
    env = CourseEnv(course, course_env_cfg(env_config("ours"), spec, seed=0, cfg=cfg))
    assert not env.visibility.visible[:, 1:].any(), "the feature must be invisible"
    action = torch.tensor(command).repeat(env.num_envs, 1)
    pos, fallen = [env.state.base_pos_w.clone()], torch.zeros(env.num_envs, dtype=torch.bool)
    touched = torch.zeros(env.num_envs, dtype=torch.bool)
    deepest = torch.full((env.num_envs,), -float("inf"))
    with torch.inference_mode():
        for _ in range(env.episode_steps):
            env.step(action)
            fallen |= env.terminated
            touched |= env.contact_peak[:, [BASE_ID, *LEG_COLLISION_IDS]].amax(dim=1) > 1.0
            pos.append(env.state.base_pos_w.clone())
            deepest = torch.maximum(deepest, deepest_foot(env))
    return torch.stack(pos).numpy(), fallen.numpy(), touched.numpy(), deepest.numpy()


def test_walks_into_an_unseen_wall_and_stays_up() -> None:
    """A 1 m wall 1.45 m ahead: the robot bumps into it at 0.8 m/s and keeps its feet for 3 s more."""
    pos, fallen, touched, deepest = walk_blind(scene("obstacle", Box(0.0, 0.0, 0.15, 2.0), 1.0), (0.8, 0.0, 0.0), 5.0)
    assert pos[:, :, 0].max() < 0.0, "walked through the wall"
    assert (pos[-1, :, 0] > -1.0).all(), "never reached the wall"
    assert touched.all(), "no body contact with the wall"
    assert not fallen.any(), f"fell at the wall: {fallen.tolist()}"
    assert (deepest < 0.05).all(), f"a foot went below the flat ground: {deepest}"


def trench() -> TestCourse:
    """A 0.3 m wide, 0.3 m deep trench across the way, 1.45 m ahead."""
    return scene("pit", Box(0.0, 0.0, 0.15, 2.0), 0.3)


def test_steps_into_an_unseen_trench_and_stays_up() -> None:
    _, fallen, _, deepest = walk_blind(trench(), (0.8, 0.0, 0.0), 5.0)
    assert (deepest > 0.1).all(), f"no foot dropped into the trench: deepest feet {deepest}"
    assert not fallen.any(), f"fell into the trench: {fallen.tolist()}"


@pytest.mark.xfail(
    strict=True,
    reason="iteration 1499 survives the misstep but stays with its front feet in the trench (TRAINING.md)",
)
def test_climbs_out_of_an_unseen_trench_and_walks_on() -> None:
    pos, fallen, _, _ = walk_blind(trench(), (0.8, 0.0, 0.0), 5.0)
    crossed = (pos[-1, :, 0] > 0.8) & ~fallen
    assert crossed.sum() >= 3, f"crossed {crossed.tolist()}, fell {fallen.tolist()}, final x {pos[-1, :, 0]}"
