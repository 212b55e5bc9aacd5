"""The locally reactive controller: the Planner's motion policies on the fields, one robot at a time.

All vectors are in the robot's yaw frame (x forward, y left). ``u`` is the unit gradient of a
field pointing downhill: towards the goal on the geodesic field, towards obstacles on the SDF.

- geodesic goal ``a = k u`` and geodesic heading ``a_wz = k atan2(u_y, u_x)``, on far from the goal;
- goal position ``a = k p_goal`` and orientation ``a_wz = k yaw_error``, on near the goal;
- damping ``a = -k q'`` on the whole twist, constant metric;
- at each obstacle control point, with ``d = max(sdf - inflation r, d_min)`` and ``v`` the point's
  velocity: SDF obstacle ``a = -(k / d) (u . v) u`` and obstacle damping ``a = -(k / d) u``, both
  with the metric ``act(d) u u^T``.

The combined acceleration, times ``integration_time``, is the velocity command; its planar part
is scaled down to keep each axis within the limit, and ``wz`` is clipped.
"""

from __future__ import annotations

import numpy as np

from resnav.planner.config import RmpConfig, TermConfig
from resnav.planner.fields import Fields
from resnav.planner.rmp import (
    CENTRE_JACOBIAN,
    HEADING_JACOBIAN,
    TWIST_JACOBIAN,
    Rmp,
    activation,
    combine,
    point_jacobians,
)

_CENTRE = np.zeros((1, 2))


def _weights(terms: tuple[TermConfig, ...], x: np.ndarray) -> np.ndarray:
    """Metric scales [B] ``weight * act(x)`` of ``terms`` at their distances ``x`` [B]."""
    return np.array([t.weight * float(activation(xi, t.metric)) for t, xi in zip(terms, x, strict=True)])


class RmpController:
    """Velocity commands (vx, vy, wz) from the fields, the goal and the base twist."""

    def __init__(self, cfg: RmpConfig | None = None) -> None:
        self.cfg = cfg or RmpConfig()
        self.points = np.asarray(self.cfg.obstacle_points, dtype=np.float64).reshape(-1, 2)
        jac = point_jacobians(self.points)
        self._point_jacobian = jac
        self._obstacle_jacobian = np.concatenate([jac, jac])  # both obstacle terms at every point
        self._centre_jacobian = np.repeat(CENTRE_JACOBIAN, 2, axis=0)
        self._heading_jacobian = np.repeat(HEADING_JACOBIAN, 2, axis=0)

    def policies(self, fields: Fields, goal_xy: np.ndarray, yaw_error: float, twist: np.ndarray) -> list[Rmp]:
        """The motion policies at this state, grouped by task space (see the module docstring)."""
        cfg = self.cfg
        dist = float(np.hypot(goal_xy[0], goal_xy[1]))
        _, grad = fields.sample("geodesic", _CENTRE)
        u = -grad[0]
        heading = float(np.arctan2(u[1], u[0])) if u.any() else 0.0
        far, near = (cfg.geodesic_goal, cfg.goal_position), (cfg.geodesic_heading, cfg.goal_orientation)
        centre = Rmp(
            np.stack([far[0].gain * u, far[1].gain * goal_xy]),
            _weights(far, np.array([dist, dist]))[:, None, None] * np.eye(2),
            self._centre_jacobian,
        )
        turn = Rmp(
            np.array([[near[0].gain * heading], [near[1].gain * yaw_error]]),
            _weights(near, np.array([dist, dist]))[:, None, None],
            self._heading_jacobian,
        )
        damping = Rmp(
            (-cfg.damping.gain * twist)[None],
            _weights((cfg.damping,), np.zeros(1))[:, None, None] * np.eye(3)[None],
            TWIST_JACOBIAN,
        )

        sdf, grad = fields.sample("sdf", self.points)
        u = -grad  # [P, 2] towards the nearest obstacle
        d = np.maximum(sdf - cfg.inflation * cfg.obstacle_radius, cfg.min_distance)
        v = self._point_jacobian @ twist  # [P, 2] velocity of each control point
        projector = u[:, :, None] * u[:, None, :]
        repel, damp = cfg.sdf_obstacle, cfg.sdf_obstacle_damping
        scale = np.concatenate([repel.weight * activation(d, repel.metric), damp.weight * activation(d, damp.metric)])
        obstacles = Rmp(
            np.concatenate([-(repel.gain / d * (u * v).sum(-1))[:, None] * u, -(damp.gain / d)[:, None] * u]),
            scale[:, None, None] * np.concatenate([projector, projector]),
            self._obstacle_jacobian,
        )
        return [centre, turn, damping, obstacles]

    def __call__(
        self, fields: Fields, goal_xy: np.ndarray, yaw_error: float, twist: np.ndarray, max_lin_vel: float | None = None
    ) -> np.ndarray:
        """Command [3] for the goal at ``goal_xy`` [2] (yaw frame), ``yaw_error`` and base ``twist`` [3]."""
        cfg = self.cfg
        goal_xy = np.asarray(goal_xy, dtype=np.float64)
        twist = np.asarray(twist, dtype=np.float64)
        if np.hypot(goal_xy[0], goal_xy[1]) < cfg.goal_distance_tol and abs(yaw_error) < cfg.goal_yaw_tol:
            return np.zeros(3)
        cmd = combine(self.policies(fields, goal_xy, yaw_error, twist)) * cfg.integration_time
        lim = cfg.max_lin_vel if max_lin_vel is None else min(cfg.max_lin_vel, max_lin_vel)
        cmd[:2] *= min(1.0, max(lim, 0.0) / max(float(np.abs(cmd[:2]).max()), 1e-12))
        cmd[2] = np.clip(cmd[2], -cfg.max_ang_vel, cfg.max_ang_vel)
        return cmd
