"""Terrain curriculum for navigation: promotion on reaching the target, demotion otherwise."""

from __future__ import annotations

import torch

from resnav.envs.mdp.curriculum import TerrainCurriculum
from resnav.terrain.config import TerrainConfig


def column_top_levels(terrain: TerrainConfig, level_caps: dict[str, int]) -> torch.Tensor:
    """The highest level of each type column of ``terrain``: ``level_caps[type]`` where given, else
    the top row."""
    unknown = set(level_caps) - set(terrain.types)
    if unknown:
        raise ValueError(f"level_caps: {sorted(unknown)} not among the terrain types {terrain.types}")
    top = terrain.num_rows - 1
    for name, cap in level_caps.items():
        if not 0 <= cap <= top:
            raise ValueError(f"level_caps[{name!r}] = {cap} must be in [0, {top}]")
    return torch.tensor([level_caps.get(terrain.column_type(c), top) for c in range(terrain.num_cols)])


class ReachCurriculum(TerrainCurriculum):
    """``TerrainCurriculum``'s levels and types, moved by success instead of walked distance.

    An env that ends its episode within reach of the target goes one level up, any other
    (timed out elsewhere, or fallen) one level down; past the top level it goes to a random
    level, as in legged_gym. ``cap_levels`` lowers the top level of chosen type columns.
    """

    top_levels: torch.Tensor | None = None  # per type column; None: every column reaches num_levels - 1

    def cap_levels(self, top_levels: torch.Tensor) -> None:
        """Keep the envs of type column ``c`` at or below ``top_levels[c]``; past it they go to a
        random level in ``[0, top_levels[c]]``. Envs already above their cap are clamped to it."""
        if top_levels.shape != (self.num_types,) or top_levels.min() < 0 or top_levels.max() >= self.num_levels:
            raise ValueError(
                f"top levels must be one per type column ({self.num_types}) in [0, {self.num_levels - 1}], "
                f"got {top_levels.tolist()}"
            )
        self.top_levels = top_levels.to(self.levels.device)
        self._clamp_to_caps()

    def update_reached(self, env_ids: torch.Tensor, reached: torch.Tensor) -> None:
        if not self.enabled or len(env_ids) == 0:
            return
        levels = self.levels[env_ids] + 2 * reached.long() - 1
        if self.top_levels is None:
            random_levels = torch.randint(0, self.num_levels, (len(env_ids),), generator=self.gen, device=levels.device)
            self.levels[env_ids] = torch.where(levels >= self.num_levels, random_levels, levels.clamp(min=0))
            return
        top = self.top_levels[self.types[env_ids]]
        draw = torch.rand(len(env_ids), generator=self.gen, device=levels.device)
        random_levels = (draw * (top + 1)).long().minimum(top)
        self.levels[env_ids] = torch.where(levels > top, random_levels, levels.clamp(min=0))

    def load_state_dict(self, state: dict[str, torch.Tensor | int]) -> None:
        """As ``TerrainCurriculum``'s, then clamped to the caps (a capped fine-tune of a run that
        climbed higher)."""
        super().load_state_dict(state)
        if self.top_levels is not None:
            self._clamp_to_caps()

    def _clamp_to_caps(self) -> None:
        self.levels.copy_(torch.minimum(self.levels, self.top_levels[self.types]))
