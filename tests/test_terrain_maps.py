"""Traversability: the filter, and the pooled yaw-aligned maps (privileged and perceived)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from resnav.terrain import PLANNER_MAP, POLICY_MAP, TraversabilityMap, generate_terrain
from resnav.terrain.shapes import Box, Disc
from tests.terrain_helpers import SMALL, flat_with

ORIGIN = torch.zeros(1, 3)


def _map(items, yaw: float = 0.0, visible=None, method="pooled", spec=POLICY_MAP, pos=ORIGIN):
    terrain, layers = flat_with(items)
    m = TraversabilityMap(terrain, layers, spec, method)
    return m(pos, torch.tensor([yaw]), visible)[0]


def test_flat_ground_is_traversable_and_an_obstacle_is_not():
    m = _map([("obstacle", Box(0.9, 0.0, 0.2, 0.2), 0.8)])
    assert m.shape == (25, 25)
    c = 12
    assert m[c, c] == 1.0 and m[:, :5].min() == 1.0  # flat ground, away from the box
    cell = round(0.9 / 0.12)
    assert m[c + cell, c] == 0.0  # on the box (ahead of the robot, axis 0 forward)
    assert m[c - cell, c] == 1.0  # nothing behind


def test_pit_floor_and_obstacle_top_are_untraversable_not_just_their_rims():
    terrain, layers = flat_with([("obstacle", Box(-2.0, 0.0, 0.7, 0.7), 0.8), ("pit", Disc(2.0, 0.0, 0.7), 0.6)])
    ij = [np.round((np.array(p) - terrain.true.origin) / 0.04).astype(int) for p in ((-2.0, 0.0), (2.0, 0.0))]
    for i, j in ij:
        assert layers.true[i, j] == 0.0 and layers.base[i, j] == 1.0


@pytest.mark.parametrize("method", ["pooled", "fine"])
def test_thin_wall_survives_pooling_at_every_yaw(method):
    # a 10 cm wall 0.8 m ahead, crossing the map; tried at yaws that put it across any pooling phase
    for yaw in np.linspace(0.0, math.pi / 2, 7):
        wall = Box(0.8 * math.cos(yaw), 0.8 * math.sin(yaw), 0.05, 1.2, yaw)
        m = _map([("obstacle", wall, 0.8)], yaw=float(yaw), method=method)
        row = m[:, 12]  # the robot's forward axis
        assert row[12 + round(0.8 / 0.12)] == 0.0, (yaw, row)
        assert (m[12 + round(0.8 / 0.12) - 1 : 12 + round(0.8 / 0.12) + 2].amin(dim=0)[4:-4] == 0).all()


def test_pooling_never_loses_a_one_cell_pillar():
    # worst case: 4 cm pillar; without a filter band it would fall between pooled samples
    terrain, layers = flat_with([])
    layers.true[100, 100] = 0.0  # one blocked fine cell (on the grid, 0.0, 0.0 is cell 100)
    m = TraversabilityMap(terrain, layers)
    rng = np.random.default_rng(0)
    pos = torch.as_tensor(rng.uniform(-0.5, 0.5, (64, 2)), dtype=torch.float32)
    out = m(pos, torch.as_tensor(rng.uniform(-math.pi, math.pi, 64), dtype=torch.float32))
    assert (out.flatten(1).amin(dim=1) == 0.0).all()


def test_perceived_map_drops_invisible_obstacles_privileged_keeps_them():
    items = [("obstacle", Box(1.0, 0.0, 0.2, 0.2), 0.8), ("pit", Disc(-1.0, 0.0, 0.3), 0.6)]
    privileged = _map(items)
    none_seen = _map(items, visible=torch.tensor([[True, False, False]]))
    only_pit = _map(items, visible=torch.tensor([[True, False, True]]))
    assert privileged.min() == 0.0 and none_seen.min() == 1.0
    assert only_pit[:12].min() == 0.0 and only_pit[13:].min() == 1.0  # the pit is behind (axis 0 < 12)


def test_pooled_and_fine_maps_agree_up_to_one_cell_of_dilation():
    train = generate_terrain(SMALL)
    t = train.terrain
    pooled = TraversabilityMap(t, train.layers)
    fine = TraversabilityMap(t, train.layers, method="fine")
    gen = torch.Generator().manual_seed(0)
    pos = torch.rand(32, 2, generator=gen) * torch.tensor([24.0, 32.0])
    yaw = torch.rand(32, generator=gen) * 2 * math.pi
    vis = torch.rand(32, t.num_features + 1, generator=gen) < 0.5
    vis[:, 0] = True
    a, b = pooled(pos, yaw, vis), fine(pos, yaw, vis)
    assert (b == 0).any()  # the draw holds blocked cells
    assert ((a <= b + 1e-6).float().mean()) > 0.99  # pooled is the more cautious
    assert ((b == 0) <= (a == 0)).all()  # what the fine map blocks, the pooled one blocks too
    assert (a - b).abs().mean() < 0.05


def test_planner_map_is_eight_metres_at_four_centimetres():
    m = _map([("obstacle", Box(3.0, 3.0, 0.3, 0.3), 0.8)], spec=PLANNER_MAP)
    assert m.shape == (200, 200) and PLANNER_MAP.size == pytest.approx(8.0)
    assert m[175, 175] == 0.0 and m[100, 100] == 1.0


def test_bad_inputs_are_named():
    terrain, layers = flat_with([])
    m = TraversabilityMap(terrain, layers)
    with pytest.raises(ValueError, match=r"base_yaw must be \[N\] = \[1\]"):
        m(ORIGIN, torch.zeros(2))
    with pytest.raises(ValueError, match="method"):
        TraversabilityMap(terrain, layers, method="bicubic")  # type: ignore[arg-type]
