"""Navigation actor and critic on rsl-rl-lib 5.5.1 models: per-group encoders, a mixing layer, then
an LSTM (actor) or an MLP (critic).

::

    actor:  scan, proprio, map, nav -> normaliser -> per-group MLPs -> mix -> LSTM -> MLP -> (vx, vy, wz)
                                                                             └─> align head ─┐
    critic: priv_proprio, ext_force, priv_map, nav -> normaliser -> per-group MLPs -> mix ─┬─> MLP -> V
                                                                              feature ────┘ (latent target)

The actor keeps its last LSTM output (``latent``) and owns the alignment head, so the head is
trained, clipped and reduced with the actor and stays out of the exports; the critic keeps its
mixing-layer output (``feature``). ``LatentPPO`` pulls ``align_head(actor.latent)`` toward
``critic.feature.detach()``. In the recurrent minibatch path both are time-major [T, B, D]:
rsl-rl unpads the LSTM output and the MLP critic's input alike.
"""

from __future__ import annotations

import copy

import torch
from rsl_rl.models import MLPModel, RNNModel
from rsl_rl.modules import RNN, HiddenState
from rsl_rl.utils import resolve_nn_activation
from tensordict import TensorDict
from torch import nn


def _mlp(input_dim: int, dims: list[int] | tuple[int, ...], activation: str) -> nn.Sequential:
    """Linear + activation for each width in ``dims`` (an empty list is the identity)."""
    layers: list[nn.Module] = []
    for width in dims:
        layers += [nn.Linear(input_dim, width), resolve_nn_activation(activation)]
        input_dim = width
    return nn.Sequential(*layers)


class GroupEncoder(nn.Module):
    """Splits a concatenated observation into its groups, encodes each with its own MLP and mixes
    the codes in one layer: [..., sum(group dims)] -> [..., mix_dim].

    Groups without an entry in ``encoders`` (e.g. the 9 navigation states) pass through unchanged.
    """

    def __init__(
        self,
        group_dims: dict[str, int],
        encoders: dict[str, list[int]],
        mix_dim: int,
        activation: str = "elu",
    ) -> None:
        super().__init__()
        unknown = set(encoders) - set(group_dims)
        if unknown:
            raise ValueError(
                f"encoders given for unknown observation groups {sorted(unknown)}; have {list(group_dims)}"
            )
        self.groups = list(group_dims)
        self.splits = [group_dims[g] for g in self.groups]
        self.encoders = nn.ModuleList(_mlp(group_dims[g], encoders.get(g, []), activation) for g in self.groups)
        code_dim = sum(encoders[g][-1] if encoders.get(g) else group_dims[g] for g in self.groups)
        self.mix = _mlp(code_dim, [mix_dim], activation)
        self.output_dim = mix_dim

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        parts = torch.split(x, self.splits, dim=-1)
        codes = [encoder(parts[i]) for i, encoder in enumerate(self.encoders)]
        return self.mix(torch.cat(codes, dim=-1))


def _group_dims(obs: TensorDict, groups: list[str]) -> dict[str, int]:
    return {g: int(obs[g].shape[-1]) for g in groups}


def _align_head(latent_dim: int, target_dim: int | None) -> nn.Module:
    """Maps the actor latent onto the critic feature (identity when no target or equal widths)."""
    if target_dim is None or target_dim == latent_dim:
        return nn.Identity()
    return nn.Linear(latent_dim, target_dim)


class _AlignedLatent:
    """The actor side of the latent loss: ``latent`` (set by ``get_latent``) through ``align_head``."""

    latent: torch.Tensor | None
    align_head: nn.Module

    def aligned_latent(self) -> torch.Tensor:
        """The last latent mapped onto the critic's feature space (for the latent loss)."""
        if self.latent is None:
            raise RuntimeError(f"{type(self).__name__}.aligned_latent() before any forward pass")
        return self.align_head(self.latent)


