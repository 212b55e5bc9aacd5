"""``diagnostics/route_offsets.py`` on hand-made trajectories: which side a robot bows out to first,
and where it stands when it passes the first feature's x."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "diagnostics"))
from route_offsets import first_bow_side, offset_at


def _paths() -> np.ndarray:
    """[T, 3 robots, 2]: straight ahead; bowing to -y by 1.5 m; to +y by 1 m, then back past -1 m."""
    t = np.linspace(0.0, 1.0, 11)
    x = 2.0 + 6.0 * t
    straight = np.stack([x, np.full_like(t, 4.5)], -1)
    bow_low = np.stack([x, 7.5 - 1.5 * np.sin(np.pi * t)], -1)
    swing = np.stack([x, 10.5 + np.where(t < 0.5, 1.0 * np.sin(2 * np.pi * t), -1.2 * np.sin(np.pi * t))], -1)
    return np.stack([straight, bow_low, swing], 1).astype(np.float32)


def test_first_bow_side_names_the_side_reached_first() -> None:
    xy = _paths()
    lateral = xy[:, :, 1] - xy[:1, :, 1]
    assert first_bow_side(lateral, 0.9).tolist() == [0, -1, 1]
    assert first_bow_side(lateral, 2.0).tolist() == [0, 0, 0]


def test_offset_at_reads_the_lateral_offset_where_the_robot_first_gets_that_far() -> None:
    xy = _paths()
    at = offset_at(xy, 1.1)  # the first sample past 1.1 m is at t = 0.2 (1.2 m ahead)
    assert at[0] == pytest.approx(0.0)
    assert at[1] == pytest.approx(-1.5 * np.sin(np.pi * 0.2), abs=1e-5)
    assert at[2] == pytest.approx(np.sin(2 * np.pi * 0.2), abs=1e-5)
    assert np.isnan(offset_at(xy, 7.0)).all()  # nobody gets 7 m ahead of its start
