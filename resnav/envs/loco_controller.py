"""The frozen locomotion policy as a batched controller: velocity command -> joint targets.

The navigation env (and evaluation) drive robots with it at 50 Hz. It computes the
locomotion policy's own actor observation from the host env's state with the same
observation terms it was trained with (no noise), and keeps its own last action.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import torch

from resnav.envs.locomotion import LocomotionEnvCfg, default_observations
from resnav.envs.managers import ObservationGroup

SHIPPED_POLICY_DIR = Path(__file__).resolve().parents[2] / "checkpoints" / "locomotion"


class LocomotionView:
    """What the locomotion observation terms read: the policy's command and last action, the host env
    for the rest (state, scan, visibility, default_joint_pos, base_yaw)."""

    def __init__(self, host, num_envs: int, device: torch.device) -> None:
        self.host = host
        self.num_envs = num_envs
        self.device = device
        self.command = SimpleNamespace(value=torch.zeros(num_envs, 3, device=device))
        self.actions = torch.zeros(num_envs, 12, device=device)

    def __getattr__(self, name: str):
        return getattr(self.host, name)


class LocomotionController:
    """Batched frozen policy (TorchScript: normaliser + MLP, deterministic mean)."""

    def __init__(self, host, policy_path: Path | str | None = None, cfg: LocomotionEnvCfg | None = None) -> None:
        path = Path(policy_path) if policy_path is not None else SHIPPED_POLICY_DIR / "policy.pt"
        if not path.exists():
            raise FileNotFoundError(f"locomotion policy not found: {path} (train one with `resnav train loco`)")
        self.policy = torch.jit.load(str(path), map_location="cpu").eval()
        self.cfg = cfg or LocomotionEnvCfg()
        self.view = LocomotionView(host, host.num_envs, host.device)
        self.obs = ObservationGroup("locomotion", default_observations(perceived=True, noise=False), self.view)

    @torch.inference_mode()
    def reset(self, env_ids: torch.Tensor) -> None:
        """Forget the last action of ``env_ids`` (it is an input of the policy)."""
        self.view.actions[env_ids] = 0.0

    @torch.inference_mode()
    def __call__(self, command: torch.Tensor) -> torch.Tensor:
        """Joint targets [N, 12] that track ``command`` [N, 3] (vx, vy, wz in the base frame)."""
        self.view.command.value = command
        actions = self.policy(self.obs.compute(self.view)).clamp(-self.cfg.action_clip, self.cfg.action_clip)
        self.view.actions = actions
        return self.view.host.default_joint_pos + self.cfg.action_scale * actions


def export_policy(checkpoint: Path | str, out: Path | str, train_cfg: dict, env) -> Path:
    """Turn an rsl-rl checkpoint into the TorchScript policy that ``LocomotionController`` loads."""
    from rsl_rl.runners import OnPolicyRunner

    runner = OnPolicyRunner(env, train_cfg, log_dir=None, device="cpu")
    runner.load(str(checkpoint))  # the base class: weights only, not the training env's curriculum
    out = Path(out)
    runner.export_policy_to_jit(str(out.parent), filename=out.name)
    return out
