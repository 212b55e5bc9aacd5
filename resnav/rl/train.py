"""``resnav train <task> [--preset NAME] [--resume]``: PPO with rsl-rl-lib's runner."""

from __future__ import annotations

import os
import time
from pathlib import Path

import torch

from resnav.envs.locomotion import LocomotionEnv
from resnav.rl.presets import get_preset
from resnav.rl.runner import ResnavRunner, latest_checkpoint, recorded_loco_policy, update_on_threads
from resnav.utils.config_io import dump_yaml


def make_env(task: str, env_cfg, verbose: bool = True):
    if task == "loco":
        from resnav.envs.nav_driven_locomotion import NavDrivenLocomotionEnv, NavDrivenLocomotionEnvCfg

        if isinstance(env_cfg, NavDrivenLocomotionEnvCfg):  # the commands come from a frozen navigator
            return NavDrivenLocomotionEnv(env_cfg, verbose=verbose)
        return LocomotionEnv(env_cfg, verbose=verbose)
    if task == "nav":
        from resnav.envs.navigation import NavigationEnv

        return NavigationEnv(env_cfg, verbose=verbose)
    raise ValueError(f"unknown task {task!r}")


def train(
    task: str,
    preset: str,
    run_dir: Path | None = None,
    resume: bool = False,
    iterations: int | None = None,
    seed: int | None = None,
    loco_policy: Path | None = None,
) -> Path:
    """Train (or resume) a preset; returns the run directory holding checkpoints and TensorBoard logs.

    ``loco_policy`` (nav only) replaces the frozen locomotion policy the navigator commands; it is
    recorded in the run's config.
    """
    try:
        env_cfg, train_cfg = get_preset(task, preset)
    except ValueError as e:
        raise SystemExit(f"resnav train {task}: {e}") from None
    if seed is not None:
        env_cfg.seed = seed
    if loco_policy is not None:
        if task != "nav":
            raise SystemExit("--loco-policy: only the navigation task commands a frozen locomotion policy")
        if not Path(loco_policy).is_file():
            raise SystemExit(f"--loco-policy: no such file {loco_policy} (expected a `resnav ship loco` policy.pt)")
        env_cfg.loco_policy = str(loco_policy)
    torch.manual_seed(env_cfg.seed)
    run_dir = Path(run_dir or f"logs/{task}_{preset}" + ("" if seed is None else f"_seed{seed}"))
    checkpoint = latest_checkpoint(run_dir)
    if checkpoint is not None and not resume:
        raise SystemExit(
            f"{run_dir} already holds checkpoints (latest {checkpoint.name}); pass --resume to continue it "
            "or --run-dir to start a new run"
        )
    if resume and checkpoint is None:
        raise SystemExit(f"--resume: no model_*.pt in {run_dir}")
    recorded = recorded_loco_policy(run_dir) if checkpoint is not None and task == "nav" else None
    if recorded is not None and loco_policy is None:
        raise SystemExit(
            f"{run_dir} was trained on the locomotion policy {recorded}; pass --loco-policy {recorded} "
            "(or another one, on purpose) to resume it"
        )
    # The first run writes config.yaml; a resume records its own config next to it (never overwrites).
    config_name = "config.yaml" if checkpoint is None else f"config_resume_{checkpoint.stem}.yaml"
    config_path = dump_yaml(run_dir / config_name, task=task, preset=preset, env=env_cfg, train=train_cfg)
    print(f"config: {config_path}")

    env = make_env(task, env_cfg)
    runner = ResnavRunner(env, train_cfg, log_dir=str(run_dir), device="cpu")
    update_on_threads(runner.alg, os.cpu_count() or 1)
    if checkpoint is not None:
        runner.load(str(checkpoint))
        runner.current_learning_iteration += 1
        print(f"resumed from {checkpoint} (next iteration {runner.current_learning_iteration})")
    total = iterations if iterations is not None else train_cfg["max_iterations"]
    remaining = max(total - runner.current_learning_iteration, 0)
    start = time.time()
    # Locomotion: episode clocks start spread over the episode (legged_gym's init_at_random_ep_len),
    # so the time-outs of a fresh or resumed run do not all fall on the same step. Navigation
    # episodes (also those under a navigator-driven locomotion fine-tune) observe their time left
    # and keep their own randomised lengths.
    runner.learn(remaining, init_at_random_ep_len=isinstance(env, LocomotionEnv))
    print(f"trained {remaining} iterations in {time.time() - start:.0f} s; checkpoints in {run_dir}")
    return run_dir
