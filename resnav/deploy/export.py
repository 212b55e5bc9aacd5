"""``resnav export``: the navigation actor as ONNX with explicit recurrent state, checked in onnxruntime.

Graph (batch 1, float32; normaliser, encoders, LSTM and MLP head inside, alignment head left out)::

    inputs:  scan [1, 208], proprio [1, 144], map [1, 625], nav [1, 9]   (one per actor group, in order)
             h_in [layers, 1, hidden], c_in [layers, 1, hidden]          (recurrent actors only)
    outputs: actions [1, 3] = (vx, vy, wz) raw, h_out, c_out

``metadata_props["resnav"]`` holds ``PolicyMetadata`` as JSON (term layout, rates, clips, version).
The export is accepted only if onnxruntime reproduces the torch actor over a recorded closed-loop
rollout, step by step with each side's own recurrent state.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import onnx
import torch
from rsl_rl.models import MLPModel
from torch import nn

from resnav.deploy.layout import METADATA_KEY, PolicyMetadata, env_metadata
from resnav.deploy.runtime import OnnxPolicy
from resnav.navigators.policy import PolicyNavigator
from resnav.rl.runner import latest_checkpoint

SHIPPED_NAV_DIR = Path(__file__).resolve().parents[2] / "checkpoints" / "navigation"
OPSET = 18


class GroupInputPolicy(nn.Module):
    """The deterministic exported actor with one input per observation group (concatenated inside)."""

    def __init__(self, actor: MLPModel) -> None:
        super().__init__()
        self.groups = list(actor.obs_groups)
        self.core = actor.as_onnx()
        self.recurrent = bool(getattr(self.core, "is_recurrent", False))

    @property
    def state_shape(self) -> tuple[int, ...]:
        return tuple(self.core.hidden_state.shape) if self.recurrent else ()

    @property
    def input_names(self) -> list[str]:
        return self.groups + (["h_in", "c_in"] if self.recurrent else [])

    @property
    def output_names(self) -> list[str]:
        return ["actions", "h_out", "c_out"] if self.recurrent else ["actions"]

    def forward(self, *inputs: torch.Tensor) -> torch.Tensor | tuple[torch.Tensor, ...]:
        n = len(self.groups)
        obs = torch.cat(inputs[:n], dim=-1)
        return self.core(obs, *inputs[n:])

    def dummy_inputs(self, group_dims: dict[str, int]) -> tuple[torch.Tensor, ...]:
        obs = tuple(torch.zeros(1, group_dims[g]) for g in self.groups)
        state = (torch.zeros(self.state_shape), torch.zeros(self.state_shape)) if self.recurrent else ()
        return obs + state


def resolve_checkpoint(setting: str, checkpoint: Path | str | None = None, seed: int = 0) -> Path:
    """``checkpoint`` (a file, or a run directory: its latest ``model_<it>.pt``), by default the shipped
    ``checkpoints/navigation/<setting>/seed_<seed>/``; raises ``FileNotFoundError`` saying what to do."""
    path = Path(checkpoint) if checkpoint is not None else SHIPPED_NAV_DIR / setting / f"seed_{seed}"
    if checkpoint is None and not path.exists():
        raise FileNotFoundError(
            f"no shipped checkpoint for setting {setting!r} ({path} is missing); train one with "
            f"`resnav train nav --setting {setting}`, or pass --checkpoint PATH"
        )
    if path.is_dir():
        found = latest_checkpoint(path)
        if found is None:
            raise FileNotFoundError(
                f"no navigation checkpoint (model_<it>.pt) in {path}; train one with "
                f"`resnav train nav --setting {setting}` and copy it there, or pass --checkpoint PATH"
            )
        return found
    if not path.is_file():
        raise FileNotFoundError(f"navigation checkpoint not found: {path} (pass --checkpoint PATH)")
    return path


def export_onnx(policy: GroupInputPolicy, metadata: PolicyMetadata, out: Path | str) -> Path:
    """Write ``policy`` as ONNX with ``metadata``; refuses to overwrite ``out``."""
    out = Path(out)
    if out.exists():
        raise FileExistsError(f"{out} exists; remove it or choose another --out")
    policy = policy.cpu().eval()
    if list(metadata.groups) != policy.groups:
        raise ValueError(f"metadata groups {list(metadata.groups)} differ from the actor's {policy.groups}")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(
            policy,
            policy.dummy_inputs(metadata.group_dims()),
            str(tmp),
            input_names=policy.input_names,
            output_names=policy.output_names,
            opset_version=OPSET,
            dynamo=False,
        )
    model = onnx.load(str(tmp))
    onnx.helper.set_model_props(model, {METADATA_KEY: metadata.to_json()})
    onnx.save(model, str(tmp))
    tmp.replace(out)
    return out


@dataclass
class Rollout:
    """A recorded closed-loop run: what the actor saw and sent, and where episodes ended."""

    obs: dict[str, np.ndarray]  # group -> [T, N, D]
    actions: np.ndarray  # [T, N, 3] the torch actor's actions
    dones: np.ndarray  # [T, N] bool: episode ended after step t (state reset before t + 1)


def record_rollout(env, navigator: PolicyNavigator, steps: int) -> Rollout:
    """Drive ``env`` with ``navigator`` for ``steps`` navigation steps and record the actor inputs."""
    groups = list(navigator.actor.obs_groups)
    obs = {g: [] for g in groups}
    actions, dones = [], []
    navigator.reset(torch.arange(env.num_envs))
    for _ in range(steps):
        batch = env.nav_batch()
        action = navigator.act(batch)
        for g in groups:
            obs[g].append(batch.policy_obs[g].numpy().copy())
        _, _, done, _ = env.step(action)
        navigator.reset(torch.nonzero(done).flatten())
        actions.append(action.numpy().copy())
        dones.append(done.numpy().copy())
    return Rollout({g: np.stack(v) for g, v in obs.items()}, np.stack(actions), np.stack(dones))


def replay(policy: OnnxPolicy, rollout: Rollout) -> np.ndarray:
    """The ONNX actions [T, N, 3] for the recorded observations, one robot at a time (batch 1)."""
    steps, num_envs = rollout.dones.shape
    actions = np.zeros_like(rollout.actions)
    for n in range(num_envs):
        state = policy.initial_state()
        for t in range(steps):
            actions[t, n], state = policy.step({g: v[t, n] for g, v in rollout.obs.items()}, state)
            if rollout.dones[t, n]:
                state = policy.initial_state()
    return actions


def export_setting(
    setting: str,
    out: Path | str,
    checkpoint: Path | str | None = None,
    loco_policy: Path | str | None = None,
    steps: int = 200,
    num_envs: int = 2,
    atol: float = 1e-5,
) -> tuple[Path, float]:
    """Export ``setting``'s checkpoint to ``out`` and check it; returns (path, max |ONNX - torch|)."""
    from resnav.envs.navigation import NavigationEnv
    from resnav.eval.settings import LEARNED, env_config, train_config
    from resnav.terrain import TerrainConfig

    out = Path(out)
    if out.exists():
        raise FileExistsError(f"{out} exists; remove it or choose another --out")
    if setting not in LEARNED:
        raise ValueError(f"unknown setting {setting!r}; expected one of {list(LEARNED)}")
    path = resolve_checkpoint(setting, checkpoint)
    env_cfg, train_cfg = env_config(setting, path.parent), train_config(setting, path)
    env_cfg = replace(env_cfg, num_envs=num_envs, terrain=TerrainConfig(num_rows=2), nthread=1)
    if loco_policy is not None:
        env_cfg = replace(env_cfg, loco_policy=str(loco_policy))
    env = NavigationEnv(env_cfg, verbose=False)
    navigator = PolicyNavigator.from_checkpoint(path, train_cfg, env.get_observations())
    policy = GroupInputPolicy(navigator.actor)
    iteration = int(torch.load(path, map_location="cpu", weights_only=False).get("iter", -1))
    metadata = env_metadata(
        env, setting, policy.state_shape, policy.recurrent, checkpoint=str(path), iteration=iteration
    )
    rollout = record_rollout(env, navigator, steps)
    tmp = out.with_name(out.name + ".unchecked")
    tmp.unlink(missing_ok=True)
    export_onnx(policy, metadata, tmp)
    error = float(np.abs(replay(OnnxPolicy(tmp), rollout) - rollout.actions).max())
    if not error <= atol:
        tmp.unlink()
        raise RuntimeError(f"onnxruntime differs from torch by {error:.3g} (> {atol:g}) over {steps} steps")
    tmp.replace(out)
    return out, error


def main(setting: str, out: Path, checkpoint: Path | None, loco_policy: Path | None, steps: int) -> int:
    try:
        path, error = export_setting(setting, out, checkpoint, loco_policy, steps)
    except (FileExistsError, FileNotFoundError, ValueError, RuntimeError) as e:
        raise SystemExit(f"resnav export: {e}") from None
    print(f"exported {setting} to {path}; onnxruntime matches torch to {error:.2g} over {steps} steps")
    return 0
