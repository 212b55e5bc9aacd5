"""``resnav eval select``: choose a run's checkpoint on held-out validation courses.

Training statistics do not predict the test courses (Ours at iteration 460 trained better than at
360 and tested worse on all six), so the checkpoint to ship is chosen by evaluating each saved
iteration of a run on courses with another layout seed than the test courses' (``course_seed`` 0,
refused here). Writes ``selection.csv`` (one row per iteration and environment) and
``selection.md`` (success per environment, the mean and the pick) into a fresh folder.

Every lane of the courses staggers its second feature to +y, so a policy that habitually bows out
to +y meets them differently from one that bows to -y; ``both_sides`` also runs each environment
on its mirror image (``EvalConfig.mirror``, rows named ``<env> mirrored``), and the mean, the pick,
then weighs both sides equally.
"""

from __future__ import annotations

import csv
from dataclasses import replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from resnav.eval.course_env import EvalConfig, TestEnvSpec, parse_test_envs
from resnav.eval.metrics import MetricsConfig
from resnav.eval.report import claim_dir, new_results_dir
from resnav.eval.runner import RunKey, run_one
from resnav.eval.settings import LEARNED
from resnav.rl.runner import checkpoints_in, recorded_loco_policy

TEST_COURSE_SEED = 0
MIRRORED = " mirrored"  # suffix of the environment name of a run on the mirrored course
SELECTION_COLUMNS = (
    "iteration",
    "env",
    "success_rate",
    "fall_rate",
    "in_pit_rate",
    "stall_rate",
    "misstep_rate",
    "time_mean",
    "planar_speed_floor",
)


def check_request(
    run_dir: Path, setting: str, course_seed: int, first: int, every: int, last: int | None = None
) -> list[tuple[int, Path]]:
    """The checkpoints with ``first <= iteration <= last`` (every ``every``-th saved one) to evaluate;
    a clear error for the test course, an unknown setting or none found."""
    if course_seed == TEST_COURSE_SEED:
        raise ValueError(f"course seed {TEST_COURSE_SEED} is the test course; select on another one")
    if setting not in LEARNED:
        raise ValueError(f"unknown learned setting {setting!r}; expected one of {list(LEARNED)}")
    if not Path(run_dir).is_dir():
        raise FileNotFoundError(f"run dir {run_dir} does not exist")
    if last is not None and last < first:
        raise ValueError(f"--last {last} is before --first {first}")
    found = checkpoints_in(run_dir, first, last, every)
    if not found:
        bounds = f"in [{first}, {last}]" if last is not None else f">= {first}"
        raise FileNotFoundError(f"no model_<iteration>.pt at iteration {bounds} in {run_dir}")
    return found


def validation_rows(
    checkpoints: list[tuple[int, Path]],
    setting: str,
    seed: int,
    envs: tuple[TestEnvSpec, ...],
    cfg: EvalConfig,
    progress: bool = True,
    both_sides: bool = False,
) -> list[dict]:
    """Evaluate ``checkpoints`` [(iteration, path)] (from ``check_request``) on ``envs`` (and, with
    ``both_sides``, on their mirror images too)."""
    rows = []
    sides = (False, True) if both_sides else (cfg.mirror,)
    # environment-major: one course build each
    jobs = [(it, path, spec, mirror) for spec in envs for mirror in sides for it, path in checkpoints]
    for it, path, spec, mirror in tqdm(jobs, desc="select", unit="run", disable=not progress):
        key = RunKey(setting, seed, spec)
        result = run_one(key, replace(cfg, mirror=mirror), metrics_cfg=MetricsConfig(), checkpoint=path)
        s = result.summary
        rows.append(
            {
                "iteration": it,
                "env": spec.name + (MIRRORED if mirror else ""),
                "success_rate": s["success"],
                "fall_rate": s["fell"],
                "in_pit_rate": s["in_pit"],
                "stall_rate": s["stalled"],
                "misstep_rate": s["misstep"],
                "time_mean": s["time"],
                "planar_speed_floor": result.planar_speed_floor,
            }
        )
    return sorted(rows, key=lambda r: (r["iteration"], r["env"]))


