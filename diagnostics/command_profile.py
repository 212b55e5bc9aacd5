"""What a navigation policy commands on the test courses, and what it commanded before its falls.

    .venv/bin/python diagnostics/command_profile.py --setting noreg --envs Obstacles-100,Obstacles-0 --robots 50

Runs one setting's shipped checkpoint (or ``--checkpoint``) as ``resnav eval`` does, records every
robot's clipped locomotion command, its raw action and the locomotion tracking error at each
navigation step, and prints per environment, as Markdown:

- over all robots and steps until a robot's end: mean planar command speed, mean |yaw-rate
  command|, the share of steps with a raw action beyond the clip, the mean action change per step
  and the mean locomotion tracking error;
- the same over the second before each fall and the second before that, for the robots that
  fell, and where they fell, as the median distance from the edge of the nearest feature of
  their lane.

Not a test and not part of Table I: a probe of why a policy falls where it falls.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from resnav.eval.course_env import EvalConfig, load_course, parse_test_envs
from resnav.eval.failure_sites import lane_feature_gaps
from resnav.eval.metrics import NEVER, first_fall
from resnav.eval.runner import RunKey, run_one

LAST_S = 1.0  # the window before a fall


class CommandRecorder:
    """``on_step`` hook of ``run_one``: the env's command, action and tracking error after each step."""

    def __init__(self) -> None:
        self.command: list[np.ndarray] = []
        self.action: list[np.ndarray] = []
        self.raw_saturated: list[np.ndarray] = []
        self.tracking: list[np.ndarray] = []
        self.dt = 0.0

    def __call__(self, key: RunKey, env, t: int) -> None:
        if t == 0:
            self.dt = env.step_dt
            return
        self.command.append(env.command.cpu().numpy().copy())
        self.action.append(env.actions.cpu().numpy().copy())
        self.raw_saturated.append((env.actions.abs() >= env.cfg.action_clip - 1e-6).any(-1).cpu().numpy())
        self.tracking.append(env.mean_tracking_error.cpu().numpy().copy())

    def arrays(self) -> dict[str, np.ndarray]:
        """[T, N, ...] arrays; ``rate`` is |a_t - a_{t-1}| (0 at the first step)."""
        action = np.stack(self.action)
        rate = np.linalg.norm(np.diff(action, axis=0, prepend=action[:1]), axis=-1)
        return {
            "command": np.stack(self.command),
            "saturated": np.stack(self.raw_saturated),
            "rate": rate,
            "tracking": np.stack(self.tracking),
        }


def window_means(a: dict[str, np.ndarray], mask: np.ndarray) -> dict[str, float]:
    """Means of the profile over the [T, N] steps in ``mask``."""
    if not mask.any():
        return dict.fromkeys(("speed", "yaw", "saturated", "rate", "tracking"), float("nan"))
    cmd = a["command"][mask]
    return {
        "speed": float(np.linalg.norm(cmd[:, :2], axis=-1).mean()),
        "yaw": float(np.abs(cmd[:, 2]).mean()),
        "saturated": 100.0 * float(a["saturated"][mask].mean()),
        "rate": float(a["rate"][mask].mean()),
        "tracking": float(a["tracking"][mask].mean()),
    }


def profile(setting: str, env_name: str, robots: int, seed: int, checkpoint: Path | None) -> str:
    spec = parse_test_envs(env_name)[0]
    cfg = EvalConfig(num_robots=robots)
    recorder = CommandRecorder()
    result = run_one(RunKey(setting, seed, spec), cfg, on_step=recorder, checkpoint=checkpoint)
    a = recorder.arrays()
    steps, n = a["rate"].shape
    falls = first_fall(result.traj)
    fell_at = np.where(falls == NEVER, steps, falls)  # the step of the fall; ``steps`` for none
    t = np.arange(steps)[:, None]
    alive = t <= fell_at[None, :]
    fallen = fell_at < steps
    last = round(LAST_S / recorder.dt)
    before_fall = alive & (t > fell_at[None, :] - last) & fallen[None, :]
    earlier = (t <= fell_at[None, :] - last) & (t > fell_at[None, :] - 2 * last) & fallen[None, :]
    course = load_course(spec.kind, cfg.lanes, cfg.course_seed)
    distances = []
    for i in np.flatnonzero(fallen):
        x, y = result.traj.pos[fell_at[i] + 1, i]
        distances.append(min(lane_feature_gaps(course, int(result.lanes[i]), x, y)[1]))
    rows = [
        ("all steps", n, window_means(a, alive)),
        (f"{2 * LAST_S:g}-{LAST_S:g} s before a fall", int(fallen.sum()), window_means(a, earlier)),
        (f"last {LAST_S:g} s before a fall", int(fallen.sum()), window_means(a, before_fall)),
    ]
    lines = [
        f"### {setting} on {env_name} ({n} robots, {source_name(result.source)})",
        "",
        f"Reached {100 * result.summary['success']:.0f} %, fell {100 * fallen.mean():.0f} %; fallen robots' median"
        f" distance to the edge of the nearest feature of their lane: "
        + (f"{np.median(distances):.2f} m" if distances else "–"),
        "",
        "| steps | robots | speed cmd [m/s] | abs yaw cmd [rad/s] | raw action clipped [%] | action change | tracking"
        " error [m/s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, count, m in rows:
        cells = f"{m['speed']:.2f} | {m['yaw']:.2f} | {m['saturated']:.0f} | {m['rate']:.3f} | {m['tracking']:.3f}"
        lines.append(f"| {name} | {count} | {cells} |")
    return "\n".join(lines) + "\n"


def source_name(source: str) -> str:
    return Path(source).name if source not in ("untrained", "planner") else source


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setting", default="noreg")
    parser.add_argument("--envs", default="Obstacles-100,Obstacles-0")
    parser.add_argument("--robots", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0, help="training seed of the shipped checkpoint")
    parser.add_argument("--checkpoint", type=Path, default=None, help="default: the shipped one")
    args = parser.parse_args()
    torch.set_num_threads(1)
    for env_name in args.envs.split(","):
        print(profile(args.setting, env_name.strip(), args.robots, args.seed, args.checkpoint))


if __name__ == "__main__":
    main()
