"""The foot height scan: pattern, frames, flat floors, and perceived versus true."""

from __future__ import annotations

import math

import numpy as np
import torch

from resnav.terrain import FootHeightScan, HeightGrid, LayeredGrid, Terrain, height_layers, ring_pattern
from resnav.terrain.shapes import Box
from tests.terrain_helpers import flat_with

FEET = torch.tensor([[0.36, 0.22], [0.36, -0.22], [-0.36, 0.22], [-0.36, -0.22]])


def _feet(xy: torch.Tensor, z: float | torch.Tensor) -> torch.Tensor:
    """[N, 4, 3] feet at the standing offsets around base positions ``xy`` [N, 2] (yaw 0)."""
    out = torch.zeros(len(xy), 4, 3)
    out[..., :2] = xy[:, None] + FEET
    out[..., 2] = torch.as_tensor(z)
    return out


def test_pattern_has_52_points_on_five_rings():
    p = ring_pattern()
    assert p.shape == (52, 2)
    radii = p.norm(dim=1)
    for n, r, chunk in zip(
        (6, 8, 10, 12, 16), (0.08, 0.16, 0.26, 0.36, 0.48), radii.split([6, 8, 10, 12, 16]), strict=True
    ):
        assert len(chunk) == n
        np.testing.assert_allclose(chunk, r, atol=1e-6)


def test_scan_over_a_flat_floor_is_constant_and_relative_to_the_foot():
    grid = HeightGrid.flat(10, 10, height=0.3)
    terrain = Terrain(grid, grid, np.zeros(grid.shape, np.int32), ())
    scan = FootHeightScan(height_layers(terrain))
    n = 64
    gen = torch.Generator().manual_seed(0)
    xy = torch.rand(n, 2, generator=gen) * 6 - 3
    foot_z = torch.rand(n, 4, generator=gen) * 0.2 + 0.3
    out = scan(_feet(xy, foot_z), torch.rand(n, generator=gen) * 2 * math.pi)
    assert out.shape == (n, 208)
    want = (0.3 - foot_z).repeat_interleave(52, dim=1)
    np.testing.assert_allclose(out, want, atol=1e-6)


def test_bilinear_scan_is_exact_on_a_tilted_plane_and_turns_with_yaw():
    g = HeightGrid.flat(10, 10)
    x = g.origin[0] + np.arange(g.shape[0])[:, None] * g.resolution
    y = g.origin[1] + np.arange(g.shape[1])[None, :] * g.resolution
    plane = (0.1 * x + 0.05 * y).astype(np.float32)
    layers = LayeredGrid(plane, plane, np.zeros(g.shape, np.int32), g.resolution, g.origin)
    scan = FootHeightScan(layers)
    feet = _feet(torch.zeros(2, 2), 0.0)
    yaw = torch.tensor([0.0, math.pi / 2])
    pts = scan.points(feet, yaw)
    np.testing.assert_allclose(scan(feet, yaw), 0.1 * pts[..., 0] + 0.05 * pts[..., 1], atol=1e-5)
    # yaw pi/2 turns the first ring point (+x of the foot) to +y of the foot
    np.testing.assert_allclose(pts[1, 0] - feet[1, 0, :2], [0.0, 0.08], atol=1e-6)


def test_scan_sees_an_invisible_pit_only_in_the_true_grid():
    terrain, _ = flat_with([("pit", Box(0.36, 0.22, 0.3, 0.3), 0.6)])
    scan = FootHeightScan(height_layers(terrain))
    feet, yaw = _feet(torch.zeros(1, 2), 0.0), torch.zeros(1)
    hidden = torch.tensor([[True, False]])
    true, seen = scan(feet, yaw), scan(feet, yaw, hidden)
    lf = slice(0, 52)  # the LF foot stands over the pit
    assert (true[0, lf][:6] < -0.5).all()  # inner ring falls into the pit
    np.testing.assert_allclose(seen[0], 0.0, atol=1e-6)  # perceived: flat
    visible = scan(feet, yaw, torch.tensor([[True, True]]))
    np.testing.assert_allclose(visible, true)
