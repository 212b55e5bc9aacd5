"""PNG pictures of the terrain (``resnav terrain preview``) and of one robot's perception
(``resnav terrain sample``), drawn with matplotlib's Agg canvas (no display needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure

from resnav.terrain.config import CourseConfig, TerrainConfig
from resnav.terrain.courses import build_course
from resnav.terrain.generator import generate_terrain
from resnav.terrain.height_scan import FootHeightScan, height_layers
from resnav.terrain.maps import TraversabilityMap
from resnav.terrain.points import clearance
from resnav.terrain.terrain import Terrain
from resnav.terrain.visibility import draw_visibility

VISIBLE, INVISIBLE = "#e0302a", "#37c8f0"  # red: perceived; ice blue: a perception failure
FEATURE_CMAP = ListedColormap([VISIBLE, INVISIBLE])
# ANYmal C feet in the base yaw frame when standing (LF, RF, LH, RH) [m]
STANCE = np.array([[0.44, 0.30], [0.44, -0.30], [-0.44, 0.30], [-0.44, -0.30]], dtype=np.float32)


def _extent(terrain: Terrain) -> tuple[float, float, float, float]:
    (x0, y0), (sx, sy), r = terrain.true.origin, terrain.true.size, terrain.true.resolution / 2
    return (x0 - r, x0 + sx + r, y0 - r, y0 + sy + r)


def _draw_terrain(ax: Axes, terrain: Terrain, visible: np.ndarray, title: str, vlim: float = 0.4) -> None:
    """Heights (grey, x to the right) with features coloured by visibility."""
    ext = _extent(terrain)
    ax.imshow(terrain.true.heights.T, origin="lower", extent=ext, cmap="gray", vmin=-vlim, vmax=vlim)
    seen = visible[terrain.feature_ids]
    layer = np.where(terrain.feature_ids > 0, np.where(seen, 0.0, 1.0), np.nan)
    ax.imshow(layer.T, origin="lower", extent=ext, cmap=FEATURE_CMAP, vmin=0, vmax=1)
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def _legend(ax: Axes) -> None:
    for color, label in ((VISIBLE, "visible feature"), (INVISIBLE, "invisible feature")):
        ax.scatter([], [], marker="s", s=40, color=color, label=label)
    ax.legend(loc="upper right", fontsize=8, framealpha=0.9)


def preview_png(out: Path, seed: int = 0) -> None:
    """Training terrain and both test courses, features coloured visible/invisible at 50 %."""
    out = Path(out)
    train = generate_terrain(TerrainConfig(seed=seed))
    courses = [build_course(CourseConfig(kind=k, seed=seed)) for k in ("obstacles", "pits")]
    gen = torch.Generator().manual_seed(seed)

    fig = Figure(figsize=(16, 17), dpi=110, layout="constrained")
    axes = fig.subplots(3, 1, height_ratios=[train.terrain.true.shape[1], *(c.terrain.true.shape[1] for c in courses)])
    t = train.terrain
    vis = draw_visibility(1, t.num_features, 0.5, generator=gen)[0].numpy()
    cfg = train.config
    _draw_terrain(
        axes[0],
        t,
        vis,
        f"training terrain (seed {seed}): {cfg.num_rows} difficulty rows along x (easy -> hard), "
        f"types along y; {t.num_features} features, each visible with p = 0.5; 8 of the spawn/target points per tile",
    )
    sp, tg = train.spawn_points[:, :, :8].reshape(-1, 3), train.target_points[:, :, :8].reshape(-1, 3)
    axes[0].scatter(sp[:, 0], sp[:, 1], s=2, color="#1f5fff", label="spawn points")
    axes[0].scatter(tg[:, 0], tg[:, 1], s=6, marker="x", linewidths=0.6, color="#ffc400", label="target points")
    for col, name in enumerate(cfg.types * cfg.repeats):
        axes[0].text(-2.8, (col + 0.5) * cfg.tile_size, name, rotation=90, va="center", fontsize=8, color="w")
    _legend(axes[0])

    for ax, course in zip(axes[1:], courses, strict=True):
        ct, cc = course.terrain, course.config
        vis = draw_visibility(1, ct.num_features, 0.5, exact=True, groups=ct.feature_group, generator=gen)[0]
        _draw_terrain(
            ax,
            ct,
            vis.numpy(),
            f"{cc.kind} test course: {cc.num_lanes} lanes ({cc.lanes_per_row} per row), "
            f"{cc.features_per_lane} features each, exactly round(0.5 n) visible per lane",
        )
        ax.scatter(course.starts[:, 0], course.starts[:, 1], s=10, color="#1f5fff", label="starts")
        ax.scatter(
            course.targets[:, 0],
            course.targets[:, 1],
            s=30,
            marker="s",
            facecolors="none",
            edgecolors="#ffc400",
            linewidths=1.0,
            label="targets",
        )
        _legend(ax)
    fig.savefig(out)


def _pick_pose(terrain: Terrain, clear: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, float, int]:
    """A free spot just before feature b, facing it, with another feature of its tile nearby.

    Returns (xy, yaw, b).
    """
    feats, grid = terrain.features, terrain.true
    centres = np.array([(f.shape.cx, f.shape.cy) for f in feats])
    for b in rng.permutation(len(feats)):
        d = np.linalg.norm(centres - centres[b], axis=1)
        for a in np.flatnonzero((d > 1.5) & (d < 2.5)):
            if feats[a].group != feats[b].group or feats[a].kind != feats[b].kind:
                continue
            u = (centres[a] - centres[b]) / d[a]
            ray = centres[b] + np.linspace(0.0, feats[b].shape.radius, 100)[:, None] * u
            edge = ray[np.flatnonzero(feats[b].shape.sdf(ray[:, 0], ray[:, 1]) <= 0)[-1]]
            xy = edge + 0.6 * u  # front feet (0.44 m ahead) just before the edge of feature b
            i, j = np.round((xy - np.asarray(grid.origin)) / grid.resolution).astype(int)
            if clear[i, j] >= 0.1 and terrain.feature_ids[i, j] == 0:
                return xy.astype(np.float32), float(np.arctan2(-u[1], -u[0])), int(b) + 1
    raise RuntimeError("no pair of nearby features with free ground between them")


def _draw_map(ax: Axes, m: np.ndarray, size: float, title: str) -> None:
    """A yaw-frame map [cells, cells] (axis 0 forward, axis 1 left) drawn forward-up, left-left."""
    h = size / 2
    im = ax.imshow(m[:, ::-1], origin="lower", extent=(h, -h, -h, h), cmap="RdYlGn", vmin=0, vmax=1)
    ax.set_xlim(h, -h)
    ax.plot([0], [0], marker=(3, 0, 0), markersize=12, color="k")
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("y, left [m]")
    ax.set_ylabel("x, forward [m]")
    ax.figure.colorbar(im, ax=ax, shrink=0.8, label="traversability")


def sample_png(out: Path, seed: int = 0) -> None:
    """For one pose: terrain with the 208 scan points, and the true and perceived 25 x 25 maps."""
    out = Path(out)
    train = generate_terrain(TerrainConfig(seed=seed))
    t = train.terrain
    clear = clearance(train.layers.true, t.true.resolution, train.config.traversability.untraversable_below)
    rng = np.random.default_rng(seed)
    xy, yaw, fb = _pick_pose(t, clear, rng)
    visible = torch.ones(1, t.num_features + 1, dtype=torch.bool)
    visible[0, fb] = False  # the feature ahead is a perception failure

    heights = height_layers(t)
    c, s = np.cos(yaw), np.sin(yaw)
    feet_xy = xy + STANCE @ np.array([[c, s], [-s, c]], dtype=np.float32)
    feet = torch.zeros(1, 4, 3)
    feet[0, :, :2] = torch.as_tensor(feet_xy)
    feet[0, :, 2] = heights.sample(feet[:, :, :2], None, "bilinear")[0] + 0.02
    scan = FootHeightScan(heights)
    pts = scan.points(feet, torch.tensor([yaw]))[0].numpy()
    h_seen = scan(feet, torch.tensor([yaw]), visible)[0].numpy()
    h_true = scan(feet, torch.tensor([yaw]))[0].numpy()

    tmap = TraversabilityMap(t, train.layers)
    pos, yaw_t = torch.as_tensor(xy[None], dtype=torch.float32), torch.tensor([yaw])
    m_true, m_seen = tmap(pos, yaw_t)[0].numpy(), tmap(pos, yaw_t, visible)[0].numpy()

    fig = Figure(figsize=(18, 6), dpi=110, layout="constrained")
    ax_t, ax_true, ax_seen = fig.subplots(1, 3)
    vis_np = visible[0].numpy()
    _draw_terrain(ax_t, t, vis_np, "terrain (grey: true height), 208 scan points: perceived h - foot z", 0.6)
    sc = ax_t.scatter(pts[:, 0], pts[:, 1], c=h_seen, s=9, cmap="coolwarm", vmin=-0.3, vmax=0.3, zorder=3)
    wrong = np.abs(h_seen - h_true) > 0.05
    ax_t.scatter(
        pts[wrong, 0],
        pts[wrong, 1],
        s=30,
        facecolors="none",
        edgecolors="k",
        linewidths=0.6,
        zorder=4,
        label="perceived != true",
    )
    fig.colorbar(sc, ax=ax_t, shrink=0.8, label="scan [m]")
    corners = np.array([[1.5, 1.5], [1.5, -1.5], [-1.5, -1.5], [-1.5, 1.5], [1.5, 1.5]])
    box = xy + corners @ np.array([[c, s], [-s, c]])
    ax_t.plot(box[:, 0], box[:, 1], color="#ffc400", linewidth=1.2, label="3 m map")
    ax_t.arrow(xy[0], xy[1], 0.6 * c, 0.6 * s, width=0.04, color="#ffc400", zorder=5)
    ax_t.set_xlim(xy[0] - 2.3, xy[0] + 2.3)
    ax_t.set_ylim(xy[1] - 2.3, xy[1] + 2.3)
    _legend(ax_t)
    size = tmap.spec.size
    _draw_map(ax_true, m_true, size, "privileged map (true grid), 25 x 25 at 12 cm")
    _draw_map(ax_seen, m_seen, size, f"perceived map: feature {fb} ({t.features[fb - 1].name}) invisible")
    fig.savefig(out)
