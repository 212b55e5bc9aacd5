"""The learned navigation policy behind the ``Navigator`` interface."""

from __future__ import annotations

from pathlib import Path

import torch
from rsl_rl.models import MLPModel
from rsl_rl.utils import resolve_class
from tensordict import TensorDict

from resnav.navigators.base import NavBatch


class PolicyNavigator:
    """Runs a trained actor on ``NavBatch.policy_obs``: its deterministic mean, or with ``sampled``
    an action drawn from its Gaussian, as in training (a diagnostic; every evaluation uses the mean).

    The actor's recurrent state is per env: ``reset(env_ids)`` zeroes it for envs that start a
    new episode (rsl-rl's ``get_inference_policy`` leaves that to the caller). ``act`` returns the
    raw action (vx, vy, wz), exactly what the policy was trained to send to ``NavigationEnv.step``,
    which clips it to the episode's speed limit for the locomotion policy.
    """

    def __init__(self, actor: MLPModel, sampled: bool = False) -> None:
        self.actor = actor.eval()
        self.sampled = sampled

    @classmethod
    def from_checkpoint(
        cls, checkpoint: Path | str, train_cfg: dict, obs: TensorDict, num_actions: int = 3, sampled: bool = False
    ) -> PolicyNavigator:
        """Rebuild the actor of ``train_cfg`` for observations shaped like ``obs`` and load its weights
        from an rsl-rl checkpoint (``model_<it>.pt``)."""
        actor_class, actor_cfg = resolve_class(dict(train_cfg["actor"]))
        actor = actor_class(obs, train_cfg["obs_groups"], "actor", num_actions, **actor_cfg)
        state = torch.load(checkpoint, map_location="cpu", weights_only=False)
        if "actor_state_dict" not in state:
            raise ValueError(f"{checkpoint} is not an rsl-rl checkpoint (no 'actor_state_dict'; keys {sorted(state)})")
        actor.load_state_dict(state["actor_state_dict"])
        return cls(actor, sampled)

    @torch.inference_mode()
    def reset(self, env_ids: torch.Tensor) -> None:
        hidden = self.actor.get_hidden_state()
        if hidden is None or len(env_ids) == 0:
            return
        h = hidden[0] if isinstance(hidden, tuple) else hidden
        dones = torch.zeros(h.shape[1], dtype=torch.bool, device=h.device)
        dones[env_ids] = True
        self.actor.reset(dones)

    @torch.inference_mode()
    def act(self, batch: NavBatch) -> torch.Tensor:
        if batch.policy_obs is None:
            raise ValueError("PolicyNavigator needs NavBatch.policy_obs (build the batch with NavigationEnv.nav_batch)")
        return self.actor(batch.policy_obs, stochastic_output=self.sampled)
