"""Evaluation outputs in a fresh folder: JSON, CSV, Markdown Table I and the figures.

``write_report(out_dir, results, meta)`` writes

- ``results.json``: the configuration, every run's summary and per-robot metrics, the per-seed
  table (``envs``, the object ``resnav eval --json`` prints) and the p-values;
- ``runs.csv`` (one row per run) and ``robots.csv`` (one row per robot and run);
- ``table1.md``: Table I (Oracle, Ours, p-value, Planner per metric), every setting's means and
  how the episodes ended (reached, fell, stalled with a foot in a pit, stalled elsewhere, still moving);
- ``ablation.png``, ``trajectories_<env>.png`` (first seed) and ``trajectories.npz`` (all paths).
"""

from __future__ import annotations

import csv
import json
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

import numpy as np

from resnav.eval.course_env import EvalConfig, eval_course
from resnav.eval.figures import ablation_png, trajectories_png
from resnav.eval.metrics import final_distance
from resnav.eval.runner import RunResult
from resnav.eval.settings import PLANNER, SETTINGS, TABLE_SETTINGS
from resnav.eval.stats import METRICS, SeedTable, mean_std, ours_vs_oracle, per_seed, success_interval

RUN_COLUMNS = (
    "setting",
    "seed",
    "env",
    "success_rate",
    "collisions_mean",
    "time_mean",
    "fall_rate",
    "stall_rate",
    "in_pit_rate",
    "misstep_rate",
    "source",
)
ROBOT_METRICS = ("success", "collisions", "time", "fell", "stalled", "in_pit", "misstep")  # the order of both CSVs
ROBOT_COLUMNS = ("setting", "seed", "env", "robot", "lane", *ROBOT_METRICS)
SHORT_OF_TARGET_M = 1.0  # [m] a robot that stalls (not in a pit) this close to its target stalled short of it


def new_results_dir(root: Path | str = "results", prefix: str = "") -> Path:
    """A new ``<root>/<prefix><timestamp>`` folder; never an existing one (a suffix is added if taken)."""
    root, stamp = Path(root), time.strftime("%Y%m%d-%H%M%S")
    for k in range(100):
        path = root / f"{prefix}{stamp}{'' if k == 0 else f'-{k}'}"
        try:
            path.mkdir(parents=True, exist_ok=False)
            return path
        except FileExistsError:
            continue
    raise FileExistsError(f"no free results folder for {root / (prefix + stamp)} (tried 100 suffixes)")


def claim_dir(path: Path | str) -> Path:
    """Create ``path`` for results; refuse a folder that exists and is not empty."""
    path = Path(path)
    if path.exists() and any(path.iterdir()):
        raise FileExistsError(f"{path} exists and is not empty; refusing to overwrite earlier results")
    path.mkdir(parents=True, exist_ok=True)
    return path


def ordered_settings(results: Sequence[RunResult]) -> list[str]:
    present = {r.key.setting for r in results}
    return [s for s in SETTINGS if s in present]


def ordered_envs(results: Sequence[RunResult]) -> list[str]:
    return list(dict.fromkeys(r.key.env.name for r in results))


def _fmt(metric: str, values: Sequence[float] | None) -> str:
    if not values:
        return "—"
    mean, std = mean_std(values)
    scale, digits = (100.0, 1) if metric == "success" else (1.0, 1 if metric == "time" else 2)
    return f"{scale * mean:.{digits}f} ± {scale * std:.{digits}f}"


def _fmt_p(p: float | None) -> str:
    return "n/a" if p is None else ("<0.001" if p < 0.001 else f"{p:.3f}")


