"""The navigation curriculum: promotion on reaching the target, and per-type level caps."""

from __future__ import annotations

import pytest
import torch

from resnav.envs.mdp.nav_curriculum import ReachCurriculum, column_top_levels
from resnav.terrain.config import TerrainConfig

NUM_ENVS, NUM_LEVELS, NUM_TYPES = 400, 10, 4


def curriculum() -> ReachCurriculum:
    gen = torch.Generator().manual_seed(0)
    return ReachCurriculum(NUM_ENVS, NUM_LEVELS, NUM_TYPES, 8.0, 3, gen, torch.device("cpu"))


def test_reaching_promotes_and_failing_demotes() -> None:
    cur = curriculum()
    cur.levels[:] = 5
    ids = torch.arange(NUM_ENVS)
    cur.update_reached(ids, ids % 2 == 0)
    assert (cur.levels[::2] == 6).all() and (cur.levels[1::2] == 4).all()


def test_capped_columns_stay_at_or_below_their_cap_and_the_others_climb() -> None:
    cur = curriculum()
    cur.cap_levels(torch.tensor([9, 9, 4, 2]))
    ids = torch.arange(NUM_ENVS)
    for _ in range(30):
        cur.update_reached(ids, torch.ones(NUM_ENVS, dtype=torch.bool))
    top = torch.tensor([9, 9, 4, 2])[cur.types]
    assert (cur.levels <= top).all()
    for column, cap in ((2, 4), (3, 2)):
        levels = cur.levels[cur.types == column]
        # past the cap an env goes to a random level up to it, so every level of the range is populated
        assert set(levels.tolist()) == set(range(cap + 1))
    assert cur.levels[cur.types == 0].max() > 4


def test_caps_clamp_levels_restored_from_an_uncapped_run() -> None:
    cur = curriculum()
    state = {"levels": torch.full((NUM_ENVS,), 8), "types": cur.types.clone(), "num_types": NUM_TYPES}
    cur.cap_levels(torch.tensor([9, 9, 4, 4]))
    cur.load_state_dict(state)
    pits = cur.types >= 2
    assert (cur.levels[pits] == 4).all() and (cur.levels[~pits] == 8).all()


def test_column_top_levels_follow_the_terrain_types() -> None:
    terrain = TerrainConfig(repeats=2)
    top = column_top_levels(terrain, {"pits_hilly": 4})
    expected = [4 if terrain.column_type(c) == "pits_hilly" else terrain.num_rows - 1 for c in range(8)]
    assert top.tolist() == expected


@pytest.mark.parametrize(
    ("caps", "message"), [({"pits_stairs": 3}, "not among the terrain types"), ({"pits_hilly": 10}, "must be in")]
)
def test_bad_level_caps_are_refused_by_name(caps: dict[str, int], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        column_top_levels(TerrainConfig(), caps)
