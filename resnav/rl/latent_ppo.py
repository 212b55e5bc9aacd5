"""PPO with latent regularization (paper Sec. III-D), on rsl-rl-lib 5.5.1's ``PPO``.

Per minibatch::

    loss = surrogate + value_loss_coef * value - entropy_coef * entropy
         + latent_loss_coef * mse(align_head(actor LSTM output), critic feature.detach())

The critic's feature is a fixed target (detached): the latent loss trains the actor's encoders,
LSTM and alignment head only. Upstream ``PPO.update`` assembles its loss inline with no hook, so
``update`` is rewritten here (own code, same algorithm) for what the navigation presets use:
clipped surrogate and value losses, adaptive learning rate, gradient clipping, multi-GPU
gradient reduction. RND and mixed precision are refused. With a coefficient of 0 (NoReg) the
latent distance is still measured and logged, without gradient.

Left-right mirror augmentation (``symmetry_cfg={"mirror": "<module>:<builder>"}``, the builder
taking the env and returning a ``resnav.envs.mdp.mirror.LeftRightMirror``) appends the mirrored
samples to every minibatch, as rsl-rl's ``Symmetry`` extension does for feed-forward policies
(Mittal et al., ICRA 2024): the surrogate, value and latent losses see both, with the original
samples' advantages, returns and old log-probabilities. rsl-rl refuses recurrent actors there,
because a mirrored trajectory needs the memory the actor would have had on the mirrored
observations. Here the rollout keeps that memory: each step also runs the actor's encoders and
LSTM on the mirrored observations (no sampling), and the storage's critic hidden-state slot,
unused by the feed-forward critic, carries it into the recurrent minibatches.

Fine-tuning on a new frozen locomotion policy starts with a critic fitted to the old one.
``critic_warmup_updates`` > 0 spends the first updates of the process on the value loss alone, at
``critic_warmup_lr``, with the actor and the learning-rate schedule held, before PPO proper; with
``schedule="fixed"`` a resume keeps the configured learning rate (upstream's ``load`` would take
the checkpoint's adapted one).
Pinned to rsl-rl-lib 5.5.1: re-check ``update`` against upstream when bumping it.
"""

from __future__ import annotations

from collections import defaultdict

import torch
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.modules import HiddenState
from rsl_rl.storage import RolloutStorage
from rsl_rl.utils import resolve_callable
from tensordict import TensorDict
from torch import nn
from torch.nn import functional


