"""``diagnostics/unfinished_robots.py`` on hand-made trajectories: the failures without a fall or a foot in a
pit split into rim stalls, other stalls and robots still moving, with what they were told."""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from resnav.eval.metrics import Trajectories, robot_metrics
from resnav.terrain.shapes import Disc

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "diagnostics"))
from unfinished_robots import CLASSES, unfinished_rows

STEPS, DT, ROBOTS = 100, 0.1, 5


def _course() -> SimpleNamespace:
    """One lane with a pit of radius 0.5 m at x = 3 m (feature 1) and another at x = 6 m (feature 2)."""
    features = [SimpleNamespace(shape=Disc(3.0, 0.0, 0.5)), SimpleNamespace(shape=Disc(6.0, 0.0, 0.5))]
    return SimpleNamespace(terrain=SimpleNamespace(features=features), lane_feature_ids=lambda lane: np.array([1, 2]))


def _episode() -> tuple[SimpleNamespace, np.ndarray]:
    """All robots walk +x from the origin toward a target at x = 9 m, in one lane.

    0: steps into pit 1 at x = 2.6, backs to x = 2.3 and stands there, told 0.6 m/s on (a rim stall);
    1: stands at x = 1 from the start (a stall away from the pits), told 0.1 m/s;
    2: walks on slowly, 0.1 m/s (still moving);
    3: reaches the target; 4: falls.
    """
    pos = np.zeros((STEPS + 1, ROBOTS, 2))
    t = np.arange(STEPS + 1) * DT
    pos[:, 0, 0] = np.minimum(t, 2.6)
    pos[27:, 0, 0] = 2.3
    pos[:, 1, 0] = 1.0
    pos[:, 2, 0] = 0.1 * t
    pos[:, 3, 0] = np.minimum(t, 9.0)
    pos[:, 4, 0] = np.minimum(t, 4.0)
    depth = np.zeros((STEPS, ROBOTS))
    depth[25:27, 0] = 0.3
    fell = np.zeros((STEPS, ROBOTS), bool)
    fell[40:, 4] = True
    target = np.tile([9.0, 0.0], (ROBOTS, 1))
    traj = Trajectories(pos, np.zeros((STEPS + 1, ROBOTS)), np.zeros((STEPS, ROBOTS), bool), fell, target, DT, depth)
    commands = np.zeros((STEPS, ROBOTS, 3))
    commands[:, 0, 0], commands[:, 1, 1], commands[:, 2, 0] = 0.6, 0.1, 0.1
    result = SimpleNamespace(
        traj=traj,
        metrics=robot_metrics(traj),
        lanes=np.zeros(ROBOTS, int),
        lane_visible=[[False, True]] + [[True, True]] * (ROBOTS - 1),
    )
    return result, commands


def test_unfinished_robots_are_split_by_where_they_ended() -> None:
    result, commands = _episode()
    rows = {row[0]: row[1:] for row in unfinished_rows(result, _course(), commands, rim=0.5, last_s=2.0)}
    assert set(rows) == set(CLASSES)
    # the rim stall misstepped, stands at the unseen pit it stepped into and is told to walk on
    assert rows[CLASSES[0]] == (1, 1, 1, 1, pytest.approx(6.7), pytest.approx(0.6))
    assert rows[CLASSES[1]] == (1, 0, 0, 0, pytest.approx(8.0), pytest.approx(0.1))
    assert rows[CLASSES[2]] == (1, 0, 0, 0, pytest.approx(8.0), pytest.approx(0.1))
