"""``diagnostics/hidden_feature_outcomes.py --by-radius`` on a hand-made results dict: the robots that
could not see a feature, split by that feature's size."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from resnav.eval.course_env import load_course

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "diagnostics"))
from hidden_feature_outcomes import radius_rows

LANES = 8


def test_radius_rows_put_each_blind_robot_in_the_quarter_of_its_hidden_pit():
    course = load_course("pits", LANES)
    radius = np.array(
        [course.terrain.features[course.lane_feature_ids(lane)[1] - 1].shape.radius for lane in range(LANES)]
    )
    big = radius > np.median(radius)
    robots = {  # every robot blind to #1; the ones facing a big #1 fall, the others reach; lane 7 sees everything
        "lane": list(range(LANES)),
        "lane_features_visible": [[True, lane == LANES - 1, True] for lane in range(LANES)],
        "success": [int(not b) for b in big],
        "misstep": [1] * LANES,
        "fell": [int(b) for b in big],
    }
    results = {
        "eval": {"lanes": LANES, "course_seed": 0},
        "runs": [{"env": "Pits-50", "setting": "ours", "robots": robots}],
    }
    rows = radius_rows(results, "Pits-50", feature=1)
    assert sum(n for _, _, _, n, *_ in rows) == LANES - 1, "only the robots blind to #1"
    lows = [low for _, low, _, *_ in rows]
    assert lows == sorted(lows) and rows[0][1] == radius[:-1].min() and rows[-1][2] == radius[:-1].max()
    _, _, _, _, reached, _, fell, depth = rows[0]
    assert (reached, fell) == (1.0, 0.0), "the smallest quarter holds the small pits, which these robots passed"
    _, _, _, _, reached_big, _, fell_big, _ = rows[-1]
    assert (reached_big, fell_big) == (0.0, 1.0), "the largest quarter holds the big pits, which these robots fell into"
    assert 0.5 <= depth <= 1.0, "the course draws pits 0.5-1.0 m deep"
    with pytest.raises(ValueError, match=r"features #0-#2, got #3"):
        radius_rows(results, "Pits-50", feature=3)
