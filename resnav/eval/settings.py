"""What is evaluated: the trained settings (one policy per training seed) and the Planner baseline.

A trained setting ``s`` with training seed ``k`` lives in ``checkpoints/navigation/<s>/seed_<k>/``:
the rsl-rl checkpoint with the highest iteration (``model_<it>.pt``) and, when present, the run's
``config.yaml``, whose ``train`` section rebuilds the actor (else the preset's), and, for a policy
trained on another locomotion policy than the shipped one, that policy as ``loco_policy.pt``, and
for a policy whose commands pass a planar speed floor, ``loco_command.yaml``. The Planner has no
training seeds; it is run once per evaluation seed, and ``checkpoints/navigation/planner/`` may hold
the same two record files, so that it drives the locomotion pairing the learned settings drive.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import torch
import yaml
from rsl_rl.utils import resolve_class
from tensordict import TensorDict

from resnav.envs.navigation import NavigationEnvCfg
from resnav.navigators.base import Navigator
from resnav.navigators.policy import PolicyNavigator
from resnav.planner import RmpPlanner
from resnav.rl.presets import PRESETS, get_preset
from resnav.rl.runner import PAIRED_LOCO_POLICY, latest_checkpoint, read_loco_command

PLANNER = "planner"
LEARNED = tuple(PRESETS["nav"])  # every nav preset: the paper's six settings and the fine-tune and smoke-test ones
SETTINGS = (*LEARNED, PLANNER)
CHECKPOINT_ROOT = Path(__file__).resolve().parents[2] / "checkpoints" / "navigation"
TABLE_SETTINGS = ("oracle", "ours", PLANNER)  # Table I's columns
ABLATION_SETTINGS = ("ours", "nopro", "noext", "nomem", "noreg")


class MissingCheckpointError(FileNotFoundError):
    """No trained policy for a setting and seed."""


def parse_settings(names: str | list[str]) -> tuple[str, ...]:
    """Setting names (``"ours,oracle,planner"``), checked against ``SETTINGS``."""
    items = [n.strip().lower() for n in (names.split(",") if isinstance(names, str) else names)]
    unknown = [n for n in items if n not in SETTINGS]
    if unknown or not items:
        raise ValueError(f"unknown settings {unknown}; expected some of {list(SETTINGS)}")
    return tuple(dict.fromkeys(items))


def run_dir(setting: str, seed: int, root: Path | None = None) -> Path:
    """The folder of ``setting``'s policy for training seed ``seed`` under ``root``. The Planner's has no
    training seeds and holds only the locomotion records it runs on, so it is always the shipped one,
    whatever root the learned policies come from."""
    if setting == PLANNER:
        return CHECKPOINT_ROOT / PLANNER
    return Path(root or CHECKPOINT_ROOT) / setting / f"seed_{seed}"


def find_checkpoint(setting: str, seed: int, root: Path | None = None) -> Path:
    """The latest ``model_<it>.pt`` of ``setting`` / ``seed``; a clear error if there is none."""
    folder = run_dir(setting, seed, root)
    checkpoint = latest_checkpoint(folder) if folder.is_dir() else None
    if checkpoint is None:
        raise MissingCheckpointError(
            f"no checkpoint for setting {setting!r}, training seed {seed}: expected {folder}/model_<iteration>.pt "
            f"(train it with `resnav train nav --setting {setting} --seed {seed}`, then `resnav ship nav"
            f" --run-dir logs/nav_{setting}_seed{seed} --setting {setting} --seed {seed}`)"
        )
    return checkpoint


def env_config(setting: str, checkpoint_dir: Path | None = None) -> NavigationEnvCfg:
    """The env config a setting was trained with (its observation groups); the Planner takes Ours'.

    A setting drives the ``loco_policy.pt`` in ``checkpoint_dir`` when there is one (for a learned
    setting, the locomotion policy it was trained on or shipped with), else the shipped locomotion
    policy, and takes the command fields recorded in ``checkpoint_dir``'s ``loco_command.yaml`` (its
    speed floor).
    """
    cfg, _ = get_preset("nav", "ours" if setting == PLANNER else setting)
    if checkpoint_dir is None:
        return cfg
    paired = checkpoint_dir / PAIRED_LOCO_POLICY
    if paired.is_file():
        cfg = replace(cfg, loco_policy=str(paired))
    return replace(cfg, **read_loco_command(checkpoint_dir))


def train_config(setting: str, checkpoint: Path | None) -> dict:
    """The run's ``train`` config next to ``checkpoint`` if saved there, else the preset's."""
    saved = checkpoint.parent / "config.yaml" if checkpoint is not None else None
    if saved is not None and saved.exists():
        return yaml.safe_load(saved.read_text())["train"]
    return get_preset("nav", setting)[1]


def untrained_policy(setting: str, obs: TensorDict, seed: int, sampled: bool = False) -> PolicyNavigator:
    """A freshly initialised actor of ``setting`` (seeded): for testing the pipeline without training."""
    train_cfg = get_preset("nav", setting)[1]
    actor_class, actor_cfg = resolve_class(dict(train_cfg["actor"]))
    with torch.random.fork_rng():
        torch.manual_seed(seed)
        actor = actor_class(obs, train_cfg["obs_groups"], "actor", 3, **actor_cfg)
    return PolicyNavigator(actor, sampled)


def load_navigator(
    setting: str,
    seed: int,
    obs: TensorDict,
    root: Path | None = None,
    allow_untrained: bool = False,
    checkpoint: Path | None = None,
    sampled: bool = False,
) -> tuple[Navigator, str]:
    """The navigator of ``setting`` for training seed ``seed``, and where it came from.

    ``obs`` are the env's observations (they size the actor). ``allow_untrained`` replaces a missing
    checkpoint by an untrained actor instead of raising ``MissingCheckpointError``. ``checkpoint``
    (a ``model_<it>.pt``) replaces the latest one of ``root/<setting>/seed_<seed>/``. ``sampled``
    makes a learned policy sample its actions (``PolicyNavigator``); the Planner has none to sample.
    """
    if setting == PLANNER:
        return RmpPlanner(), "RmpPlanner()"
    if checkpoint is None:
        try:
            checkpoint = find_checkpoint(setting, seed, root)
        except MissingCheckpointError:
            if not allow_untrained:
                raise
            return untrained_policy(setting, obs, seed, sampled), "untrained"
    navigator = PolicyNavigator.from_checkpoint(checkpoint, train_config(setting, checkpoint), obs, sampled=sampled)
    return navigator, str(checkpoint)


def check_checkpoints(
    settings: tuple[str, ...],
    seeds: tuple[int, ...],
    root: Path | None = None,
    seeds_for: dict[str, tuple[int, ...]] | None = None,
) -> None:
    """Raise ``MissingCheckpointError`` listing every missing policy before anything runs (``seeds_for``:
    the seeds of the settings that do not run ``seeds``)."""
    missing = []
    for setting in settings:
        for seed in (seeds_for or {}).get(setting, seeds) if setting != PLANNER else ():
            try:
                find_checkpoint(setting, seed, root)
            except MissingCheckpointError as err:
                missing.append(str(err))
    if missing:
        raise MissingCheckpointError("\n".join(missing))
