"""Evaluation figures (matplotlib Agg, the style of ``resnav.terrain.pictures``).

- ``ablation_png``: bars of success, base collisions and time cost per environment and setting,
  error bars the std across seeds (paper Fig. 7);
- ``trajectories_png``: top view of one test environment: the course with each feature coloured
  by whether the robot of its lane perceived it, and every robot's path per setting.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from resnav.eval.metrics import NEVER, first_fall
from resnav.eval.runner import RunResult
from resnav.eval.stats import METRICS, SeedTable, mean_std
from resnav.terrain import TestCourse
from resnav.terrain.pictures import FEATURE_CMAP, INVISIBLE, VISIBLE

SETTING_COLORS = {
    "ours": "#1f5fff",
    "oracle": "#7a3fbf",
    "planner": "#f08c00",
    "nopro": "#2ca02c",
    "noext": "#17becf",
    "nomem": "#8c564b",
    "noreg": "#e377c2",
    "tiny": "#7f7f7f",
}
METRIC_LABELS = {"success": "success rate [%]", "collisions": "avg. base collisions", "time": "avg. time cost [s]"}


def setting_color(setting: str) -> str:
    return SETTING_COLORS.get(setting, "#333333")


def ablation_png(out: Path, table: SeedTable, settings: Sequence[str], envs: Sequence[str]) -> None:
    """Grouped bars: one panel per metric, one group per environment, one bar per setting."""
    fig = Figure(figsize=(max(8.0, 1.6 * len(envs) + 2), 9), dpi=110, layout="constrained")
    axes = fig.subplots(len(METRICS), 1, sharex=True)
    width = 0.8 / max(len(settings), 1)
    x = np.arange(len(envs))
    for ax, metric in zip(axes, METRICS, strict=True):
        for i, setting in enumerate(settings):
            rows = [table.get(e, {}).get(setting) for e in envs]
            mean, std = np.array([mean_std(row[metric]) if row else (np.nan, 0.0) for row in rows]).T
            scale = 100.0 if metric == "success" else 1.0
            ax.bar(
                x + (i - (len(settings) - 1) / 2) * width,
                scale * mean,
                width,
                yerr=scale * std,
                capsize=2,
                color=setting_color(setting),
                label=setting,
            )
        ax.set_ylabel(METRIC_LABELS[metric])
        ax.set_ylim(0, 105 if metric == "success" else None)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_title("settings per test environment (mean ± std across seeds)", fontsize=10)
    # Below the panels: inside one, the legend hid the bars of the first environment.
    fig.legend(*axes[0].get_legend_handles_labels(), ncol=len(settings), fontsize=8, loc="outside lower center")
    axes[-1].set_xticks(x, envs)
    fig.savefig(out)


def _lane_visibility(course: TestCourse, lanes: np.ndarray, visible: np.ndarray) -> np.ndarray:
    """[F + 1]: each feature as perceived by the first robot that runs its lane (unused lanes: visible)."""
    groups = course.terrain.feature_group
    out = np.ones(course.terrain.num_features + 1, dtype=bool)
    for lane in np.unique(lanes):
        robot = int(np.flatnonzero(lanes == lane)[0])
        ids = course.lane_feature_ids(int(lane))
        out[ids] = visible[robot, ids]
    out[groups < 0] = True
    return out


def trajectories_png(out: Path, course: TestCourse, runs: Sequence[RunResult], title: str) -> None:
    """Top view of ``course`` and the paths of ``runs`` (same environment and seed, one per setting)."""
    if not runs:
        raise ValueError("trajectories_png needs at least one run")
    t, first = course.terrain, runs[0]
    used = np.unique(first.lanes)
    lo = np.minimum(course.starts[used, :2], course.targets[used, :2]).min(axis=0)
    hi = np.maximum(course.starts[used, :2], course.targets[used, :2]).max(axis=0)
    half_lane = course.config.lane_width / 2
    margin = np.array([1.5, half_lane])
    lo, hi = lo - margin, hi + margin
    span = hi - lo
    axes_width = float(np.clip(0.22 * span[0], 5.0, 22.0))  # inches; the legend takes about 2.5 more
    fig = Figure(figsize=(axes_width + 2.5, axes_width * span[1] / span[0] + 1.0), dpi=130, layout="constrained")
    ax = fig.subplots()

    (x0, y0), (sx, sy), r = t.true.origin, t.true.size, t.true.resolution / 2
    extent = (x0 - r, x0 + sx + r, y0 - r, y0 + sy + r)
    ax.imshow(t.true.heights.T, origin="lower", extent=extent, cmap="gray", vmin=-0.4, vmax=0.4)
    seen = _lane_visibility(course, first.lanes, first.visible)[t.feature_ids]
    layer = np.where(t.feature_ids > 0, np.where(seen, 0.0, 1.0), np.nan)
    ax.imshow(layer.T, origin="lower", extent=extent, cmap=FEATURE_CMAP, vmin=0, vmax=1)

    handles = [
        Line2D([], [], marker="s", ls="", color=VISIBLE, label="perceived feature"),
        Line2D([], [], marker="s", ls="", color=INVISIBLE, label="invisible feature"),
    ]
    for run in runs:
        color, pos = setting_color(run.key.setting), run.traj.pos
        fell, ok = first_fall(run.traj), run.metrics["success"]
        for n in range(run.traj.num_robots):
            end = fell[n] + 1 if fell[n] != NEVER else len(pos) - 1
            ax.plot(pos[: end + 1, n, 0], pos[: end + 1, n, 1], color=color, lw=0.8, alpha=0.85)
            marker = "o" if ok[n] else ("x" if fell[n] != NEVER else "s")
            ax.plot(pos[end, n, 0], pos[end, n, 1], marker=marker, ms=3.5, color=color, mfc=color if ok[n] else "none")
        rate = 100 * float(np.mean(ok))
        handles.append(Line2D([], [], color=color, label=f"{run.key.setting}: {rate:.0f} % success"))
    targets, starts = first.traj.target, first.traj.pos[0]
    ax.scatter(starts[:, 0], starts[:, 1], s=8, color="#1f5fff", zorder=3)
    ax.scatter(targets[:, 0], targets[:, 1], s=40, marker="s", facecolors="none", edgecolors="#ffc400", zorder=3)
    handles += [
        Line2D([], [], marker="s", ls="", mfc="none", mec="#ffc400", label="target (0.5 m)"),
        Line2D([], [], marker="o", ls="", color="k", label="end: reached"),
        Line2D([], [], marker="x", ls="", color="k", label="end: fell"),
        Line2D([], [], marker="s", ls="", mfc="none", color="k", label="end: time out"),
    ]
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=8, framealpha=0.9)
    fig.savefig(out)
