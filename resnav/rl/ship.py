"""``resnav ship loco|nav``: turn a training run into a shipped checkpoint folder.

Locomotion: the folder holds ``policy.pt`` (TorchScript actor: normaliser + MLP, what the
navigation env loads), ``model.pt`` (the rsl-rl checkpoint, to resume or fine-tune), the run's
``config*.yaml`` and ``TRAINING.md`` (iterations, env steps, wall time, metrics).

Navigation: ``checkpoints/navigation/<setting>/seed_<k>/`` holds the rsl-rl checkpoint
``model_<it>.pt`` (what evaluation, export and the demo load) and the run's ``config*.yaml``; a run
trained on another locomotion policy than the shipped one (``resnav train nav --loco-policy``) also
ships that policy as ``loco_policy.pt``, which evaluation and the demo then drive, and a run trained
with a planar speed floor records it in ``loco_command.yaml``.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import replace
from pathlib import Path

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR, export_policy
from resnav.envs.locomotion import LocomotionEnv
from resnav.rl.presets import get_preset
from resnav.rl.runner import (
    PAIRED_LOCO_POLICY,
    latest_checkpoint,
    recorded_loco_policy,
    recorded_speed_floor,
    write_loco_command,
)


def ship_locomotion(
    run_dir: Path, out_dir: Path = SHIPPED_POLICY_DIR, checkpoint: Path | None = None, preset: str = "rough"
) -> Path:
    """Export ``checkpoint`` (default: the run's latest) into ``out_dir``; refuses to overwrite."""
    run_dir, out_dir = Path(run_dir), Path(out_dir)
    checkpoint = Path(checkpoint) if checkpoint else latest_checkpoint(run_dir)
    if checkpoint is None or not checkpoint.exists():
        raise SystemExit(f"no checkpoint to ship in {run_dir}")
    if (out_dir / "policy.pt").exists():
        raise SystemExit(f"{out_dir} already holds a shipped policy; move it away first")
    env_cfg, train_cfg = get_preset("loco", preset)
    env = LocomotionEnv(replace(env_cfg, num_envs=2), verbose=False)
    out_dir.mkdir(parents=True, exist_ok=True)
    export_policy(checkpoint, out_dir / "policy.pt", train_cfg, env)
    shutil.copy2(checkpoint, out_dir / "model.pt")
    for config in sorted(run_dir.glob("config*.yaml")):
        shutil.copy2(config, out_dir / config.name)
    return out_dir


def ship_navigation(run_dir: Path, out_dir: Path, checkpoint: Path | None = None) -> Path:
    """Copy ``checkpoint`` (default: the run's latest) and the run's configs into ``out_dir``;
    refuses when ``out_dir`` already holds a checkpoint."""
    run_dir, out_dir = Path(run_dir), Path(out_dir)
    checkpoint = Path(checkpoint) if checkpoint else latest_checkpoint(run_dir)
    if checkpoint is None or not checkpoint.exists():
        raise SystemExit(f"no checkpoint to ship in {run_dir}")
    shipped = latest_checkpoint(out_dir)
    if shipped is not None:
        raise SystemExit(f"{out_dir} already holds {shipped.name}; move it away first")
    loco_policy = recorded_loco_policy(run_dir)
    if loco_policy is not None and not Path(loco_policy).is_file():
        raise SystemExit(f"{run_dir} was trained on the locomotion policy {loco_policy}, which is missing")
    out_dir.mkdir(parents=True, exist_ok=True)
    shutil.copy2(checkpoint, out_dir / checkpoint.name)
    for config in sorted(run_dir.glob("config*.yaml")):
        shutil.copy2(config, out_dir / config.name)
    if loco_policy is not None:
        shutil.copy2(loco_policy, out_dir / PAIRED_LOCO_POLICY)
    if (floor := recorded_speed_floor(run_dir)) > 0:
        write_loco_command(out_dir, floor)
    return out_dir


def write_summary(out_dir: Path, lines: list[str], metrics: dict) -> None:
    """``TRAINING.md``: free-form lines, then the evaluation metrics as JSON."""
    text = "\n".join(lines) + "\n\n## Evaluation (`resnav eval loco --json`)\n\n```json\n"
    text += json.dumps(metrics, indent=2) + "\n```\n"
    (Path(out_dir) / "TRAINING.md").write_text(text)
