"""Latent regularization: gradient path, alignment in the recurrent minibatch path, and descent."""

from __future__ import annotations

import itertools
from types import SimpleNamespace

import pytest
import torch
from rsl_rl.storage import RolloutStorage
from tensordict import TensorDict

from resnav.navigators.policy import PolicyNavigator
from resnav.rl.latent_ppo import LatentPPO
from resnav.rl.models import NavActor, NavActorMLP, NavCritic
from resnav.rl.presets import get_preset

N, T = 6, 10
GROUPS = {"scan": 6, "proprio": 5, "map": 8, "nav": 3, "priv_proprio": 4, "ext_force": 2, "priv_map": 8}
OBS_GROUPS = {"actor": ["scan", "proprio", "map", "nav"], "critic": ["priv_proprio", "ext_force", "priv_map", "nav"]}


pytestmark = pytest.mark.usefixtures("one_torch_thread")


def observations(step: int) -> TensorDict:
    g = torch.Generator().manual_seed(1000 + step)
    return TensorDict({k: torch.randn(N, d, generator=g) for k, d in GROUPS.items()}, batch_size=[N])


def dones_at(step: int) -> torch.Tensor:
    """Episodes end at different steps in different envs (and twice in env 0)."""
    return torch.tensor([step in (2, 6), step == 4, False, step == 0, step == 8, step == 5])


def build(
    coef: float = 1.0, memory: bool = True, lr: float = 1e-3, max_std: float | None = None, **kwargs
) -> LatentPPO:
    torch.manual_seed(0)
    obs = observations(0)
    common = {"hidden_dims": [16], "obs_normalization": False}
    enc = {"scan": [8], "map": [8]}
    dist = {"class_name": "GaussianDistribution", "init_std": 0.5}
    if max_std is not None:
        dist["std_range"] = [1e-6, max_std]
    if memory:
        actor = NavActor(obs, OBS_GROUPS, "actor", 3, distribution_cfg=dist, rnn_hidden_dim=12, mix_dim=16,
                         latent_target_dim=10, encoders=enc, **common)  # fmt: skip
    else:
        actor = NavActorMLP(obs, OBS_GROUPS, "actor", 3, distribution_cfg=dist, memory_dim=12, mix_dim=16,
                            latent_target_dim=10, encoders=enc, **common)  # fmt: skip
    critic = NavCritic(obs, OBS_GROUPS, "critic", 1, mix_dim=10, encoders={"priv_map": [8]}, **common)
    storage = RolloutStorage("rl", N, T, obs, [3], "cpu")
    return LatentPPO(actor, critic, storage, latent_loss_coef=coef, learning_rate=lr, schedule="fixed",
                     num_learning_epochs=2, num_mini_batches=2, **kwargs)  # fmt: skip


def rollout(alg: LatentPPO) -> tuple[torch.Tensor, torch.Tensor]:
    """T steps of a fixed fake env; returns the actor latents and critic features seen during it."""
    latents, features = [], []
    alg.actor.reset()
    with torch.inference_mode():
        for step in range(T):
            alg.act(observations(step))
            latents.append(alg.actor.latent.clone())
            features.append(alg.critic.feature.clone())
            rewards = observations(step)["nav"][:, 0]
            alg.process_env_step(observations(step + 1), rewards, dones_at(step), {})
        alg.compute_returns(observations(T))
    return torch.stack(latents), torch.stack(features)


def test_latent_gradient_reaches_actor_only() -> None:
    alg = build()
    for step in range(2):  # two steps: the LSTM's recurrent weights get gradient from the second
        obs = observations(step)
        alg.actor(obs)
        alg.critic(obs)
    alg.latent_loss().backward()
    assert all(p.grad is None for p in alg.critic.parameters()), "the critic feature must be a detached target"
    for name in ("encoder", "rnn", "align_head"):
        grads = [p.grad for p in getattr(alg.actor, name).parameters()]
        assert all(g is not None and g.abs().sum() > 0 for g in grads), f"no latent gradient in actor.{name}"


def test_recurrent_minibatch_aligns_actor_latent_and_critic_feature() -> None:
    """In the padded update path, actor LSTM outputs and critic features are the rollout's, step by step."""
    alg = build()
    latents, features = rollout(alg)
    batch = next(alg.storage.recurrent_mini_batch_generator(num_mini_batches=1, num_epochs=1))
    with torch.no_grad():
        alg.actor(batch.observations, masks=batch.masks, hidden_state=batch.hidden_states[0])
        alg.critic(batch.observations, masks=batch.masks, hidden_state=batch.hidden_states[1])
    assert alg.actor.latent.shape == (T, N, 12) and alg.critic.feature.shape == (T, N, 10)
    torch.testing.assert_close(alg.actor.latent, latents, rtol=1e-5, atol=1e-5)
    torch.testing.assert_close(alg.critic.feature, features, rtol=1e-5, atol=1e-5)


def latent_history(coef: float, memory: bool, iterations: int = 12) -> list[float]:
    alg = build(coef=coef, memory=memory, lr=3e-3)
    history = []
    for _ in range(iterations):
        rollout(alg)
        history.append(alg.update()["latent"])
    return history


