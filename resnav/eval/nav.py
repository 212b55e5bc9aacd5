"""``resnav eval``: the navigation evaluation of the paper (Sec. IV-C, Table I, ablation figure).

Runs every setting x seed x test environment and writes ``results/<timestamp>/`` (see
``resnav.eval.report``). With ``as_json`` it prints one JSON object, the per-seed table
``{"envs": {env: {setting: {"success": [...], "collisions": [...], "time": [...]}}}}``: one value
per seed, each the mean over the robots (success as a rate in [0, 1]; Table I shows percent).
"""

from __future__ import annotations

import json
import platform
import sys
import time
from pathlib import Path

import mujoco
import torch

from resnav.eval.course_env import EvalConfig, parse_test_envs
from resnav.eval.metrics import MetricsConfig
from resnav.eval.report import claim_dir, json_summary, new_results_dir, write_report
from resnav.eval.runner import RunResult, StepHook, evaluate
from resnav.eval.settings import MissingCheckpointError, check_checkpoints, parse_settings


def parse_seeds(text: str, flag: str = "--seeds") -> tuple[int, ...]:
    try:
        seeds = tuple(dict.fromkeys(int(s) for s in text.split(",")))
    except ValueError:
        raise ValueError(f"{flag} must be comma-separated integers, e.g. 0,1,2; got {text!r}") from None
    if not seeds or min(seeds) < 0:
        raise ValueError(f"{flag} must be non-negative integers, got {text!r}")
    return seeds


def parse_seeds_for(items: list[str] | None, settings: tuple[str, ...]) -> dict[str, tuple[int, ...]]:
    """``["oracle=0,1"]`` -> ``{"oracle": (0, 1)}``: the seeds of settings that do not run ``--seeds``."""
    seeds_for: dict[str, tuple[int, ...]] = {}
    for item in items or []:
        setting, sep, seeds = item.partition("=")
        setting = setting.strip().lower()
        if not sep or setting not in settings:
            raise ValueError(f"--seeds-for takes SETTING=SEEDS for one of --settings {list(settings)}, got {item!r}")
        parsed = parse_seeds(seeds, f"--seeds-for {setting}")
        if setting in seeds_for:
            raise ValueError(f"--seeds-for: {setting!r} is given twice")
        seeds_for[setting] = parsed
    return seeds_for


def run_evaluation(
    settings: tuple[str, ...],
    seeds: tuple[int, ...],
    cfg: EvalConfig,
    envs: str | None = None,
    out: Path | None = None,
    results_root: Path = Path("results"),
    checkpoints: Path | None = None,
    allow_untrained: bool = False,
    progress: bool = True,
    on_step: StepHook | None = None,
    prefix: str = "",
    seeds_for: dict[str, tuple[int, ...]] | None = None,
) -> tuple[Path, list[RunResult]]:
    """Check the checkpoints, claim the output folder, run, write every file; returns (folder, results).
    ``seeds_for`` gives some settings other seeds than ``seeds``."""
    if not allow_untrained:
        check_checkpoints(settings, seeds, checkpoints, seeds_for)
    specs = parse_test_envs(envs)
    out_dir = claim_dir(out) if out is not None else new_results_dir(results_root, prefix)
    start = time.perf_counter()
    results = evaluate(
        settings, seeds, specs, cfg, checkpoints, allow_untrained, MetricsConfig(), progress, on_step, seeds_for
    )
    meta = {
        "argv": sys.argv,
        "settings": list(settings),
        "seeds": list(seeds),
        "seeds_for": {k: list(v) for k, v in (seeds_for or {}).items()},
        "allow_untrained": allow_untrained,
        "wall_s": round(time.perf_counter() - start, 1),
        "created": time.strftime("%Y-%m-%d %H:%M:%S"),
        "versions": {"python": platform.python_version(), "torch": torch.__version__, "mujoco": mujoco.__version__},
    }
    write_report(out_dir, results, cfg, meta)
    return out_dir, results


def main(
    settings: str = "ours,oracle,planner",
    seeds: str = "0,1,2",
    seeds_for: list[str] | None = None,
    robots: int = 100,
    as_json: bool = False,
    envs: str | None = None,
    episode_s: float = 18.0,
    velocity_limit: float = 1.0,
    lane_walls: float = 0.0,
    mirror: bool = False,
    out: Path | None = None,
    checkpoints: Path | None = None,
    allow_untrained: bool = False,
    loco_policy: str | None = None,
    speed_floor: float | None = None,
) -> int:
    try:
        names, seed_list = parse_settings(settings), parse_seeds(seeds)
        seeds_of = parse_seeds_for(seeds_for, names)
        if robots < 1 or episode_s <= 0:
            raise ValueError(f"--robots must be >= 1 and --episode-s > 0, got {robots} and {episode_s}")
        if velocity_limit <= 0:
            raise ValueError(f"--velocity-limit must be > 0 m/s, got {velocity_limit}")
        if lane_walls < 0:
            raise ValueError(f"--lane-walls must be >= 0 m (0: no walls), got {lane_walls}")
        cfg = EvalConfig(
            num_robots=robots,
            episode_s=episode_s,
            velocity_limit=velocity_limit,
            lane_walls=lane_walls,
            mirror=mirror,
            loco_policy=loco_policy,
            planar_speed_floor=speed_floor,
        )
        out_dir, results = run_evaluation(
            names,
            seed_list,
            cfg,
            envs,
            out,
            checkpoints=checkpoints,
            allow_untrained=allow_untrained,
            seeds_for=seeds_of,
        )
    except (ValueError, MissingCheckpointError, FileExistsError, FileNotFoundError) as err:
        raise SystemExit(f"resnav eval: {err}") from None
    if as_json:
        print(json.dumps(json_summary(results)))
    else:
        print((out_dir / "table1.md").read_text())
        print(f"wrote {out_dir}/")
    return 0
