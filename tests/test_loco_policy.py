"""The shipped locomotion policy: it stands, walks where it is told, and survives missteps."""

from __future__ import annotations

from dataclasses import replace

import pytest
import torch

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.envs.locomotion import LocomotionEnv
from resnav.eval.loco import eval_env_cfg

POLICY = SHIPPED_POLICY_DIR / "policy.pt"


@pytest.fixture(scope="module")
def policy():
    if not POLICY.exists():
        pytest.fail(f"no shipped locomotion policy at {POLICY}")
    return torch.jit.load(str(POLICY)).eval()


def _run(policy, command: tuple[float, float, float], seconds: float, level: int = 0, envs: int = 4):
    cfg = eval_env_cfg(num_envs=envs, seed=1, level=level, duration_s=seconds)
    cfg = replace(cfg, terrain=replace(cfg.terrain, num_rows=max(level + 1, 2)))
    env = LocomotionEnv(cfg, verbose=False)
    env.command.cfg.resample_time_s = 1e9
    target = torch.tensor(command).repeat(envs, 1)
    env.command.value[:] = target
    obs = env.get_observations()
    velocities, failed = [], torch.zeros(envs, dtype=torch.bool)
    with torch.inference_mode():
        for _ in range(int(seconds / env.step_dt)):
            env.command.value[:] = target
            obs, _, dones, extras = env.step(policy(obs["actor"]))
            failed |= dones & ~extras["time_outs"]
            velocities.append(torch.cat([env.state.base_lin_vel_b[:, :2], env.state.base_ang_vel_b[:, 2:]], dim=1))
    return torch.stack(velocities), failed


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
