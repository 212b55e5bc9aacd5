"""Run every setting x seed x test environment: one 18 s episode of all robots per run.

For a seed ``k`` the learned settings use their policy of training seed ``k``; the Planner runs
once per ``k``. All runs with the same seed and test environment share the course, the starts,
the targets and the visible features (checked here), and torch's global generator is seeded with
``k`` for each run (observation noise, untrained actors) inside ``torch.random.fork_rng``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.envs.mdp.contacts import BASE_ID
from resnav.envs.mdp.pits import deepest_foot
from resnav.eval.course_env import CourseEnv, EvalConfig, TestEnvSpec, course_env_cfg, eval_course
from resnav.eval.failure_sites import failure_sites
from resnav.eval.metrics import MetricsConfig, Trajectories, robot_metrics, summarize
from resnav.eval.settings import PLANNER, env_config, load_navigator, run_dir
from resnav.navigators.base import Navigator

BASE_CONTACT_FORCE = 1.0  # [N] base contact counts above this peak force in a step (as the collision reward)


@dataclass(frozen=True)
class RunKey:
    setting: str
    seed: int
    env: TestEnvSpec

    @property
    def label(self) -> str:
        return f"{self.setting}/seed_{self.seed}/{self.env.name}"


StepHook = Callable[[RunKey, CourseEnv, int], None]


@dataclass
class RunResult:
    """One run: its trajectories, per-robot metrics, the robots' lanes and visibility [N, F + 1]."""

    key: RunKey
    source: str  # checkpoint path, "untrained" or the planner
    traj: Trajectories
    metrics: dict[str, np.ndarray]
    lanes: np.ndarray
    visible: np.ndarray
    wall_s: float
    loco_policy: str = ""  # the locomotion policy the navigator commanded
    planar_speed_floor: float = 0.0  # [m/s] the floor its planar commands passed (0: none)
    lane_visible: list[list[bool]] = field(default_factory=list)  # per robot: its lane's features, seen or not
    failure_site: list[str | None] = field(default_factory=list)  # per robot: ``failure_sites.SITES`` or None

    @property
    def summary(self) -> dict[str, float]:
        return summarize(self.metrics)


@torch.inference_mode()
def run_episode(
    env: CourseEnv, navigator: Navigator, planner_map: bool, on_step: Callable[[int], None] | None = None
) -> Trajectories:
    """Drive all robots for the env's episode; ``on_step(t)`` sees the state after step t (0: the start)."""
    n, steps = env.num_envs, env.episode_steps
    navigator.reset(torch.arange(n, device=env.device))
    pos, yaw = [env.state.base_pos_w[:, :2].clone()], [env.base_yaw.clone()]
    contact, fell, depth = [], [], []
    if on_step:
        on_step(0)
    for t in range(steps):
        env.step(navigator.act(env.nav_batch(planner_map=planner_map)))
        pos.append(env.state.base_pos_w[:, :2].clone())
        yaw.append(env.base_yaw.clone())
        contact.append(env.contact_peak[:, BASE_ID] > BASE_CONTACT_FORCE)
        fell.append(env.terminated.clone())
        depth.append(deepest_foot(env))
        if on_step:
            on_step(t + 1)
    return Trajectories(
        pos=torch.stack(pos).cpu().numpy().astype(np.float64),
        yaw=torch.stack(yaw).cpu().numpy().astype(np.float64),
        base_contact=torch.stack(contact).cpu().numpy(),
        fell=torch.stack(fell).cpu().numpy(),
        target=env.target_pos_w[:, :2].cpu().numpy().astype(np.float64),
        dt=env.step_dt,
        foot_depth=torch.stack(depth).cpu().numpy().astype(np.float64),
    )


def run_one(
    key: RunKey,
    cfg: EvalConfig,
    checkpoints: Path | None = None,
    allow_untrained: bool = False,
    metrics_cfg: MetricsConfig | None = None,
    on_step: StepHook | None = None,
    checkpoint: Path | None = None,
    sampled: bool = False,
) -> RunResult:
    """One setting on one test environment with one seed (``checkpoint``: this one, not the latest;
    ``sampled``: a learned policy samples its actions, a diagnostic, instead of running its mean)."""
    start = time.perf_counter()
    course = eval_course(key.env.kind, cfg)
    with torch.random.fork_rng():
        torch.manual_seed(key.seed)
        folder = checkpoint.parent if checkpoint is not None else run_dir(key.setting, key.seed, checkpoints)
        env = CourseEnv(course, course_env_cfg(env_config(key.setting, folder), key.env, key.seed, cfg))
        navigator, source = load_navigator(
            key.setting, key.seed, env.get_observations(), checkpoints, allow_untrained, checkpoint, sampled
        )
        torch.manual_seed(key.seed)
        hook = (lambda t: on_step(key, env, t)) if on_step else None
        traj = run_episode(env, navigator, planner_map=key.setting == PLANNER, on_step=hook)
    lanes, visible = env.lane.cpu().numpy(), env.visibility.visible.cpu().numpy()
    metrics = robot_metrics(traj, metrics_cfg)
    return RunResult(
        key=key,
        source=source,
        traj=traj,
        metrics=metrics,
        lanes=lanes,
        visible=visible,
        wall_s=time.perf_counter() - start,
        loco_policy=env.cfg.loco_policy or str(SHIPPED_POLICY_DIR / "policy.pt"),
        planar_speed_floor=env.cfg.planar_speed_floor,
        lane_visible=[visible[i, course.lane_feature_ids(int(lane))].tolist() for i, lane in enumerate(lanes)],
        failure_site=failure_sites(course, traj, metrics, lanes, visible),
    )


def evaluate(
    settings: Sequence[str],
    seeds: Sequence[int],
    envs: Sequence[TestEnvSpec],
    cfg: EvalConfig | None = None,
    checkpoints: Path | None = None,
    allow_untrained: bool = False,
    metrics_cfg: MetricsConfig | None = None,
    progress: bool = True,
    on_step: StepHook | None = None,
    seeds_for: Mapping[str, Sequence[int]] | None = None,
) -> list[RunResult]:
    """Every setting x seed x environment (environment-major, so each course is built once); a setting in
    ``seeds_for`` runs its own seeds instead of ``seeds``."""
    cfg = cfg or EvalConfig()
    seeds_of = {s: tuple((seeds_for or {}).get(s, seeds)) for s in settings}
    every_seed = sorted({k for ks in seeds_of.values() for k in ks})
    keys = [RunKey(s, k, e) for e in envs for k in every_seed for s in settings if k in seeds_of[s]]
    results: list[RunResult] = []
    shown: dict[tuple[int, TestEnvSpec], np.ndarray] = {}
    bar = tqdm(keys, desc="eval", unit="run", disable=not progress)
    for key in bar:
        bar.set_postfix_str(key.label)
        result = run_one(key, cfg, checkpoints, allow_untrained, metrics_cfg, on_step)
        first = shown.setdefault((key.seed, key.env), result.visible)
        if not np.array_equal(first, result.visible):
            raise RuntimeError(f"{key.label}: visible features differ from the other settings' with this seed")
        results.append(result)
    return results