class LatentPPO(PPO):
    """``PPO`` plus ``latent_loss_coef * latent_loss``; the actor needs ``aligned_latent()``, the critic
    ``feature`` (``resnav.rl.models``)."""

    def __init__(
        self,
        actor: MLPModel,
        critic: MLPModel,
        storage: RolloutStorage,
        latent_loss_coef: float = 1.0,
        symmetry_cfg: dict | None = None,
        critic_warmup_updates: int = 0,
        critic_warmup_lr: float = 1e-4,
        **kwargs,
    ) -> None:
        for key in ("rnd_cfg", "use_mixed_precision"):
            if kwargs.get(key):
                raise ValueError(f"LatentPPO does not support {key!r} (got {kwargs[key]!r})")
        if latent_loss_coef < 0:
            raise ValueError(f"latent_loss_coef must be >= 0, got {latent_loss_coef}")
        if critic_warmup_updates < 0 or critic_warmup_lr <= 0:
            raise ValueError(
                f"critic_warmup_updates must be >= 0 and critic_warmup_lr > 0, "
                f"got {critic_warmup_updates} and {critic_warmup_lr}"
            )
        if not hasattr(actor, "aligned_latent") or not hasattr(critic, "feature"):
            raise TypeError(
                f"LatentPPO needs an actor with aligned_latent() and a critic with feature "
                f"(resnav.rl.models.NavActor / NavCritic), got {type(actor).__name__} / {type(critic).__name__}"
            )
        super().__init__(actor, critic, storage, **kwargs)
        self.latent_loss_coef = latent_loss_coef
        self.mirror = _resolve_mirror(symmetry_cfg, critic)
        self._mirrored_hidden: HiddenState = None
        self.critic_warmup_updates_left = critic_warmup_updates
        self.critic_warmup_lr = critic_warmup_lr
        self.configured_learning_rate = self.learning_rate

    def load(self, loaded_dict: dict, load_cfg: dict | None, strict: bool) -> bool:
        """``PPO.load``; a fixed schedule keeps the configured learning rate."""
        resumed = super().load(loaded_dict, load_cfg, strict)
        if self.schedule != "adaptive":
            self._set_learning_rate(self.configured_learning_rate)
        return resumed

    def _set_learning_rate(self, learning_rate: float) -> None:
        self.learning_rate = learning_rate
        for group in self.optimizer.param_groups:
            group["lr"] = learning_rate

    # -------------------------------------------------------------- rollout
    def act(self, obs: TensorDict) -> torch.Tensor:
        """``PPO.act``; with mirror augmentation a recurrent actor also steps its memory on the mirror."""
        actions = super().act(obs)
        if self.mirror is not None and self.actor.is_recurrent:
            self.transition.hidden_states = (self.transition.hidden_states[0], self._mirrored_hidden)
            self._mirrored_hidden = self._step_mirrored_memory(obs)
        return actions

    def process_env_step(
        self, obs: TensorDict, rewards: torch.Tensor, dones: torch.Tensor, extras: dict[str, torch.Tensor]
    ) -> None:
        super().process_env_step(obs, rewards, dones, extras)
        if self._mirrored_hidden is not None:
            states = self._mirrored_hidden
            for state in states if isinstance(states, tuple) else (states,):  # LSTM (h, c) or GRU h
                state[..., dones == 1, :] = 0.0

    @torch.no_grad()
    def _step_mirrored_memory(self, obs: TensorDict) -> HiddenState:
        """The actor's LSTM state after this step on the mirrored observations (its own state is kept)."""
        rnn = self.actor.rnn
        own = rnn.hidden_state
        rnn.hidden_state = self._mirrored_hidden
        try:
            self.actor.get_latent(self.mirror.observations(obs))
            return rnn.hidden_state
        finally:
            rnn.hidden_state = own

    def latent_loss(self) -> torch.Tensor:
        """MSE between the actor's aligned latent and the critic's feature of the last forward passes."""
        return functional.mse_loss(self.actor.aligned_latent(), self.critic.feature.detach())

    def update(self) -> dict[str, float]:
        """Optimisation epochs over the stored rollout; returns the mean of each loss."""
        warmup = self.critic_warmup_updates_left > 0
        if warmup:
            self.critic_warmup_updates_left -= 1
            policy_lr = self.learning_rate
            self._set_learning_rate(self.critic_warmup_lr)
        recurrent = self.actor.is_recurrent or self.critic.is_recurrent
        if recurrent:
            batches = self.storage.recurrent_mini_batch_generator(self.num_mini_batches, self.num_learning_epochs)
        else:
            batches = self.storage.mini_batch_generator(self.num_mini_batches, self.num_learning_epochs)
        sums: dict[str, float] = defaultdict(float)
        num_updates = 0
        for batch in batches:
            losses = self._losses(batch, adapt_lr=not warmup)
            if warmup:  # the actor gets no gradient, so Adam leaves it as it is
                loss = self.value_loss_coef * losses["value"]
            else:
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
        if self.mirror is not None:  # the normalisers see both sides, as the losses do
            obs = torch.cat([obs, self.mirror.observations(obs)])
        if not warmup:  # a held actor keeps its normaliser too
            self.actor.update_normalization(obs)
        self.critic.update_normalization(obs)
        self.storage.clear()
        if warmup:
            self._set_learning_rate(policy_lr)
        return {name: total / max(num_updates, 1) for name, total in sums.items()}

    def _losses(self, batch: RolloutStorage.Batch, adapt_lr: bool = True) -> dict[str, torch.Tensor]:
        """PPO's surrogate, value and entropy terms and the latent loss on one minibatch (adapts the lr)."""
        if self.normalize_advantage_per_mini_batch:
            with torch.no_grad():
                batch.advantages = (batch.advantages - batch.advantages.mean()) / (batch.advantages.std() + 1e-8)
        sample_dim = 1 if self.actor.is_recurrent else 0  # recurrent minibatches are time-major [T, B, ...]
        original = batch.actions.shape[sample_dim]
        if self.mirror is not None:
            batch = self._with_mirrored_samples(batch, sample_dim)
        self.actor(batch.observations, masks=batch.masks, hidden_state=batch.hidden_states[0], stochastic_output=True)
        log_prob = self.actor.get_output_log_prob(batch.actions)
        values = self.critic(batch.observations, masks=batch.masks, hidden_state=batch.hidden_states[1])
        entropy = self.actor.output_entropy
        # the learning rate follows the KL on the rollout's own samples (a view: no copy)
        own_params = tuple(p.narrow(sample_dim, 0, original) for p in self.actor.output_distribution_params)
        if adapt_lr:
            self._adapt_learning_rate(batch.old_distribution_params, own_params)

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

    def _with_mirrored_samples(self, batch: RolloutStorage.Batch, sample_dim: int) -> RolloutStorage.Batch:
        """``batch`` with its mirror image appended along the sample dimension (trajectories, if recurrent).

        The mirrored samples reuse the originals' advantages, returns, values and old log-probabilities;
        a recurrent actor starts them from the memory the rollout kept on the mirrored observations.
        """

        def twice(x: torch.Tensor) -> torch.Tensor:
            return torch.cat([x, x], dim=sample_dim)

        hidden = batch.hidden_states
        if self.actor.is_recurrent:
            actor_hidden = _cat_hidden(hidden[0], hidden[1])
            masks = torch.cat([batch.masks, batch.masks], dim=1)
        else:
            actor_hidden, masks = hidden[0], batch.masks
        return RolloutStorage.Batch(
            observations=torch.cat([batch.observations, self.mirror.observations(batch.observations)], dim=sample_dim),
            actions=torch.cat([batch.actions, self.mirror.actions(batch.actions)], dim=sample_dim),
            values=twice(batch.values),
            advantages=twice(batch.advantages),
            returns=twice(batch.returns),
            old_actions_log_prob=twice(batch.old_actions_log_prob),
            old_distribution_params=batch.old_distribution_params,
            hidden_states=(actor_hidden, None),
            masks=masks,
        )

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
        self._set_learning_rate(self.learning_rate)


