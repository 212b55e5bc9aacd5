"""onnxruntime inference of an exported navigation policy: one robot per call, state kept by the caller
(``OnnxPolicy``) or per env (``OnnxNavigator``, the ``Navigator`` of evaluation)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import onnxruntime as ort
import torch

from resnav.deploy.layout import METADATA_KEY, PolicyMetadata
from resnav.envs.mdp.nav_commands import locomotion_command
from resnav.navigators.base import NavBatch

State = tuple[np.ndarray, np.ndarray] | None  # (h, c) of a recurrent policy, each [layers, 1, hidden]


def cpu_session(path: Path | str, threads: int = 1) -> ort.InferenceSession:
    """An onnxruntime CPU session on ``threads`` intra-op threads, no inter-op parallelism."""
    options = ort.SessionOptions()
    options.intra_op_num_threads = threads
    options.inter_op_num_threads = 1
    options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    return ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])


class OnnxPolicy:
    """An exported policy: ``step(obs, state) -> (action [3], new state)``, batch 1.

    Inputs are checked before the graph runs (every group present, of its width, finite; the
    state of its shape): a malformed input raises ``ValueError`` and yields no action.
    """

    def __init__(self, path: Path | str, threads: int = 1) -> None:
        self.path = Path(path)
        self.session = cpu_session(self.path, threads)
        props = self.session.get_modelmeta().custom_metadata_map
        if METADATA_KEY not in props:
            raise ValueError(f"{self.path} has no '{METADATA_KEY}' metadata; export it with `resnav export`")
        self.metadata = PolicyMetadata.from_json(props[METADATA_KEY])
        self.group_dims = self.metadata.group_dims()
        expected = list(self.group_dims) + (["h_in", "c_in"] if self.metadata.recurrent else [])
        names = [i.name for i in self.session.get_inputs()]
        if names != expected:
            raise ValueError(f"{self.path} has inputs {names}; its metadata describes {expected}")
        self.state_shape = tuple(self.metadata.state_shape)

    def initial_state(self) -> State:
        """Zero LSTM state (start of an episode), or None for a feed-forward policy."""
        if not self.metadata.recurrent:
            return None
        return np.zeros(self.state_shape, np.float32), np.zeros(self.state_shape, np.float32)

    def check(self, obs: Mapping[str, np.ndarray | torch.Tensor]) -> dict[str, np.ndarray]:
        """The graph's group inputs [1, D] float32, or ``ValueError`` naming the bad group."""
        missing = set(self.group_dims) - set(obs)
        if missing:
            raise ValueError(f"observation lacks groups {sorted(missing)}; the policy reads {list(self.group_dims)}")
        feed = {}
        for group, dim in self.group_dims.items():
            value = obs[group]
            value = value.detach().cpu().numpy() if isinstance(value, torch.Tensor) else np.asarray(value)
            if value.shape not in ((dim,), (1, dim)):
                raise ValueError(f"observation group {group!r} must be [{dim}] or [1, {dim}], got {list(value.shape)}")
            bad = np.flatnonzero(~np.isfinite(value))
            if bad.size:
                raise ValueError(f"observation group {group!r} has non-finite values at indices {bad[:8].tolist()}")
            feed[group] = value.reshape(1, dim).astype(np.float32, copy=False)
        return feed

    def _check_state(self, state: State) -> dict[str, np.ndarray]:
        if not self.metadata.recurrent:
            return {}
        if state is None or len(state) != 2:
            raise ValueError("a recurrent policy needs state = (h, c); start from initial_state()")
        for name, value in zip(("h_in", "c_in"), state, strict=True):
            if value.shape != self.state_shape or not np.isfinite(value).all():
                raise ValueError(f"{name} must be finite and {list(self.state_shape)}, got {list(value.shape)}")
        return {"h_in": state[0], "c_in": state[1]}

    def locomotion_command(self, action: np.ndarray, velocity_limit: float) -> np.ndarray:
        """The command [3] for the locomotion policy from a raw ``action`` [3] under the speed limit
        v_bar ``velocity_limit``: clipped, deadband and speed floor applied exactly as in training."""
        meta = self.metadata
        command = locomotion_command(
            torch.as_tensor(np.asarray(action, np.float32).reshape(1, 3)),
            torch.tensor([float(velocity_limit)]),
            meta.max_yaw_rate,
            meta.min_planar_speed,
            meta.planar_speed_floor,
        )
        return command[0].numpy()

    def step(self, obs: Mapping[str, np.ndarray | torch.Tensor], state: State) -> tuple[np.ndarray, State]:
        """The raw action (vx, vy, wz) [3] and the next state for one robot's observation groups."""
        feed = self.check(obs) | self._check_state(state)
        outputs = self.session.run(None, feed)
        action = outputs[0].reshape(-1)
        return action, ((outputs[1], outputs[2]) if self.metadata.recurrent else None)


class OnnxNavigator:
    """``Navigator`` over ``OnnxPolicy``: one graph call per env, LSTM state kept per env.

    ``act`` checks every env's observation first, so a malformed one raises ``ValueError``
    before any env's state advances.
    """

    def __init__(self, policy: OnnxPolicy | Path | str, num_envs: int) -> None:
        self.policy = policy if isinstance(policy, OnnxPolicy) else OnnxPolicy(policy)
        self.num_envs = num_envs
        self.states: list[State] = [self.policy.initial_state() for _ in range(num_envs)]

    def reset(self, env_ids: torch.Tensor) -> None:
        for i in env_ids.tolist():
            self.states[i] = self.policy.initial_state()

    def act(self, batch: NavBatch) -> torch.Tensor:
        if batch.policy_obs is None:
            raise ValueError("OnnxNavigator needs NavBatch.policy_obs (build the batch with NavigationEnv.nav_batch)")
        obs = {g: batch.policy_obs[g] for g in self.policy.group_dims}
        sizes = {g: int(v.shape[0]) for g, v in obs.items()}
        if set(sizes.values()) != {self.num_envs}:
            raise ValueError(f"batch has {sizes} envs per group; this navigator was built for {self.num_envs}")
        feeds = []
        for i in range(self.num_envs):
            try:
                feeds.append(self.policy.check({g: v[i] for g, v in obs.items()}))
            except ValueError as e:
                raise ValueError(f"env {i}: {e}") from None
        actions = np.zeros((self.num_envs, len(self.policy.metadata.action_names)), np.float32)
        for i, feed in enumerate(feeds):
            actions[i], self.states[i] = self.policy.step(feed, self.states[i])
        return torch.from_numpy(actions).to(batch.base_pos_w.device)
