"""Planner fields: signed distance, geodesic distance, sampling with gradients, pooling."""

from __future__ import annotations

import numpy as np
import pytest

from resnav.planner import FieldConfig, build_fields, pool_blocks, signed_distance
from resnav.planner.fields import clip_to_map, sample_upwind_direction, sample_with_gradient

RES = 0.08
N = 100  # 8 m at 8 cm
ORIGIN = np.zeros((1, 2))


def open_map() -> np.ndarray:
    return np.ones((N, N))


def test_sdf_of_a_half_plane_is_the_distance_to_its_edge() -> None:
    blocked = np.zeros((N, N), dtype=bool)
    blocked[:50] = True  # boundary between rows 49 and 50
    sdf = signed_distance(blocked, RES)
    assert sdf[60, 30] == pytest.approx(10.5 * RES)
    assert sdf[40, 30] == pytest.approx(-9.5 * RES)
    assert sdf[49, 0] < 0 < sdf[50, 0]


def test_sdf_without_obstacles_is_positive_everywhere() -> None:
    assert (signed_distance(np.zeros((N, N), dtype=bool), RES) > 5.0).all()
    assert (signed_distance(np.ones((N, N), dtype=bool), RES) < -5.0).all()


def test_sdf_gradient_points_away_from_an_obstacle() -> None:
    trav = open_map()
    trav[70:80, 45:55] = 0.0  # a block ahead
    fields = build_fields(trav, RES, np.array([-3.0, 0.0]))
    value, grad = fields.sample("sdf", np.array([[0.5, 0.0]]))
    assert 0.9 < value[0] < 1.2  # the block starts 1.56 m ahead, blurred
    assert grad[0] @ np.array([-1.0, 0.0]) > 0.99


def test_geodesic_in_the_open_is_euclidean_and_descends_to_the_goal() -> None:
    for goal in ([3.0, 0.0], [-2.0, 2.0], [0.5, -3.5]):
        fields = build_fields(open_map(), RES, np.array(goal))
        value, grad = fields.sample("geodesic", ORIGIN)
        dist = np.hypot(*goal)
        # first-order Fast Marching overestimates diagonal distances by up to about 6 %
        assert value[0] == pytest.approx(dist - fields.geodesic_resolution, rel=0.08)
        assert -grad[0] @ (np.array(goal) / dist) > 0.99


def test_geodesic_leads_around_a_wall() -> None:
    trav = open_map()
    trav[60:64, 20:75] = 0.0  # wall 0.8 m ahead, open on the left (axis 1 > 75)
    goal = np.array([3.0, 0.0])
    fields = build_fields(trav, RES, goal)
    value, grad = fields.sample("geodesic", ORIGIN)
    descent = -grad[0]
    assert value[0] > np.hypot(*goal) + 1.0  # the detour is longer than the straight line
    assert descent[1] > 0.7  # heads left, towards the gap
    free = build_fields(open_map(), RES, goal)
    assert fields.geodesic.max() > free.geodesic.max()


def test_unknown_cells_cost_more_than_free_ones() -> None:
    trav = open_map()
    trav[55:60] = np.nan  # unknown band across the map ahead
    goal = np.array([3.0, 0.0])
    assert build_fields(trav, RES, goal).sample("geodesic", ORIGIN)[0][0] > (
        build_fields(open_map(), RES, goal).sample("geodesic", ORIGIN)[0][0] + 0.5
    )
    assert (build_fields(trav, RES, goal).sdf > 0).all()  # unknown is not an obstacle


def test_goal_beyond_the_map_grows_the_geodesic_domain() -> None:
    goal = np.array([5.0, 2.5])  # 1.1 m beyond the map edge, within geodesic_margin
    fields = build_fields(open_map(), RES, goal)
    assert fields.geodesic.shape[0] > N // 2  # 16 cm cells, plus unknown space around the map
    assert fields.seed_radius == pytest.approx(fields.geodesic_resolution)  # the goal lies in the domain
    _, grad = fields.sample("geodesic", ORIGIN)
    assert -grad[0] @ (goal / np.linalg.norm(goal)) > 0.97  # unknown space costs 3 x: bends to stay on the map
    far = build_fields(open_map(), RES, np.array([20.0, 0.0]))  # beyond even the grown domain
    assert far.seed_radius > 10.0
    assert -far.sample("geodesic", ORIGIN)[1][0] @ np.array([1.0, 0.0]) > 0.99


