"""Termination terms: ``f(env) -> BoolTensor[N]``."""

from __future__ import annotations

import math

import torch

from resnav.envs.mdp.contacts import BASE_ID


def base_contact(env, threshold: float = 1.0) -> torch.Tensor:
    return env.state.contact_force_w[:, BASE_ID].norm(dim=-1) > threshold


def bad_orientation(env, limit_angle: float = math.radians(70.0)) -> torch.Tensor:
    return env.state.projected_gravity_b[:, 2] > -math.cos(limit_angle)


def physics_unstable(env) -> torch.Tensor:
    return env.state.unstable


def out_of_terrain(env, margin: float = 1.0) -> torch.Tensor:
    """The base left the terrain grid (minus ``margin``), where the heightfield ends."""
    xy = env.state.base_pos_w[:, :2]
    low, high = env.terrain_bounds
    return ((xy < low + margin) | (xy > high - margin)).any(dim=1)
