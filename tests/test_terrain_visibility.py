"""Perception failures: visibility draws and the perceived height grid."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from resnav.terrain import FeatureVisibility, draw_visibility, generate_terrain, height_layers, perceived_grid
from tests.terrain_helpers import SMALL


@pytest.fixture(scope="module")
def terrain():
    return generate_terrain(SMALL).terrain


def test_visibility_zero_removes_every_obstacle_and_pit(terrain):
    vis = draw_visibility(1, terrain.num_features, 0.0)[0]
    seen = perceived_grid(terrain, vis)
    np.testing.assert_array_equal(seen.heights, terrain.base.heights)
    feats = terrain.feature_ids > 0
    assert (np.abs(terrain.true.heights - seen.heights)[feats] >= 0.5 - 1e-5).all()


def test_visibility_one_perceives_the_true_grid(terrain):
    vis = draw_visibility(1, terrain.num_features, 1.0)[0]
    np.testing.assert_array_equal(perceived_grid(terrain, vis).heights, terrain.true.heights)


def test_partial_visibility_removes_exactly_the_invisible_features(terrain):
    vis = draw_visibility(1, terrain.num_features, 0.5, generator=torch.Generator().manual_seed(0))[0].numpy()
    seen = perceived_grid(terrain, vis).heights
    ids = terrain.feature_ids
    np.testing.assert_array_equal(seen[vis[ids]], terrain.true.heights[vis[ids]])
    np.testing.assert_array_equal(seen[~vis[ids]], terrain.base.heights[~vis[ids]])


@pytest.mark.parametrize("ratio", [0.0, 0.3, 0.5, 1.0])
def test_exact_mode_shows_floor_or_ceil_of_v_n_and_v_over_the_envs(terrain, ratio):
    n = terrain.num_features
    vis = draw_visibility(64, n, ratio, exact=True)
    assert vis[:, 0].all()  # the 'no feature' id is always visible
    seen = vis[:, 1:].sum(dim=1)
    assert set(seen.tolist()) <= {int(np.floor(ratio * n)), int(np.ceil(ratio * n))}
    assert abs(seen.float().mean() / n - ratio) <= 2 / 64
    assert ratio in (0.0, 1.0) or len({tuple(v.tolist()) for v in vis}) > 1  # random, not fixed


def test_an_exact_draw_does_not_depend_on_the_batch_size():
    groups = np.repeat(np.arange(4), 3)  # four lanes of three features
    few, many = (draw_visibility(k, 12, 0.5, True, groups, torch.Generator().manual_seed(0)) for k in (4, 8))
    assert torch.equal(few, many[:4])


def test_exact_mode_per_group_counts_within_each_group():
    groups = np.array([-1, 0, 0, 0, 1, 1, 2, 2, 2, 2])  # slot 0 is 'no feature'
    vis = draw_visibility(200, 9, 0.5, exact=True, groups=groups)[:, 1:]
    per_group = [vis[:, groups[1:] == g].sum(dim=1) for g in range(3)]
    assert (per_group[1] == 1).all() and (per_group[2] == 2).all()  # 1 of 2 and 2 of 4 for every env
    # 1 or 2 of 3, half the envs each: 50 % of the group over the envs
    assert (per_group[0] == 1).sum() == (per_group[0] == 2).sum() == 100
    # each feature of a group gets its turn
    assert ((vis.float().mean(dim=0) - 0.5).abs() < 0.1).all()


def test_per_env_ratio_and_sampled_mode_match_the_ratio_on_average():
    ratio = torch.tensor([0.0, 0.25, 0.75, 1.0]).repeat_interleave(500)
    vis = draw_visibility(2000, 400, ratio, generator=torch.Generator().manual_seed(1))[:, 1:]
    means = vis.float().mean(dim=1).view(4, 500).mean(dim=1)
    np.testing.assert_allclose(means, [0.0, 0.25, 0.75, 1.0], atol=0.01)


def test_bad_ratio_is_named():
    with pytest.raises(ValueError, match=r"\[0, 1\].*1\.5"):
        draw_visibility(2, 5, 1.5)
    with pytest.raises(ValueError, match="num_envs=3"):
        draw_visibility(3, 5, torch.tensor([0.1, 0.2]))


def test_feature_visibility_redraws_only_reset_envs(terrain):
    fv = FeatureVisibility(terrain, num_envs=6, exact=True, seed=0)
    assert fv.visible.all()
    fv.resample(torch.tensor([1, 4]), 0.0)
    hidden = ~fv.visible[:, 1:]
    assert hidden[[1, 4]].all() and not hidden[[0, 2, 3, 5]].any()


def test_per_env_perceived_sampling_matches_the_perceived_grid(terrain):
    layers, n = height_layers(terrain), 8
    vis = draw_visibility(n, terrain.num_features, 0.5, generator=torch.Generator().manual_seed(2))
    rng = np.random.default_rng(0)
    cells = rng.integers(0, terrain.true.shape, size=(n, 500, 2))
    xy = torch.as_tensor(np.asarray(terrain.true.origin) + cells * terrain.true.resolution, dtype=torch.float32)
    got = layers.sample(xy, vis, "nearest")
    for e in range(n):
        want = perceived_grid(terrain, vis[e]).heights[cells[e, :, 0], cells[e, :, 1]]
        np.testing.assert_allclose(got[e].numpy(), want, atol=1e-6)
