"""Pit terms shared by the locomotion and navigation envs: how deep a foot hangs in an unseen pit.

The depth of a foot is measured against the base terrain with pits filled (``env.base_ground``),
the ground a robot that cannot see the pit expects. ``foot_in_pit`` is a rate to penalise;
``FootLiftProgress`` pays for getting the foot back up, the step a blind misstep has to be
undone by.
"""

from __future__ import annotations

import torch


def deepest_foot(env, spread: float = 0.0) -> torch.Tensor:
    """[N] depth of each robot's lowest foot below the ground with pits filled [m] (positive in a pit).

    The ground is the nearest cell's; with ``spread`` > 0, the lowest of the cells at the foot and
    ``spread`` away along x and y, so a foot at the low side of a step edge does not read as sunk.
    """
    feet = env.state.foot_pos_w
    xy = feet[..., :2]
    if spread > 0:
        offsets = torch.tensor([[0, 0], [spread, 0], [-spread, 0], [0, spread], [0, -spread]], device=xy.device)
        ground = env.base_ground((xy[:, :, None] + offsets).flatten(1, 2)).view(*xy.shape[:2], -1).amin(dim=2)
    else:
        ground = env.base_ground(xy)
    return (ground - feet[..., 2]).amax(dim=1)


def foot_in_pit(env, tolerance: float = 0.1, max_depth: float = 0.5, spread: float = 0.08) -> torch.Tensor:
    """How far [m] the lowest foot hangs in a pit, beyond ``tolerance`` (clipped at ``max_depth``),
    per second: a dense signal for getting a leg back out after a blind misstep. The ground under a
    foot is the lowest within ``spread`` (``deepest_foot``): pits are 0.5 m deep or more, boxes steps 0.16 m at most."""
    return (deepest_foot(env, spread) - tolerance).clamp(min=0.0, max=max_depth - tolerance)


class FootLiftProgress:
    """How fast the lowest foot rises out of a pit [m/s]: ``(h_prev - h) / dt`` with ``h = foot_in_pit``.

    Potential-based shaping (potential ``-h``): over an episode it sums to the depth the foot started
    at minus the depth it ends at, so it cannot be farmed by dipping a foot in and out, but it pays
    at the very step a foot comes up. ``foot_in_pit`` charges for hanging there; this term gives
    the lift its credit at once, instead of through the slow decay of a penalty rate. The first
    step of an episode pays nothing.
    """

    def __init__(self, env, tolerance: float = 0.1, max_depth: float = 0.5, spread: float = 0.08) -> None:
        self.params = {"tolerance": tolerance, "max_depth": max_depth, "spread": spread}
        self.previous = torch.full((env.num_envs,), float("nan"), device=env.device)

    def __call__(self, env) -> torch.Tensor:
        depth = foot_in_pit(env, **self.params)
        lift = torch.nan_to_num(self.previous - depth, nan=0.0)
        self.previous = depth
        return lift / env.step_dt

    def reset(self, env_ids: torch.Tensor) -> None:
        self.previous[env_ids] = float("nan")