def _cat_hidden(own: HiddenState, mirrored: HiddenState) -> HiddenState:
    """Two batches of recurrent states side by side ([layers, B, H] each; an LSTM's h and c alike)."""
    if isinstance(own, torch.Tensor):
        return torch.cat([own, mirrored], dim=1)
    return tuple(torch.cat([h, m], dim=1) for h, m in zip(own, mirrored, strict=True))


def _resolve_mirror(symmetry_cfg: dict | None, critic: MLPModel):
    """The ``LeftRightMirror`` of ``symmetry_cfg`` (``{"mirror": builder, "env": env}``), or None."""
    if not symmetry_cfg:
        return None
    cfg = dict(symmetry_cfg)
    env, builder = cfg.pop("env", None), cfg.pop("mirror", None)
    if cfg:
        raise ValueError(
            f"LatentPPO's symmetry_cfg takes only 'mirror' (a builder path such as "
            f"'resnav.envs.mdp.mirror:navigation_mirror'), got also {sorted(cfg)}"
        )
    if builder is None or env is None:
        raise ValueError(f"LatentPPO's symmetry_cfg needs 'mirror' and the runner's 'env', got {symmetry_cfg}")
    if critic.is_recurrent:
        raise ValueError("mirror augmentation needs a feed-forward critic: its hidden-state slot carries the mirror")
    return resolve_callable(builder)(env)
