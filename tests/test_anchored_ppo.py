"""AnchoredPPO: the anchor phase pulls the actor toward a frozen reference on the anchored steps."""

from __future__ import annotations

import pytest
import torch
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage
from tensordict import TensorDict

from resnav.rl.anchored_ppo import AnchoredPPO
from resnav.rl.presets import get_preset

N, T, OBS, ACT = 8, 6, 5, 3
OBS_GROUPS = {"actor": ["actor"], "critic": ["critic"]}


pytestmark = pytest.mark.usefixtures("one_torch_thread")


def observations(anchored: torch.Tensor, seed: int = 0) -> TensorDict:
    g = torch.Generator().manual_seed(seed)
    return TensorDict(
        {"actor": torch.randn(N, OBS, generator=g), "critic": torch.randn(N, OBS, generator=g), "anchor": anchored},
        batch_size=[N],
    )


def build(tmp_path, anchored: torch.Tensor, **kwargs) -> AnchoredPPO:
    """An AnchoredPPO whose reference is its actor's initial weights, then the actor perturbed; the
    storage filled with T steps whose ``anchor`` weight is ``anchored`` [N, 1] in every step."""
    torch.manual_seed(0)
    obs = observations(anchored)
    dist = {"class_name": "GaussianDistribution", "init_std": 0.5}
    actor = MLPModel(obs, OBS_GROUPS, "actor", ACT, hidden_dims=[16], obs_normalization=True, distribution_cfg=dist)
    critic = MLPModel(obs, OBS_GROUPS, "critic", 1, hidden_dims=[16])
    reference = tmp_path / "reference.pt"
    torch.save({"actor_state_dict": actor.state_dict()}, reference)
    with torch.no_grad():
        for parameter in actor.mlp.parameters():
            parameter.add_(0.3 * torch.randn_like(parameter))
    storage = RolloutStorage("rl", N, T, obs, [ACT], "cpu")
    alg = AnchoredPPO(actor, critic, storage, anchor_checkpoint=str(reference), learning_rate=3e-3, **kwargs)
    for step in range(T):
        alg.storage.observations[step].copy_(observations(anchored, seed=step))
    return alg


def distance_to_reference(alg: AnchoredPPO, rows: torch.Tensor) -> float:
    """Mean squared distance of the mean actions on the stored steps of envs ``rows``."""
    obs = alg.storage.observations[:, rows].flatten(0, 1)
    with torch.no_grad():
        return float((alg.actor(obs) - alg.reference(obs)).square().mean())


def test_anchor_phase_pulls_the_actor_to_the_reference_on_anchored_steps(tmp_path):
    anchored = (torch.arange(N) < N // 2).float()[:, None]
    alg = build(tmp_path, anchored, anchor_mini_batches=1)  # one step per phase: its loss is the distance before it
    rows = torch.arange(N // 2)
    before = distance_to_reference(alg, rows)
    assert before > 1e-3, "the perturbed actor starts away from its reference"
    losses = [alg.anchor_phase()["anchor"] for _ in range(60)]
    after = distance_to_reference(alg, rows)
    assert losses[0] == pytest.approx(before, rel=1e-5), "the first loss is the distance on the anchored steps"
    assert after < 0.1 * before, f"anchored distance {before:.4f} -> {after:.4f}"
    assert alg.anchor_phase()["anchor_share"] == pytest.approx(0.5)
    reference = {k: v.clone() for k, v in alg.reference.state_dict().items()}
    alg.anchor_phase()
    assert all(torch.equal(v, alg.reference.state_dict()[k]) for k, v in reference.items()), "the reference is frozen"


def test_more_anchor_mini_batches_pull_harder_in_one_phase(tmp_path):
    anchored = (torch.arange(N) < N // 2).float()[:, None]
    rows = torch.arange(N // 2)
    gain = {}
    for steps in (1, 8):
        alg = build(tmp_path, anchored, anchor_mini_batches=steps)
        before = distance_to_reference(alg, rows)
        alg.anchor_phase()
        gain[steps] = before - distance_to_reference(alg, rows)
    # Adam's steps have about the same size whatever the loss scale: eight of them go several times as far.
    assert gain[8] > 3 * gain[1] > 0, f"one phase of 1 / 8 steps closes {gain[1]:.4f} / {gain[8]:.4f}"


def test_the_firm_preset_only_takes_more_anchor_steps():
    _, train = get_preset("loco", "anchored_back_out")
    _, firm = get_preset("loco", "anchored_back_out_firm")
    assert firm["algorithm"] == {**train["algorithm"], "anchor_mini_batches": 16}
    assert train["algorithm"]["anchor_mini_batches"] == 4


def test_anchor_phase_leaves_the_actor_alone_without_anchored_steps(tmp_path):
    alg = build(tmp_path, torch.zeros(N, 1))
    weights = [p.clone() for p in alg.actor.parameters()]
    assert alg.anchor_phase() == {"anchor": 0.0, "anchor_share": 0.0}
    assert all(torch.equal(a, b) for a, b in zip(weights, alg.actor.parameters(), strict=True))


def test_anchored_ppo_refuses_a_missing_group_or_checkpoint(tmp_path):
    obs = observations(torch.ones(N, 1)).exclude("anchor")
    actor = MLPModel(
        obs, OBS_GROUPS, "actor", ACT, hidden_dims=[4], distribution_cfg={"class_name": "GaussianDistribution"}
    )
    critic = MLPModel(obs, OBS_GROUPS, "critic", 1, hidden_dims=[4])
    storage = RolloutStorage("rl", N, T, obs, [ACT], "cpu")
    with pytest.raises(ValueError, match="no observation group 'anchor'"):
        AnchoredPPO(actor, critic, storage, anchor_checkpoint=str(tmp_path / "none.pt"))
    storage = RolloutStorage("rl", N, T, observations(torch.ones(N, 1)), [ACT], "cpu")
    with pytest.raises(FileNotFoundError, match=r"none\.pt"):
        AnchoredPPO(actor, critic, storage, anchor_checkpoint=str(tmp_path / "none.pt"))
