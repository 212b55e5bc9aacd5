"""Batched quaternion helpers in torch; quaternions are (w, x, y, z)."""

from __future__ import annotations

import torch


def quat_rotate(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Rotate vectors ``v`` [..., 3] by unit quaternions ``q`` [..., 4] (body to world)."""
    w, xyz = q[..., :1], q[..., 1:]
    t = 2.0 * torch.cross(xyz, v, dim=-1)
    return v + w * t + torch.cross(xyz, t, dim=-1)


def quat_rotate_inverse(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Rotate vectors ``v`` [..., 3] by the inverse of ``q`` [..., 4] (world to body)."""
    w, xyz = q[..., :1], q[..., 1:]
    t = 2.0 * torch.cross(xyz, v, dim=-1)
    return v - w * t + torch.cross(xyz, t, dim=-1)


def yaw_from_quat(q: torch.Tensor) -> torch.Tensor:
    """Heading angle [rad] of ``q`` [..., 4] about world z."""
    w, x, y, z = q.unbind(-1)
    return torch.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quat_from_yaw(yaw: torch.Tensor) -> torch.Tensor:
    """Quaternions [..., 4] of pure rotations by ``yaw`` about world z."""
    half = 0.5 * yaw
    zeros = torch.zeros_like(half)
    return torch.stack((torch.cos(half), zeros, zeros, torch.sin(half)), dim=-1)


def tilt_angle(projected_gravity_b: torch.Tensor) -> torch.Tensor:
    """Angle [rad] between the base z axis and world up, from the projected gravity [..., 3]."""
    return torch.acos(torch.clamp(-projected_gravity_b[..., 2], -1.0, 1.0))


def wrap_angle(angle: torch.Tensor) -> torch.Tensor:
    """Wrap angles to [-pi, pi)."""
    return torch.remainder(angle + torch.pi, 2 * torch.pi) - torch.pi


def yaw_frame_xy(xy_w: torch.Tensor, yaw: torch.Tensor) -> torch.Tensor:
    """Planar world vectors ``xy_w`` [N, ..., 2] in the yaw frames ``yaw`` [N] (x forward, y left)."""
    shape = (-1,) + (1,) * (xy_w.dim() - 2)
    c, s = torch.cos(yaw).view(shape), torch.sin(yaw).view(shape)
    x, y = xy_w[..., 0], xy_w[..., 1]
    return torch.stack([c * x + s * y, -s * x + c * y], dim=-1)
