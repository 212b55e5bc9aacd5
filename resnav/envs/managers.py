"""Term configs and the small managers that evaluate them (the Isaac Lab / mjlab pattern).

A term is a plain function ``f(env, **params) -> Tensor`` or a small class with
``__init__(env, **params)``, ``__call__(env) -> Tensor`` and ``reset(env_ids)``
for terms that keep state. Configs list terms by name; the env only orchestrates.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import torch


@dataclass
class ObsTerm:
    """One observation term: ``clip(func(env, **params) * scale + noise, -clip, clip)``."""

    func: Callable[..., torch.Tensor] | type
    params: dict[str, Any] = field(default_factory=dict)
    scale: float = 1.0
    noise: float = 0.0  # half-width of uniform noise, in scaled units
    clip: float | None = None


@dataclass
class RewTerm:
    """One reward term, ``weight * func(env, **params) * dt`` per step (legged_gym's convention).

    ``after_clip``: added after a negative step total is clipped to 0, as legged_gym adds its
    termination reward, so a penalty on falling survives the clipping."""

    func: Callable[..., torch.Tensor] | type
    weight: float
    params: dict[str, Any] = field(default_factory=dict)
    after_clip: bool = False


@dataclass
class DoneTerm:
    """One termination term: the episode ends where ``func(env, **params)`` is True."""

    func: Callable[..., torch.Tensor]
    params: dict[str, Any] = field(default_factory=dict)


def evaluate_terminations(terms: dict[str, DoneTerm], env: Any) -> tuple[dict[str, torch.Tensor], torch.Tensor]:
    """Each term's bool [N] (where it fired) and their union (all False without terms)."""
    reasons = {k: t.func(env, **t.params) for k, t in terms.items()}
    terminated = torch.zeros(env.num_envs, dtype=torch.bool, device=env.device)
    for fired in reasons.values():
        terminated |= fired
    return reasons, terminated


def _instantiate(func: Callable | type, env: Any, params: dict[str, Any]) -> Callable[[Any], torch.Tensor]:
    """Bind a term: stateful classes are built once with the env, functions get their params."""
    if inspect.isclass(func):
        return func(env, **params)
    return lambda e: func(e, **params)


class ObservationGroup:
    """Evaluates a list of named terms and concatenates them into one [N, D] tensor."""

    def __init__(self, name: str, terms: dict[str, ObsTerm], env: Any, add_noise: bool = True) -> None:
        self.name = name
        self.cfgs = terms
        self.add_noise = add_noise
        self._terms = {k: _instantiate(t.func, env, t.params) for k, t in terms.items()}
        self.dims = {k: int(fn(env).shape[-1]) for k, fn in self._terms.items()}

    @property
    def dim(self) -> int:
        return sum(self.dims.values())

    def reset(self, env_ids: torch.Tensor) -> None:
        for fn in self._terms.values():
            if hasattr(fn, "reset"):
                fn.reset(env_ids)

    def compute(self, env: Any) -> torch.Tensor:
        parts = []
        for name, fn in self._terms.items():
            cfg = self.cfgs[name]
            value = fn(env) * cfg.scale
            if self.add_noise and cfg.noise > 0:
                value = value + (2 * torch.rand_like(value) - 1) * cfg.noise
            if cfg.clip is not None:
                value = value.clamp(-cfg.clip, cfg.clip)
            parts.append(value)
        return torch.cat(parts, dim=-1)

    def table(self) -> str:
        rows = [f"Observation group '{self.name}' ({self.dim} values)"]
        rows += [
            f"  {k:28s} dim {d:4d}  scale {self.cfgs[k].scale:g}  noise {self.cfgs[k].noise:g}"
            for k, d in self.dims.items()
        ]
        return "\n".join(rows)


class RewardManager:
    """Weighted sum of reward terms; keeps per-term episode sums for logging."""

    def __init__(self, terms: dict[str, RewTerm], env: Any, dt: float, clip_negative_total: bool = False) -> None:
        self.cfgs = {k: t for k, t in terms.items() if t.weight != 0.0}
        self.dt = dt
        self.clip_negative_total = clip_negative_total
        self._terms = {k: _instantiate(t.func, env, t.params) for k, t in self.cfgs.items()}
        self.episode_sums = {k: torch.zeros(env.num_envs, device=env.device) for k in self.cfgs}

    def compute(self, env: Any) -> torch.Tensor:
        total = torch.zeros(env.num_envs, device=env.device)
        unclipped = torch.zeros_like(total)
        for name, fn in self._terms.items():
            value = fn(env) * (self.cfgs[name].weight * self.dt)
            self.episode_sums[name] += value
            if self.cfgs[name].after_clip:
                unclipped += value
            else:
                total += value
        if self.clip_negative_total:
            total.clamp_(min=0.0)
        return total + unclipped

    def reset(self, env_ids: torch.Tensor, episode_time_s: torch.Tensor) -> dict[str, float]:
        """Per-term mean reward per second over the finished episodes; clears their sums."""
        log = {}
        duration = episode_time_s.clamp(min=1e-6)
        for name, sums in self.episode_sums.items():
            log[f"Episode_Reward/{name}"] = float((sums[env_ids] / duration).mean()) if len(env_ids) else 0.0
            sums[env_ids] = 0.0
        for fn in self._terms.values():
            if hasattr(fn, "reset"):
                fn.reset(env_ids)
        return log

    def table(self) -> str:
        rows = ["Reward terms"] + [f"  {k:28s} weight {t.weight:g}" for k, t in self.cfgs.items()]
        return "\n".join(rows)
