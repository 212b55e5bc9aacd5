"""rsl-rl's ``OnPolicyRunner`` with atomic checkpoints that carry the env's curriculum state."""

from __future__ import annotations

import os
import re
import tempfile
import time
from pathlib import Path

import torch
import yaml
from rsl_rl.runners import OnPolicyRunner

_CHECKPOINT = re.compile(r"model_(\d+)\.pt$")
PAIRED_LOCO_POLICY = "loco_policy.pt"  # in a nav checkpoint folder: the locomotion policy it was trained on
LOCO_COMMAND = "loco_command.yaml"  # in a nav checkpoint folder: how its actions become locomotion commands
LOCO_COMMAND_FIELDS = ("planar_speed_floor",)  # the ``NavigationEnvCfg`` fields ``LOCO_COMMAND`` may set


class ResnavRunner(OnPolicyRunner):
    """Saves ``model_<it>.pt`` atomically (write to a temp file, then rename) with the env's
    ``state_dict()`` (curriculum levels), so ``--resume`` continues where training stopped.

    Besides every ``save_interval``-th iteration, it also saves an iteration when waiting for the
    next one would leave more than ``save_every_s`` seconds since the last save (judged by the
    duration of the iteration just finished); ``None`` saves by the interval alone.
    """

    def __init__(
        self, env, train_cfg: dict, log_dir: str | None = None, device: str = "cpu", save_every_s: float | None = 540.0
    ) -> None:
        if save_every_s is not None and save_every_s < 0:
            raise ValueError(f"save_every_s must be >= 0 or None, got {save_every_s}")
        super().__init__(env, train_cfg, log_dir, device)
        self.save_every_s = save_every_s
        self._last_save = time.monotonic()
        log_iteration = self.logger.log

        def log_then_save_if_due(*args, **kwargs) -> None:
            log_iteration(*args, **kwargs)
            it = kwargs["it"]
            if self.logger.writer is not None and it % self.cfg["save_interval"] != 0 and self._save_due(kwargs):
                self.save(os.path.join(self.logger.log_dir, f"model_{it}.pt"))

        self.logger.log = log_then_save_if_due

    def _save_due(self, log_kwargs: dict) -> bool:
        if self.save_every_s is None:
            return False
        iteration_s = log_kwargs.get("collect_time", 0.0) + log_kwargs.get("learn_time", 0.0)
        return time.monotonic() - self._last_save + iteration_s > self.save_every_s

    def save(self, path: str, infos: dict | None = None) -> None:
        infos = dict(infos or {})
        if hasattr(self.env, "state_dict"):
            infos["env_state"] = self.env.state_dict()
        saved = self.alg.save()
        saved["iter"] = self.current_learning_iteration
        saved["infos"] = infos
        target = Path(path)
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=target.parent, suffix=".tmp")
        os.close(fd)
        try:
            torch.save(saved, tmp)
            os.replace(tmp, target)
            self._last_save = time.monotonic()
        finally:
            if os.path.exists(tmp):
                os.remove(tmp)

    def load(self, path: str, load_cfg: dict | None = None, strict: bool = True, map_location: str | None = None):
        infos = super().load(path, load_cfg, strict, map_location)
        if infos and "env_state" in infos and hasattr(self.env, "load_state_dict"):
            self.env.load_state_dict(infos["env_state"])
        return infos


def update_on_threads(alg, threads: int) -> None:
    """Make ``alg.update()`` run on ``threads`` torch threads, restoring the caller's count after.

    The navigation env keeps torch on one thread while it steps (``NavigationEnvCfg.torch_threads``:
    the MuJoCo rollout has the cores), which would otherwise leave PPO's update, with nothing to
    share the cores with, on one thread too."""
    if threads < 1:
        raise ValueError(f"threads must be >= 1, got {threads}")
    update = alg.update

    def update_with_threads(*args, **kwargs):
        collection_threads = torch.get_num_threads()
        torch.set_num_threads(threads)
        try:
            return update(*args, **kwargs)
        finally:
            torch.set_num_threads(collection_threads)

    alg.update = update_with_threads


def checkpoints_in(run_dir: Path, first: int = 0, last: int | None = None, every: int = 1) -> list[tuple[int, Path]]:
    """The ``model_<it>.pt`` in ``run_dir`` with ``first <= it <= last`` (every ``every``-th saved one)
    as (iteration, path), by iteration."""
    found = sorted((int(m.group(1)), p) for p in Path(run_dir).glob("model_*.pt") if (m := _CHECKPOINT.search(p.name)))
    return [(it, p) for it, p in found if it >= first and (last is None or it <= last)][::every]


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The ``model_<it>.pt`` with the highest iteration in ``run_dir``, if any."""
    found = checkpoints_in(run_dir)
    return found[-1][1] if found else None


def latest_run_config(run_dir: Path) -> dict | None:
    """A run's latest config (``config.yaml``, or the newest ``config_resume_model_<it>.yaml``), if any."""
    configs = [(-1, run_dir / "config.yaml")] if (run_dir / "config.yaml").exists() else []
    for path in run_dir.glob("config_resume_model_*.yaml"):
        iteration = path.stem.removeprefix("config_resume_model_")
        if iteration.isdigit():
            configs.append((int(iteration), path))
    return yaml.safe_load(max(configs)[1].read_text()) if configs else None


def _recorded_env(run_dir: Path) -> dict:
    """The ``env`` section of a run's latest config ({} without one)."""
    return (latest_run_config(run_dir) or {}).get("env") or {}


def recorded_loco_policy(run_dir: Path) -> str | None:
    """The ``env.loco_policy`` of a run's latest config."""
    return _recorded_env(run_dir).get("loco_policy")


def recorded_speed_floor(run_dir: Path) -> float:
    """The ``env.planar_speed_floor`` of a run's latest config (0 when absent: runs before the floor)."""
    return float(_recorded_env(run_dir).get("planar_speed_floor", 0.0))


def read_loco_command(folder: Path) -> dict[str, float]:
    """The ``LOCO_COMMAND`` overrides of a nav checkpoint folder ({} without the file); a clear error
    naming the file for anything but a mapping of ``LOCO_COMMAND_FIELDS`` to numbers >= 0."""
    path = Path(folder) / LOCO_COMMAND
    if not path.is_file():
        return {}
    raw = yaml.safe_load(path.read_text())
    if not isinstance(raw, dict):
        raise ValueError(f"{path}: expected a mapping of {list(LOCO_COMMAND_FIELDS)} to values, got {raw!r}")
    unknown = sorted(set(raw) - set(LOCO_COMMAND_FIELDS))
    if unknown:
        raise ValueError(f"{path}: unknown fields {unknown}; expected some of {list(LOCO_COMMAND_FIELDS)}")
    bad = {k: v for k, v in raw.items() if isinstance(v, bool) or not isinstance(v, int | float) or v < 0}
    if bad:
        raise ValueError(f"{path}: values must be numbers >= 0, got {bad}")
    return {k: float(v) for k, v in raw.items()}


def write_loco_command(folder: Path, planar_speed_floor: float) -> Path:
    """Record in ``folder`` that its policy's commands pass a planar speed floor (``LOCO_COMMAND``)."""
    path = Path(folder) / LOCO_COMMAND
    header = "# How this navigation policy's actions become locomotion commands (NavigationEnvCfg fields).\n"
    path.write_text(header + yaml.safe_dump({"planar_speed_floor": float(planar_speed_floor)}))
    return path
