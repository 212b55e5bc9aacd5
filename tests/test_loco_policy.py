"""The shipped locomotion policy: it stands, walks where it is told, and survives missteps."""

from __future__ import annotations

import pytest
import torch

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.eval.loco import eval_env_cfg
from resnav.eval.loco_creep import evaluate_creep, hold_commands

POLICY = SHIPPED_POLICY_DIR / "policy.pt"


@pytest.fixture(scope="module")
def policy():
    if not POLICY.exists():
        pytest.fail(f"no shipped locomotion policy at {POLICY}")
    return torch.jit.load(str(POLICY)).eval()


def _run(policy, command: tuple[float, float, float], seconds: float, level: int = 0, envs: int = 4):
    return hold_commands(policy, torch.tensor(command).repeat(envs, 1), seconds, level=level)


def test_stands_still_on_a_zero_command(policy):
    velocities, failed = _run(policy, (0.0, 0.0, 0.0), seconds=4.0)
    assert not failed.any()
    assert velocities[-50:, :, :2].norm(dim=-1).mean() < 0.15


@pytest.mark.parametrize(
    "command",
    [
        (0.8, 0.0, 0.0),
        (0.0, 0.5, 0.0),
        (-0.5, 0.0, 0.0),
        (0.0, 0.0, 0.8),  # turn in place
    ],
)
def test_walks_where_it_is_told(policy, command):
    velocities, failed = _run(policy, command, seconds=4.0)
    assert not failed.any()
    achieved = velocities[-100:].mean(dim=(0, 1))  # the last 2 s
    assert torch.allclose(achieved, torch.tensor(command), atol=0.2), f"commanded {command}, achieved {achieved}"


def test_issue_criteria_one_metre_in_three_seconds_and_turning_at_one_rad_per_s(policy):
    """The acceptance numbers: > 1 m forward in 3 s at vx = 1 m/s, and a turn at wz = 1 rad/s."""
    cfg = eval_env_cfg()
    dt = cfg.physics.timestep * cfg.decimation
    velocities, failed = _run(policy, (1.0, 0.0, 0.0), seconds=3.0)
    assert not failed.any()
    forward = velocities[:, :, 0].sum(dim=0) * dt  # base-frame distance walked
    assert (forward > 1.0).all(), f"walked {forward.tolist()} m"
    velocities, failed = _run(policy, (0.0, 0.0, 1.0), seconds=3.0)
    assert not failed.any()
    turned = velocities[:, :, 2].sum(dim=0) * dt
    assert (turned > 2.4).all(), f"turned {turned.tolist()} rad in 3 s, not 80 % of 3 rad"


def test_creeps_when_told_to_walk_just_above_the_deadband():
    """A navigation policy closes the last half metre to its target at 0.2-0.4 m/s: the shipped
    policy walks those speeds (about 0.62 of them on average) instead of standing."""
    result = evaluate_creep(POLICY)
    assert result["fall_rate"] == 0.0
    assert result["creep_forward_0.30"] > 0.15 and result["creep_backward_0.30"] > 0.15, result
    assert result["creep_ratio"] > 0.45, result
