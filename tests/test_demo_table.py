"""The demo's summary table: one line per run with the same outcome split as ``table1.md``."""

from __future__ import annotations

import numpy as np

from resnav.eval.course_env import TestEnvSpec
from resnav.eval.demo import summary_table
from resnav.eval.metrics import robot_metrics
from resnav.eval.report import outcome_shares
from resnav.eval.runner import RunKey, RunResult
from tests.test_eval_metrics import hand_made


def test_summary_line_splits_the_failures_like_the_outcomes_table() -> None:
    traj = hand_made()  # 2 of 4 reach; one falls, one stands stuck with a foot in a pit
    key = RunKey("ours", 0, TestEnvSpec("pits", 0.0))
    run = RunResult(key, "model.pt", traj, robot_metrics(traj), np.zeros(4), np.ones((4, 2)), wall_s=1.0)
    header, line = summary_table([run]).splitlines()
    assert header.split()[6:12] == ["fell", "in", "pit", "short", "stalled", "moving"]
    cells = line.split()
    assert cells[:3] == ["Pits-0", "ours", "50%"]
    assert cells[5:10] == ["25%", "25%", "0%", "0%", "0%"], line  # fell, in pit, short, stalled elsewhere, moving
    assert cells[-1] == "model.pt"


def test_a_robot_that_stalls_just_outside_the_radius_stalled_short_of_the_target() -> None:
    traj = hand_made()
    traj.pos[:, 1, 0] = traj.target[1, 0] - 0.6  # robot 1 stands 0.6 m short all along, its foot in a pit
    traj.foot_depth[-1, 1] = 0.0  # now on the ground: it stalled short of the target, not in a pit
    key = RunKey("ours", 0, TestEnvSpec("obstacles", 0.5))
    run = RunResult(key, "model.pt", traj, robot_metrics(traj), np.zeros(4), np.ones((4, 2)), wall_s=1.0)
    shares = outcome_shares([run])
    assert shares["short"] == 25.0 and shares["stalled"] == 0.0 and shares["in_pit"] == 0.0, shares
    traj.pos[:, 1, 0] = traj.target[1, 0] - 3.0  # 3 m short: stalled elsewhere
    run = RunResult(key, "model.pt", traj, robot_metrics(traj), np.zeros(4), np.ones((4, 2)), wall_s=1.0)
    shares = outcome_shares([run])
    assert shares["short"] == 0.0 and shares["stalled"] == 25.0, shares
