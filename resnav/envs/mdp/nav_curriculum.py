"""Terrain curriculum for navigation: promotion on reaching the target, demotion otherwise."""

from __future__ import annotations

import torch

from resnav.envs.mdp.curriculum import TerrainCurriculum


class ReachCurriculum(TerrainCurriculum):
    """``TerrainCurriculum``'s levels and types, moved by success instead of walked distance.

    An env that ends its episode within reach of the target goes one level up, any other
    (timed out elsewhere, or fallen) one level down; past the top level it goes to a random
    level, as in legged_gym.
    """

    def update_reached(self, env_ids: torch.Tensor, reached: torch.Tensor) -> None:
        if not self.enabled or len(env_ids) == 0:
            return
        levels = self.levels[env_ids] + 2 * reached.long() - 1
        random_levels = torch.randint(0, self.num_levels, (len(env_ids),), generator=self.gen, device=levels.device)
        self.levels[env_ids] = torch.where(levels >= self.num_levels, random_levels, levels.clamp(min=0))
