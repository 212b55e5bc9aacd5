"""Termination terms of the navigation env: ``f(env) -> BoolTensor[N]``.

Collisions do not end an episode (the policy has to touch invisible obstacles to find
them); falls do: tipping over, dropping into a pit (``terminations.base_below_ground``), or an
unstable simulation.
"""

from __future__ import annotations

import torch


def physics_unstable(env) -> torch.Tensor:
    """The simulation flagged the env in any physics step of the navigation step."""
    return env.unstable_in_step
