"""The simulation backend interface: a batch of N robots stepped together.

Everything the env layer reads comes back as one ``SimState`` of torch
tensors. A backend (MuJoCo on CPU threads today, MuJoCo Warp on GPU later)
implements ``reset``, ``write_root_velocity`` and ``step`` from the same
``MjModel``; nothing else of MuJoCo leaks to the env layer.

Conventions: world frame z up; quaternions (w, x, y, z); "_b" = base frame;
joint order ``resnav.robot.JOINT_NAMES``; contact bodies
``resnav.robot.CONTACT_BODIES`` (base, 4 thighs, 4 shanks, 4 feet).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Protocol

import torch


@dataclass
class SimState:
    """State of all envs after a step. Shapes: N envs, K substeps of the last step."""

    base_pos_w: torch.Tensor  # [N, 3]
    base_quat_w: torch.Tensor  # [N, 4] (w, x, y, z)
    base_lin_vel_w: torch.Tensor  # [N, 3]
    base_ang_vel_w: torch.Tensor  # [N, 3]
    base_lin_vel_b: torch.Tensor  # [N, 3]
    base_ang_vel_b: torch.Tensor  # [N, 3]
    projected_gravity_b: torch.Tensor  # [N, 3] unit gravity direction in the base frame
    joint_pos: torch.Tensor  # [N, 12]
    joint_vel: torch.Tensor  # [N, 12]
    joint_torque: torch.Tensor  # [N, K, 12] applied (clipped) torque at every substep
    imu_acc: torch.Tensor  # [N, K, 3] accelerometer (specific force, base frame) at every substep
    foot_pos_w: torch.Tensor  # [N, 4, 3] foot frames (contact point of the foot sphere at rest)
    contact_force_w: torch.Tensor  # [N, 13, 3] net contact force acting on each contact body
    contact_peak: torch.Tensor  # [N, 13] largest norm of that force over the K substeps
    unstable: torch.Tensor  # [N] bool: NaN, exploded or MuJoCo warning in this step; reset these envs

    def select(self, env_ids: torch.Tensor) -> SimState:
        """The state of a subset of envs."""
        return SimState(**{f.name: getattr(self, f.name)[env_ids] for f in fields(self)})


class SimBackend(Protocol):
    """What the env layer needs from a physics engine."""

    num_envs: int
    physics_dt: float

    def reset(
        self,
        env_ids: torch.Tensor,
        root_pos: torch.Tensor,
        root_quat: torch.Tensor,
        joint_pos: torch.Tensor,
        root_lin_vel: torch.Tensor | None = None,
        root_ang_vel: torch.Tensor | None = None,
        joint_vel: torch.Tensor | None = None,
    ) -> None:
        """Place envs ``env_ids`` at the given root poses and joint states (velocities default to 0)."""
        ...

    def write_root_velocity(self, env_ids: torch.Tensor, lin_vel_w: torch.Tensor, ang_vel_w: torch.Tensor) -> None:
        """Overwrite the base twist (world frame) of ``env_ids``, e.g. for pushes."""
        ...

    def step(self, joint_targets: torch.Tensor, substeps: int) -> SimState:
        """Hold ``joint_targets`` [N, 12] for ``substeps`` physics steps and return the new state."""
        ...

    @property
    def state(self) -> SimState:
        """The state after the last ``step`` or ``reset``."""
        ...
