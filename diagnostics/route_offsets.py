"""How far each setting's robots bow out sideways on a course, from a ``resnav eval`` folder.

    .venv/bin/python diagnostics/route_offsets.py results/<timestamp> [--envs Pits-0,Obstacles-0] [--bow 0.9]

A robot starts on its lane's centre line facing +x, with the target straight ahead; the lane's
features keep within ``lane_width / 2 - 0.3`` (1.2 m) of that line (``terrain/courses.py``), so a
robot more than about 1.2 m to either side passes beside all of them. Per setting and course this
prints the median of each robot's largest excursion to -y and to +y, the share that bowed out by
more than ``--bow`` metres to each side (first), the success of each group, and the median signed
offset where the robot first gets 1.3 m ahead of its start, the x of the first feature, which
lies across the straight line (a robot there with an offset of under about 0.5 m meets it). On a
0 % course the policy sees no feature, so a route it takes there is a habit, not a reaction. Not
a test and not part of Table I.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

FIRST_FEATURE_AHEAD = 1.3  # [m] the first feature's x from the start, ``x_a`` in ``terrain/courses.py``


def first_bow_side(lateral: np.ndarray, bow: float) -> np.ndarray:
    """Per robot: -1 if it first got ``bow`` to -y, +1 to +y, 0 never; ``lateral`` is [T, robots]."""
    beyond = np.abs(lateral) > bow
    first = np.where(beyond.any(0), beyond.argmax(0), 0)
    side = np.sign(lateral[first, np.arange(lateral.shape[1])])
    return np.where(beyond.any(0), side, 0).astype(int)


def offset_at(xy: np.ndarray, ahead: float) -> np.ndarray:
    """Per robot: its sideways offset when it first got ``ahead`` metres past its start in x; NaN never."""
    progress, lateral = xy[:, :, 0] - xy[:1, :, 0], xy[:, :, 1] - xy[:1, :, 1]
    past = progress >= ahead
    first = past.argmax(0)
    return np.where(past.any(0), lateral[first, np.arange(xy.shape[1])], np.nan)


def _median_or_nan(values: np.ndarray) -> float:
    return float(np.nanmedian(values)) if np.isfinite(values).any() else float("nan")


def _rate(reached: np.ndarray, mask: np.ndarray) -> float:
    return float(reached[mask].mean()) if mask.any() else float("nan")


def route_rows(folder: Path, envs: list[str], bow: float) -> list[tuple]:
    """(env, setting, robots, median offset at the first feature, median -y, median +y, share -y,
    share +y, success -y, +y, neither)."""
    trajectories = np.load(folder / "trajectories.npz")
    results = json.loads((folder / "results.json").read_text())
    success = {(r["setting"], r["seed"], r["env"]): np.asarray(r["robots"]["success"], bool) for r in results["runs"]}
    rows = []
    for (setting, seed, env), reached in success.items():
        if env not in envs:
            continue
        xy = trajectories[f"{setting}__seed_{seed}__{env}"]  # [T, robots, 2]
        lateral = xy[:, :, 1] - xy[:1, :, 1]
        side = first_bow_side(lateral, bow)
        rows.append(
            (
                env,
                f"{setting} (seed {seed})",
                lateral.shape[1],
                _median_or_nan(offset_at(xy, FIRST_FEATURE_AHEAD)),
                float(np.median(lateral.min(0))),
                float(np.median(lateral.max(0))),
                float(np.mean(side < 0)),
                float(np.mean(side > 0)),
                _rate(reached, side < 0),
                _rate(reached, side > 0),
                _rate(reached, side == 0),
            )
        )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="a resnav eval output folder (results.json, trajectories.npz)")
    parser.add_argument("--envs", default="Obstacles-0,Pits-0", help="comma-separated test environments")
    parser.add_argument("--bow", type=float, default=0.9, help="sideways excursion that counts as bowing out [m]")
    args = parser.parse_args()
    if args.bow <= 0:
        parser.error(f"--bow must be > 0 m, got {args.bow}")
    for name in ("results.json", "trajectories.npz"):
        if not (args.results / name).is_file():
            parser.error(f"{args.results} has no {name}; pass a resnav eval output folder")
    envs = [e.strip() for e in args.envs.split(",") if e.strip()]
    b = f"{args.bow:g} m"
    print(f"{args.results}: sideways excursion from the lane centre line [m], bowing out = beyond {b}")
    print(
        "| env | setting | robots | offset at the first feature | median to -y | median to +y "
        "| bowed -y first | bowed +y first | success: -y | +y | neither |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for env, setting, n, at_first, low, high, share_low, share_high, *rates in route_rows(args.results, envs, args.bow):
        shown = " | ".join("–" if np.isnan(r) else f"{r:.2f}" for r in rates)
        first = "–" if np.isnan(at_first) else f"{at_first:+.2f}"
        sides = f"{low:+.2f} | {high:+.2f} | {share_low:.2f} | {share_high:.2f}"
        print(f"| {env} | {setting} | {n} | {first} | {sides} | {shown} |")


if __name__ == "__main__":
    main()
