"""MuJoCo on CPU threads: all envs stepped by one ``mujoco.rollout`` call per env step.

Each env is one full-physics state vector. A step hands the [N, nstate]
states and the [N, K, nu] held joint targets to the C rollout, which runs the
K substeps of every env on a thread pool (one ``MjData`` per thread) and
writes states and sensor readings of every substep into preallocated
arrays. The state tensors are views and casts of those arrays: there is no
Python loop over envs on the step path.

Every quantity is read from MJCF sensors (see ``resnav/robot/build_mjcf.py``)
or the state vector, so a GPU backend can produce the same ``SimState`` from
the same ``MjModel``.

Determinism: a rollout starts every env from its state vector with a zero
solver warm start, so an env's trajectory depends only on its own state and
targets: the batch equals stepping each env alone, bit for bit.
"""

from __future__ import annotations

import os

import mujoco
import numpy as np
import torch
from mujoco import rollout

from resnav.robot import CONTACT_BODIES, FOOT_SITES, JOINT_NAMES
from resnav.sim.backend import SimState
from resnav.utils.rotations import quat_rotate_inverse

_FULL = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)
_CTRL = int(mujoco.mjtState.mjSTATE_CTRL)
_GRAVITY_W = torch.tensor([0.0, 0.0, -1.0])


