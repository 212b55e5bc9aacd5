"""PPO that keeps a fine-tuned actor near a frozen reference policy where told to (rsl-rl-lib 5.5.1).

A locomotion fine-tune that teaches one new skill (surviving a blind misstep into a pit) also
moves the policy everywhere else, and a navigation policy trained on the old locomotion policy
fails on the new one (locomotion ``TRAINING.md``: every fine-tune cost Ours 10-70 points).
``AnchoredPPO`` runs ``PPO.update`` unchanged, then an anchor phase over the same rollout::

    anchor = sum_t w_t * mean_j (mu_j(o_t) - mu_ref_j(o_t))^2 / sum_t w_t

one gradient step per minibatch on ``anchor_coef * anchor``, where ``mu`` is the actor's mean
action, ``mu_ref`` the reference's (its own observation normaliser included, frozen), and
``w_t`` the observation group ``anchor_group`` (``resnav.envs.mdp.anchor.ordinary_step``: 1 on
plain walking, optionally more on slow commands, 0 at a pit). A separate phase, as phasic
policy gradient runs its auxiliary phase, leaves upstream's update untouched; pinned to
rsl-rl-lib 5.5.1 like ``LatentPPO``.
Adam normalises the step size, so ``anchor_coef`` changes little; more gradient steps
(``anchor_mini_batches``) make the anchor stronger.
"""

from __future__ import annotations

import copy
from pathlib import Path

import torch
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage
from torch import nn


class AnchoredPPO(PPO):
    """``PPO`` plus an anchor phase toward the actor of ``anchor_checkpoint`` on weighted steps."""

    def __init__(
        self,
        actor: MLPModel,
        critic: MLPModel,
        storage: RolloutStorage,
        anchor_checkpoint: str,
        anchor_coef: float = 1.0,
        anchor_group: str = "anchor",
        anchor_mini_batches: int = 4,
        **kwargs,
    ) -> None:
        if anchor_coef < 0:
            raise ValueError(f"anchor_coef must be >= 0, got {anchor_coef}")
        if anchor_mini_batches < 1:
            raise ValueError(f"anchor_mini_batches must be >= 1, got {anchor_mini_batches}")
        if actor.is_recurrent:
            raise ValueError("AnchoredPPO anchors feed-forward actors only")
        if anchor_group not in storage.observations:
            raise ValueError(
                f"AnchoredPPO: the env has no observation group {anchor_group!r} "
                f"(has {sorted(storage.observations.keys())}); add it to the env config's extra_obs"
            )
        super().__init__(actor, critic, storage, **kwargs)
        self.anchor_coef = anchor_coef
        self.anchor_group = anchor_group
        self.anchor_mini_batches = anchor_mini_batches
        self.reference = load_reference_actor(self._raw_actor, Path(anchor_checkpoint), self.device)

    def update(self) -> dict[str, float]:
        """``PPO.update``, then ``anchor_phase``; its figures join the returned losses."""
        return {**super().update(), **self.anchor_phase()}

    def anchor_phase(self) -> dict[str, float]:
        """One pass over the stored rollout's anchored steps, in ``anchor_mini_batches`` gradient
        steps; returns ``anchor`` (the mean loss before each step) and ``anchor_share`` (the share of
        the rollout's steps anchored)."""
        observations = self.storage.observations.flatten(0, 1)
        weights = observations[self.anchor_group][:, 0]
        anchored = torch.nonzero(weights > 0).flatten()
        share = float(len(anchored)) / max(len(weights), 1)
        if len(anchored) == 0 or self.anchor_coef == 0:
            return {"anchor": 0.0, "anchor_share": share}
        total = 0.0
        chunks = anchored[torch.randperm(len(anchored), device=anchored.device)].chunk(self.anchor_mini_batches)
        for chunk in chunks:
            loss = self.anchor_loss(observations[chunk], weights[chunk])
            self.optimizer.zero_grad()
            (self.anchor_coef * loss).backward()
            nn.utils.clip_grad_norm_(self.actor.parameters(), self.max_grad_norm)
            self.optimizer.step()
            total += float(loss.detach())
        return {"anchor": total / len(chunks), "anchor_share": share}

    def anchor_loss(self, observations, weights: torch.Tensor) -> torch.Tensor:
        """Weighted mean squared distance between the actor's and the reference's mean actions."""
        mean = self.actor(observations)
        with torch.no_grad():
            target = self.reference(observations)
        per_step = (mean - target).square().mean(dim=1)
        return (weights * per_step).sum() / weights.sum().clamp_min(1e-8)


def load_reference_actor(actor: MLPModel, checkpoint: Path, device: str | torch.device) -> MLPModel:
    """A frozen copy of ``actor`` with the actor weights (normaliser included) of an rsl-rl checkpoint."""
    if not checkpoint.is_file():
        raise FileNotFoundError(f"anchor_checkpoint: no such file {checkpoint} (expected an rsl-rl model_*.pt)")
    saved = torch.load(checkpoint, map_location=device, weights_only=False)
    if "actor_state_dict" not in saved:
        raise ValueError(f"anchor_checkpoint {checkpoint} has no actor_state_dict (keys {sorted(saved)})")
    reference = copy.deepcopy(actor)
    reference.load_state_dict(saved["actor_state_dict"])
    reference.eval()
    for parameter in reference.parameters():
        parameter.requires_grad_(False)
    return reference
