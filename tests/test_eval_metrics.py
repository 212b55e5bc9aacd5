"""Evaluation metrics and statistics on hand-made trajectories (no simulation)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from resnav.eval.metrics import (
    NEVER,
    MetricsConfig,
    Trajectories,
    first_arrival,
    robot_metrics,
    stalled,
    stuck_in_pit,
    summarize,
)
from resnav.eval.stats import mean_std, success_interval, welch_p

T, DT = 10, 0.1


def hand_made() -> Trajectories:
    """Four robots, target at (5, 0); each column is a case of the metric definitions.

    0: arrives at step 4 (t = 0.5 s), never touches anything;
    1: never arrives, base contact in 3 steps;
    2: falls at step 2 before arriving at step 5; contacts at steps 1, 2 (counted) and 6 (after the fall);
    3: arrives at step 3 (0.4 s), falls later at step 6: a success;
    robots 1 and 2 end with a foot 0.3 m down in a pit.
    """
    n = 4
    target = np.array([[5.0, 0.0]] * n)
    dist = np.full((T + 1, n), 3.0)  # distance to the target after each step (row 0: the start)
    dist[5:, 0] = 0.2  # row 5 = after step 4
    dist[6:, 2] = 0.1
    dist[4:, 3] = 0.49
    pos = np.stack([target[None, :, 0] - dist, np.zeros_like(dist)], axis=-1)
    contact = np.zeros((T, n), dtype=bool)
    contact[[2, 5, 7], 1] = True
    contact[[1, 2, 6], 2] = True
    fell = np.zeros((T, n), dtype=bool)
    fell[2:, 2] = True
    fell[6:, 3] = True
    depth = np.zeros((T, n))
    depth[-1, [1, 2]] = 0.3
    return Trajectories(pos, np.zeros((T + 1, n)), contact, fell, target, DT, depth)


def test_metrics_of_hand_made_trajectories() -> None:
    m = robot_metrics(hand_made())
    np.testing.assert_array_equal(m["success"], [True, False, False, True])
    np.testing.assert_array_equal(m["collisions"], [0, 3, 2, 0])
    np.testing.assert_allclose(m["time"], [0.5, 30.0, 30.0, 0.4])
    np.testing.assert_array_equal(m["fell"], [False, False, True, True])
    np.testing.assert_array_equal(m["stalled"], [False, True, False, False])  # 1 stood 3 m short all along
    np.testing.assert_array_equal(m["in_pit"], [False, True, False, False])  # 2 is in a pit too, but fell
    np.testing.assert_array_equal(m["misstep"], [False, True, True, False])  # feet 0.3 m down at the end
    s = summarize(m)
    assert s["success"] == pytest.approx(0.5)
    assert s["collisions"] == pytest.approx(1.25)
    assert s["time"] == pytest.approx((0.5 + 30 + 30 + 0.4) / 4)


def test_stalled_robot_stays_put_for_the_final_window_and_a_moving_one_does_not() -> None:
    """Three failed, upright robots over 10 s: one stuck for the last 6 s, one creeping 0.1 m/s,
    one moving until 4 s before the end."""
    steps, n, dt = 100, 3, 0.1
    t = np.arange(steps + 1) * dt
    x = np.stack([np.minimum(t, 4.0) * 0.5, t * 0.1, np.minimum(t, 6.0) * 0.5], axis=1)
    pos = np.stack([x, np.zeros_like(x)], axis=-1)
    flags, depth = np.zeros((steps, n), bool), np.zeros((steps, n))
    traj = Trajectories(pos, np.zeros((steps + 1, n)), flags, flags, np.full((n, 2), 9.0), dt, depth)
    np.testing.assert_array_equal(stalled(traj, window_s=5.0, distance=0.25), [True, False, False])
    np.testing.assert_array_equal(stalled(traj, window_s=3.0, distance=0.25), [True, False, True])
    np.testing.assert_array_equal(stalled(traj, window_s=5.0, distance=0.6), [True, True, True])  # crept 0.5 m
    np.testing.assert_array_equal(stalled(traj, window_s=7.0, distance=0.25), [False, False, False])
    fallen = Trajectories(pos, traj.yaw, traj.base_contact, np.ones((steps, n), bool), traj.target, dt, depth)
    assert not stalled(fallen).any(), "a fallen robot is counted as a fall, not as stalled"


def test_stuck_in_pit_needs_a_stall_and_a_foot_below_the_ground_at_the_end() -> None:
    """Four upright, failed robots: stalled with a foot 0.3 m down at the end, stalled with a foot
    0.05 m down, stalled with the foot pulled out in the last step, and walking with a foot 0.3 m down."""
    steps, n, dt = 100, 4, 0.1
    x = np.zeros((steps + 1, n))
    x[:, 3] = np.arange(steps + 1) * dt * 0.5
    pos = np.stack([x, np.zeros_like(x)], axis=-1)
    depth = np.full((steps, n), 0.3)
    depth[:, 1] = 0.05
    depth[-1, 2] = -0.01
    flags = np.zeros((steps, n), bool)
    traj = Trajectories(pos, np.zeros((steps + 1, n)), flags, flags, np.full((n, 2), 20.0), dt, depth)
    np.testing.assert_array_equal(stuck_in_pit(traj, MetricsConfig()), [True, False, False, False])
    np.testing.assert_array_equal(stuck_in_pit(traj, MetricsConfig(pit_foot_depth=0.04)), [True, True, False, False])


def test_a_misstep_counts_only_before_the_target_is_reached() -> None:
    """Three robots walking 0.5 m/s to a target 2 m ahead: a foot 0.3 m down at 1 s (then recovered),
    the same after arriving (at 5 s), and a foot only 0.05 m down."""
    steps, n, dt = 100, 3, 0.1
    x = np.repeat(np.minimum(np.arange(steps + 1) * dt * 0.5, 2.0)[:, None], n, axis=1)
    pos = np.stack([x, np.zeros_like(x)], axis=-1)
    depth = np.zeros((steps, n))
    depth[10:13, 0] = 0.3
    depth[50:53, 1] = 0.3
    depth[10:13, 2] = 0.05
    flags = np.zeros((steps, n), bool)
    traj = Trajectories(pos, np.zeros((steps + 1, n)), flags, flags, np.tile([2.0, 0.0], (n, 1)), dt, depth)
    m = robot_metrics(traj)
    np.testing.assert_array_equal(m["success"], [True, True, True])
    np.testing.assert_array_equal(m["misstep"], [True, False, False])
    shallow = robot_metrics(traj, MetricsConfig(pit_foot_depth=0.04))
    np.testing.assert_array_equal(shallow["misstep"], [True, False, True])


def test_radius_is_strict_and_configurable() -> None:
    traj = hand_made()
    assert first_arrival(traj, radius=0.49)[3] == NEVER  # 0.49 m is not within 0.49 m
    assert first_arrival(traj, radius=0.5)[3] == 3
    assert first_arrival(traj, radius=3.5)[1] == 0  # already within reach after the first step


def test_trajectory_shapes_are_checked() -> None:
    t = hand_made()
    with pytest.raises(ValueError, match="pos must have shape"):
        Trajectories(t.pos[1:], t.yaw, t.base_contact, t.fell, t.target, DT, t.foot_depth)
    with pytest.raises(ValueError, match="foot_depth must have shape"):
        Trajectories(t.pos, t.yaw, t.base_contact, t.fell, t.target, DT, t.foot_depth[1:])


def test_mean_std_uses_the_sample_std() -> None:
    assert mean_std([1.0, 2.0, 3.0]) == pytest.approx((2.0, 1.0))
    assert mean_std([4.0]) == (4.0, 0.0)


def test_welch_p_is_one_sided_in_the_better_direction() -> None:
    ours, oracle = [0.92, 0.90, 0.94], [0.54, 0.47, 0.61]
    two_sided = stats.ttest_ind(ours, oracle, equal_var=False).pvalue
    assert welch_p(ours, oracle, "success") == pytest.approx(two_sided / 2)
    assert welch_p(oracle, ours, "success") == pytest.approx(1 - two_sided / 2)
    # fewer collisions and less time are better
    assert welch_p([1.0, 2.0, 3.0], [30.0, 35.0, 28.0], "collisions") < 0.01
    assert welch_p([30.0, 35.0, 28.0], [1.0, 2.0, 3.0], "time") > 0.99
    assert welch_p([1.0], [2.0, 3.0], "time") is None
    assert welch_p([0.0, 0.0], [0.0, 0.0], "collisions") is None
    with pytest.raises(ValueError, match="unknown metric"):
        welch_p([1.0, 2.0], [1.0, 2.0], "falls")


def test_success_interval_is_the_wilson_interval_and_narrows_with_robots() -> None:
    low, high = success_interval(79, 100)
    assert (low, high) == pytest.approx((0.7002, 0.8583), abs=5e-4)  # Wilson, z = 1.96
    low_300, high_300 = success_interval(237, 300)
    assert low < low_300 < 0.79 < high_300 < high
    assert success_interval(0, 10)[0] == 0.0 and 0.0 < success_interval(0, 10)[1] < 0.35
    assert success_interval(10, 10)[1] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="at least one robot"):
        success_interval(0, 0)
    with pytest.raises(ValueError, match=r"successes must lie in \[0, 5\]"):
        success_interval(6, 5)