def best_iteration(rows: list[dict]) -> tuple[int, float]:
    """The iteration with the highest mean success over the environments (the earliest on a tie)."""
    by_it: dict[int, list[float]] = {}
    for row in rows:
        by_it.setdefault(row["iteration"], []).append(row["success_rate"])
    means = {it: float(np.mean(v)) for it, v in by_it.items()}
    best = max(means, key=lambda it: (means[it], -it))
    return best, means[best]


def _cell(row: dict) -> str:
    return f"{100 * row['success_rate']:.0f} ({100 * row['fall_rate']:.0f} / {100 * row['in_pit_rate']:.0f})"


def selection_markdown(rows: list[dict], cfg: EvalConfig, run_dir: Path) -> str:
    envs = list(dict.fromkeys(r["env"] for r in rows))
    table = {(r["iteration"], r["env"]): r for r in rows}
    best, best_mean = best_iteration(rows)
    floors = sorted({r["planar_speed_floor"] for r in rows})  # the runs' own: a flag's, the preset's or the record's
    floor_text = " / ".join(f"{f:g}" for f in floors)
    lines = [
        f"# Checkpoint selection: `{run_dir}`",
        "",
        f"Validation courses: layout seed {cfg.course_seed} (the test courses use {TEST_COURSE_SEED}), "
        f"{cfg.num_robots} robots, {cfg.episode_s:g} s episodes, locomotion policy "
        f"`{cfg.loco_policy or 'checkpoints/locomotion/policy.pt'}`"
        + (f", planar speed floor {floor_text} m/s" if any(floors) else ", no planar speed floor")
        + ". Success in %; fell and in-pit in brackets.",
        "",
        "| iteration | " + " | ".join(envs) + " | mean success |",
        "|---" * (len(envs) + 2) + "|",
    ]
    for it in sorted({r["iteration"] for r in rows}):
        cells = [table[(it, e)] for e in envs]
        text = [_cell(c) for c in cells]
        mean = 100 * np.mean([c["success_rate"] for c in cells])
        mark = " **best**" if it == best else ""
        lines.append(f"| {it}{mark} | " + " | ".join(text) + f" | {mean:.1f} |")
    lines += ["", f"Best: iteration {best}, mean success {100 * best_mean:.1f} %."]
    return "\n".join(lines) + "\n"


def main(
    run_dir: Path,
    setting: str = "ours",
    seed: int = 0,
    envs: str = "Obstacles-50,Pits-50",
    robots: int = 50,
    course_seed: int = 1,
    first: int = 0,
    every: int = 1,
    out: Path | None = None,
    loco_policy: str | None = None,
    episode_s: float = 18.0,
    last: int | None = None,
    both_sides: bool = False,
    speed_floor: float | None = None,
) -> int:
    try:
        if robots < 1 or every < 1 or episode_s <= 0:
            raise ValueError(
                f"--robots and --every must be >= 1 and --episode-s > 0, got {robots}, {every}, {episode_s}"
            )
        checkpoints = check_request(Path(run_dir), setting.lower(), course_seed, first, every, last)
        if loco_policy is None:
            loco_policy = recorded_loco_policy(Path(run_dir))  # the one the run was trained on (None: shipped)
        cfg = EvalConfig(
            num_robots=robots,
            episode_s=episode_s,
            course_seed=course_seed,
            loco_policy=loco_policy,
            planar_speed_floor=speed_floor,
        )
        specs = parse_test_envs(envs)
        out_dir = claim_dir(out) if out is not None else new_results_dir("results", prefix="select_")
        rows = validation_rows(checkpoints, setting.lower(), seed, specs, cfg, both_sides=both_sides)
    except (ValueError, FileNotFoundError, FileExistsError) as err:
        raise SystemExit(f"resnav eval select: {err}") from None
    with open(out_dir / "selection.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=SELECTION_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    text = selection_markdown(rows, cfg, Path(run_dir))
    (out_dir / "selection.md").write_text(text)
    print(text)
    print(f"wrote {out_dir}/")
    return 0
