"""Left-right mirror of the navigation env's observations and actions (reflection y -> -y).

ANYmal C is symmetric about its sagittal plane, and so is the navigation task: a robot mirrored
in the base's x-z plane, on the mirrored terrain, toward the mirrored target, sees the mirrored
observations and should send the mirrored command. Every observation term maps to a signed
permutation of its values::

    mirrored[..., i] = sign[i] * x[..., index[i]]

- vectors in the base or yaw frame negate y (angular velocities negate x and z);
- the four legs swap left and right (LF <-> RF, LH <-> RH); hip abduction (HAA, about x)
  changes sign, hip and knee flexion (HFE, KFE, about y) keep it;
- the foot scan swaps the feet and reflects each ring (point k of n -> point n - k);
- the 25 x 25 map reflects its left axis (cell (i, j) -> (i, 24 - j));
- the command (vx, vy, wz) becomes (vx, -vy, -wz).

A term without a mirror here is refused by name, so a new observation cannot be mirrored by
accident as if it were symmetric.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch
from tensordict import TensorDict

from resnav.envs.mdp import nav_observations as nav_obs
from resnav.envs.mdp import observations as obs
from resnav.robot import JOINT_NAMES, LEGS
from resnav.terrain.height_scan import RING_POINTS


@dataclass(frozen=True)
class SignedPermutation:
    """``x -> sign * x[..., index]`` over the last dimension."""

    index: torch.Tensor
    sign: torch.Tensor

    def __post_init__(self) -> None:
        if self.index.shape != self.sign.shape or self.index.ndim != 1:
            raise ValueError(f"index {tuple(self.index.shape)} and sign {tuple(self.sign.shape)} must be equal 1-d")
        if not torch.equal(torch.sort(self.index).values, torch.arange(len(self.index))):
            raise ValueError("index must be a permutation of 0..n-1")

    @classmethod
    def signs(cls, *sign: float) -> SignedPermutation:
        """No reordering, only ``sign``."""
        return cls(torch.arange(len(sign)), torch.tensor(sign, dtype=torch.float32))

    @classmethod
    def cat(cls, parts: list[SignedPermutation]) -> SignedPermutation:
        """Blocks side by side, each acting on its own slice."""
        offsets = torch.cumsum(torch.tensor([0] + [len(p) for p in parts[:-1]]), 0)
        index = torch.cat([p.index + o for p, o in zip(parts, offsets, strict=True)])
        return cls(index, torch.cat([p.sign for p in parts]))

    def tile(self, frames: int) -> SignedPermutation:
        """The same map on each of ``frames`` consecutive blocks (a history, oldest first)."""
        return SignedPermutation.cat([self] * frames)

    def __len__(self) -> int:
        return len(self.index)

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        return x[..., self.index.to(x.device)] * self.sign.to(x.device, x.dtype)


def _mirror_leg(leg: str) -> str:
    return {"L": "R", "R": "L"}[leg[0]] + leg[1:]


LEG_SWAP = [LEGS.index(_mirror_leg(leg)) for leg in LEGS]
"""For each leg slot, the slot of its mirror image (``LEGS`` order)."""

JOINTS = SignedPermutation(
    torch.tensor([JOINT_NAMES.index(_mirror_leg(name)) for name in JOINT_NAMES]),
    torch.tensor([-1.0 if name.endswith("HAA") else 1.0 for name in JOINT_NAMES]),
)
"""12 joint values (positions relative to the symmetric default pose, velocities, torques)."""

VECTOR = SignedPermutation.signs(1.0, -1.0, 1.0)  # a polar vector: velocity, acceleration, gravity
AXIAL = SignedPermutation.signs(-1.0, 1.0, -1.0)  # an axial vector: angular velocity
PLANAR = SignedPermutation.signs(1.0, -1.0)  # a planar (x, y) vector
COMMAND = SignedPermutation.signs(1.0, -1.0, -1.0)  # (vx, vy, wz)
HEADING = SignedPermutation.signs(-1.0, 1.0)  # (sin, cos) of a relative yaw


def ring_reflection(points: tuple[int, ...] = RING_POINTS) -> torch.Tensor:
    """Index of each ring point's mirror image in ``height_scan.ring_pattern``: point k -> n - k."""
    index, start = [], 0
    for n in points:
        index += [start + (n - k) % n for k in range(n)]
        start += n
    return torch.tensor(index)


def foot_scan_mirror() -> SignedPermutation:
    """The 4 x 52 foot scan: the feet swap sides, every ring reflects."""
    ring = ring_reflection()
    per_foot = len(ring)
    index = torch.cat([LEG_SWAP[foot] * per_foot + ring for foot in range(len(LEGS))])
    return SignedPermutation(index, torch.ones(len(index)))


