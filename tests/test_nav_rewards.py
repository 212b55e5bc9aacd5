"""Navigation reward terms on a stand-in env: task terms live only in the last T_r seconds."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest
import torch

from resnav.envs.mdp import nav_rewards as r
from resnav.envs.navigation import navigation_rewards


def fake_env(time_left: list[float], distance: list[float], yaw_error: float = 0.0, speed: float = 0.0):
    n = len(time_left)
    base = torch.zeros(n, 3)
    target = torch.zeros(n, 3)
    target[:, 0] = torch.tensor(distance)
    lin_vel = torch.zeros(n, 3)
    lin_vel[:, 0] = speed
    return SimpleNamespace(
        time_left=torch.tensor(time_left),
        state=SimpleNamespace(base_pos_w=base, base_lin_vel_b=lin_vel, base_quat_w=torch.tensor([[1.0, 0, 0, 0]] * n)),
        target_pos_w=target,
        target_yaw=torch.full((n,), yaw_error),
        base_yaw=torch.zeros(n),
        step_dt=0.1,
    )


TASK_TERMS = [name for name, t in navigation_rewards().items() if "window_s" in t.params]


@pytest.mark.parametrize("name", TASK_TERMS)
def test_task_terms_zero_before_the_window_and_maximal_at_the_target(name: str) -> None:
    cfg = navigation_rewards()[name]
    window = cfg.params["window_s"]
    # at the target, standing, aligned: before the window / at its start / inside / last step
    env = fake_env([window + 0.1, window, window - 0.1, 0.0], [0.0] * 4)
    value = cfg.func(env, **cfg.params)
    assert value[:2].tolist() == [0.0, 0.0], f"{name} pays outside the last {window} s"
    assert torch.allclose(value[2:], torch.full((2,), 1.0 / window)), f"{name} is not maximal at the target"


# The error each task term tracks; the others must not change what it pays.
TRACKED = {"position_tight": "distance", "position_soft": "distance", "heading": "yaw_error", "stand_still": "speed"}


@pytest.mark.parametrize("name", TASK_TERMS)
def test_task_terms_pay_less_for_their_own_error_only(name: str) -> None:
    cfg = navigation_rewards()[name]
    best = 1.0 / cfg.params["window_s"]
    errors = {"distance": 0.3, "yaw_error": 0.5, "speed": 0.3}
    for error, value in errors.items():
        env = fake_env(
            [0.0], [value if error == "distance" else 0.0], **({} if error == "distance" else {error: value})
        )
        paid = float(cfg.func(env, **cfg.params)[0])
        if error == TRACKED[name]:
            assert paid < 0.99 * best, f"{name} ignores its {error}"
        else:
            assert paid == pytest.approx(best), f"{name} reacts to {error}"
    if "max_distance" in cfg.params:  # near the target only
        far = fake_env([0.0], [cfg.params["max_distance"] + 0.1])
        assert float(cfg.func(far, **cfg.params)[0]) == 0.0, f"{name} pays away from the target"


def test_window_sum_equals_weight() -> None:
    """Summed over an episode at zero error, a task term integrates to 1 (so that it pays its weight)."""
    cfg = navigation_rewards()["position_tight"]
    dt, steps = 0.1, 180
    time_left = [(steps - k) * dt for k in range(1, steps + 1)]
    value = cfg.func(fake_env(time_left, [0.0] * steps), **cfg.params)
    assert math.isclose(float(value.sum()) * dt, 1.0, rel_tol=1e-5)


def test_event_and_rate_terms() -> None:
    env = fake_env([5.0, 5.0], [3.0, 0.2])
    assert r.time_penalty(env, radius=0.5).tolist() == [1.0, 0.0]
    env.command = torch.tensor([[0.05, 0.0, 0.0], [0.0, 0.5, 0.0]])
    assert r.small_command(env, min_speed=0.2, radius=1.0).tolist() == pytest.approx([0.75, 0.0])
    assert r.heading_misalignment(env).tolist() == pytest.approx([0.0, 1.0])
    env.actions = torch.tensor([[1.5, 0.0, 0.0], [0.3, 0.0, 0.0]])
    env.velocity_limit = torch.tensor([1.0, 1.0])
    assert r.overspeed(env).tolist() == pytest.approx([0.25, 0.0])


def test_progress_pays_per_metre_of_approach_and_nothing_after_a_reset() -> None:
    env = fake_env([5.0, 5.0], [4.0, 3.0])
    env.num_envs, env.device = 2, torch.device("cpu")
    progress = r.TargetProgress(env)
    assert progress(env).tolist() == [0.0, 0.0]  # no previous distance yet
    env.target_pos_w[:, 0] = torch.tensor([3.5, 3.2])  # robot 0 approached 0.5 m, robot 1 receded 0.2 m
    assert progress(env) * env.step_dt == pytest.approx(torch.tensor([0.5, -0.2]))
    progress.reset(torch.tensor([1]))
    env.target_pos_w[:, 0] = torch.tensor([3.0, 1.0])
    assert progress(env) * env.step_dt == pytest.approx(torch.tensor([0.5, 0.0]))
