"""The demo's summary table: one line per run with the same outcome split as ``table1.md``."""

from __future__ import annotations

import numpy as np

from resnav.eval.course_env import TestEnvSpec
from resnav.eval.demo import summary_table
from resnav.eval.metrics import robot_metrics
from resnav.eval.runner import RunKey, RunResult
from tests.test_eval_metrics import hand_made


def test_summary_line_splits_the_failures_like_the_outcomes_table() -> None:
    traj = hand_made()  # 2 of 4 reach; one falls, one stands stuck with a foot in a pit
    key = RunKey("ours", 0, TestEnvSpec("pits", 0.0))
    run = RunResult(key, "model.pt", traj, robot_metrics(traj), np.zeros(4), np.ones((4, 2)), wall_s=1.0)
    header, line = summary_table([run]).splitlines()
    assert header.split()[6:11] == ["fell", "in", "pit", "stalled", "moving"]
    cells = line.split()
    assert cells[:3] == ["Pits-0", "ours", "50%"]
    assert cells[5:9] == ["25%", "25%", "0%", "0%"], line  # fell, in pit, stalled elsewhere, moving
    assert cells[-1] == "model.pt"
