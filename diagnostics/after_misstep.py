"""What a navigation policy commands in the second after its robot first steps into a pit, by outcome.

    .venv/bin/python diagnostics/after_misstep.py --setting ours --envs Pits-50 --robots 300
        [--course-seed 1] [--loco-policy POLICY.pt]

Runs one setting's shipped checkpoint (or ``--checkpoint``) as ``resnav eval`` does, with its
recorded locomotion pairing (or ``--loco-policy`` under it, with the pairing's speed floor). For
every robot that misstepped (a foot more than 0.1 m down in a pit before it reached the target,
``metrics.misstepped``), it takes the direction the base moved in over the second up to that first
misstep and prints, as Markdown, split by how the episode ended:

- the mean planar command along that direction over the next second (negative: backing out),
  and the share of those steps with a command pointing back (a negative component);
- the share of robots with every foot out of the pit, and not fallen, a second after it;
- the median time from the misstep to a fall, for those that fell.

It tells whether a robot that falls after a misstep was told to back out (then the locomotion
policy did not get out) or was told to go on. Not a test and not part of Table I.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch
from rollout_args import add_rollout_arguments, env_names, rollout_config

from resnav.eval.course_env import EvalConfig, parse_test_envs
from resnav.eval.metrics import NEVER, MetricsConfig, first_fall, first_step
from resnav.eval.runner import RunKey, run_one
from resnav.utils.rotations import yaw_frame_xy

WINDOW_S = 1.0  # the second before (approach direction) and after (response) the first misstep


class CommandLog:
    """``on_step`` hook of ``run_one``: the locomotion command [N, 3] (base frame) of each step."""

    def __init__(self) -> None:
        self.commands: list[np.ndarray] = []

    def __call__(self, key: RunKey, env, t: int) -> None:
        if t > 0:
            self.commands.append(env.command.cpu().numpy().copy())


def outcome(metrics: dict[str, np.ndarray]) -> np.ndarray:
    """Str [N]: reached, fell, stuck in a pit or other."""
    labels = np.full(len(metrics["success"]), "other", dtype=object)
    labels[metrics["in_pit"]] = "stuck in a pit"
    labels[metrics["fell"]] = "fell"
    labels[metrics["success"]] = "reached"
    return labels


def response_rows(result, commands: np.ndarray, depth: float) -> list[tuple[str, int, float, float, float, float]]:
    """(outcome, robots, mean command along the approach [m/s], backing steps [%], out after the window [%],
    median time from the misstep to a fall [s], nan without falls)."""
    traj, window = result.traj, round(WINDOW_S / result.traj.dt)
    misstep = np.where(result.metrics["misstep"], first_step(traj.foot_depth > depth), NEVER)
    falls = first_fall(traj)
    labels = outcome(result.metrics)
    per_robot: dict[str, list[tuple[float, float, bool]]] = {}
    for i in np.flatnonzero(misstep != NEVER):
        m = int(misstep[i])
        approach = traj.pos[m + 1, i] - traj.pos[max(m + 1 - window, 0), i]
        if np.linalg.norm(approach) < 1e-3:
            continue  # stepped in standing still: no direction to back out along
        approach /= np.linalg.norm(approach)
        end = min(m + 1 + window, commands.shape[0], falls[i] + 1 if falls[i] != NEVER else commands.shape[0])
        steps = np.arange(m + 1, end)
        if steps.size == 0:
            continue
        yaw = torch.as_tensor(traj.yaw[steps, i], dtype=torch.float64)
        # the approach direction in each step's base frame, where the commands are
        approach_b = yaw_frame_xy(torch.as_tensor(approach).expand(len(steps), 2), yaw).numpy()
        along = (commands[steps, i, :2] * approach_b).sum(axis=-1)
        last = min(m + window, traj.num_steps - 1)
        out = bool(traj.foot_depth[last, i] <= depth) and (falls[i] == NEVER or falls[i] > last)
        to_fall = (falls[i] - m) * traj.dt if falls[i] != NEVER else np.nan
        per_robot.setdefault(labels[i], []).append((float(along.mean()), float((along < 0).mean()), out, to_fall))
    rows = []
    for label in ("reached", "fell", "stuck in a pit", "other"):
        items = per_robot.get(label, [])
        if items:
            along, back, out, to_fall = (np.array(v, dtype=float) for v in zip(*items, strict=True))
            fall_s = float(np.nanmedian(to_fall)) if np.isfinite(to_fall).any() else np.nan
            rows.append((label, len(items), along.mean(), 100 * back.mean(), 100 * out.mean(), fall_s))
    return rows


def report(setting: str, env_name: str, seed: int, checkpoint: Path | None, cfg: EvalConfig) -> str:
    spec = parse_test_envs(env_name)[0]
    log = CommandLog()
    result = run_one(RunKey(setting, seed, spec), cfg, on_step=log, checkpoint=checkpoint)
    robots = cfg.num_robots
    depth = MetricsConfig().pit_foot_depth
    rows = response_rows(result, np.stack(log.commands), depth)
    lines = [
        f"### {setting} on {env_name} ({robots} robots, {Path(result.source).name}, floor "
        f"{result.planar_speed_floor:g} m/s)",
        "",
        f"Reached {100 * result.summary['success']:.0f} %, misstepped {100 * result.summary['misstep']:.0f} %."
        f" The {WINDOW_S:g} s after the first misstep of each robot that misstepped while moving:",
        "",
        "| outcome | robots | command along the approach [m/s] | steps backing out [%] | feet out"
        f" {WINDOW_S:g} s later [%] | misstep to fall, median [s] |",
        "|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {o} | {n} | {a:+.2f} | {b:.0f} | {f:.0f} | " + ("–" if np.isnan(t) else f"{t:.1f}") + " |"
        for o, n, a, b, f, t in rows
    ]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_rollout_arguments(parser)
    args = parser.parse_args()
    cfg = rollout_config(args)
    for env_name in env_names(args):
        print(report(args.setting, env_name, args.seed, args.checkpoint, cfg))


if __name__ == "__main__":
    main()
