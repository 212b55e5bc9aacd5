"""``diagnostics/after_misstep.py`` on hand-made trajectories: the command along the approach after a
robot's first misstep, whether it got out, and how soon it fell."""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from resnav.eval.metrics import MetricsConfig, Trajectories, robot_metrics

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "diagnostics"))
from after_misstep import response_rows

STEPS, DT = 30, 0.1


def _episode() -> tuple[SimpleNamespace, np.ndarray]:
    """Robot 0 walks +x, steps in at step 10, backs out at 0.4 m/s and walks on to its target; robot 1
    walks +y (yaw 90 deg, commands in its base frame), steps in at step 12, keeps going and falls at 18."""
    t = np.arange(STEPS + 1) * DT
    pos = np.zeros((STEPS + 1, 2, 2))
    pos[:, 0, 0] = 0.5 * t
    pos[:, 1, 1] = 0.5 * np.minimum(t, 1.8)
    yaw = np.zeros((STEPS + 1, 2))
    yaw[:, 1] = np.pi / 2
    depth = np.zeros((STEPS, 2))
    depth[10:14, 0] = 0.3
    depth[12:, 1] = 0.5
    fell = np.zeros((STEPS, 2), bool)
    fell[18:, 1] = True
    target = np.array([[0.5 * STEPS * DT, 0.0], [0.0, 9.0]])
    traj = Trajectories(pos, yaw, np.zeros((STEPS, 2), bool), fell, target, DT, depth)
    commands = np.zeros((STEPS, 2, 3))
    commands[:, 0, 0] = 0.5
    commands[11:21, 0, 0] = -0.4  # backing out for the second after the misstep
    commands[:, 1, 0] = 0.5  # straight on
    return SimpleNamespace(traj=traj, metrics=robot_metrics(traj)), commands


def test_response_rows_split_the_command_after_a_misstep_by_outcome() -> None:
    result, commands = _episode()
    rows = {row[0]: row[1:] for row in response_rows(result, commands, MetricsConfig().pit_foot_depth)}
    assert set(rows) == {"reached", "fell"}
    robots, along, backing, out, to_fall = rows["reached"]
    assert (robots, along, backing, out) == (1, pytest.approx(-0.4), 100.0, 100.0) and np.isnan(to_fall)
    robots, along, backing, out, to_fall = rows["fell"]
    assert (robots, along, backing, out, to_fall) == (1, pytest.approx(0.5), 0.0, 0.0, pytest.approx(0.6))
