"""Navigator-driven locomotion fine-tune env throughput: learner steps/s (50 Hz) and physics steps/s (200 Hz).

    python benchmarks/bench_nav_driven_env.py [--envs 128 512] [--steps 50]

The learner's actions come from the shipped locomotion policy (1720, what the preset fine-tunes),
so the robots walk and reset as in training. The breakdown splits the wall time into the batched
physics, the frozen navigator (its observation groups and LSTM, every 5th step), the learner's
observation groups, and the rest (rewards, terminations, resets, histories). The learner's own
inference is outside the env and is timed separately.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

import torch

from resnav.envs.nav_driven_locomotion import NavDrivenLocomotionEnv
from resnav.rl.presets import get_preset

WALKER = Path(__file__).resolve().parents[1] / "checkpoints/navigation/ours/seed_0/loco_policy.pt"


def clocked(seconds: dict[str, float], part: str, method):
    """``method`` that adds its wall time to ``seconds[part]``."""

    def run(*args, **kwargs):
        start = time.perf_counter()
        try:
            return method(*args, **kwargs)
        finally:
            seconds[part] = seconds.get(part, 0.0) + time.perf_counter() - start

    return run


def bench(num_envs: int, steps: int) -> dict[str, float]:
    cfg, _ = get_preset("loco", "nav_driven")
    env = NavDrivenLocomotionEnv(replace(cfg, num_envs=num_envs), verbose=False)
    walker = torch.jit.load(str(WALKER)).eval()
    seconds: dict[str, float] = {}
    env.sim.step = clocked(seconds, "physics", env.sim.step)
    env._navigate = clocked(seconds, "navigator", env._navigate)
    env.get_observations = clocked(seconds, "learner observations", env.get_observations)
    act = clocked(seconds, "learner inference", walker)
    with torch.inference_mode():
        obs = env.get_observations()
        for _ in range(10):  # warm-up, two navigation steps
            obs, *_ = env.step(act(obs["actor"]))
        seconds.clear()
        start = time.perf_counter()
        for _ in range(steps):
            obs, *_ = env.step(act(obs["actor"]))
        wall = time.perf_counter() - start
    env_wall = wall - seconds["learner inference"]
    known = seconds["physics"] + seconds["navigator"] + seconds["learner observations"]
    return {
        "envs": num_envs,
        "learner_steps_per_s": num_envs * steps / wall,
        "physics_steps_per_s": num_envs * steps * cfg.loco_decimation / wall,
        **{f"{part} [%]": 100 * t / wall for part, t in seconds.items()},
        "rest [%]": 100 * (env_wall - known) / wall,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, nargs="+", default=[128, 512])
    parser.add_argument("--steps", type=int, default=50, help="learner steps timed (after 10 warm-up steps)")
    args = parser.parse_args()
    for num_envs in args.envs:
        result = bench(num_envs, args.steps)
        print("  ".join(f"{k} {v:.0f}" if isinstance(v, float) else f"{k} {v}" for k, v in result.items()))


if __name__ == "__main__":
    main()