class MujocoCpuBackend:
    """A batch of ``num_envs`` robots of ``model`` on ``nthread`` CPU threads.

    ``max_joint_vel`` and ``max_base_vel`` bound what counts as a sane state:
    beyond them (or on NaN, or on a MuJoCo warning) an env is flagged
    ``unstable``, its numbers are zeroed in the returned state, and its
    simulation state is rolled back to the start of the step until the env
    layer resets it. Other envs are never affected.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        num_envs: int,
        nthread: int | None = None,
        max_joint_vel: float = 100.0,
        max_base_vel: float = 50.0,
        chunk_divisor: int = 4,
    ) -> None:
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        if model.nu != len(JOINT_NAMES):
            raise ValueError(f"model has {model.nu} actuators, expected {len(JOINT_NAMES)} (one per joint)")
        self.model = model
        self.num_envs = num_envs
        self.physics_dt = float(model.opt.timestep)
        self.nthread = min(nthread or os.cpu_count() or 1, num_envs)
        self.max_joint_vel = max_joint_vel
        self.max_base_vel = max_base_vel
        self._chunk_size = max(1, num_envs // (self.nthread * chunk_divisor))
        self._models = [model] * num_envs
        self._variants = [model]
        self._datas = [mujoco.MjData(model) for _ in range(self.nthread)]
        self._pool = rollout.Rollout(nthread=self.nthread if self.nthread > 1 else 0)
        self._scratch = mujoco.MjData(model)
        self._nstate = mujoco.mj_stateSize(model, _FULL)
        self._qpos = slice(1, 1 + model.nq)
        self._qvel = slice(1 + model.nq, 1 + model.nq + model.nv)
        self._sensor = _SensorLayout(model)

        # State vectors of all envs, initialised to the model's first keyframe (or qpos0).
        if model.nkey > 0:
            mujoco.mj_resetDataKeyframe(model, self._scratch, 0)
        else:
            mujoco.mj_resetData(model, self._scratch)
        mujoco.mj_forward(model, self._scratch)
        state = np.empty(self._nstate)
        mujoco.mj_getState(model, self._scratch, state, _FULL)
        self._state0 = np.tile(state, (num_envs, 1))
        self._substeps = 0
        self._allocate(1)
        self._ctrl[:] = self._scratch.ctrl
        self._states[:, 0] = self._state0
        self._sensordata[:, 0] = self._scratch.sensordata
        self._unstable = np.zeros(num_envs, dtype=bool)
        self._last = self._to_state(self._states[:, -1], self._sensordata[:, -1], self._sensordata)

    # ------------------------------------------------------------------ interface
    @property
    def state(self) -> SimState:
        return self._last

    def reset(
        self,
        env_ids: torch.Tensor,
        root_pos: torch.Tensor,
        root_quat: torch.Tensor,
        joint_pos: torch.Tensor,
        root_lin_vel: torch.Tensor | None = None,
        root_ang_vel: torch.Tensor | None = None,
        joint_vel: torch.Tensor | None = None,
    ) -> None:
        ids = self._check_ids(env_ids)
        n = len(ids)
        if n == 0:
            return
        root_pos = self._check(root_pos, (n, 3), "root_pos")
        quat = self._check(root_quat, (n, 4), "root_quat")
        norm = np.linalg.norm(quat, axis=1, keepdims=True)
        if (norm < 1e-6).any():
            raise ValueError("root_quat contains a zero quaternion")
        quat = quat / norm
        joint_pos = self._check(joint_pos, (n, len(JOINT_NAMES)), "joint_pos")
        lin = np.zeros((n, 3)) if root_lin_vel is None else self._check(root_lin_vel, (n, 3), "root_lin_vel")
        ang = np.zeros((n, 3)) if root_ang_vel is None else self._check(root_ang_vel, (n, 3), "root_ang_vel")
        qd = np.zeros((n, len(JOINT_NAMES))) if joint_vel is None else self._check(joint_vel, (n, 12), "joint_vel")

        states = self._state0[ids]
        states[:, 0] = 0.0  # time
        qpos = states[:, self._qpos]
        qpos[:, :3], qpos[:, 3:7], qpos[:, 7:] = root_pos, quat, joint_pos
        qvel = states[:, self._qvel]
        qvel[:, :3] = lin
        qvel[:, 3:6] = _world_to_body(quat, ang)
        qvel[:, 6:] = qd
        states[:, self._qpos], states[:, self._qvel] = qpos, qvel
        self._state0[ids] = states
        self._unstable[ids] = False
        self._refresh(ids, ctrl=joint_pos)

    def write_root_velocity(self, env_ids: torch.Tensor, lin_vel_w: torch.Tensor, ang_vel_w: torch.Tensor) -> None:
        ids = self._check_ids(env_ids)
        n = len(ids)
        if n == 0:
            return
        lin = self._check(lin_vel_w, (n, 3), "lin_vel_w")
        ang = self._check(ang_vel_w, (n, 3), "ang_vel_w")
        quat = self._state0[ids, self._qpos][:, 3:7]
        qv0 = self._qvel.start
        self._state0[ids, qv0 : qv0 + 3] = lin
        self._state0[ids, qv0 + 3 : qv0 + 6] = _world_to_body(quat, ang)

    def set_model_variants(self, variants: list[mujoco.MjModel]) -> None:
        """Register physics variants of the model (see ``resnav.sim.randomization``)."""
        for variant in variants:
            if variant.nq != self.model.nq or variant.nsensordata != self.model.nsensordata:
                raise ValueError("a model variant differs in size from the backend's model")
        self._variants = list(variants)

    def assign_model_variant(self, env_ids: torch.Tensor, variant_ids: torch.Tensor) -> None:
        """Simulate ``env_ids`` with the registered variants ``variant_ids`` from their next step on."""
        ids = self._check_ids(env_ids)
        choice = torch.as_tensor(variant_ids).cpu().long().numpy().reshape(-1)
        if choice.shape != ids.shape or (choice.size and not 0 <= choice.min() <= choice.max() < len(self._variants)):
            raise ValueError(f"variant_ids must be {len(ids)} indices in [0, {len(self._variants)})")
        for env, variant in zip(ids.tolist(), choice.tolist(), strict=True):
            self._models[env] = self._variants[variant]

    def step(self, joint_targets: torch.Tensor, substeps: int) -> SimState:
        if substeps < 1:
            raise ValueError(f"substeps must be >= 1, got {substeps}")
        if joint_targets.shape != (self.num_envs, len(JOINT_NAMES)):
            raise ValueError(
                f"joint_targets must have shape ({self.num_envs}, {len(JOINT_NAMES)}), got {tuple(joint_targets.shape)}"
            )
        targets = joint_targets.detach().to("cpu", torch.float64).numpy()
        if not np.isfinite(targets).all():
            raise ValueError("joint_targets contains NaN or inf")
        self.rollout_raw(targets, substeps, advance=False)
        self._last = self._extract()
        return self._last

    def physics_state(self, env_id: int) -> tuple[mujoco.MjModel, np.ndarray]:
        """The model and full-physics state vector of one env (for rendering with ``mj_setState``)."""
        self._check_ids(torch.tensor([env_id]))
        return self._models[env_id], self._state0[env_id].copy()

    # ------------------------------------------------------------------ internals
    def rollout_raw(self, targets: np.ndarray, substeps: int, advance: bool = True) -> None:
        """Run the C rollout of all envs from their state vectors under ``targets`` [N, 12] (float64).

        With ``advance`` the state vectors move to the last substep unchecked: the
        benchmark's raw-physics path, without extraction or instability checks.
        """
        if substeps != self._substeps:
            self._allocate(substeps)
        self._ctrl[:] = targets[:, None, :]
        self._pool.rollout(
            self._models,
            self._datas,
            self._state0,
            self._ctrl,
            control_spec=_CTRL,
            skip_checks=True,
            nstep=substeps,
            state=self._states,
            sensordata=self._sensordata,
            chunk_size=self._chunk_size,
        )
        if advance:
            self._state0[:] = self._states[:, -1]

    def _allocate(self, substeps: int) -> None:
        n, m = self.num_envs, self.model
        self._substeps = substeps
        self._ctrl = np.zeros((n, substeps, m.nu))
        self._states = np.zeros((n, substeps, self._nstate))
        self._sensordata = np.zeros((n, substeps, m.nsensordata))

    def _extract(self) -> SimState:
        """Turn the rollout's output arrays into a ``SimState``; advance the state vectors."""
        last_state = self._states[:, -1]
        last_sensor = self._sensordata[:, -1]
        # A MuJoCo warning freezes an env's rollout from that substep on: its clock stops.
        expected_time = self._state0[:, 0] + self._substeps * self.physics_dt
        frozen = last_state[:, 0] < expected_time - 0.5 * self.physics_dt
        finite = np.isfinite(last_state).all(axis=1) & np.isfinite(self._sensordata).all(axis=(1, 2))
        qvel = np.abs(np.nan_to_num(last_state[:, self._qvel], nan=np.inf))
        exploded = (qvel[:, 6:] > self.max_joint_vel).any(axis=1) | (qvel[:, :6] > self.max_base_vel).any(axis=1)
        bad = frozen | ~finite | exploded
        good = ~bad
        self._state0[good] = last_state[good]  # bad envs keep their pre-step state until reset
        self._unstable |= bad
        return self._to_state(last_state, last_sensor, self._sensordata)

    def _to_state(self, last_state: np.ndarray, last_sensor: np.ndarray, sensor_hist: np.ndarray) -> SimState:
        s = self._sensor
        sensor = torch.from_numpy(np.nan_to_num(last_sensor.astype(np.float32), nan=0.0, posinf=0.0, neginf=0.0))
        hist = torch.from_numpy(
            np.nan_to_num(sensor_hist[:, :, s.hist].astype(np.float32), nan=0.0, posinf=0.0, neginf=0.0)
        )
        qstate = torch.from_numpy(np.nan_to_num(last_state.astype(np.float32), nan=0.0, posinf=0.0, neginf=0.0))
        unstable = torch.from_numpy(self._unstable.copy())
        if unstable.any():
            sensor[unstable] = 0.0
            hist[unstable] = 0.0
            qstate[unstable] = 0.0
            sensor[unstable, s.base_quat.start] = 1.0
        quat = sensor[:, s.base_quat]
        n = self.num_envs
        return SimState(
            base_pos_w=sensor[:, s.base_pos],
            base_quat_w=quat,
            base_lin_vel_w=sensor[:, s.base_lin_vel_w],
            base_ang_vel_w=sensor[:, s.base_ang_vel_w],
            base_lin_vel_b=sensor[:, s.base_lin_vel_b],
            base_ang_vel_b=sensor[:, s.gyro],
            projected_gravity_b=quat_rotate_inverse(quat, _GRAVITY_W.expand(n, 3)),
            joint_pos=qstate[:, self._qpos][:, 7:],
            joint_vel=qstate[:, self._qvel][:, 6:],
            joint_torque=hist[:, :, s.hist_torque],
            imu_acc=hist[:, :, s.hist_acc],
            foot_pos_w=sensor[:, s.foot_pos].view(n, len(FOOT_SITES), 3),
            # MuJoCo's contact sensor reports the force body1 exerts; we report the force acting on it.
            contact_force_w=-sensor[:, s.contact].view(n, len(CONTACT_BODIES), 3),
            contact_peak=hist[:, :, s.hist_contact].unflatten(2, (len(CONTACT_BODIES), 3)).norm(dim=-1).amax(dim=1),
            unstable=unstable,
        )

    def _refresh(self, ids: np.ndarray, ctrl: np.ndarray) -> None:
        """Recompute sensors of freshly written envs (a loop, but only over the envs just reset)."""
        d = self._scratch
        for row, env in enumerate(ids):
            m = self._models[env]
            mujoco.mj_setState(m, d, self._state0[env], _FULL)
            d.ctrl[:] = ctrl[row]
            mujoco.mj_forward(m, d)
            self._states[env, :] = self._state0[env]
            self._sensordata[env, :] = d.sensordata
        self._last = self._to_state(self._states[:, -1], self._sensordata[:, -1], self._sensordata)

    def _check_ids(self, env_ids: torch.Tensor) -> np.ndarray:
        ids = torch.as_tensor(env_ids).detach().cpu().long().numpy().reshape(-1)
        if ids.size and (ids.min() < 0 or ids.max() >= self.num_envs):
            raise ValueError(f"env_ids must lie in [0, {self.num_envs}), got range [{ids.min()}, {ids.max()}]")
        return ids

    @staticmethod
    def _check(value: torch.Tensor, shape: tuple[int, int], name: str) -> np.ndarray:
        array = torch.as_tensor(value).detach().cpu().to(torch.float64).numpy()
        if array.shape != shape:
            raise ValueError(f"{name} must have shape {shape}, got {array.shape}")
        if not np.isfinite(array).all():
            raise ValueError(f"{name} contains NaN or inf")
        return array


