"""The shipped navigation checkpoints are what their folder says, and evaluation can drive them.

Evaluation builds each setting's observations from its preset (``eval/settings.env_config``),
not from the ``config.yaml`` shipped beside the checkpoint; these tests check that the two agree,
so that a checkpoint trained with other observations (say, an Ours run shipped as NoPro) fails
here instead of being evaluated on inputs it never saw.
"""

from __future__ import annotations

import hashlib
from dataclasses import replace
from pathlib import Path

import pytest
import torch
import yaml

from resnav.envs.navigation import NavigationEnv
from resnav.eval.settings import CHECKPOINT_ROOT, PLANNER, env_config, load_navigator, run_dir
from resnav.rl.presets import PRESETS, get_preset
from resnav.rl.runner import PAIRED_LOCO_POLICY, read_loco_command
from resnav.terrain.config import TerrainConfig
from resnav.utils.config_io import to_plain

SHIPPED = sorted(p for p in CHECKPOINT_ROOT.glob("*/seed_*") if p.parent.name in PRESETS["nav"])
OBSERVATION_FIELDS = ("observations", "actor_groups", "critic_groups")
MODEL_FIELDS = ("actor", "critic", "obs_groups")
# Training presets that differ from a setting only in physics or curriculum, not in what the policy sees.
TRAINING_VARIANTS = {"ours": ("ours_bare",), "oracle": ("oracle_bare",)}


def test_the_paper_settings_that_were_trained_are_shipped() -> None:
    assert {"ours", "oracle", "nopro", "noext", "nomem", "noreg"} <= {p.parent.name for p in SHIPPED}


@pytest.mark.parametrize("folder", SHIPPED, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_shipped_config_matches_its_preset(folder: Path) -> None:
    setting = folder.parent.name
    assert len(list(folder.glob("model_*.pt"))) == 1, f"{folder} must hold exactly one model_<it>.pt"
    saved = yaml.safe_load((folder / "config.yaml").read_text())
    assert saved["task"] == "nav"
    assert saved["preset"] in (setting, *TRAINING_VARIANTS.get(setting, ())), f"{folder}: trained as {saved['preset']}"
    env_cfg, train_cfg = (to_plain(part) for part in get_preset("nav", setting))
    for field in OBSERVATION_FIELDS:
        assert saved["env"][field] == env_cfg[field], f"{folder}: env.{field} differs from the {setting} preset"
    for field in MODEL_FIELDS:
        assert saved["train"][field] == train_cfg[field], f"{folder}: train.{field} differs from the {setting} preset"


@pytest.mark.parametrize("folder", SHIPPED, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_shipped_locomotion_pairing_is_what_evaluation_runs(folder: Path) -> None:
    """A folder's ``loco_policy.pt`` and ``loco_command.yaml`` (its locomotion pairing) reach the env
    config that evaluation, the demo and export build, and the paired policy maps observations to
    joint targets."""
    cfg = env_config(folder.parent.name, folder)
    paired = folder / PAIRED_LOCO_POLICY
    assert (Path(cfg.loco_policy) == paired) if paired.is_file() else (cfg.loco_policy is None)
    assert cfg.planar_speed_floor == read_loco_command(folder).get("planar_speed_floor", 0.0)
    if paired.is_file():
        policy = torch.jit.load(str(paired), map_location="cpu")
        assert policy(torch.zeros(2, 48 + 208)).shape == (2, 12)  # proprioception + foot scan -> 12 joints


def test_shipped_ours_seed_0_runs_on_locomotion_1720_with_its_speed_floor() -> None:
    """The pair the README's Table I and the demo measure (``ours/seed_0/TRAINING.md``, session 48)."""
    folder = CHECKPOINT_ROOT / "ours" / "seed_0"
    assert read_loco_command(folder) == {"planar_speed_floor": 0.45}
    assert (folder / PAIRED_LOCO_POLICY).is_file()


def test_every_shipped_navigator_drives_one_locomotion_pairing() -> None:
    """Table I compares navigators on one robot: every shipped policy and the Planner command the
    same locomotion policy through the same speed floor (`docs/results.md`)."""
    navigators = [(folder.parent.name, folder) for folder in SHIPPED] + [(PLANNER, run_dir(PLANNER, 0))]
    pairings = {}
    for setting, folder in navigators:
        cfg = env_config(setting, folder)
        assert cfg.loco_policy is not None, f"{folder} has no {PAIRED_LOCO_POLICY}"
        pairings[folder] = (hashlib.sha256(Path(cfg.loco_policy).read_bytes()).hexdigest(), cfg.planar_speed_floor)
    assert len(set(pairings.values())) == 1, pairings


@pytest.fixture(scope="module")
def env() -> NavigationEnv:
    cfg, _ = get_preset("nav", "ours")
    return NavigationEnv(replace(cfg, num_envs=2, terrain=TerrainConfig(num_rows=2)), verbose=False)


@pytest.mark.parametrize("folder", SHIPPED, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_shipped_checkpoint_loads_and_drives_the_env(folder: Path, env: NavigationEnv) -> None:
    seed = int(folder.name.removeprefix("seed_"))
    navigator, source = load_navigator(folder.parent.name, seed, env.get_observations())
    assert Path(source).parent == folder
    navigator.reset(torch.arange(env.num_envs))
    for _ in range(3):
        command = navigator.act(env.nav_batch())
        assert command.shape == (env.num_envs, 3) and torch.isfinite(command).all()
        env.step(command)
