"""Navigation env throughput: env steps/s (10 Hz) and physics steps/s (200 Hz), with a breakdown.

    python benchmarks/bench_nav_env.py [--envs 64 256] [--steps 10] [--torch-threads 1] [--policy PATH]
        [--level L] [--pit-walls on off]

Each navigation step runs 5 locomotion-policy steps over 4 physics steps each (20 physics steps).
Actions are a fixed forward command with noise. The breakdown splits the wall time into the
batched physics, the locomotion policy (its observation terms and MLP), the navigation
observation groups and the rest (rewards, terminations, resets, histories). ``--level`` puts every
env on one curriculum row (9: the most obstacles and pits); ``--pit-walls`` times the world with
and without the boxes that line the pits (``sim/pit_walls.py``).
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict
from collections.abc import Callable
from dataclasses import replace

import torch

from resnav.envs.navigation import NavigationEnv, NavigationEnvCfg

TIMES: dict[str, float] = defaultdict(float)


def timed(name: str, fn: Callable) -> Callable:
    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        TIMES[name] += time.perf_counter() - t0
        return out

    return wrapper


class TimedController:
    """Times the env's locomotion controller calls (``__call__`` is looked up on the type)."""

    def __init__(self, controller) -> None:
        self.controller = controller
        self.call = timed("locomotion policy", controller.__call__)

    def __call__(self, command: torch.Tensor) -> torch.Tensor:
        return self.call(command)

    def __getattr__(self, name: str):
        return getattr(self.controller, name)


def bench(
    num_envs: int, steps: int, policy: str | None, torch_threads: int | None, level: int | None, pit_walls: bool
) -> dict[str, float]:
    cfg = replace(NavigationEnvCfg(), num_envs=num_envs, loco_policy=policy, torch_threads=torch_threads)
    cfg = replace(cfg, physics=replace(cfg.physics, pit_walls=pit_walls))
    if level is not None:
        cfg = replace(cfg, curriculum=False, fixed_level=level)
    env = NavigationEnv(cfg, verbose=False)
    env.sim.step = timed("physics", env.sim.step)
    env.loco = TimedController(env.loco)
    env._compute_observations = timed("nav observations", env._compute_observations)
    gen = torch.Generator().manual_seed(0)
    mean = torch.tensor([0.6, 0.0, 0.0])

    def actions() -> torch.Tensor:
        return mean + 0.3 * torch.randn(num_envs, 3, generator=gen)

    for _ in range(2):
        env.step(actions())
    TIMES.clear()
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(actions())
    wall = time.perf_counter() - t0
    physics_per_step = env.cfg.nav_decimation * env.cfg.loco_decimation
    out = {
        "envs": num_envs,
        "env_steps_per_s": num_envs * steps / wall,
        "physics_steps_per_s": num_envs * steps * physics_per_step / wall,
        "ms_per_step": 1e3 * wall / steps,
    }
    parts = dict(TIMES)
    parts["other"] = wall - sum(parts.values())
    out.update({f"share_{k}": v / wall for k, v in parts.items()})
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, nargs="+", default=[64, 256])
    parser.add_argument("--steps", type=int, default=10, help="navigation steps to time (after 2 warm-up steps)")
    parser.add_argument("--torch-threads", type=int, default=1, help="NavigationEnvCfg.torch_threads (0: torch's)")
    parser.add_argument("--policy", default=None, help="TorchScript locomotion policy (default: the shipped one)")
    parser.add_argument(
        "--level", type=int, default=None, help="one curriculum row for every env (default: curriculum)"
    )
    parser.add_argument("--pit-walls", nargs="+", choices=("on", "off"), default=["on"], help="PhysicsConfig.pit_walls")
    args = parser.parse_args()
    threads = args.torch_threads or None
    for walls in args.pit_walls:
        for n in args.envs:
            r = bench(n, args.steps, args.policy, threads, args.level, walls == "on")
            shares = "  ".join(f"{k[6:]} {100 * v:.0f}%" for k, v in r.items() if k.startswith("share_"))
            print(
                f"pit walls {walls:3s} {n:5d} envs: {r['env_steps_per_s']:7.0f} env steps/s  "
                f"{r['physics_steps_per_s']:8.0f} physics steps/s  {r['ms_per_step']:6.1f} ms/step  "
                f"torch threads {torch.get_num_threads()}  [{shares}]"
            )


if __name__ == "__main__":
    main()