def test_clip_to_map_moves_a_point_along_the_ray() -> None:
    goal = clip_to_map(np.array([10.0, 5.0]), (N, N), RES)
    assert goal[0] == pytest.approx((N / 2 - 1.5) * RES)
    assert goal[1] / goal[0] == pytest.approx(0.5)
    np.testing.assert_array_equal(clip_to_map(np.array([1.0, -2.0]), (N, N), RES), [1.0, -2.0])


def test_sampling_is_exact_on_a_linear_field() -> None:
    x = (np.arange(N) - (N - 1) / 2) * RES
    field = 2.0 * x[:, None] - 0.5 * x[None, :] + 1.0
    points = np.array([[0.0, 0.0], [0.31, -0.07], [-1.23, 2.5]])
    value, grad = sample_with_gradient(field, RES, points)
    np.testing.assert_allclose(value, 2.0 * points[:, 0] - 0.5 * points[:, 1] + 1.0, atol=1e-9)
    np.testing.assert_allclose(grad, np.tile([2.0, -0.5], (3, 1)), atol=1e-9)


def test_upwind_direction_is_the_gradient_direction_on_a_linear_field() -> None:
    x = (np.arange(N) - (N - 1) / 2) * RES
    field = 2.0 * x[:, None] - 0.5 * x[None, :] + 1.0
    points = np.array([[0.0, 0.0], [0.31, -0.07], [-1.23, 2.5]])
    value, direction = sample_upwind_direction(field, RES, points)
    np.testing.assert_allclose(value, 2.0 * points[:, 0] - 0.5 * points[:, 1] + 1.0, atol=1e-9)
    np.testing.assert_allclose(direction, np.tile([2.0, -0.5], (3, 1)) / np.hypot(2.0, 0.5), atol=1e-9)


def test_upwind_direction_in_a_narrow_corridor_ignores_the_walls() -> None:
    """Arrival times along a corridor two cells wide (axis 1 = 49, 50) that descend along axis 0,
    between expensive cells whose times are far higher: central differences read the walls and
    turn the descent sideways; the upwind direction follows the corridor."""
    x = (np.arange(N) - (N - 1) / 2) * RES
    field = np.tile(x[:, None] * 1.0 + 5.0, (1, N))
    field[:, :49] += 8.0
    field[:, 51:] += 3.0
    point = np.array([[0.1, -0.02]])  # inside the corridor, a little off its centre line
    _, central = sample_with_gradient(field, RES, point)
    assert abs(central[0, 1]) > abs(central[0, 0])  # the wall dominates
    _, direction = sample_upwind_direction(field, RES, point)
    np.testing.assert_allclose(direction[0], [1.0, 0.0], atol=1e-9)


def test_pool_blocks_keeps_the_extreme_of_each_block() -> None:
    values = np.arange(16.0).reshape(4, 4)
    np.testing.assert_array_equal(pool_blocks(values, 2, np.max), [[5, 7], [13, 15]])
    np.testing.assert_array_equal(pool_blocks(values, 2, np.min), [[0, 2], [8, 10]])
    with pytest.raises(ValueError, match="divisible"):
        pool_blocks(np.zeros((5, 4)), 2)


def test_bad_inputs_are_named() -> None:
    with pytest.raises(ValueError, match="2-D"):
        build_fields(np.ones(10), RES, np.zeros(2))
    with pytest.raises(ValueError, match="resolution"):
        build_fields(open_map(), 0.0, np.zeros(2))
    with pytest.raises(ValueError, match="goal_xy"):
        build_fields(open_map(), RES, np.array([1.0, np.nan]))
    with pytest.raises(ValueError, match="divisible"):
        build_fields(np.ones((101, 101)), RES, np.zeros(2))
    with pytest.raises(ValueError, match="sdf_blur_cells"):
        FieldConfig(sdf_blur_cells=4)
    with pytest.raises(ValueError, match="field name"):
        build_fields(open_map(), RES, np.ones(2)).sample("height", ORIGIN)  # type: ignore[arg-type]
