"""How much could backing off after a blind misstep save? A navigation policy plus a privileged reflex.

    .venv/bin/python diagnostics/backoff_reflex.py [--checkpoint PATH] [--course-seed 1] [--envs Pits-50]

Runs a learned setting on a course twice: as it is, and with a reflex that overrides its command
whenever a foot is more than ``--depth`` below the pit-filled ground (privileged: the policy itself
cannot read this). The reflex reverses the last planar command (``--direction reverse``), or heads
straight away from the centre of the nearest pit of the robot's lane (``--direction away``, also
privileged), or steps sideways in the base frame to the side of that centre the base is on
(``--direction lateral``, the paper's "drag the robot out of the pit with lateral velocity
commands", Sec. V), at ``--speed`` for ``--hold-s`` after the foot was last that deep, then hands back.
If the reflex does not lower the falls, no navigation-level reaction at 10 Hz will: the falls are
decided by the locomotion policy.
Prints success, fall, in-pit and misstep rates of both runs. Not a test and not part of Table I.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import torch

from resnav.envs.mdp.pits import deepest_foot
from resnav.eval.course_env import CourseEnv, EvalConfig, course_env_cfg, load_course, parse_test_envs
from resnav.eval.metrics import robot_metrics, summarize
from resnav.eval.runner import run_episode
from resnav.eval.settings import env_config, find_checkpoint, load_navigator
from resnav.navigators.base import NavBatch, Navigator
from resnav.utils.rotations import yaw_frame_xy

DIRECTIONS = ("reverse", "away", "lateral")


class BackOffReflex:
    """Wraps a navigator: while a foot hangs in a pit (and ``hold_s`` after) it backs off, reversing the
    last planar command, heading away from the pit or stepping sideways away from it (``direction``)."""

    def __init__(
        self, inner: Navigator, env: CourseEnv, depth: float, speed: float, hold_s: float, direction: str = "reverse"
    ) -> None:
        if direction not in DIRECTIONS:
            raise ValueError(f"unknown reflex direction {direction!r}; expected one of {DIRECTIONS}")
        self.inner, self.env, self.depth, self.speed, self.mode = inner, env, depth, speed, direction
        self.hold_steps = round(hold_s / env.step_dt)
        self.hold = torch.zeros(env.num_envs, dtype=torch.long)
        self.direction = torch.zeros(env.num_envs, 2)  # base frame ("reverse", "lateral") or world frame ("away")
        features = env.course.terrain.features
        centres = [
            [(features[fid - 1].shape.cx, features[fid - 1].shape.cy) for fid in env.course.lane_feature_ids(lane)]
            for lane in env.lane.tolist()
        ]
        self.pit_centres = torch.tensor(centres, dtype=torch.float32)  # [N, F, 2] the lane's feature centres

    def reset(self, env_ids: torch.Tensor) -> None:
        self.inner.reset(env_ids)
        self.hold[env_ids] = 0

    def act(self, batch: NavBatch) -> torch.Tensor:
        action = self.inner.act(batch).clone()  # the policy keeps stepping its memory
        deep = deepest_foot(self.env) > self.depth
        planar = self.env.command[:, :2]
        speed = planar.norm(dim=1, keepdim=True)
        back = torch.where(speed > 1e-3, -planar / speed.clamp_min(1e-3), torch.tensor([-1.0, 0.0]))
        fresh = deep & (self.hold == 0)
        if self.mode == "reverse":
            self.direction[fresh] = back[fresh]
        else:
            offset = self.env.state.base_pos_w[:, None, :2] - self.pit_centres  # [N, F, 2] from each centre
            nearest = offset.norm(dim=2).argmin(dim=1)
            away = offset[torch.arange(len(nearest)), nearest]
            if self.mode == "away":
                self.direction[fresh] = (away / away.norm(dim=1, keepdim=True).clamp_min(1e-6))[fresh]
            else:  # sideways in the base frame, to the side of the pit's centre the base is on
                side = torch.sign(yaw_frame_xy(away, self.env.base_yaw)[:, 1])
                lateral = torch.stack([torch.zeros_like(side), torch.where(side == 0, 1.0, side)], dim=1)
                self.direction[fresh] = lateral[fresh]
        self.hold = torch.where(deep, torch.full_like(self.hold, self.hold_steps), (self.hold - 1).clamp(min=0))
        on = self.hold > 0
        heading = yaw_frame_xy(self.direction, self.env.base_yaw) if self.mode == "away" else self.direction
        action[on, :2] = heading[on] * self.speed
        action[on, 2] = 0.0
        return action


def run(setting: str, checkpoint: Path, spec, cfg: EvalConfig, reflex: dict | None) -> dict[str, float]:
    course = load_course(spec.kind, cfg.lanes, cfg.course_seed)
    with torch.random.fork_rng():
        torch.manual_seed(0)
        env = CourseEnv(course, course_env_cfg(env_config(setting, checkpoint.parent), spec, 0, cfg))
        navigator, _ = load_navigator(setting, 0, env.get_observations(), None, False, checkpoint)
        if reflex is not None:
            navigator = BackOffReflex(navigator, env, **reflex)
        torch.manual_seed(0)
        traj = run_episode(env, navigator, planner_map=False)
    return summarize(robot_metrics(traj))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setting", default="ours")
    parser.add_argument("--checkpoint", type=Path, default=None, help="default: the shipped one")
    parser.add_argument("--envs", default="Pits-50")
    parser.add_argument("--course-seed", type=int, default=1, help="1: the validation courses")
    parser.add_argument("--robots", type=int, default=100)
    parser.add_argument("--depth", type=float, default=0.1, help="[m] foot depth that triggers the reflex")
    parser.add_argument("--speed", type=float, default=0.6, help="[m/s] back-off speed")
    parser.add_argument("--hold-s", type=float, default=1.0, help="[s] back off this long after the last deep foot")
    parser.add_argument(
        "--direction",
        choices=DIRECTIONS,
        default="reverse",
        help="reverse the command, head away from the pit, or step sideways away from it",
    )
    args = parser.parse_args()
    checkpoint = args.checkpoint or find_checkpoint(args.setting, 0)
    cfg = EvalConfig(num_robots=args.robots, course_seed=args.course_seed)
    reflex = {"depth": args.depth, "speed": args.speed, "hold_s": args.hold_s, "direction": args.direction}
    for spec in parse_test_envs(args.envs):
        for name, options in (("as trained", None), ("with the reflex", reflex)):
            s = run(args.setting, checkpoint, spec, cfg, options)
            rates = ", ".join(f"{k} {100 * s[k]:.0f} %" for k in ("success", "fell", "in_pit", "misstep"))
            print(f"{spec.name} {checkpoint.name} {name}: {rates}", flush=True)


if __name__ == "__main__":
    main()