class NavActor(_AlignedLatent, RNNModel):
    """Recurrent actor: encoders and mixing layer before rsl-rl's RNN, its MLP head after.

    Extra config keys (beyond ``RNNModel``'s): ``encoders`` (group -> hidden widths), ``mix_dim``
    and ``latent_target_dim`` (the critic's ``mix_dim``: width of the alignment head's output).
    """

    def __init__(
        self,
        obs: TensorDict,
        obs_groups: dict[str, list[str]],
        obs_set: str,
        output_dim: int,
        hidden_dims: tuple[int, ...] | list[int] = (128,),
        activation: str = "elu",
        obs_normalization: bool = True,
        distribution_cfg: dict | None = None,
        rnn_type: str = "lstm",
        rnn_hidden_dim: int = 256,
        rnn_num_layers: int = 1,
        encoders: dict[str, list[int]] | None = None,
        mix_dim: int = 256,
        latent_target_dim: int | None = None,
    ) -> None:
        super().__init__(
            obs,
            obs_groups,
            obs_set,
            output_dim,
            hidden_dims,
            activation,
            obs_normalization,
            distribution_cfg,
            rnn_type,
            rnn_hidden_dim,
            rnn_num_layers,
        )
        self.encoder = GroupEncoder(_group_dims(obs, self.obs_groups), encoders or {}, mix_dim, activation)
        # RNNModel built its RNN on the raw observation; ours reads the mixing layer.
        self.rnn = RNN(mix_dim, rnn_hidden_dim, rnn_num_layers, rnn_type)
        self.align_head = _align_head(rnn_hidden_dim, latent_target_dim)
        self.latent: torch.Tensor | None = None

    def get_latent(
        self, obs: TensorDict, masks: torch.Tensor | None = None, hidden_state: HiddenState = None
    ) -> torch.Tensor:
        x = self.encoder(MLPModel.get_latent(self, obs))
        self.latent = self.rnn(x, masks, hidden_state).squeeze(0)
        return self.latent

    def as_jit(self) -> nn.Module:
        return _JitLSTMActor(self)

    def as_onnx(self, verbose: bool = False) -> nn.Module:
        return _OnnxLSTMActor(self)


class NavActorMLP(_AlignedLatent, MLPModel):
    """The NoMem actor: ``NavActor`` with its LSTM replaced by one MLP layer of the same width."""

    def __init__(
        self,
        obs: TensorDict,
        obs_groups: dict[str, list[str]],
        obs_set: str,
        output_dim: int,
        hidden_dims: tuple[int, ...] | list[int] = (128,),
        activation: str = "elu",
        obs_normalization: bool = True,
        distribution_cfg: dict | None = None,
        memory_dim: int = 256,
        encoders: dict[str, list[int]] | None = None,
        mix_dim: int = 256,
        latent_target_dim: int | None = None,
    ) -> None:
        self.memory_dim = memory_dim
        super().__init__(
            obs, obs_groups, obs_set, output_dim, hidden_dims, activation, obs_normalization, distribution_cfg
        )
        self.encoder = GroupEncoder(_group_dims(obs, self.obs_groups), encoders or {}, mix_dim, activation)
        self.memory = _mlp(mix_dim, [memory_dim], activation)
        self.align_head = _align_head(memory_dim, latent_target_dim)
        self.latent: torch.Tensor | None = None

    def _get_latent_dim(self) -> int:
        return self.memory_dim

    def get_latent(
        self, obs: TensorDict, masks: torch.Tensor | None = None, hidden_state: HiddenState = None
    ) -> torch.Tensor:
        self.latent = self.memory(self.encoder(super().get_latent(obs)))
        return self.latent

    def as_jit(self) -> nn.Module:
        return _ExportedFeedForward(self)

    def as_onnx(self, verbose: bool = False) -> nn.Module:
        return _ExportedFeedForward(self)


class NavCritic(MLPModel):
    """Feed-forward critic; ``feature`` (the mixing-layer output) is the actor's latent target."""

    def __init__(
        self,
        obs: TensorDict,
        obs_groups: dict[str, list[str]],
        obs_set: str,
        output_dim: int,
        hidden_dims: tuple[int, ...] | list[int] = (256, 128),
        activation: str = "elu",
        obs_normalization: bool = True,
        distribution_cfg: dict | None = None,
        encoders: dict[str, list[int]] | None = None,
        mix_dim: int = 256,
    ) -> None:
        self.mix_dim = mix_dim
        super().__init__(
            obs, obs_groups, obs_set, output_dim, hidden_dims, activation, obs_normalization, distribution_cfg
        )
        self.encoder = GroupEncoder(_group_dims(obs, self.obs_groups), encoders or {}, mix_dim, activation)
        self.feature: torch.Tensor | None = None

    def _get_latent_dim(self) -> int:
        return self.mix_dim

    def get_latent(
        self, obs: TensorDict, masks: torch.Tensor | None = None, hidden_state: HiddenState = None
    ) -> torch.Tensor:
        self.feature = self.encoder(super().get_latent(obs))
        return self.feature