def table1_markdown(table: SeedTable, envs: Sequence[str], settings: Sequence[str]) -> str:
    """Table I (one block per metric: Oracle, Ours, p-value, Planner) and every setting's means, as Markdown."""
    p_values = ours_vs_oracle(table)
    names = {"success": "Success rate (%)", "collisions": "Avg. base collisions", "time": "Avg. time cost (s)"}
    lines = [
        "# Table I: comparison in simulation",
        "",
        "Mean ± std across seeds; p: one-sided Welch t-test that Ours is better than Oracle.",
    ]
    for m in METRICS:
        lines += ["", f"## {names[m]}", "", "| Environment | Oracle | Ours | p | Planner |", "|---|---|---|---|---|"]
        for env in envs:
            if m == "collisions" and env.startswith("Pits"):
                continue  # the paper: base collisions apply to obstacles only (all values are in runs.csv)
            row = table.get(env, {})
            oracle, ours, planner = (row.get(s, {}).get(m) for s in TABLE_SETTINGS)
            p = _fmt_p(p_values[env][m]) if ours and oracle else "—"
            lines.append(f"| {env} | {_fmt(m, oracle)} | {_fmt(m, ours)} | {p} | {_fmt(m, planner)} |")
    lines += ["", "## All settings", ""]
    header = ["Environment", "Setting", "Seeds", *(names[m] for m in METRICS)]
    lines += ["| " + " | ".join(header) + " |", "|---" * len(header) + "|"]
    for env in envs:
        for s in settings:
            if s in table.get(env, {}):
                vals = table[env][s]
                cells = [_fmt(m, vals[m]) for m in METRICS]
                lines.append(f"| {env} | {s} | {len(vals['success'])} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def outcome_shares(results: Sequence[RunResult]) -> dict[str, float]:
    """How the robots of ``results`` ended, in % of all of them: reached, fell, stalled with a foot in a pit
    (``in_pit``), stalled short of the target (``short``: not in a pit, ending within
    ``SHORT_OF_TARGET_M`` of it), stalled elsewhere (``stalled``), still moving."""
    m = {k: np.concatenate([r.metrics[k] for r in results]) for k in ("success", "fell", "stalled", "in_pit")}
    near = np.concatenate([final_distance(r.traj) for r in results]) < SHORT_OF_TARGET_M
    fell = m["fell"] & ~m["success"]
    moving = ~m["success"] & ~fell & ~m["stalled"]
    short = m["stalled"] & ~m["in_pit"] & near
    shares = {
        "reached": m["success"],
        "fell": fell,
        "in_pit": m["in_pit"],
        "short": short,
        "stalled": m["stalled"] & ~m["in_pit"] & ~short,
        "moving": moving,
    }
    return {k: 100.0 * float(v.mean()) for k, v in shares.items()}


def pooled_success_interval(results: Sequence[RunResult]) -> tuple[float, float]:
    """Wilson 95 % interval, in %, of the success rate of all robots of ``results`` pooled."""
    reached = np.concatenate([r.metrics["success"] for r in results]).astype(bool)
    low, high = success_interval(int(reached.sum()), reached.size)
    return 100.0 * low, 100.0 * high


def unseen_failure_share(results: Sequence[RunResult]) -> float:
    """% of the robots of ``results`` that fell or stalled in a pit at a feature they could not see."""
    sites = [site for r in results for site in r.failure_site]
    return 100.0 * sum(site == "unseen" for site in sites) / max(len(sites), 1)


def misstep_shares(results: Sequence[RunResult]) -> tuple[float, float | None]:
    """% of the robots of ``results`` that misstepped into a pit, and % of those that still reached the
    target (None: none misstepped)."""
    misstep = np.concatenate([r.metrics["misstep"] for r in results])
    reached = np.concatenate([r.metrics["success"] for r in results])
    recovered = 100.0 * float(reached[misstep].mean()) if misstep.any() else None
    return 100.0 * float(misstep.mean()), recovered


def outcomes_markdown(results: Sequence[RunResult], envs: Sequence[str], settings: Sequence[str]) -> str:
    """How every episode ended, per environment and setting (robots of all seeds pooled), as Markdown."""
    lines = [
        "## Outcomes (% of robots, seeds pooled)",
        "",
        "Failures split into falls, stalls (upright, within `stall_distance` of the final position for the last"
        " `stall_window_s`: 0.25 m and 5 s by default) with a foot stuck in a pit (more than `pit_foot_depth`,"
        " 0.1 m, below the pit-filled ground at the end), short of the target (ending within"
        f" {SHORT_OF_TARGET_M:g} m of it, as when the locomotion policy does not creep the last stretch) or"
        " elsewhere, and robots still moving at the end."
        " The last column is the share of robots that fell or stalled in a pit within 0.6 m of a feature of"
        " their lane they could not see (`eval/failure_sites.py`). A robot misstepped if a foot went more than"
        " `pit_foot_depth` below the pit-filled ground before it reached its target; the last two columns are"
        " the share that did, and how many of those still reached the target. The bracket after Reached is its"
        " Wilson 95 % interval over the robots (the spread a single seed has; it says nothing about other"
        " training seeds).",
        "",
        "| Environment | Setting | Robots | Reached [95 %] | Fell | Stalled, foot in a pit | Stalled short of the"
        " target | Stalled elsewhere | Still moving | Failed at an unseen feature | Misstepped | Reached after a"
        " misstep |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for env in envs:
        for s in settings:
            runs = [r for r in results if r.key.env.name == env and r.key.setting == s]
            if runs:
                o, (low, high) = outcome_shares(runs), pooled_success_interval(runs)
                robots = sum(len(r.lanes) for r in runs)
                reached = f"{o['reached']:.0f} [{low:.0f}, {high:.0f}]"
                cells = " | ".join(
                    [reached, *(f"{o[k]:.0f}" for k in ("fell", "in_pit", "short", "stalled", "moving"))]
                )
                misstep, recovered = misstep_shares(runs)
                after = "–" if recovered is None else f"{recovered:.0f}"
                tail = f"{unseen_failure_share(runs):.0f} | {misstep:.0f} | {after}"
                lines.append(f"| {env} | {s} | {robots} | {cells} | {tail} |")
    return "\n".join(lines) + "\n"


def json_summary(results: Sequence[RunResult]) -> dict:
    """``{"envs": {env: {setting: {"success": [rate per seed], "collisions": [...], "time": [...]}}}}``."""
    return {"envs": per_seed(results)}


def _run_record(r: RunResult) -> dict:
    return {
        "setting": r.key.setting,
        "seed": r.key.seed,
        "env": r.key.env.name,
        "source": r.source,
        "loco_policy": r.loco_policy,
        "planar_speed_floor": r.planar_speed_floor,
        "wall_s": round(r.wall_s, 2),
        "summary": r.summary,
        "robots": {k: v.tolist() for k, v in r.metrics.items()}
        | {"lane": r.lanes.tolist(), "lane_features_visible": r.lane_visible, "failure_site": r.failure_site},
    }


def write_csv(out_dir: Path, results: Sequence[RunResult]) -> tuple[Path, Path]:
    runs_csv, robots_csv = out_dir / "runs.csv", out_dir / "robots.csv"
    with runs_csv.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(RUN_COLUMNS)
        for r in results:
            s, head = r.summary, [r.key.setting, r.key.seed, r.key.env.name]
            w.writerow([*head, *(s[k] for k in ROBOT_METRICS), r.source])
    with robots_csv.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(ROBOT_COLUMNS)
        for r in results:
            m, head = r.metrics, [r.key.setting, r.key.seed, r.key.env.name]
            for n, lane in enumerate(r.lanes):
                values = [float(m[k][n]) if k == "time" else int(m[k][n]) for k in ROBOT_METRICS]
                w.writerow([*head, n, int(lane), *values])
    return runs_csv, robots_csv


def write_report(
    out_dir: Path, results: Sequence[RunResult], cfg: EvalConfig, meta: dict | None = None, figures: bool = True
) -> list[Path]:
    """Every output file of an evaluation into ``out_dir`` (which must exist); returns their paths.

    ``meta`` (command line, versions, timing) is stored in ``results.json`` beside ``cfg``.
    """
    if not results:
        raise ValueError("write_report needs at least one run")
    out_dir = Path(out_dir)
    table, envs, settings = per_seed(results), ordered_envs(results), ordered_settings(results)
    written = []

    path = out_dir / "results.json"
    record = {
        "meta": meta or {},
        "eval": asdict(cfg) | {"lanes": cfg.lanes},
        "envs": table,
        "p_values_ours_vs_oracle": ours_vs_oracle(table),
        "runs": [_run_record(r) for r in results],
    }
    path.write_text(json.dumps(record, indent=1))
    written.append(path)
    written += write_csv(out_dir, results)
    path = out_dir / "table1.md"
    heading, _, body = table1_markdown(table, envs, settings).partition("\n")
    if cfg.lane_walls > 0:
        heading += f"\n\nCourse variant: {cfg.lane_walls:g} m walls along every lane boundary (`--lane-walls`)."
    if cfg.mirror:
        heading += "\n\nCourse variant: every lane mirrored across its centre line (`--mirror-courses`)."
    path.write_text(heading + "\n" + body + "\n" + outcomes_markdown(results, envs, settings))
    written.append(path)
    path = out_dir / "trajectories.npz"
    np.savez_compressed(path, **{r.key.label.replace("/", "__"): r.traj.pos.astype(np.float32) for r in results})
    written.append(path)
    if not figures:
        return written

    path = out_dir / "ablation.png"
    ablation_png(path, table, [s for s in settings if s != PLANNER] + ([PLANNER] if PLANNER in settings else []), envs)
    written.append(path)
    first_seed = min(r.key.seed for r in results)
    for env in envs:
        runs = [r for r in results if r.key.env.name == env and r.key.seed == first_seed]
        course = eval_course(runs[0].key.env.kind, cfg)
        path = out_dir / f"trajectories_{env}.png"
        title = f"{env}, seed {first_seed}: {len(runs[0].lanes)} robots per setting, {cfg.episode_s:g} s episode"
        if cfg.lane_walls > 0:
            title += f", {cfg.lane_walls:g} m lane walls"
        if cfg.mirror:
            title += ", mirrored"
        trajectories_png(path, course, runs, title)
        written.append(path)
    return written
