"""Where a robot failed: at a feature of its lane it could see, at one it could not, or away from both.

A failure is a fall, or a stall with a foot stuck in a pit, of a robot that did not reach its target
(``robot_metrics``). Its site is the base position after the first fall step, or at the end of the
episode for a stall; the feature is the nearest one of the robot's lane whose outline lies within
``radius`` of that position.
"""

from __future__ import annotations

import numpy as np

from resnav.eval.metrics import NEVER, Trajectories, first_fall
from resnav.terrain.courses import TestCourse

SITES = ("seen", "unseen", "away")  # at a visible feature, at an invisible one, no feature within reach


def lane_feature_gaps(course: TestCourse, lane: int, x: float, y: float) -> tuple[np.ndarray, list[float]]:
    """Ids of the features of ``lane`` and the signed distance [m] from ``(x, y)`` to each one's outline."""
    ids = course.lane_feature_ids(lane)
    return ids, [float(course.terrain.features[fid - 1].shape.sdf(np.array(x), np.array(y))) for fid in ids]


def failure_sites(
    course: TestCourse,
    traj: Trajectories,
    metrics: dict[str, np.ndarray],
    lanes: np.ndarray,
    visible: np.ndarray,
    radius: float = 0.6,
) -> list[str | None]:
    """Per robot: one of ``SITES`` if it failed, else None. ``visible`` [N, F + 1] is per robot."""
    falls = first_fall(traj)
    sites: list[str | None] = []
    for robot, lane in enumerate(lanes):
        if metrics["success"][robot] or not (metrics["fell"][robot] or metrics["in_pit"][robot]):
            sites.append(None)
            continue
        x, y = traj.pos[falls[robot] + 1 if falls[robot] != NEVER else -1, robot]
        ids, gaps = lane_feature_gaps(course, int(lane), x, y)
        if not gaps or min(gaps) > radius:
            sites.append("away")
        else:
            sites.append("seen" if visible[robot, ids[int(np.argmin(gaps))]] else "unseen")
    return sites
