"""Means of TensorBoard scalars over iteration windows, as a Markdown table for a ``TRAINING.md``.

    .venv/bin/python diagnostics/tensorboard_summary.py logs/nav_nopro_seed0 \
        --tags Episode/success,Termination/fall,terrain_level,Loss/latent --window 10

Each requested tag may be a full tag or a substring of one (every tag containing it is listed).
Columns are the first window, evenly spaced windows between, and the last window of the run.
Not a test and not part of the package.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator


def load_scalars(run_dir: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every scalar tag of the run's event files as (steps, values), later files winning on a step."""
    files = sorted(run_dir.glob("events.out.tfevents.*"), key=lambda p: p.stat().st_mtime)
    if not files:
        raise FileNotFoundError(f"no TensorBoard event files in {run_dir}")
    merged: dict[str, dict[int, float]] = {}
    for path in files:
        accumulator = EventAccumulator(str(path), size_guidance={"scalars": 0})
        accumulator.Reload()
        for tag in accumulator.Tags()["scalars"]:
            merged.setdefault(tag, {}).update({e.step: e.value for e in accumulator.Scalars(tag)})
    return {
        tag: (np.array(sorted(points)), np.array([points[s] for s in sorted(points)])) for tag, points in merged.items()
    }


def matching_tags(available: list[str], requested: list[str]) -> list[str]:
    """The available tags that equal or contain a requested name, in request order."""
    tags: list[str] = []
    for name in requested:
        hits = [t for t in available if t == name] or [t for t in available if name in t]
        if not hits:
            raise KeyError(f"no scalar tag matches {name!r}; tags: {', '.join(sorted(available))}")
        tags += [t for t in hits if t not in tags]
    return tags


def window_starts(last_step: int, window: int, columns: int) -> list[int]:
    """First step of each window: 0, evenly spaced ones, and the one ending at ``last_step``."""
    final = max(last_step - window + 1, 0)
    spaced = {int(round(s / window) * window) for s in np.linspace(0, final, columns)}
    return sorted({s for s in spaced if s + window <= final} | {final})


def summary_table(scalars: dict, tags: list[str], window: int, columns: int) -> str:
    """Markdown table: one row per tag, one column per window of ``window`` iterations."""
    last_step = int(max(scalars[t][0].max() for t in tags))
    starts = window_starts(last_step, window, columns)
    header = "| tag | " + " | ".join(f"{s}–{s + window - 1}" for s in starts) + " |"
    lines = [header, "|---" * (len(starts) + 1) + "|"]
    for tag in tags:
        steps, values = scalars[tag]
        cells = []
        for start in starts:
            inside = values[(steps >= start) & (steps < start + window)]
            cells.append(f"{inside.mean():.3g}" if inside.size else "–")
        lines.append(f"| {tag} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--tags", default="Episode/success,Episode_Termination/fall,Curriculum/terrain_level")
    parser.add_argument("--window", type=int, default=10, help="iterations per mean")
    parser.add_argument("--columns", type=int, default=4, help="windows in the table")
    args = parser.parse_args()
    if args.window < 1 or args.columns < 1:
        parser.error("--window and --columns must be at least 1")
    scalars = load_scalars(args.run_dir)
    tags = matching_tags(list(scalars), [t for t in args.tags.split(",") if t])
    print(summary_table(scalars, tags, args.window, args.columns))


if __name__ == "__main__":
    main()
