"""Termination terms: ``f(env) -> BoolTensor[N]``."""

from __future__ import annotations

import math

import torch

from resnav.envs.mdp.contacts import BASE_ID


def base_contact(env, threshold: float = 1.0, exempt_rim_starts: bool = False) -> torch.Tensor:
    """The base touches anything; ``exempt_rim_starts``: not for episodes that started on a pit's rim."""
    touching = env.state.contact_force_w[:, BASE_ID].norm(dim=-1) > threshold
    return touching & ~env.started_on_rim if exempt_rim_starts else touching


def base_below_ground(env, min_height: float = 0.25) -> torch.Tensor:
    """The base is less than ``min_height`` above the ground with pits filled (it fell into a pit)."""
    ground = env.base_ground(env.state.base_pos_w[:, None, :2])[:, 0]
    return env.state.base_pos_w[:, 2] - ground < min_height


def bad_orientation(env, limit_angle: float = math.radians(70.0)) -> torch.Tensor:
    return env.state.projected_gravity_b[:, 2] > -math.cos(limit_angle)


def physics_unstable(env) -> torch.Tensor:
    return env.state.unstable


def out_of_terrain(env, margin: float = 1.0) -> torch.Tensor:
    """The base left the terrain grid (minus ``margin``), where the heightfield ends."""
    xy = env.state.base_pos_w[:, :2]
    low, high = env.terrain_bounds
    return ((xy < low + margin) | (xy > high - margin)).any(dim=1)


def fell(env) -> torch.Tensor:
    """[N] episodes that ended in a fall this step: any termination but leaving the terrain fired
    (also when the robot left the terrain in the same step), from ``env.termination_reasons``."""
    falls = [fired for name, fired in env.termination_reasons.items() if name != "out_of_terrain"]
    if not falls:
        return torch.zeros(env.num_envs, dtype=torch.bool, device=env.device)
    return torch.stack(falls).any(dim=0)
