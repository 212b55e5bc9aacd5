"""Outcomes by which of its lane's features a robot could not see, from a ``resnav eval`` folder.

    .venv/bin/python diagnostics/hidden_feature_outcomes.py results/<timestamp> [--env Pits-50]

A course lane holds its features in a fixed order (``terrain/courses.py``): #0 across the straight
line from start to target, #1 staggered to +y, #2 to -y. At 50 % visibility half the robots have
one of the three hidden and half two, so the robots split into six groups by the hidden ones
(``draw_visibility``, exact mode; results folders older than that rule hid exactly one). Prints, per
setting and group, the robots' reached, misstepped and fell shares, and the mean radius and depth
of the hidden features (from the course the folder was run on). ``--by-radius K`` instead splits the
robots that could not see feature #K into quarters of that feature's circumscribed radius. Not a test
and not part of Table I.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

from resnav.eval.course_env import load_course, parse_test_envs
from resnav.terrain.courses import TestCourse


def hidden_pattern(visible: list[bool]) -> str:
    """'#1' for a lane whose feature 1 alone is hidden; 'none' if all are seen."""
    hidden = [f"#{k}" for k, seen in enumerate(visible) if not seen]
    return "+".join(hidden) if hidden else "none"


def course_and_runs(results: dict, env_name: str) -> tuple[TestCourse, list[dict]]:
    """The course a results folder ran ``env_name`` on, and that env's runs (with per-robot visibility)."""
    spec = parse_test_envs(env_name)[0]
    cfg = results["eval"]
    course = load_course(
        spec.kind, cfg["lanes"], cfg["course_seed"], cfg.get("lane_walls", 0.0), cfg.get("mirror", False)
    )
    runs = [r for r in results["runs"] if r["env"] == spec.name]
    for run in runs:
        if "lane_features_visible" not in run["robots"]:
            raise ValueError(f"{run['setting']}: this results.json predates per-robot visibility; rerun the eval")
    return course, runs


def outcome_rows(results: dict, env_name: str) -> list[tuple]:
    """(setting, pattern, n, reached, misstepped, fell, hidden radius, hidden depth) per group."""
    course, runs = course_and_runs(results, env_name)
    features = course.terrain.features
    rows = []
    for run in runs:
        robots = run["robots"]
        groups: dict[str, list[int]] = defaultdict(list)
        for robot, visible in enumerate(robots["lane_features_visible"]):
            groups[hidden_pattern(visible)].append(robot)
        for pattern, members in sorted(groups.items()):
            hidden = [
                features[fid - 1]
                for robot in members
                for k, fid in enumerate(course.lane_feature_ids(robots["lane"][robot]))
                if not robots["lane_features_visible"][robot][k]
            ]
            share = {key: float(np.mean([robots[key][r] for r in members])) for key in ("success", "misstep", "fell")}
            radius = float(np.mean([f.shape.radius for f in hidden])) if hidden else float("nan")
            depth = -float(np.mean([f.level for f in hidden])) if hidden else float("nan")  # flat course: z = 0
            rows.append((run["setting"], pattern, len(members), *share.values(), radius, depth))
    return rows


def radius_rows(results: dict, env_name: str, feature: int) -> list[tuple]:
    """(setting, radius low, radius high, n, reached, misstepped, fell, depth) per quarter of the
    circumscribed radius of feature #``feature``, over the robots that could not see it."""
    course, runs = course_and_runs(results, env_name)
    if not 0 <= feature < course.config.features_per_lane:
        raise ValueError(f"--by-radius: a lane has features #0-#{course.config.features_per_lane - 1}, got #{feature}")
    rows = []
    for run in runs:
        robots = run["robots"]
        blind = [r for r, visible in enumerate(robots["lane_features_visible"]) if not visible[feature]]
        if not blind:
            continue
        hidden = [course.terrain.features[course.lane_feature_ids(robots["lane"][r])[feature] - 1] for r in blind]
        radius = np.array([f.shape.radius for f in hidden])
        depth = -np.array([f.level for f in hidden])  # flat course: z = 0
        edges = np.quantile(radius, [0.0, 0.25, 0.5, 0.75, 1.0])
        quarter = np.clip(np.searchsorted(edges, radius, side="right") - 1, 0, 3)
        outcome = {
            key: np.array([robots[key][r] for r in blind], dtype=float) for key in ("success", "misstep", "fell")
        }
        for q in range(4):
            chosen = quarter == q
            if chosen.any():
                shares = [float(outcome[key][chosen].mean()) for key in ("success", "misstep", "fell")]
                rows.append(
                    (run["setting"], edges[q], edges[q + 1], int(chosen.sum()), *shares, float(depth[chosen].mean()))
                )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="a resnav eval output folder (with results.json)")
    parser.add_argument("--env", default="Pits-50", help="test environment (default Pits-50)")
    parser.add_argument("--by-radius", type=int, default=None, metavar="K", help="split by feature #K's size")
    args = parser.parse_args()
    results = json.loads((args.results / "results.json").read_text())
    print(f"{args.results} {args.env}")
    if args.by_radius is not None:
        print(f"| setting | #{args.by_radius} radius [m] | robots | reached | misstepped | fell | its depth [m] |")
        print("|---|---|---|---|---|---|---|")
        for setting, low, high, n, reached, misstep, fell, depth in radius_rows(results, args.env, args.by_radius):
            shares = f"{reached:.2f} | {misstep:.2f} | {fell:.2f}"
            print(f"| {setting} | {low:.2f}-{high:.2f} | {n} | {shares} | {depth:.2f} |")
        return
    print("| setting | hidden | robots | reached | misstepped | fell | hidden radius [m] | hidden depth [m] |")
    print("|---|---|---|---|---|---|---|---|")
    for setting, pattern, n, reached, misstep, fell, radius, depth in outcome_rows(results, args.env):
        shares = f"{reached:.2f} | {misstep:.2f} | {fell:.2f}"
        print(f"| {setting} | {pattern} | {n} | {shares} | {radius:.2f} | {depth:.2f} |")


if __name__ == "__main__":
    main()