@pytest.mark.parametrize("memory", [True, False])
def test_latent_loss_goes_down_with_ppo_updates(memory: bool) -> None:
    """A few PPO iterations on a fixed fake env: the latent loss falls, and stays below NoReg's."""
    regularized, free = latent_history(5.0, memory), latent_history(0.0, memory)
    assert all(b < a for a, b in itertools.pairwise(regularized)), regularized
    assert regularized[-1] < 0.8 * regularized[0], regularized
    assert regularized[-1] < free[-1], (regularized, free)


def test_noreg_still_logs_latent_but_does_not_train_the_head() -> None:
    alg = build(coef=0.0)
    head = [p.detach().clone() for p in alg.actor.align_head.parameters()]
    rollout(alg)
    losses = alg.update()
    assert losses["latent"] > 0
    for before, after in zip(head, alg.actor.align_head.parameters(), strict=True):
        assert torch.equal(before, after)


def parameters(module: torch.nn.Module) -> list[torch.Tensor]:
    return [p.detach().clone() for p in module.parameters()]


def same(before: list[torch.Tensor], module: torch.nn.Module) -> bool:
    return all(torch.equal(a, b) for a, b in zip(before, module.parameters(), strict=True))


def test_critic_warmup_fits_the_value_alone_then_hands_over_to_ppo() -> None:
    alg = build(lr=1e-3, critic_warmup_updates=2, critic_warmup_lr=3e-3)
    actor, critic = parameters(alg.actor), parameters(alg.critic)
    for _ in range(2):
        rollout(alg)
        alg.update()
        assert alg.learning_rate == 1e-3 and all(g["lr"] == 1e-3 for g in alg.optimizer.param_groups)
    assert same(actor, alg.actor), "the actor is held during the warm-up"
    assert not same(critic, alg.critic), "the critic is fitted during the warm-up"
    rollout(alg)
    alg.update()
    assert not same(actor, alg.actor), "PPO updates the actor after the warm-up"
    with pytest.raises(ValueError, match="critic_warmup_updates must be >= 0"):
        build(critic_warmup_updates=-1)


def test_a_fixed_schedule_resume_keeps_the_configured_learning_rate() -> None:
    saved = build(lr=5e-5).save()
    assert saved["optimizer_state_dict"]["param_groups"][0]["lr"] == 5e-5
    alg = build(lr=2e-5)
    alg.load(saved, None, strict=True)
    assert alg.learning_rate == 2e-5 and all(g["lr"] == 2e-5 for g in alg.optimizer.param_groups)


def test_a_capped_std_resumes_a_noisier_checkpoint_at_the_cap_and_leaves_its_std_alone() -> None:
    """``ours_low_noise``: a checkpoint trained with std 0.5 samples at the 0.1 cap, and PPO moves the
    mean only; the preset sets the cap without touching Ours' own config."""
    capped = build(max_std=0.1, lr=3e-3)
    capped.load(build().save(), None, strict=True)
    learned_std = capped.actor.distribution.std_param.detach().clone()
    assert torch.allclose(learned_std, torch.full((3,), 0.5))
    mean = parameters(capped.actor.mlp)
    rollout(capped)
    capped.update()
    assert torch.allclose(capped.actor.output_std, torch.tensor(0.1))
    assert torch.equal(capped.actor.distribution.std_param, learned_std), "the capped std gets no gradient"
    assert not same(mean, capped.actor.mlp), "PPO still updates the mean"
    low_noise, ours = get_preset("nav", "ours_low_noise")[1], get_preset("nav", "ours")[1]
    assert low_noise["actor"]["distribution_cfg"]["std_range"] == [1e-6, 0.1]
    assert "std_range" not in ours["actor"]["distribution_cfg"]


def test_the_navigator_runs_the_mean_unless_told_to_sample() -> None:
    actor = build().actor
    batch = SimpleNamespace(policy_obs=observations(0))

    def first_action(navigator: PolicyNavigator) -> torch.Tensor:
        navigator.actor.reset()  # the same memory for every call
        return navigator.act(batch)

    mean = [first_action(PolicyNavigator(actor)) for _ in range(2)]
    sampled = [first_action(PolicyNavigator(actor, sampled=True)) for _ in range(2)]
    assert torch.equal(mean[0], mean[1])
    assert not torch.equal(sampled[0], sampled[1]) and not torch.equal(sampled[0], mean[0])
    assert (sampled[0] - mean[0]).std() == pytest.approx(0.5, rel=0.5), "samples spread by the actor's std"


def test_exports_match_the_actor() -> None:
    alg = build()
    actor = alg.actor.eval()
    jit = torch.jit.script(actor.as_jit())
    actor.reset()
    for step in range(3):
        obs = observations(step)[:1]
        expected = actor(obs)
        got = jit(torch.cat([obs[g] for g in OBS_GROUPS["actor"]], dim=-1))
        torch.testing.assert_close(got, expected)
