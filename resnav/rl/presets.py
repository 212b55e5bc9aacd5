"""Named training presets: an env config and an rsl-rl train config per task."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from resnav.envs.locomotion import LocomotionEnvCfg
from resnav.sim import PhysicsConfig


def ppo_mlp_cfg(hidden: list[int], steps: int, iterations: int, save_interval: int) -> dict:
    """legged_gym's PPO settings for an MLP actor-critic (rsl-rl-lib 5.x config dict).

    Deviation: initial action std 0.5 (legged_gym: 1.0); flailing robots cost 3-4x more
    contact physics, which on two CPU cores is the training budget.
    """
    return {
        "num_steps_per_env": steps,
        "max_iterations": iterations,
        "save_interval": save_interval,
        "obs_groups": {"actor": ["actor"], "critic": ["critic"]},
        "check_for_nan": True,
        "algorithm": {
            "class_name": "PPO",
            "num_learning_epochs": 5,
            "num_mini_batches": 4,
            "clip_param": 0.2,
            "gamma": 0.99,
            "lam": 0.95,
            "value_loss_coef": 1.0,
            "entropy_coef": 0.01,
            "learning_rate": 1e-3,
            "max_grad_norm": 1.0,
            "schedule": "adaptive",
            "desired_kl": 0.01,
        },
        "actor": {
            "class_name": "MLPModel",
            "hidden_dims": hidden,
            "activation": "elu",
            "obs_normalization": True,
            "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": 0.5},
        },
        "critic": {"class_name": "MLPModel", "hidden_dims": hidden, "activation": "elu", "obs_normalization": True},
    }


def loco_rough() -> tuple[LocomotionEnvCfg, dict]:
    """The shipped locomotion policy: 1024 envs on the curriculum terrain.

    Physics without noslip (25 % faster on the heightfield): a walking robot re-plants its
    feet long before MuJoCo's contact creep (a few mm per second at stance) matters.
    """
    env = LocomotionEnvCfg(num_envs=1024, physics=PhysicsConfig(noslip_iterations=0))
    return env, ppo_mlp_cfg([512, 256, 128], steps=24, iterations=1500, save_interval=20)


def loco_tiny() -> tuple[LocomotionEnvCfg, dict]:
    """A few envs and iterations: smoke tests and CI."""
    env, train = loco_rough()
    env = replace(env, num_envs=16)
    train.update(num_steps_per_env=8, max_iterations=2, save_interval=1)
    train["actor"]["hidden_dims"] = train["critic"]["hidden_dims"] = [32, 32]
    return env, train


PRESETS: dict[str, dict[str, Callable[[], tuple[object, dict]]]] = {
    "loco": {"rough": loco_rough, "tiny": loco_tiny},
}


def get_preset(task: str, name: str) -> tuple[object, dict]:
    if task not in PRESETS:
        raise ValueError(f"unknown task {task!r}; expected one of {sorted(PRESETS)}")
    if name not in PRESETS[task]:
        raise ValueError(f"unknown {task} preset {name!r}; expected one of {sorted(PRESETS[task])}")
    return PRESETS[task][name]()
