"""``resnav eval loco --rim-starts``: shares over rim starts, reproducible, and able to tell a walker from a statue."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
import torch

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.eval.loco_rim_starts import evaluate_rim_starts, rim_start_env_cfg
from resnav.terrain.config import Ramp


def small_cfg(pits: Ramp | None = None):
    pits = pits or Ramp(2, 8)
    cfg = rim_start_env_cfg(num_envs=16, seed=3, level=2)
    terrain = replace(cfg.terrain, num_rows=3, tile_size=4.0, pits=replace(cfg.terrain.pits, count=pits))
    return replace(cfg, terrain=terrain, nthread=2)


class Statue(torch.nn.Module):
    """Holds the default joint pose: zero actions."""

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.zeros(obs.shape[0], 12)


def test_rim_start_shares_add_up_and_repeat_with_the_seed() -> None:
    policy = SHIPPED_POLICY_DIR / "policy.pt"
    first = evaluate_rim_starts(policy, small_cfg(), duration_s=2.0, walk_away_m=0.6, progress=False)
    again = evaluate_rim_starts(policy, small_cfg(), duration_s=2.0, walk_away_m=0.6, progress=False)
    assert first == again
    assert first["rim_starts"] == 8  # the two pit columns of four
    shares = first["fall_rate"] + first["walked_away_rate"] + first["stuck_rate"] + first["left_terrain_rate"]
    assert shares == pytest.approx(1.0)
    assert first["walked_away_rate"] > 0.0  # the trained policy walks some robots off the rim


def test_a_robot_that_does_not_walk_never_walks_away(tmp_path: Path) -> None:
    path = tmp_path / "statue.pt"
    torch.jit.script(Statue()).save(str(path))
    result = evaluate_rim_starts(path, small_cfg(), duration_s=2.0, walk_away_m=0.6, progress=False)
    assert result["walked_away_rate"] == 0.0 and result["fall_rate"] + result["stuck_rate"] == pytest.approx(1.0)


def test_a_terrain_without_pits_is_refused() -> None:
    with pytest.raises(ValueError, match="no env started on a pit rim"):
        evaluate_rim_starts(SHIPPED_POLICY_DIR / "policy.pt", small_cfg(Ramp(0, 0)), duration_s=0.1, progress=False)
