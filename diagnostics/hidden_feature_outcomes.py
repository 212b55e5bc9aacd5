"""Outcomes by which of its lane's features a robot could not see, from a ``resnav eval`` folder.

    .venv/bin/python diagnostics/hidden_feature_outcomes.py results/<timestamp> [--env Pits-50]

A course lane holds its features in a fixed order (``terrain/courses.py``): #0 across the straight
line from start to target, #1 staggered to +y, #2 to -y. At 50 % visibility half the robots have
one of the three hidden and half two, so the robots split into six groups by the hidden ones
(``draw_visibility``, exact mode; results folders older than that rule hid exactly one). Prints, per
setting and group, the robots' reached, misstepped and fell shares, and the mean radius and depth
of the hidden features (from the course the folder was run on). Not a test and not part of Table I.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

from resnav.eval.course_env import load_course, parse_test_envs


def hidden_pattern(visible: list[bool]) -> str:
    """'#1' for a lane whose feature 1 alone is hidden; 'none' if all are seen."""
    hidden = [f"#{k}" for k, seen in enumerate(visible) if not seen]
    return "+".join(hidden) if hidden else "none"


def outcome_rows(results: dict, env_name: str) -> list[tuple]:
    """(setting, pattern, n, reached, misstepped, fell, hidden radius, hidden depth) per group."""
    spec = parse_test_envs(env_name)[0]
    cfg = results["eval"]
    course = load_course(
        spec.kind, cfg["lanes"], cfg["course_seed"], cfg.get("lane_walls", 0.0), cfg.get("mirror", False)
    )
    features = course.terrain.features
    rows = []
    for run in (r for r in results["runs"] if r["env"] == spec.name):
        robots = run["robots"]
        if "lane_features_visible" not in robots:
            raise ValueError(f"{run['setting']}: this results.json predates per-robot visibility; rerun the eval")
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="a resnav eval output folder (with results.json)")
    parser.add_argument("--env", default="Pits-50", help="test environment (default Pits-50)")
    args = parser.parse_args()
    results = json.loads((args.results / "results.json").read_text())
    print(f"{args.results} {args.env}")
    print("| setting | hidden | robots | reached | misstepped | fell | hidden radius [m] | hidden depth [m] |")
    print("|---|---|---|---|---|---|---|---|")
    for setting, pattern, n, reached, misstep, fell, radius, depth in outcome_rows(results, args.env):
        shares = f"{reached:.2f} | {misstep:.2f} | {fell:.2f}"
        print(f"| {setting} | {pattern} | {n} | {shares} | {radius:.2f} | {depth:.2f} |")


if __name__ == "__main__":
    main()
