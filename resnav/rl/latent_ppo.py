"""PPO with latent regularization (paper Sec. III-D), on rsl-rl-lib 5.5.1's ``PPO``.

Per minibatch::

    loss = surrogate + value_loss_coef * value - entropy_coef * entropy
         + latent_loss_coef * mse(align_head(actor LSTM output), critic feature.detach())

The critic's feature is a fixed target (detached): the latent loss trains the actor's encoders,
LSTM and alignment head only. Upstream ``PPO.update`` assembles its loss inline with no hook, so
``update`` is rewritten here (own code, same algorithm) for what the navigation presets use:
clipped surrogate and value losses, adaptive learning rate, gradient clipping, multi-GPU
gradient reduction. RND, symmetry augmentation and mixed precision are refused. With a
coefficient of 0 (NoReg) the latent distance is still measured and logged, without gradient.
Pinned to rsl-rl-lib 5.5.1: re-check ``update`` against upstream when bumping it.
"""

from __future__ import annotations

from collections import defaultdict

import torch
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage
from torch import nn
from torch.nn import functional


class LatentPPO(PPO):
    """``PPO`` plus ``latent_loss_coef * latent_loss``; the actor needs ``aligned_latent()``, the critic
    ``feature`` (``resnav.rl.models``)."""

    def __init__(
        self, actor: MLPModel, critic: MLPModel, storage: RolloutStorage, latent_loss_coef: float = 1.0, **kwargs
    ) -> None:
        for key in ("rnd_cfg", "symmetry_cfg", "use_mixed_precision"):
            if kwargs.get(key):
                raise ValueError(f"LatentPPO does not support {key!r} (got {kwargs[key]!r})")
        if latent_loss_coef < 0:
            raise ValueError(f"latent_loss_coef must be >= 0, got {latent_loss_coef}")
        if not hasattr(actor, "aligned_latent") or not hasattr(critic, "feature"):
            raise TypeError(
                f"LatentPPO needs an actor with aligned_latent() and a critic with feature "
                f"(resnav.rl.models.NavActor / NavCritic), got {type(actor).__name__} / {type(critic).__name__}"
            )
        super().__init__(actor, critic, storage, **kwargs)
        self.latent_loss_coef = latent_loss_coef

    def latent_loss(self) -> torch.Tensor:
        """MSE between the actor's aligned latent and the critic's feature of the last forward passes."""
        return functional.mse_loss(self.actor.aligned_latent(), self.critic.feature.detach())

    def update(self) -> dict[str, float]:
        """Optimisation epochs over the stored rollout; returns the mean of each loss."""
        recurrent = self.actor.is_recurrent or self.critic.is_recurrent
        if recurrent:
            batches = self.storage.recurrent_mini_batch_generator(self.num_mini_batches, self.num_learning_epochs)
        else:
            batches = self.storage.mini_batch_generator(self.num_mini_batches, self.num_learning_epochs)
        sums: dict[str, float] = defaultdict(float)
        num_updates = 0
        for batch in batches:
            losses = self._losses(batch)
            loss = (
                losses["surrogate"]
                + self.value_loss_coef * losses["value"]
                - self.entropy_coef * losses["entropy"]
                + self.latent_loss_coef * losses["latent"]
            )
            self.optimizer.zero_grad()
            loss.backward()
            if self.is_multi_gpu:
                self.reduce_parameters()
            nn.utils.clip_grad_norm_(self.actor.parameters(), self.max_grad_norm)
            nn.utils.clip_grad_norm_(self.critic.parameters(), self.max_grad_norm)
            self.optimizer.step()
            for name, value in losses.items():
                sums[name] += value.item()
            num_updates += 1

        obs = self.storage.observations.flatten(0, 1)
        self.actor.update_normalization(obs)
        self.critic.update_normalization(obs)
        self.storage.clear()
        return {name: total / max(num_updates, 1) for name, total in sums.items()}

    def _losses(self, batch: RolloutStorage.Batch) -> dict[str, torch.Tensor]:
        """PPO's surrogate, value and entropy terms and the latent loss on one minibatch (adapts the lr)."""
        if self.normalize_advantage_per_mini_batch:
            with torch.no_grad():
                batch.advantages = (batch.advantages - batch.advantages.mean()) / (batch.advantages.std() + 1e-8)
        self.actor(batch.observations, masks=batch.masks, hidden_state=batch.hidden_states[0], stochastic_output=True)
        log_prob = self.actor.get_output_log_prob(batch.actions)
        values = self.critic(batch.observations, masks=batch.masks, hidden_state=batch.hidden_states[1])
        entropy = self.actor.output_entropy
        self._adapt_learning_rate(batch.old_distribution_params, self.actor.output_distribution_params)

        advantages = torch.squeeze(batch.advantages)
        ratio = torch.exp(log_prob - torch.squeeze(batch.old_actions_log_prob))
        clipped = torch.clamp(ratio, 1.0 - self.clip_param, 1.0 + self.clip_param)
        surrogate = torch.max(-advantages * ratio, -advantages * clipped).mean()

        if self.use_clipped_value_loss:
            values_clipped = batch.values + (values - batch.values).clamp(-self.clip_param, self.clip_param)
            value = torch.max((values - batch.returns).square(), (values_clipped - batch.returns).square()).mean()
        else:
            value = (values - batch.returns).square().mean()

        if self.latent_loss_coef > 0:
            latent = self.latent_loss()
        else:
            with torch.no_grad():
                latent = self.latent_loss()
        return {"surrogate": surrogate, "value": value, "entropy": entropy.mean(), "latent": latent}

    def _adapt_learning_rate(self, old_params: tuple[torch.Tensor, ...], new_params: tuple[torch.Tensor, ...]) -> None:
        """rsl-rl's adaptive schedule: divide the lr by 1.5 above 2x the target KL, multiply below half."""
        if self.desired_kl is None or self.schedule != "adaptive":
            return
        with torch.inference_mode():
            kl = self.actor.get_kl_divergence(old_params, new_params).mean()
            if self.is_multi_gpu:
                torch.distributed.all_reduce(kl, op=torch.distributed.ReduceOp.SUM)
                kl /= self.gpu_world_size
            if self.gpu_global_rank == 0:
                if kl > self.desired_kl * 2.0:
                    self.learning_rate = max(1e-5, self.learning_rate / 1.5)
                elif 0.0 < kl < self.desired_kl / 2.0:
                    self.learning_rate = min(1e-2, self.learning_rate * 1.5)
            if self.is_multi_gpu:
                lr = torch.tensor(self.learning_rate, device=self.device)
                torch.distributed.broadcast(lr, src=0)
                self.learning_rate = lr.item()
        for group in self.optimizer.param_groups:
            group["lr"] = self.learning_rate
