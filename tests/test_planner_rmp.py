"""Planner motion policies, their combination, the controller and the ``Navigator`` wrapper."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import torch

from resnav.navigators import NavBatch, Navigator
from resnav.planner import MetricConfig, Rmp, RmpConfig, RmpController, RmpPlanner, activation, build_fields, combine
from resnav.planner.rmp import CENTRE_JACOBIAN, point_jacobians

RES = 0.08
N = 100
STILL = np.zeros(3)


def open_fields(goal: np.ndarray, trav: np.ndarray | None = None):
    return build_fields(np.ones((N, N)) if trav is None else trav, RES, goal)


def test_activations() -> None:
    far = MetricConfig("logistic", 0.5, 10.0)
    near = MetricConfig("inverse_logistic", 0.5, 10.0)
    assert activation(0.5, far) == pytest.approx(0.5)
    assert activation(3.0, far) == pytest.approx(1.0)
    assert activation(3.0, near) == pytest.approx(0.01)  # floored
    assert activation(0.0, near) > 0.99
    assert activation(7.0, MetricConfig()) == 1.0
    with pytest.raises(ValueError, match="kind"):
        MetricConfig("gaussian")  # type: ignore[arg-type]


def test_combine_is_the_metric_weighted_mean() -> None:
    one = Rmp(np.array([[1.0, 0.0]]), np.eye(2)[None], CENTRE_JACOBIAN)
    three = Rmp(np.array([[0.0, 3.0]]), 3.0 * np.eye(2)[None], CENTRE_JACOBIAN)
    turn = Rmp(np.array([[0.5]]), np.ones((1, 1, 1)), np.array([[[0.0, 0.0, 1.0]]]))
    np.testing.assert_allclose(combine([one, three, turn]), [0.25, 2.25, 0.5])


def test_point_jacobian_is_the_velocity_of_a_body_point() -> None:
    jac = point_jacobians(np.array([[0.3, 0.1]]))
    np.testing.assert_allclose(jac[0] @ np.array([1.0, 0.0, 2.0]), [1.0 - 0.2, 0.6])


@pytest.mark.parametrize("angle", [0.0, 0.7, 2.0, -2.5, math.pi])
def test_in_a_clear_field_the_command_points_at_the_goal(angle: float) -> None:
    goal = 3.0 * np.array([math.cos(angle), math.sin(angle)])
    cmd = RmpController()(open_fields(goal), goal, 0.0, STILL)
    direction = cmd[:2] / np.linalg.norm(cmd[:2])
    assert direction @ (goal / 3.0) > math.cos(math.radians(5.0))  # 16 cm geodesic grid
    assert np.linalg.norm(cmd[:2]) > 0.95  # gain 2 against the unit damping metric: about 1 m/s
    if abs(angle) > 0.1:
        assert np.sign(cmd[2]) == np.sign(angle) or abs(angle) == pytest.approx(math.pi)
    assert abs(cmd[2]) <= 1.0


def test_near_the_goal_it_settles_position_and_heading() -> None:
    ctl = RmpController()
    goal = np.array([0.3, -0.1])
    cmd = ctl(open_fields(goal), goal, 0.0, STILL)
    assert cmd[:2] @ goal > 0 and np.linalg.norm(cmd[:2]) < 1.0
    cmd = ctl(open_fields(np.zeros(2)), np.zeros(2), 1.0, STILL)  # on the spot, turned away
    assert np.abs(cmd[:2]).max() < 0.05 and cmd[2] > 0.5
    np.testing.assert_array_equal(ctl(open_fields(np.zeros(2)), np.array([0.05, 0.0]), 0.05, STILL), np.zeros(3))


def test_velocity_limits() -> None:
    ctl = RmpController(RmpConfig(max_lin_vel=0.6, max_ang_vel=0.4))
    goal = np.array([2.0, 2.5])
    cmd = ctl(open_fields(goal), goal, 0.0, STILL)
    assert np.abs(cmd[:2]).max() == pytest.approx(0.6) and abs(cmd[2]) == pytest.approx(0.4)
    assert np.abs(ctl(open_fields(goal), goal, 0.0, STILL, max_lin_vel=0.3)[:2]).max() == pytest.approx(0.3)
    np.testing.assert_array_equal(ctl(open_fields(goal), goal, 0.0, STILL, max_lin_vel=0.0)[:2], [0.0, 0.0])


def test_obstacle_terms_stop_the_approach_to_a_wall() -> None:
    """Facing a wall across the whole map, the goal straight behind it: slows, then backs off once close."""
    ctl = RmpController()
    goal = np.array([3.0, 0.0])
    speeds = []
    for gap in (2.0, 1.2, 0.8, 0.6, 0.4):  # from the body centre to the wall [m]
        trav = np.ones((N, N))
        row = round(gap / RES + (N - 1) / 2)
        trav[row : row + 4] = 0.0
        speeds.append(ctl(build_fields(trav, RES, goal), goal, 0.0, np.array([0.3, 0.0, 0.0]))[0])
    assert speeds[0] > 0.3
    assert all(a >= b - 1e-9 for a, b in itertools.pairwise(speeds))
    assert speeds[3] < 0.0 and speeds[4] < 0.0  # the inflated front corners reach the wall: back off


def make_batch(pos: list[list[float]], yaw: list[float], target: list[list[float]], maps: torch.Tensor) -> NavBatch:
    n = len(pos)
    return NavBatch(
        base_pos_w=torch.tensor(pos),
        base_yaw=torch.tensor(yaw),
        base_lin_vel_b=torch.zeros(n, 3),
        base_ang_vel_b=torch.zeros(n, 3),
        target_pos_w=torch.tensor(target),
        target_yaw=torch.zeros(n),
        time_left=torch.full((n,), 10.0),
        velocity_limit=torch.ones(n),
        planner_map=maps,
        planner_map_resolution=0.04,
    )


def test_navigator_commands_in_the_base_frame() -> None:
    planner: Navigator = RmpPlanner()
    maps = torch.ones(3, 200, 200)  # 4 cm input, pooled to 8 cm inside
    batch = make_batch(
        [[0.0, 0.0, 0.6], [5.0, 5.0, 0.6], [1.0, -1.0, 0.6]],
        [0.0, math.pi / 2, math.pi / 4],
        [[3.0, 0.0, 0.6], [5.0, 8.0, 0.6], [3.0, 1.0, 0.6]],
        maps,
    )
    planner.reset(torch.arange(3))
    cmd = planner.act(batch)
    assert cmd.shape == (3, 3) and cmd.dtype == torch.float32
    for i in range(3):  # every target lies straight ahead in its robot's frame
        assert cmd[i, 0] == pytest.approx(1.0, abs=0.02) and abs(cmd[i, 1]) < 0.03 and abs(cmd[i, 2]) < 0.05
    with pytest.raises(ValueError, match="planner_map"):
        planner.act(make_batch([[0.0, 0.0, 0.0]], [0.0], [[1.0, 0.0, 0.0]], None))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="planner_map"):
        planner.act(make_batch([[0.0, 0.0, 0.0]], [0.0], [[1.0, 0.0, 0.0]], torch.ones(2, 200, 200)))
