"""Shared fixtures: the flat world and a helper to place robots."""

from __future__ import annotations

import mujoco
import pytest
import torch

from resnav.robot import DEFAULT_JOINT_POS, STAND_BASE_HEIGHT
from resnav.sim import MujocoCpuBackend, build_world
from resnav.sim.standing import standing_joint_targets


@pytest.fixture(scope="module")
def one_torch_thread():
    """Tiny networks: torch's intra-op threads only fight the sim for the cores (12 s -> 0.4 s in
    ``test_nav_latent``). Use with ``pytestmark = pytest.mark.usefixtures("one_torch_thread")``."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="session")
def flat_model() -> mujoco.MjModel:
    return build_world()


@pytest.fixture(scope="session")
def stand_targets() -> torch.Tensor:
    return torch.tensor(standing_joint_targets(), dtype=torch.float32)


def place_standing(sim: MujocoCpuBackend, xy: torch.Tensor | None = None, yaw: torch.Tensor | None = None) -> None:
    """Reset every env of ``sim`` to the default pose at ``xy`` [N, 2] with heading ``yaw`` [N]."""
    from resnav.utils.rotations import quat_from_yaw

    n = sim.num_envs
    pos = torch.zeros(n, 3, dtype=torch.float64)
    pos[:, 2] = STAND_BASE_HEIGHT
    if xy is not None:
        pos[:, :2] = xy
    quat = quat_from_yaw(torch.zeros(n, dtype=torch.float64) if yaw is None else yaw.double())
    sim.reset(torch.arange(n), pos, quat, torch.tensor(DEFAULT_JOINT_POS).repeat(n, 1))
