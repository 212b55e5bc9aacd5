"""``resnav demo``: Ours against the Planner, fully blind (0 % visibility) on both test courses.

The same evaluation as ``resnav eval`` (settings ``ours,planner``, seed 0, Obstacles-0 and Pits-0,
a few robots) into ``output/demo_<timestamp>/``, plus ``demo.mp4``: robot 0 of each run filmed
offscreen (MuJoCo, EGL) every ``FRAME_EVERY`` navigation steps and played at ``FPS`` (twice real time),
Ours left and the Planner right, the obstacle course then the pit course. Software GL is slow, so the
renderer gets a 7 m crop of the course without shadows and reflections (about 5x less CPU per frame).
It needs the shipped policy ``checkpoints/navigation/ours/seed_0/model_<it>.pt``;
``allow_untrained`` runs an untrained actor instead, to try the pipeline end to end.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from pathlib import Path

import imageio.v2 as imageio
import mujoco
import numpy as np
from PIL import Image, ImageDraw

from resnav.eval.course_env import CourseEnv, EvalConfig
from resnav.eval.nav import run_evaluation
from resnav.eval.play import EnvRenderer
from resnav.eval.report import outcome_shares
from resnav.eval.runner import RunKey, RunResult
from resnav.eval.settings import MissingCheckpointError

DEMO_SETTINGS = ("ours", "planner")
DEMO_ENVS = "Obstacles-0,Pits-0"
DEMO_SEED = 0
FRAME_EVERY = 2  # navigation steps (0.1 s) per frame
FPS = 10  # playback: twice real time


class RunFilm:
    """``StepHook`` that renders one robot of every run every ``FRAME_EVERY`` navigation steps, with a
    renderer on a crop of the course around the robot's lane."""

    def __init__(self, robot: int = 0, width: int = 400, height: int = 300, azimuth: float = 45.0) -> None:
        self.robot, self.width, self.height, self.azimuth = robot, width, height, azimuth
        self.frames: dict[RunKey, list[np.ndarray]] = {}
        self._renderers: dict[RunKey, EnvRenderer] = {}

    def __call__(self, key: RunKey, env: CourseEnv, step: int) -> None:
        if key not in self._renderers:
            lane = int(env.lane[self.robot])
            start, target = env.course.starts[lane], env.course.targets[lane]
            center = (float(start[0] + target[0]) / 2, float(start[1]))
            renderer = EnvRenderer(
                env.sim,
                env.course.terrain,
                center,
                env.cfg.physics.pit_walls,
                crop_half_size=3.5,
                width=self.width,
                height=self.height,
            )
            for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION):
                renderer.renderer.scene.flags[flag] = False
            self._renderers[key], self.frames[key] = renderer, []
        if step % FRAME_EVERY == 0 or step == env.episode_steps:
            self.frames[key].append(self._renderers[key].render(self.robot, self.azimuth))
        if step == env.episode_steps:
            del self._renderers[key]  # free the GL context


def _label(frame: np.ndarray, text: str, bar: int = 20) -> np.ndarray:
    """``frame`` with a black title bar above it."""
    image = Image.new("RGB", (frame.shape[1], frame.shape[0] + bar))
    image.paste(Image.fromarray(frame), (0, bar))
    ImageDraw.Draw(image).text((6, 4), text, fill=(255, 255, 255))
    return np.asarray(image)


def write_video(path: Path, film: RunFilm, results: list[RunResult]) -> Path:
    """Side by side per environment (settings left to right), environments one after another."""
    by_env: dict[str, list[RunResult]] = {}
    for r in results:
        by_env.setdefault(r.key.env.name, []).append(r)
    with imageio.get_writer(path, fps=FPS, codec="libx264", quality=7, macro_block_size=8) as writer:
        for env_name, runs in by_env.items():
            clips = [film.frames[r.key] for r in runs]
            for t in range(max(len(c) for c in clips)):
                tiles = []
                for r, clip in zip(runs, clips, strict=True):
                    ok = "reached" if r.metrics["success"][film.robot] else "not reached"
                    tag = " (untrained)" if r.source == "untrained" else ""
                    seconds = min(t * FRAME_EVERY, r.traj.num_steps) * r.traj.dt
                    text = f"{env_name}  {r.key.setting}{tag}  t = {seconds:4.1f} s  [{ok}]"
                    tiles.append(_label(clip[min(t, len(clip) - 1)], text))
                writer.append_data(np.concatenate(tiles, axis=1))
    return path


def summary_table(results: list[RunResult]) -> str:
    """One line per run: success, collisions, time and how the failures ended (as in ``table1.md``)."""
    head = (
        "environment",
        "setting",
        "success",
        "collisions",
        "time [s]",
        "fell",
        "in pit",
        "short",
        "stalled",
        "moving",
    )
    lines = ["{:13s} {:8s} {:>8s} {:>11s} {:>9s} {:>6s} {:>6s} {:>6s} {:>7s} {:>6s}  policy".format(*head)]
    for r in results:
        s, o = r.summary, outcome_shares([r])
        ends = f"{o['fell']:5.0f}% {o['in_pit']:5.0f}% {o['short']:5.0f}% {o['stalled']:6.0f}% {o['moving']:5.0f}%"
        lines.append(
            f"{r.key.env.name:13s} {r.key.setting:8s} {100 * s['success']:7.0f}% {s['collisions']:11.1f} "
            f"{s['time']:9.1f} {ends}  {r.source}"
        )
    return "\n".join(lines)


def main(
    robots: int = 10,
    allow_untrained: bool = False,
    checkpoints: Path | None = None,
    loco_policy: str | None = None,
    episode_s: float = 18.0,
    video: bool = True,
    out: Path | None = None,
) -> int:
    cfg = EvalConfig(num_robots=robots, episode_s=episode_s, loco_policy=loco_policy)
    film = RunFilm() if video else None
    try:
        out_dir, results = run_evaluation(
            DEMO_SETTINGS,
            (DEMO_SEED,),
            cfg,
            DEMO_ENVS,
            out,
            results_root=Path("output"),
            checkpoints=checkpoints,
            allow_untrained=allow_untrained,
            on_step=film,
            prefix="demo_",
        )
    except MissingCheckpointError as err:
        raise SystemExit(
            f"resnav demo: {err}\nThe demo runs the shipped navigation policy; to try the pipeline without it, "
            "run `resnav demo --allow-untrained` (an untrained actor in its place)."
        ) from None
    except (ValueError, FileExistsError, FileNotFoundError) as err:
        raise SystemExit(f"resnav demo: {err}") from None
    if film is not None:
        write_video(out_dir / "demo.mp4", film, results)
    print(summary_table(results))
    print(f"wrote {out_dir}/ (table1.md, results.json, trajectories_*.png{', demo.mp4' if video else ''})")
    return 0