class _SensorLayout:
    """Slices of ``sensordata`` for each quantity, resolved once from sensor names."""

    def __init__(self, model: mujoco.MjModel) -> None:
        def block(names: list[str]) -> slice:
            ids = [model.sensor(name).id for name in names]
            start = int(model.sensor_adr[ids[0]])
            stop = int(model.sensor_adr[ids[-1]] + model.sensor_dim[ids[-1]])
            if stop - start != sum(int(model.sensor_dim[i]) for i in ids):
                raise ValueError(f"sensors {names[0]}..{names[-1]} are not contiguous in the model")
            return slice(start, stop)

        self.base_pos = block(["base_pos"])
        self.base_quat = block(["base_quat"])
        self.base_lin_vel_w = block(["base_lin_vel_w"])
        self.base_ang_vel_w = block(["base_ang_vel_w"])
        self.base_lin_vel_b = block(["base_lin_vel_b"])
        self.gyro = block(["imu_gyro"])
        acc = block(["imu_acc"])
        self.foot_pos = block([f"{site}_pos" for site in FOOT_SITES])
        torque = block([f"{joint}_torque" for joint in JOINT_NAMES])
        self.contact = block([f"{body}_contact" for body in CONTACT_BODIES])
        # Per-substep quantities are gathered into one small history array.
        self.hist = np.r_[torque, acc, self.contact]
        self.hist_torque = slice(0, torque.stop - torque.start)
        self.hist_acc = slice(self.hist_torque.stop, self.hist_torque.stop + 3)
        self.hist_contact = slice(self.hist_acc.stop, self.hist_acc.stop + self.contact.stop - self.contact.start)


def _world_to_body(quat: np.ndarray, vec_w: np.ndarray) -> np.ndarray:
    q = torch.from_numpy(np.ascontiguousarray(quat))
    v = torch.from_numpy(np.ascontiguousarray(vec_w))
    return quat_rotate_inverse(q, v).numpy()
