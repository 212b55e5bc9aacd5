"""The actor observation from plain robot-state inputs: the contract a robot-side node fills.

A robot node (e.g. ROS 2) calls, for one robot:

- ``push_joint_torques(tau)`` every physics period (``Rates.physics_dt``, 5 ms): measured joint
  torques [12] in N m, joint order ``PolicyMetadata.joint_names``;
- ``push_imu(acc)`` every locomotion period (``Rates.loco_dt``, 20 ms): accelerometer specific
  force [3] in m/s^2, base frame (x forward, y left, z up; about +9.81 z at rest);
- ``assemble(RobotInputs)`` every navigation period (``Rates.nav_dt``, 100 ms), then runs the
  policy and calls ``record_action(action)`` with the action it sent;
- ``reset()`` at the start of a mission (new goal), with the policy's recurrent state.

Frames: "odom" is any gravity-aligned world frame (z up) in which the base pose, the feet, the
elevation grid and the goal are all expressed; "base" is the robot's base frame. Terms are computed
as the env's (``resnav.envs.mdp``) and scaled as ``PolicyMetadata.groups`` says; no noise is added.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from resnav.deploy.layout import PolicyMetadata


@dataclass
class ElevationGrid:
    """A height map in the odom frame: ``heights[i, j]`` [m] at x = origin[0] + i * resolution,
    y = origin[1] + j * resolution (axis 0 along x). It must cover every foot by the outer scan ring
    (0.48 m); cells may be NaN where unobserved, but not under a scan point's 4 neighbours."""

    heights: np.ndarray  # [nx, ny] m
    resolution: float  # m per cell
    origin: tuple[float, float]  # odom xy of cell (0, 0) [m]


@dataclass
class RobotInputs:
    """One robot's state at a navigation step (units SI; shapes as commented)."""

    base_pos: np.ndarray  # [3] m, odom
    base_quat: np.ndarray  # [4] (w, x, y, z) base -> odom
    base_lin_vel: np.ndarray  # [3] m/s, base frame (state estimator)
    base_ang_vel: np.ndarray  # [3] rad/s, base frame (gyro)
    joint_pos: np.ndarray  # [12] rad, ``joint_names`` order
    joint_vel: np.ndarray  # [12] rad/s
    foot_pos: np.ndarray  # [4, 3] m, odom, ``foot_names`` order (foot contact point)
    elevation: ElevationGrid  # perceived terrain around the robot, for the foot height scan
    traversability: np.ndarray  # [cells, cells] in [0, 1] (1 free), base yaw frame, axis 0 forward, 1 left
    target_pos: np.ndarray  # [2] (or [3]) m, odom
    target_yaw: float  # rad, odom
    time_left: float  # s until the mission deadline
    velocity_limit: float  # m/s planar speed limit


