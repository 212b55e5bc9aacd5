"""Observation terms of the navigation env: ``f(env) -> Tensor[N, D]``.

Histories (base acceleration, joint torque) and per-step contact sums are kept by the env,
which fills them inside its locomotion loop; these terms only read them.
"""

from __future__ import annotations

import torch

from resnav.envs.mdp.contacts import BASE_ID, THIGH_IDS
from resnav.utils.rotations import wrap_angle, yaw_frame_xy

EXT_FORCE_IDS = [BASE_ID, *THIGH_IDS]  # bodies whose external force direction the critic sees


def base_acc_history(env) -> torch.Tensor:
    """The last 5 accelerometer readings (specific force, base frame), 20 ms apart: [N, 15]."""
    return env.acc_history.flatten(1)


def joint_torque_history(env) -> torch.Tensor:
    """The last 8 applied joint torques at physics-step spacing (5 ms; the paper: 2.5 ms): [N, 96]."""
    return env.torque_history.flatten(1)


def traversability_map(env, perceived: bool = True) -> torch.Tensor:
    """The 25 x 25 map around the base (3 m at 12 cm), flattened: perceived, or true for the critic."""
    visible = env.visibility.visible if perceived else None
    return env.policy_map(env.state.base_pos_w, env.base_yaw, visible).flatten(1)


def external_force_directions(env, threshold: float = 1.0) -> torch.Tensor:
    """Horizontal external-force directions on the base and the 4 thighs, in the yaw frame: [N, 10].

    Forces are averaged over the locomotion steps (50 Hz samples) of the last navigation step; a body with less than
    ``threshold`` newtons of horizontal force gets a zero vector, the others a unit vector.
    """
    f = env.contact_force_sum_w[:, EXT_FORCE_IDS, :2] / env.cfg.nav_decimation
    f_b = yaw_frame_xy(f, env.base_yaw)
    norm = f_b.norm(dim=-1, keepdim=True)
    return torch.where(norm > threshold, f_b / norm.clamp(min=1e-6), torch.zeros_like(f_b)).flatten(1)


def target_position_b(env) -> torch.Tensor:
    """Target position relative to the base, in the base yaw frame (x forward, y left): [N, 2]."""
    return yaw_frame_xy(env.target_pos_w[:, :2] - env.state.base_pos_w[:, :2], env.base_yaw)


def target_heading_b(env) -> torch.Tensor:
    """Target yaw relative to the base yaw as (sin, cos), continuous across +-pi: [N, 2]."""
    e = wrap_angle(env.target_yaw - env.base_yaw)
    return torch.stack([torch.sin(e), torch.cos(e)], dim=1)


def time_left(env) -> torch.Tensor:
    """Seconds left in the episode, T - t: [N, 1]."""
    return env.time_left[:, None]


def velocity_limit(env) -> torch.Tensor:
    """The episode's planar speed limit v_bar [m/s]: [N, 1]."""
    return env.velocity_limit[:, None]


def last_nav_action(env) -> torch.Tensor:
    """The previous navigation action (vx, vy, wz) as the policy sent it: [N, 3]."""
    return env.actions