def map_mirror(cells: int) -> SignedPermutation:
    """A flattened ``cells x cells`` map (axis 0 forward, axis 1 left): its left axis reflects."""
    i, j = torch.meshgrid(torch.arange(cells), torch.arange(cells), indexing="ij")
    index = (i * cells + (cells - 1 - j)).flatten()
    return SignedPermutation(index, torch.ones(len(index)))


def force_directions_mirror() -> SignedPermutation:
    """Planar directions on the base and the four thighs (``LEGS`` order): the thighs swap sides."""
    slots = [0, *(1 + s for s in LEG_SWAP)]
    index = torch.tensor([2 * slot + axis for slot in slots for axis in (0, 1)])
    return SignedPermutation(index, PLANAR.sign.repeat(len(slots)))


def _fixed(mirror: SignedPermutation) -> Callable[[int], SignedPermutation]:
    return lambda dim: mirror


def _history(frame: SignedPermutation) -> Callable[[int], SignedPermutation]:
    return lambda dim: frame.tile(dim // len(frame))


TERM_MIRRORS: dict[Callable, Callable[[int], SignedPermutation]] = {
    obs.foot_scan: lambda dim: foot_scan_mirror(),
    obs.base_lin_vel: _fixed(VECTOR),
    obs.base_ang_vel: _fixed(AXIAL),
    nav_obs.base_acc_history: _history(VECTOR),
    obs.projected_gravity: _fixed(VECTOR),
    obs.joint_pos_rel: _fixed(JOINTS),
    obs.joint_vel: _fixed(JOINTS),
    nav_obs.joint_torque_history: _history(JOINTS),
    nav_obs.traversability_map: lambda dim: map_mirror(round(dim**0.5)),
    nav_obs.external_force_directions: lambda dim: force_directions_mirror(),
    nav_obs.last_nav_action: _fixed(COMMAND),
    nav_obs.target_position_b: _fixed(PLANAR),
    nav_obs.target_heading_b: _fixed(HEADING),
    nav_obs.time_left: _fixed(SignedPermutation.signs(1.0)),
    nav_obs.velocity_limit: _fixed(SignedPermutation.signs(1.0)),
}
"""Observation term function -> its mirror for the term's width (``ObsTerm.func``; module doc)."""


class LeftRightMirror:
    """Mirrors observation TensorDicts group by group, and navigation actions.

    ``groups`` maps each group to its ordered ``(term name, term function, dim)``; a term's scale
    and noise do not matter (the maps only reorder and negate).
    """

    def __init__(self, groups: dict[str, list[tuple[str, Callable, int]]]) -> None:
        self.groups: dict[str, SignedPermutation] = {}
        for group, terms in groups.items():
            parts = []
            for name, func, dim in terms:
                if func not in TERM_MIRRORS:
                    raise ValueError(
                        f"observation term {group}/{name} ({getattr(func, '__name__', func)}) has no left-right "
                        "mirror; add one to resnav.envs.mdp.mirror.TERM_MIRRORS"
                    )
                part = TERM_MIRRORS[func](dim)
                if len(part) != dim:
                    raise ValueError(f"the mirror of {group}/{name} has {len(part)} values, the term has {dim}")
                parts.append(part)
            self.groups[group] = SignedPermutation.cat(parts)

    def observations(self, obs_td: TensorDict) -> TensorDict:
        """Every group of ``obs_td`` mirrored (the groups this mirror knows; others are refused)."""
        names = list(obs_td.keys())  # iterating a TensorDict itself walks its batch dimension
        unknown = set(names) - set(self.groups)
        if unknown:
            raise KeyError(f"no mirror for observation groups {sorted(unknown)}; have {sorted(self.groups)}")
        return TensorDict(
            {g: self.groups[g](obs_td[g]) for g in names}, batch_size=obs_td.batch_size, device=obs_td.device
        )

    @staticmethod
    def actions(actions: torch.Tensor) -> torch.Tensor:
        """(vx, vy, wz) -> (vx, -vy, -wz)."""
        return COMMAND(actions)


def navigation_mirror(env) -> LeftRightMirror:
    """The mirror of a ``NavigationEnv``'s observation groups (its ``obs_groups`` managers)."""
    return LeftRightMirror(
        {
            name: [(term, group.cfgs[term].func, dim) for term, dim in group.dims.items()]
            for name, group in env.obs_groups.items()
        }
    )
