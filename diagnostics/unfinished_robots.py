"""Where the robots that failed without falling or sticking a foot in a pit ended, and what they were told.

    .venv/bin/python diagnostics/unfinished_robots.py --setting ours --envs Pits-50 --robots 300
        [--course-seed 1] [--loco-policy POLICY.pt]

Runs one setting's shipped checkpoint (or ``--checkpoint``) as ``resnav eval`` does, with its
recorded locomotion pairing. A robot is *unfinished* if it did not reach its target, never fell
and did not end stalled with a foot in a pit: the failures left over after Table I's fall and
in-pit shares. Each one is put in one of three classes:

- *stalled at a pit's rim*: stalled (``metrics.stalled``), with the base within ``--rim`` of the
  outline of a feature of its lane;
- *stalled elsewhere*: stalled anywhere else;
- *still moving*: not stalled at the end of the episode.

Per class it prints, as Markdown, how many robots there are, how many of them misstepped on the
way, how many of the rim stalls stand at a feature they could not see and at the one they first
stepped into, the median final distance to the target, and the mean planar command (after the
clip and the speed floor) over the last ``--last-s`` seconds. A rim stall with a command well
above the floor is a robot told to walk on across a pit that it stood at and did not cross. Not
a test and not part of Table I.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from after_misstep import CommandLog
from rollout_args import add_rollout_arguments, env_names, rollout_config

from resnav.eval.course_env import EvalConfig, eval_course, parse_test_envs
from resnav.eval.failure_sites import lane_feature_gaps
from resnav.eval.metrics import NEVER, MetricsConfig, first_step
from resnav.eval.runner import RunKey, RunResult, run_one

CLASSES = ("stalled at a pit's rim", "stalled elsewhere", "still moving")


def nearest_feature(course, lane: int, xy: np.ndarray) -> tuple[int, int, float]:
    """(feature id, its index in the lane, signed gap [m] from ``xy`` to its outline) of the nearest one."""
    ids, gaps = lane_feature_gaps(course, lane, float(xy[0]), float(xy[1]))
    k = int(np.argmin(gaps))
    return int(ids[k]), k, gaps[k]


def unfinished_rows(result: RunResult, course, commands: np.ndarray, rim: float, last_s: float) -> list[tuple]:
    """(class, robots, misstepped, at an unseen feature, at the first one stepped in, median distance to
    the target [m], mean planar command [m/s]) per class; the two 'at' counts only for rim stalls."""
    metrics, traj = result.metrics, result.traj
    unfinished = ~metrics["success"] & ~metrics["fell"] & ~metrics["in_pit"]
    depth = MetricsConfig().pit_foot_depth
    first_misstep = np.where(metrics["misstep"], first_step(traj.foot_depth > depth), NEVER)
    window = max(1, round(last_s / traj.dt))
    speed = np.linalg.norm(commands[-window:, :, :2], axis=-1).mean(axis=0)
    distance = np.linalg.norm(traj.pos[-1] - traj.target, axis=-1)
    members: dict[str, list[tuple[bool, bool, bool, float, float]]] = {c: [] for c in CLASSES}
    for i in np.flatnonzero(unfinished):
        lane = int(result.lanes[i])
        fid, k, gap = nearest_feature(course, lane, traj.pos[-1, i])
        at_rim = bool(metrics["stalled"][i]) and gap <= rim
        label = CLASSES[0] if at_rim else CLASSES[1] if metrics["stalled"][i] else CLASSES[2]
        unseen = at_rim and not result.lane_visible[i][k]
        stepped_in = at_rim and first_misstep[i] != NEVER
        if stepped_in:
            stepped_in = nearest_feature(course, lane, traj.pos[first_misstep[i] + 1, i])[0] == fid
        members[label].append((bool(metrics["misstep"][i]), unseen, stepped_in, distance[i], speed[i]))
    rows = []
    for label in CLASSES:
        if members[label]:
            mis, unseen, stepped, dist, cmd = (np.array(v) for v in zip(*members[label], strict=True))
            rows.append(
                (label, len(mis), int(mis.sum()), int(unseen.sum()), int(stepped.sum()), np.median(dist), cmd.mean())
            )
    return rows


def report(
    setting: str, env_name: str, seed: int, checkpoint: Path | None, cfg: EvalConfig, rim: float, last_s: float
) -> str:
    spec = parse_test_envs(env_name)[0]
    log = CommandLog()
    result = run_one(RunKey(setting, seed, spec), cfg, on_step=log, checkpoint=checkpoint)
    rows = unfinished_rows(result, eval_course(spec.kind, cfg), np.stack(log.commands), rim, last_s)
    summary = result.summary
    lines = [
        f"### {setting} on {env_name} ({cfg.num_robots} robots, course seed {cfg.course_seed}, "
        f"{Path(result.source).name}, floor {result.planar_speed_floor:g} m/s)",
        "",
        f"Reached {100 * summary['success']:.0f} %, fell {100 * summary['fell']:.0f} %, stalled with a foot in a"
        f" pit {100 * summary['in_pit']:.0f} %. The rest, by where they ended (rim: base within {rim:g} m of a"
        f" feature's outline; command: mean planar command over the last {last_s:g} s):",
        "",
        "| class | robots | misstepped | at an unseen feature | at the one first stepped in |"
        " distance to the target, median [m] | command [m/s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for label, n, mis, unseen, stepped, dist, cmd in rows:
        at = (str(unseen), str(stepped)) if label == CLASSES[0] else ("–", "–")
        lines.append(f"| {label} | {n} | {mis} | {at[0]} | {at[1]} | {dist:.2f} | {cmd:.2f} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_rollout_arguments(parser)
    parser.add_argument("--rim", type=float, default=0.5, help="base-to-outline distance of a rim stall [m]")
    parser.add_argument("--last-s", type=float, default=2.0, help="window of the command mean [s]")
    args = parser.parse_args()
    if args.rim < 0 or args.last_s <= 0:
        parser.error(f"--rim must be >= 0 and --last-s > 0, got {args.rim} and {args.last_s}")
    cfg = rollout_config(args)
    for env_name in env_names(args):
        print(report(args.setting, env_name, args.seed, args.checkpoint, cfg, args.rim, args.last_s))


if __name__ == "__main__":
    main()
