"""Smoke: ``resnav train nav --preset tiny`` for 2 iterations, then drive the env with its actor."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import pytest
import torch

from resnav.cli import main
from resnav.envs import loco_controller
from resnav.envs.navigation import NavigationEnv
from resnav.eval.settings import env_config
from resnav.navigators.policy import PolicyNavigator
from resnav.rl.presets import PRESETS, get_preset
from resnav.rl.runner import update_on_threads


@pytest.fixture
def loco_policy(monkeypatch: pytest.MonkeyPatch) -> None:
    """The presets drive the shipped locomotion policy."""
    if not (loco_controller.SHIPPED_POLICY_DIR / "policy.pt").exists():
        pytest.fail("no shipped locomotion policy at checkpoints/locomotion/policy.pt")


def test_all_six_settings_are_presets() -> None:
    assert {"ours", "oracle", "nopro", "noext", "nomem", "noreg", "tiny"} <= set(PRESETS["nav"])
    ours, _ = get_preset("nav", "ours")
    assert get_preset("nav", "oracle")[0].visibility == 1.0 and ours.visibility == 0.5
    assert get_preset("nav", "noreg")[1]["algorithm"]["latent_loss_coef"] == 0.0
    assert get_preset("nav", "nomem")[1]["actor"]["class_name"].endswith("NavActorMLP")
    nopro = get_preset("nav", "nopro")[0].observations["proprio"]
    assert nopro["joint_torque_history"].scale == 0.0 and nopro["base_lin_vel"].scale != 0.0
    assert get_preset("nav", "noext")[0].observations["scan"]["foot_scan"].scale == 0.0


def test_ours_bare_differs_from_ours_only_in_the_pit_walls() -> None:
    (ours, ours_train), (bare, bare_train) = get_preset("nav", "ours"), get_preset("nav", "ours_bare")
    assert ours.physics.pit_walls and not bare.physics.pit_walls
    assert replace(bare, physics=ours.physics) == ours and bare_train == ours_train


def test_oracle_bare_is_ours_bare_with_every_feature_visible() -> None:
    (oracle, oracle_train), (bare, bare_train) = get_preset("nav", "oracle_bare"), get_preset("nav", "ours_bare")
    assert oracle.visibility == 1.0 and bare.visibility == 0.5 and not oracle.physics.pit_walls
    assert replace(oracle, visibility=bare.visibility) == bare and oracle_train == bare_train


def test_train_tiny_writes_checkpoint_and_policy_navigates(loco_policy, tmp_path: Path) -> None:
    run_dir = tmp_path / "nav_tiny"
    assert main(["train", "nav", "--preset", "tiny", "--run-dir", str(run_dir), "--iterations", "2"]) == 0
    checkpoint = run_dir / "model_1.pt"
    assert checkpoint.exists() and (run_dir / "config.yaml").exists()
    saved = torch.load(checkpoint, weights_only=False)
    assert "curriculum" in saved["infos"]["env_state"]

    env_cfg, train_cfg = get_preset("nav", "tiny")
    env = NavigationEnv(env_cfg, verbose=False)
    navigator = PolicyNavigator.from_checkpoint(checkpoint, train_cfg, env.get_observations())
    for _ in range(3):
        actions = navigator.act(env.nav_batch())
        assert actions.shape == (env.num_envs, 3) and torch.isfinite(actions).all()
        _, _, dones, _ = env.step(actions)
        navigator.reset(torch.nonzero(dones).flatten())
    navigator.reset(torch.tensor([0, 2]))
    h, _ = navigator.actor.get_hidden_state()
    assert (h[:, [0, 2]] == 0).all() and (h[:, 1] != 0).any()

    # ship: the checkpoint and its config land where evaluation looks; a second ship refuses
    shipped = tmp_path / "shipped" / "tiny" / "seed_0"
    args = ["ship", "nav", "--run-dir", str(run_dir), "--setting", "tiny", "--seed", "0", "--out", str(shipped)]
    assert main(args) == 0
    assert (shipped / "model_1.pt").exists() and (shipped / "config.yaml").exists()
    with pytest.raises(SystemExit, match=r"already holds model_1\.pt"):
        main(args)


def test_train_nav_drives_the_given_locomotion_policy(loco_policy, tmp_path: Path) -> None:
    run_dir = tmp_path / "nav_tiny"
    policy = tmp_path / "loco" / "policy.pt"
    with pytest.raises(SystemExit, match=r"no such file .*policy\.pt"):
        main(["train", "nav", "--preset", "tiny", "--run-dir", str(run_dir), "--loco-policy", str(policy)])
    with pytest.raises(SystemExit, match="only the navigation task"):
        main(["train", "loco", "--preset", "tiny", "--run-dir", str(run_dir), "--loco-policy", str(policy)])
    with pytest.raises(SystemExit, match=r"resnav train nav: unknown nav preset 'bogus'; expected one of .*'ours'"):
        main(["train", "nav", "--setting", "bogus", "--run-dir", str(run_dir)])
    assert not run_dir.exists()

    policy.parent.mkdir()
    policy.write_bytes((loco_controller.SHIPPED_POLICY_DIR / "policy.pt").read_bytes())
    args = ["train", "nav", "--preset", "tiny", "--run-dir", str(run_dir), "--iterations", "1"]
    assert main([*args, "--loco-policy", str(policy)]) == 0
    assert f"loco_policy: {policy}" in (run_dir / "config.yaml").read_text()
    with pytest.raises(SystemExit, match=r"trained on the locomotion policy .*pass --loco-policy"):
        main([*args, "--resume", "--iterations", "2"])
    assert main([*args, "--resume", "--iterations", "2", "--loco-policy", str(policy)]) == 0
    assert f"loco_policy: {policy}" in (run_dir / "config_resume_model_0.yaml").read_text()

    # ship: the locomotion policy travels with the checkpoint, and evaluation drives it
    shipped = tmp_path / "shipped"
    ship = ["ship", "nav", "--run-dir", str(run_dir), "--setting", "tiny", "--seed", "0", "--out"]
    assert main([*ship, str(shipped)]) == 0
    assert (shipped / "loco_policy.pt").read_bytes() == policy.read_bytes()
    assert env_config("tiny", shipped).loco_policy == str(shipped / "loco_policy.pt")
    assert env_config("tiny", tmp_path).loco_policy is None
    policy.unlink()
    with pytest.raises(SystemExit, match="which is missing"):
        main([*ship, str(tmp_path / "elsewhere")])


def test_the_ppo_update_runs_on_its_own_thread_count_and_restores_the_envs() -> None:
    seen = []
    alg = SimpleNamespace(update=lambda: seen.append(torch.get_num_threads()) or {"value": 1.0})
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        update_on_threads(alg, 2)
        assert alg.update() == {"value": 1.0}
        assert seen == [2] and torch.get_num_threads() == 1
        with pytest.raises(ValueError, match="threads must be >= 1"):
            update_on_threads(alg, 0)
    finally:
        torch.set_num_threads(before)