# ---------------------------------------------------------------------------- exports
def _deterministic(model: MLPModel) -> nn.Module:
    return model.distribution.as_deterministic_output_module() if model.distribution is not None else nn.Identity()


class _ExportedLSTM(nn.Module):
    """Deterministic copy of a ``NavActor`` (normaliser, encoders, LSTM, MLP head; no align head)."""

    def __init__(self, model: NavActor) -> None:
        super().__init__()
        if not isinstance(model.rnn.rnn, nn.LSTM):
            raise NotImplementedError(f"export supports LSTM actors only, got {type(model.rnn.rnn).__name__}")
        self.obs_normalizer = copy.deepcopy(model.obs_normalizer)
        self.encoder = copy.deepcopy(model.encoder)
        self.lstm = copy.deepcopy(model.rnn.rnn).cpu()
        self.mlp = copy.deepcopy(model.mlp)
        self.deterministic_output = _deterministic(model)
        self.input_size = model.obs_dim
        shape = (self.lstm.num_layers, 1, self.lstm.hidden_size)
        self.register_buffer("hidden_state", torch.zeros(shape))
        self.register_buffer("cell_state", torch.zeros(shape))

    def step(
        self, x: torch.Tensor, h: torch.Tensor, c: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        z = self.encoder(self.obs_normalizer(x))
        z, (h, c) = self.lstm(z.unsqueeze(0), (h, c))
        return self.deterministic_output(self.mlp(z.squeeze(0))), h, c


class _JitLSTMActor(_ExportedLSTM):
    """TorchScript export: keeps its LSTM state between calls; ``reset()`` clears it."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        actions, h, c = self.step(x, self.hidden_state, self.cell_state)
        self.hidden_state[:] = h
        self.cell_state[:] = c
        return actions

    @torch.jit.export
    def reset(self) -> None:
        self.hidden_state[:] = 0.0
        self.cell_state[:] = 0.0


class _OnnxLSTMActor(_ExportedLSTM):
    """ONNX export with explicit state: ``(obs, h_in, c_in) -> (actions, h_out, c_out)``, batch 1."""

    is_recurrent: bool = True

    def forward(
        self, obs: torch.Tensor, h_in: torch.Tensor, c_in: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        return self.step(obs, h_in, c_in)

    def get_dummy_inputs(self) -> tuple[torch.Tensor, ...]:
        return (torch.zeros(1, self.input_size), torch.zeros_like(self.hidden_state), torch.zeros_like(self.cell_state))

    @property
    def input_names(self) -> list[str]:
        return ["obs", "h_in", "c_in"]

    @property
    def output_names(self) -> list[str]:
        return ["actions", "h_out", "c_out"]


class _ExportedFeedForward(nn.Module):
    """Deterministic feed-forward actor (NoMem) for TorchScript and ONNX (input ``obs``)."""

    is_recurrent: bool = False

    def __init__(self, model: NavActorMLP) -> None:
        super().__init__()
        self.obs_normalizer = copy.deepcopy(model.obs_normalizer)
        self.encoder = copy.deepcopy(model.encoder)
        self.memory = copy.deepcopy(model.memory)
        self.mlp = copy.deepcopy(model.mlp)
        self.deterministic_output = _deterministic(model)
        self.input_size = model.obs_dim

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.deterministic_output(self.mlp(self.memory(self.encoder(self.obs_normalizer(x)))))

    @torch.jit.export
    def reset(self) -> None:
        pass

    def get_dummy_inputs(self) -> tuple[torch.Tensor]:
        return (torch.zeros(1, self.input_size),)

    @property
    def input_names(self) -> list[str]:
        return ["obs"]

    @property
    def output_names(self) -> list[str]:
        return ["actions"]
