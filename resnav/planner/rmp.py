"""Riemannian motion policies in SE(2) and their metric-weighted combination.

A motion policy (``Rmp``) asks for an acceleration ``a`` in a task space reached from the base
twist ``q' = (vx, vy, wz)`` through a Jacobian ``J`` (``x' = J q'``), with a metric ``M`` saying
how much each task direction matters. The combined base acceleration minimises
``sum_i |J_i q'' - a_i|^2_{M_i}``, i.e. solves the 3 x 3 system
``(sum_i J_i^T M_i J_i) q'' = sum_i J_i^T M_i a_i``.

Task spaces: the base centre (J = [I 0]), the heading (J = [0 0 1]), the whole twist (J = I)
and a body point p (J = [[1, 0, -p_y], [0, 1, p_x]], the velocity of p under the twist).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from resnav.planner.config import MetricConfig

CENTRE_JACOBIAN = np.array([[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]])
HEADING_JACOBIAN = np.array([[[0.0, 0.0, 1.0]]])
TWIST_JACOBIAN = np.eye(3)[None]


@dataclass
class Rmp:
    """B motion policies of one kind: accelerations [B, k], metrics [B, k, k], Jacobians [B, k, 3]."""

    accel: np.ndarray
    metric: np.ndarray
    jacobian: np.ndarray


def activation(x: np.ndarray | float, cfg: MetricConfig) -> np.ndarray:
    """The scalar metric activation of ``cfg`` at ``x``, floored at ``cfg.floor``."""
    x = np.asarray(x, dtype=np.float64)
    if cfg.kind == "constant":
        act = np.ones_like(x)
    else:
        act = 1.0 / (1.0 + np.exp(-cfg.steepness * (x - cfg.offset)))
        if cfg.kind == "inverse_logistic":
            act = 1.0 - act
    return np.maximum(act, cfg.floor)


def point_jacobians(points: np.ndarray) -> np.ndarray:
    """Jacobians [P, 2, 3] from the base twist to the planar velocity of body ``points`` [P, 2]."""
    jac = np.zeros((len(points), 2, 3))
    jac[:, 0, 0] = jac[:, 1, 1] = 1.0
    jac[:, 0, 2] = -points[:, 1]
    jac[:, 1, 2] = points[:, 0]
    return jac


def combine(rmps: Sequence[Rmp]) -> np.ndarray:
    """Base acceleration [3] minimising the metric-weighted squared errors of all ``rmps``."""
    lhs = np.zeros((3, 3))
    rhs = np.zeros(3)
    for rmp in rmps:
        jtm = rmp.jacobian.transpose(0, 2, 1) @ rmp.metric  # J^T M [B, 3, k]
        lhs += (jtm @ rmp.jacobian).sum(0)
        rhs += (jtm @ rmp.accel[..., None]).sum(0)[:, 0]
    try:
        return np.linalg.solve(lhs, rhs)
    except np.linalg.LinAlgError:  # no policy constrains some direction (e.g. no damping)
        return np.linalg.lstsq(lhs, rhs, rcond=None)[0]
