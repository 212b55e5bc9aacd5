"""The training terrain generator and the test courses."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy import ndimage

from resnav.terrain import CourseConfig, TerrainConfig, build_course, generate_terrain
from resnav.terrain.points import clearance, connected
from tests.terrain_helpers import SMALL


@pytest.fixture(scope="module")
def train():
    return generate_terrain(SMALL)


@pytest.fixture(scope="module")
def course():
    return build_course(CourseConfig(num_lanes=12, lanes_per_row=6, seed=1))


def test_layout_is_rows_of_difficulty_by_type_columns(train):
    cfg, t = train.config, train.terrain
    n, b = round(cfg.tile_size / cfg.resolution), round(cfg.border / cfg.resolution)
    assert t.true.shape == (cfg.num_rows * n + 2 * b, cfg.num_cols * n + 2 * b)
    assert t.true.resolution == 0.04 and t.base.shape == t.true.shape
    assert t.true.origin == pytest.approx((-cfg.border, -cfg.border))
    border = np.ones(t.true.shape, dtype=bool)
    border[b:-b, b:-b] = False
    assert (t.true.heights[border] == 0).all()  # flat margin
    for f in t.features:  # obstacles on the obstacle columns, pits on the pit columns
        row, col = divmod(f.group, cfg.num_cols)
        assert cfg.column_type(col).startswith("obstacles" if f.kind == "obstacle" else "pits")
        assert row * cfg.tile_size <= f.shape.cx < (row + 1) * cfg.tile_size


def test_same_seed_same_terrain_other_seed_other_terrain(train):
    again = generate_terrain(SMALL)
    np.testing.assert_array_equal(again.terrain.true.heights, train.terrain.true.heights)
    np.testing.assert_array_equal(again.terrain.feature_ids, train.terrain.feature_ids)
    np.testing.assert_array_equal(again.target_points, train.target_points)
    other = generate_terrain(TerrainConfig(num_rows=3, border=1.0, seed=4))
    assert not np.array_equal(other.terrain.true.heights, train.terrain.true.heights)


def test_features_differ_from_base_only_in_their_masks(train):
    t = train.terrain
    outside = t.feature_ids == 0
    np.testing.assert_array_equal(t.true.heights[outside], t.base.heights[outside])
    for k, f in enumerate(t.features, start=1):
        mask = t.feature_ids == k
        assert mask.any()
        rise = t.true.heights[mask] - t.base.heights[mask]
        if f.kind == "obstacle":
            assert rise.min() >= 0.6 - 1e-5  # blocks the base
        else:
            assert rise.max() <= -0.5 + 1e-5  # traps a leg


def test_obstacles_have_boxes_walls_and_pillars(train):
    names = {f.name for f in train.terrain.features}
    assert {"box", "wall", "pillar", "square_pit", "round_pit"} <= names


def test_difficulty_raises_roughness_and_feature_count(train):
    cfg, t = train.config, train.terrain
    counts = np.bincount(t.feature_group[1:], minlength=cfg.num_rows * cfg.num_cols).reshape(cfg.num_rows, -1)
    assert (counts[-1] > counts[0]).all()
    for col in range(cfg.num_cols):
        spread = [np.ptp(t.base.heights[train.tile_window(row, col)]) for row in range(cfg.num_rows)]
        assert spread[-1] > spread[0], (cfg.column_type(col), spread)


def test_targets_and_spawns_are_clear_of_features_and_reachable(train):
    cfg, t = train.config, train.terrain
    clear = clearance(train.layers.true, t.true.resolution, cfg.traversability.untraversable_below)
    near_feature = ndimage.binary_dilation(t.feature_ids > 0, iterations=round(0.5 / t.true.resolution))
    for row in range(cfg.num_rows):
        for col in range(cfg.num_cols):
            sx, sy = train.tile_window(row, col)
            pts = np.concatenate([train.spawn_points[row, col], train.target_points[row, col]])
            ij = np.round((pts[:, :2] - np.asarray(t.true.origin)) / t.true.resolution).astype(int)
            assert (t.feature_ids[ij[:, 0], ij[:, 1]] == 0).all()
            assert not near_feature[ij[:, 0], ij[:, 1]].any()
            assert (clear[ij[:, 0], ij[:, 1]] >= cfg.points.clearance).all()
            assert ((ij[:, 0] >= sx.start) & (ij[:, 0] < sx.stop) & (ij[:, 1] >= sy.start) & (ij[:, 1] < sy.stop)).all()
            np.testing.assert_allclose(pts[:, 2], t.true.heights[ij[:, 0], ij[:, 1]])
            # every point lies in one free region of the tile, so each target is reachable
            local = clear[sx, sy]
            a = (ij[0, 0] - sx.start, ij[0, 1] - sy.start)
            for i, j in ij[1::16]:
                assert connected(local, cfg.points.reach_radius, a, (i - sx.start, j - sy.start))


def test_course_lanes_have_their_own_start_target_and_blocking_features(course):
    cfg, t = course.config, course.terrain
    assert course.starts.shape == course.targets.shape == (cfg.num_lanes, 3)
    np.testing.assert_allclose(course.targets[:, 0] - course.starts[:, 0], cfg.goal_distance)
    np.testing.assert_allclose(course.targets[:, 1], course.starts[:, 1])
    clear = clearance(course.layers.true, t.true.resolution, cfg.traversability.untraversable_below)
    origin = np.asarray(t.true.origin)
    for lane in range(cfg.num_lanes):
        ids = course.lane_feature_ids(lane)
        assert len(ids) == cfg.features_per_lane
        y_mid = course.starts[lane, 1]
        assert all(abs(t.features[k - 1].shape.cy - y_mid) < cfg.lane_width / 2 for k in ids)
        line = np.linspace(course.starts[lane, :2], course.targets[lane, :2], 300)
        ij = np.round((line - origin) / t.true.resolution).astype(int)
        assert np.isin(t.feature_ids[ij[:, 0], ij[:, 1]], ids).any()  # must get past a feature
        a, g = (
            tuple(np.round((p[:2] - origin) / t.true.resolution).astype(int))
            for p in (course.starts[lane], course.targets[lane])
        )
        assert connected(clear, cfg.points.reach_radius, a, g)


def test_course_is_deterministic(course):
    again = build_course(course.config)
    np.testing.assert_array_equal(again.terrain.true.heights, course.terrain.true.heights)


def test_lane_walls_close_the_lane_edges_and_keep_the_features(course):
    cfg = course.config
    walled = build_course(replace(cfg, lane_walls=0.8))
    t, w = course.terrain, walled.terrain
    assert [(f.name, f.level, f.shape.cx, f.shape.cy) for f in w.features] == [
        (f.name, f.level, f.shape.cx, f.shape.cy) for f in t.features
    ]
    np.testing.assert_array_equal(w.feature_ids, t.feature_ids)
    changed = w.true.heights != t.true.heights
    np.testing.assert_array_equal(changed, w.base.heights != t.base.heights)  # seen at any visibility
    res, origin = w.true.resolution, np.asarray(w.true.origin)
    x_mid = origin[0] + np.arange(w.true.shape[0]) * res
    y = origin[1] + np.arange(w.true.shape[1]) * res
    rows = cfg.num_lanes // cfg.lanes_per_row
    inside = (x_mid > 0.1) & (x_mid < rows * cfg.lane_length - 0.1)
    for k in range(cfg.lanes_per_row + 1):  # every boundary, the outer two included
        column = int(np.argmin(np.abs(y - k * cfg.lane_width)))
        assert w.true.heights[inside, column] == pytest.approx(0.8), f"no wall at y = {k * cfg.lane_width} m"
    mid_lane = np.abs((y / cfg.lane_width) % 1.0 - 0.5) < 0.4
    assert not changed[:, mid_lane].any()  # nothing but the walls moved
    assert (walled.layers.true[changed] < cfg.traversability.untraversable_below).all()  # untraversable
    clear = clearance(walled.layers.true, res, cfg.traversability.untraversable_below)
    for lane in range(cfg.num_lanes):
        a, g = (tuple(map(int, w.true.nearest_cell(*p[:2]))) for p in (walled.starts[lane], walled.targets[lane]))
        assert connected(clear, cfg.points.reach_radius, a, g), f"lane {lane} is closed off by its walls"
    with pytest.raises(ValueError, match="lane_walls"):
        CourseConfig(lane_walls=-0.1)


def test_a_mirrored_course_is_the_mirror_image_of_the_course_lane_by_lane():
    cfg = CourseConfig(kind="pits", num_lanes=6, lanes_per_row=6, seed=1)
    plain, mirrored = build_course(cfg), build_course(replace(cfg, mirror=True))
    np.testing.assert_array_equal(mirrored.starts, plain.starts)
    np.testing.assert_array_equal(mirrored.targets, plain.targets)
    t, m = plain.terrain, mirrored.terrain
    assert [(f.name, f.level, f.group) for f in m.features] == [(f.name, f.level, f.group) for f in t.features]
    res, origin = t.true.resolution, np.asarray(t.true.origin)
    x_cells = origin[0] + np.arange(t.true.shape[0]) * res
    y_cells = origin[1] + np.arange(t.true.shape[1]) * res
    for k, (f, g) in enumerate(zip(t.features, m.features, strict=True), start=1):
        y_mid = plain.starts[f.group, 1]
        assert g.shape.cx == f.shape.cx and g.shape.cy - y_mid == pytest.approx(y_mid - f.shape.cy)
        assert getattr(g.shape, "yaw", 0.0) == -getattr(f.shape, "yaw", 0.0)
        if k - plain.lane_feature_ids(f.group)[0] == 1:  # the first staggered feature: +y, mirrored -y
            assert f.shape.cy > y_mid + 0.2 and g.shape.cy < y_mid - 0.2
        cells_f, cells_g = np.nonzero(t.feature_ids == k), np.nonzero(m.feature_ids == k)
        np.testing.assert_array_equal(cells_g[0], cells_f[0])
        offsets_f, offsets_g = y_mid - y_cells[cells_f[1]], y_cells[cells_g[1]] - y_mid
        np.testing.assert_allclose(np.sort(offsets_g), np.sort(offsets_f), atol=1e-4)
        inside = g.shape.sdf(x_cells[cells_g[0]], y_cells[cells_g[1]])  # the mirrored raster is the mirrored shape
        assert (inside <= res).all()
    np.testing.assert_array_equal(np.sort(m.true.heights, axis=None), np.sort(t.true.heights, axis=None))


def test_bad_configs_name_the_value():
    with pytest.raises(ValueError, match="wobbly"):
        TerrainConfig(types=("wobbly",))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="tile_size"):
        TerrainConfig(tile_size=8.01)
    with pytest.raises(ValueError, match="lane end"):
        CourseConfig(start_x=5.0, goal_distance=6.0)


def test_stairs_tiles_are_legged_gym_pyramids_whose_steps_grow_with_difficulty():
    from resnav.terrain import StairsConfig

    stairs = StairsConfig(down_share=0.5)
    cfg = TerrainConfig(num_rows=3, tile_size=8.0, types=("obstacles_stairs", "pits_stairs"), stairs=stairs, seed=2)
    t = generate_terrain(cfg)
    signs = []
    for row in range(cfg.num_rows):
        for col in range(cfg.num_cols):
            tile = t.terrain.base.heights[t.tile_window(row, col)]
            h = stairs.step_height.at(cfg.difficulty(row))
            assert (tile[0] == 0).all() and (tile[:, -1] == 0).all(), "the outer ring meets the border at 0"
            rises = np.unique(np.abs(np.diff(tile[:, tile.shape[1] // 2])).round(4))
            assert rises == pytest.approx([0.0, h], abs=1e-4), f"steps of {h} m only: {rises}"
            centre = tile[tile.shape[0] // 2 - 10 : tile.shape[0] // 2 + 10, tile.shape[1] // 2]
            assert np.ptp(centre) == 0, "a flat platform in the middle"
            steps = round(((cfg.tile_size - stairs.platform) / 2) // stairs.step_width)
            assert abs(centre[0]) == pytest.approx(steps * h, abs=1e-4)
            signs.append(np.sign(centre[0]))
    assert set(signs) == {-1.0, 1.0}, "stairs up and stairs down"
    pits = [f for f in t.terrain.features if f.kind == "pit"]
    assert all(cfg.column_type(divmod(f.group, cfg.num_cols)[1]) == "pits_stairs" for f in pits)
    with pytest.raises(ValueError, match=r"StairsConfig.down_share must be in \[0, 1\], got 2"):
        StairsConfig(down_share=2.0)
