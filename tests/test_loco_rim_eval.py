"""``resnav eval loco --rim-starts``: shares over rim starts, reproducible, and able to tell a walker from a statue."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
import torch

from resnav.cli import main
from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.envs.locomotion import LocomotionEnv
from resnav.eval.loco_rim_starts import away_from_pit, evaluate_rim_starts, rim_start_env_cfg
from resnav.terrain.config import Ramp
from resnav.utils.rotations import yaw_from_quat
from tests.terrain_helpers import small_pit_terrain


def small_cfg(pits: Ramp | None = None):
    cfg = rim_start_env_cfg(num_envs=16, seed=3, level=2)
    terrain = small_pit_terrain(cfg.terrain, pits)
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


def test_pointed_commands_lead_away_from_the_pit_in_the_world_frame() -> None:
    env = LocomotionEnv(small_cfg(), verbose=False)
    rim = env.started_on_rim
    away = away_from_pit(env)
    assert torch.allclose(away[rim].norm(dim=1), torch.ones(int(rim.sum()))) and (away[~rim] == 0).all()
    features = env.training_terrain.terrain.features
    for i in torch.nonzero(rim).flatten().tolist():  # start = pit centre + a positive multiple of the direction
        shape = features[int(env.rim_pit[i]) - 1].shape
        offset = env.spawn_xy[i] - torch.tensor([shape.cx, shape.cy])
        assert float(offset @ away[i]) == pytest.approx(float(offset.norm()), rel=1e-4)
    before = env.command.value.clone()
    with torch.inference_mode():
        env.command.point(rim, away, torch.full((env.num_envs,), 0.8), env.base_yaw)
        yaw = yaw_from_quat(env.state.base_quat_w)
    c, s = torch.cos(yaw), torch.sin(yaw)
    vx, vy = env.command.value[:, 0], env.command.value[:, 1]
    world = torch.stack([c * vx - s * vy, s * vx + c * vy], dim=1)
    assert torch.allclose(world[rim], 0.8 * away[rim], atol=1e-5) and (env.command.value[rim, 2] == 0).all()
    assert torch.equal(env.command.value[~rim], before[~rim]), "robots off the rims keep their commands"


def test_the_command_direction_is_recorded_and_checked() -> None:
    policy = SHIPPED_POLICY_DIR / "policy.pt"
    assert evaluate_rim_starts(policy, small_cfg(), duration_s=0.2, progress=False, command="away")["command"] == "away"
    with pytest.raises(ValueError, match="unknown rim-start command 'sideways'"):
        evaluate_rim_starts(policy, small_cfg(), duration_s=0.1, progress=False, command="sideways")


def test_rim_command_needs_rim_starts() -> None:
    with pytest.raises(SystemExit, match="--rim-command: only with --rim-starts"):
        main(["eval", "loco", "--rim-command", "away"])