def _vector(name: str, value: np.ndarray | float, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as float64 of ``shape``, or ``ValueError`` naming the input."""
    array = np.asarray(value, dtype=np.float64)
    if array.shape != shape:
        raise ValueError(f"RobotInputs.{name} must have shape {list(shape)}, got {list(array.shape)}")
    if not np.isfinite(array).all():
        raise ValueError(f"RobotInputs.{name} has non-finite values: {array.tolist()}")
    return array


def _quat_rotate_inverse(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    w, xyz = q[0], q[1:]
    t = 2.0 * np.cross(xyz, v)
    return v - w * t + np.cross(xyz, t)


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


class ObservationAssembler:
    """Builds the actor's observation groups ``{group: float32 [D]}`` from ``RobotInputs`` and the
    histories it keeps (accelerations, torques, previous action); one instance per robot."""

    def __init__(self, metadata: PolicyMetadata) -> None:
        self.meta = metadata
        self.joint_offset = np.asarray(metadata.default_joint_pos, dtype=np.float64)
        rings = []
        for n, r in zip(metadata.scan_ring_points, metadata.scan_ring_radii, strict=True):
            a = np.arange(n) * (2.0 * math.pi / n)
            rings.append(np.stack([r * np.cos(a), r * np.sin(a)], axis=-1))
        self.scan_pattern = np.concatenate(rings)  # [52, 2] yaw frame
        self.terms = {name: getattr(self, f"_{name}", None) for name in self._term_funcs()}
        unknown = sorted(k for k, fn in self.terms.items() if fn is None)
        if unknown:
            raise ValueError(f"the assembler cannot compute observation terms {unknown}")
        self.reset()

    def _term_funcs(self) -> set[str]:
        return {t.func for terms in self.meta.groups.values() for t in terms}

    # ------------------------------------------------------------------ histories
    def reset(self) -> None:
        """Forget the histories (start of a mission): torques 0, previous action 0, no IMU sample."""
        rates = self.meta.rates
        self.acc_history = np.zeros((rates.acc_frames, 3))
        self.torque_history = np.zeros((rates.torque_frames, len(self.meta.joint_names)))
        self.last_action = np.zeros(len(self.meta.action_names))
        self._imu_seen = False

    def push_imu(self, acc: np.ndarray) -> None:
        """One accelerometer sample [3] (m/s^2, base frame) per locomotion period; the first after
        ``reset`` fills the whole history (as the env does at an episode start)."""
        acc = _vector("imu acc", acc, (3,))
        if not self._imu_seen:
            self.acc_history[:] = acc
            self._imu_seen = True
        else:
            self.acc_history = np.concatenate([self.acc_history[1:], acc[None]])

    def push_joint_torques(self, torques: np.ndarray) -> None:
        """One joint torque sample [12] (N m) per physics period."""
        torques = _vector("joint torques", torques, (len(self.meta.joint_names),))
        self.torque_history = np.concatenate([self.torque_history[1:], torques[None]])

    def record_action(self, action: np.ndarray) -> None:
        """The action the policy sent (raw; clipped here as the env clips it)."""
        action = _vector("action", action, (len(self.meta.action_names),))
        self.last_action = np.clip(action, -self.meta.action_clip, self.meta.action_clip)

    # ------------------------------------------------------------------ observation
    def assemble(self, inputs: RobotInputs) -> dict[str, np.ndarray]:
        """The actor observation groups for ``inputs``; ``ValueError`` names a malformed input."""
        if not self._imu_seen:
            raise ValueError("no IMU sample since reset(); call push_imu() every locomotion period")
        s = self._checked(inputs)
        groups = {}
        for group, specs in self.meta.groups.items():
            parts = []
            for spec in specs:
                value = self.terms[spec.func](s, **spec.params) * spec.scale
                if spec.clip is not None:
                    value = np.clip(value, -spec.clip, spec.clip)
                if value.shape != (spec.dim,):
                    raise ValueError(f"term {spec.name!r} gave {value.shape[0]} values, the policy expects {spec.dim}")
                parts.append(value)
            groups[group] = np.concatenate(parts).astype(np.float32)
        return groups

    def _checked(self, inputs: RobotInputs) -> dict:
        n_joints, cells = len(self.meta.joint_names), self.meta.map_cells
        quat = _vector("base_quat", inputs.base_quat, (4,))
        norm = float(np.linalg.norm(quat))
        if abs(norm - 1.0) > 1e-3:
            raise ValueError(f"RobotInputs.base_quat must be a unit quaternion (w, x, y, z), got norm {norm:.4f}")
        quat = quat / norm
        w, x, y, z = quat
        s = {
            "base_pos": _vector("base_pos", inputs.base_pos, (3,)),
            "quat": quat,
            "yaw": math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)),
            "lin_vel": _vector("base_lin_vel", inputs.base_lin_vel, (3,)),
            "ang_vel": _vector("base_ang_vel", inputs.base_ang_vel, (3,)),
            "joint_pos": _vector("joint_pos", inputs.joint_pos, (n_joints,)),
            "joint_vel": _vector("joint_vel", inputs.joint_vel, (n_joints,)),
            "foot_pos": _vector("foot_pos", inputs.foot_pos, (len(self.meta.foot_names), 3)),
            "traversability": _vector("traversability", inputs.traversability, (cells, cells)),
            "target_pos": _vector("target_pos", np.asarray(inputs.target_pos)[:2], (2,)),
            "target_yaw": float(_vector("target_yaw", inputs.target_yaw, ())),
            "time_left": float(_vector("time_left", inputs.time_left, ())),
            "velocity_limit": float(_vector("velocity_limit", inputs.velocity_limit, ())),
            "elevation": inputs.elevation,
        }
        if not ((s["traversability"] >= 0.0) & (s["traversability"] <= 1.0)).all():
            raise ValueError("RobotInputs.traversability must lie in [0, 1] (1 = free)")
        return s

    # ------------------------------------------------------------------ terms (names of resnav.envs.mdp)
    def _foot_scan(self, s: dict, perceived: bool = True, clip: float = 1.0) -> np.ndarray:
        c, sn = math.cos(s["yaw"]), math.sin(s["yaw"])
        px, py = self.scan_pattern[:, 0], self.scan_pattern[:, 1]
        offset = np.stack([c * px - sn * py, sn * px + c * py], axis=-1)
        points = s["foot_pos"][:, None, :2] + offset[None]  # [4, 52, 2]
        heights = _bilinear(s["elevation"], points.reshape(-1, 2), self.meta.foot_names)
        foot_z = np.repeat(s["foot_pos"][:, 2], len(self.scan_pattern))
        return np.clip(heights - foot_z, -clip, clip)

    def _base_lin_vel(self, s: dict) -> np.ndarray:
        return s["lin_vel"]

    def _base_ang_vel(self, s: dict) -> np.ndarray:
        return s["ang_vel"]

    def _base_acc_history(self, s: dict) -> np.ndarray:
        return self.acc_history.reshape(-1)

    def _projected_gravity(self, s: dict) -> np.ndarray:
        return _quat_rotate_inverse(s["quat"], np.array([0.0, 0.0, -1.0]))

    def _joint_pos_rel(self, s: dict) -> np.ndarray:
        return s["joint_pos"] - self.joint_offset

    def _joint_vel(self, s: dict) -> np.ndarray:
        return s["joint_vel"]

    def _joint_torque_history(self, s: dict) -> np.ndarray:
        return self.torque_history.reshape(-1)

    def _traversability_map(self, s: dict, perceived: bool = True) -> np.ndarray:
        return s["traversability"].reshape(-1)

    def _last_nav_action(self, s: dict) -> np.ndarray:
        return self.last_action

    def _target_position_b(self, s: dict) -> np.ndarray:
        d = s["target_pos"] - s["base_pos"][:2]
        c, sn = math.cos(s["yaw"]), math.sin(s["yaw"])
        return np.array([c * d[0] + sn * d[1], -sn * d[0] + c * d[1]])

    def _target_heading_b(self, s: dict) -> np.ndarray:
        e = _wrap(s["target_yaw"] - s["yaw"])
        return np.array([math.sin(e), math.cos(e)])

    def _time_left(self, s: dict) -> np.ndarray:
        return np.array([s["time_left"]])

    def _velocity_limit(self, s: dict) -> np.ndarray:
        return np.array([s["velocity_limit"]])


def _bilinear(grid: ElevationGrid, xy: np.ndarray, foot_names: tuple[str, ...]) -> np.ndarray:
    """Heights at odom points ``xy`` [M, 2] (foot by foot); ``ValueError`` off the grid or on NaN."""
    heights = np.asarray(grid.heights, dtype=np.float64)
    if heights.ndim != 2 or min(heights.shape) < 2:
        raise ValueError(f"ElevationGrid.heights must be 2-D with at least 2 x 2 cells, got {list(heights.shape)}")
    if not grid.resolution > 0:
        raise ValueError(f"ElevationGrid.resolution must be positive, got {grid.resolution}")
    nx, ny = heights.shape
    fx = (xy[:, 0] - grid.origin[0]) / grid.resolution
    fy = (xy[:, 1] - grid.origin[1]) / grid.resolution
    per_foot = len(xy) // len(foot_names)
    outside = (fx < 0) | (fx > nx - 1) | (fy < 0) | (fy > ny - 1)
    if outside.any():
        foot = foot_names[int(np.flatnonzero(outside)[0]) // per_foot]
        (x0, y0), res = grid.origin, grid.resolution
        raise ValueError(
            f"the scan around {foot} leaves the elevation grid (x {x0:.2f}..{x0 + (nx - 1) * res:.2f}, "
            f"y {y0:.2f}..{y0 + (ny - 1) * res:.2f} m); centre a larger grid on the robot"
        )
    ix = np.minimum(np.floor(fx), nx - 2).astype(np.int64)
    iy = np.minimum(np.floor(fy), ny - 2).astype(np.int64)
    tx, ty = fx - ix, fy - iy
    v00, v01 = heights[ix, iy], heights[ix, iy + 1]
    v10, v11 = heights[ix + 1, iy], heights[ix + 1, iy + 1]
    lo = v00 + ty * (v01 - v00)
    hi = v10 + ty * (v11 - v10)
    out = lo + tx * (hi - lo)
    unknown = ~np.isfinite(out)
    if unknown.any():
        foot = foot_names[int(np.flatnonzero(unknown)[0]) // per_foot]
        raise ValueError(f"the elevation grid is unknown (NaN) under the scan around {foot}")
    return out
