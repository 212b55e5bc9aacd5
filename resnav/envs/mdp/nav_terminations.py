"""Termination terms of the navigation env: ``f(env) -> BoolTensor[N]``.

Collisions do not end an episode (the policy has to touch invisible obstacles to find
them); falls do: tipping over, dropping into a pit, or an unstable simulation.
"""

from __future__ import annotations

import torch


def base_below_ground(env, min_height: float = 0.25) -> torch.Tensor:
    """The base is less than ``min_height`` above the ground with pits filled (it fell into a pit)."""
    ground = env.base_ground(env.state.base_pos_w[:, None, :2])[:, 0]
    return env.state.base_pos_w[:, 2] - ground < min_height


def physics_unstable(env) -> torch.Tensor:
    """The simulation flagged the env in any physics step of the navigation step."""
    return env.unstable_in_step
