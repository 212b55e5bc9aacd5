"""Failure sites: a fall or a stuck foot is put at the nearest feature of the robot's lane, seen or not."""

from __future__ import annotations

import numpy as np

from resnav.eval.course_env import load_course
from resnav.eval.failure_sites import failure_sites
from resnav.eval.metrics import Trajectories


def test_failures_are_placed_at_the_feature_and_its_visibility() -> None:
    course = load_course("pits", 2)
    first, second = course.lane_feature_ids(0)[:2]
    pit, other = (course.terrain.features[fid - 1].shape for fid in (first, second))
    far = course.starts[0, :2]  # the start lies clear of every feature
    n, steps = 4, 3
    pos = np.repeat(far[None, None], steps + 1, axis=0).repeat(n, axis=1)
    pos[1:, 0] = [pit.cx, pit.cy]  # robot 0 falls in the first pit at step 0
    pos[-1, 2] = [other.cx, other.cy]  # robot 2 ends stuck in the second pit
    fell = np.zeros((steps, n), dtype=bool)
    fell[0, 0] = fell[1, 3] = True  # robot 3 falls at its start, away from any pit
    traj = Trajectories(
        pos=pos,
        yaw=np.zeros((steps + 1, n)),
        base_contact=np.zeros((steps, n), dtype=bool),
        fell=fell,
        target=course.targets[[0, 0, 0, 0], :2],
        dt=0.1,
        foot_depth=np.zeros((steps, n)),
    )
    metrics = {"fell": fell.any(axis=0), "in_pit": np.array([False, False, True, False]), "success": np.zeros(n, bool)}
    visible = np.ones((n, course.terrain.num_features + 1), dtype=bool)
    visible[0, first] = False
    sites = failure_sites(course, traj, metrics, np.zeros(n, dtype=int), visible)
    assert sites == ["unseen", None, "seen", "away"]
    metrics["success"][0] = True  # reached the target before it fell: not a failure
    assert failure_sites(course, traj, metrics, np.zeros(n, dtype=int), visible)[0] is None
