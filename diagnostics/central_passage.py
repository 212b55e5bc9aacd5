"""How many course lanes connect start and target when the robot keeps near the centre line.

    .venv/bin/python diagnostics/central_passage.py [--bands 1.5,1.2,0.9] [--radii 0.3,0.35] [--seed 0]

For each test course (course seed ``--seed``, 100 lanes), and each band and reach radius, counts
the lanes whose start and target connect through cells that are at least the radius away from
anything untraversable (true map) and within the band of the lane's centre line. The lane's
features keep within 1.2 m of that line, so a band of 1.5 m (the lane's half width) allows the
free strip along the lane edge and 1.2 m or less does not. Not a test and not part of Table I.
"""

from __future__ import annotations

import argparse

import numpy as np

from resnav.eval.course_env import load_course
from resnav.terrain.points import clearance, connected


def connected_lanes(kind: str, seed: int, band: float, radius: float) -> tuple[int, int]:
    """(lanes connected within ``band`` of their centre line at reach ``radius``, lanes)."""
    course = load_course(kind, 100, seed)  # type: ignore[arg-type]
    t, cfg = course.terrain, course.config
    res = t.true.resolution
    clear = clearance(course.layers.true, res, cfg.traversability.untraversable_below)
    y = t.true.origin[1] + np.arange(t.true.shape[1]) * res
    count = 0
    for lane in range(cfg.num_lanes):
        start, target = (
            tuple(map(int, t.true.nearest_cell(*p[:2]))) for p in (course.starts[lane], course.targets[lane])
        )
        kept = clear.copy()
        kept[:, np.abs(y - course.starts[lane, 1]) > band] = 0.0
        count += connected(kept, radius, start, target)
    return count, cfg.num_lanes


def _floats(text: str, name: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise SystemExit(f"{name}: expected comma-separated metres, got {text!r}") from None
    if not values or min(values) <= 0:
        raise SystemExit(f"{name}: expected positive metres, got {text!r}")
    return values


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bands", default="1.5,1.2,0.9", help="half widths around the centre line [m]")
    parser.add_argument("--radii", default="0.3,0.35", help="reach radii [m] (the courses are built with 0.3)")
    parser.add_argument("--seed", type=int, default=0, help="course seed (0: the test courses, 1: validation)")
    args = parser.parse_args()
    bands, radii = _floats(args.bands, "--bands"), _floats(args.radii, "--radii")
    print("| course | reach radius [m] | " + " | ".join(f"within {b:g} m" for b in bands) + " |")
    print("|---|---|" + "---|" * len(bands))
    for kind in ("obstacles", "pits"):
        for radius in radii:
            counts = [connected_lanes(kind, args.seed, band, radius) for band in bands]
            print(f"| {kind} | {radius:g} | " + " | ".join(f"{n} of {total}" for n, total in counts) + " |")


if __name__ == "__main__":
    main()
