"""legged_gym's terrain curriculum: envs move between difficulty rows by how far they walk."""

from __future__ import annotations

import torch


class TerrainCurriculum:
    """Per-env terrain level (row) and type (column) of the tile grid.

    At reset an env is promoted if it walked more than half a tile, and demoted if it
    walked less than half of what its command asked for; past the top level it goes
    to a random level (so the top stays populated without collapsing onto it).
    """

    def __init__(
        self,
        num_envs: int,
        num_levels: int,
        num_types: int,
        tile_size: float,
        max_init_level: int,
        generator: torch.Generator,
        device: torch.device,
        enabled: bool = True,
    ) -> None:
        self.num_levels = num_levels
        self.num_types = num_types
        self.tile_size = tile_size
        self.enabled = enabled
        self.gen = generator
        top = min(max_init_level, num_levels - 1)
        self.levels = torch.randint(0, top + 1, (num_envs,), generator=generator, device=device)
        self.types = torch.arange(num_envs, device=device) % num_types

    def update(self, env_ids: torch.Tensor, distance: torch.Tensor, commanded_distance: torch.Tensor) -> None:
        if not self.enabled or len(env_ids) == 0:
            return
        up = distance > self.tile_size / 2
        down = (distance < 0.5 * commanded_distance) & ~up
        levels = self.levels[env_ids] + up.long() - down.long()
        beyond = levels >= self.num_levels
        random_levels = torch.randint(0, self.num_levels, (len(env_ids),), generator=self.gen, device=levels.device)
        self.levels[env_ids] = torch.where(beyond, random_levels, levels.clamp(min=0))

    def state_dict(self) -> dict[str, torch.Tensor | int]:
        return {"levels": self.levels.clone(), "types": self.types.clone(), "num_types": self.num_types}

    def load_state_dict(self, state: dict[str, torch.Tensor | int]) -> None:
        """Levels and columns of a saved run. A run saved on another number of type columns (a
        fine-tune onto a terrain with more types) keeps its levels but not its columns: every
        column of this terrain gets its share of the envs."""
        if state["levels"].shape != self.levels.shape:
            raise ValueError(
                f"curriculum state is for {state['levels'].shape[0]} envs, this env has {self.levels.shape[0]}"
            )
        self.levels.copy_(state["levels"])
        saved_types = state.get("num_types", int(state["types"].max()) + 1)
        if saved_types == self.num_types:
            self.types.copy_(state["types"])
        else:
            print(
                f"curriculum: saved on {saved_types} type columns, this terrain has {self.num_types}; columns re-dealt"
            )
