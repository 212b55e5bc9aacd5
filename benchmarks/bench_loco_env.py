"""Locomotion env throughput: env steps/s and physics steps/s, and where the time goes.

    python benchmarks/bench_loco_env.py [--envs 1024] [--steps 30]

Steps the training env with a policy-sized MLP and reports the share of the step spent
in the physics rollout, observations and rewards.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import torch

from resnav.envs.locomotion import LocomotionEnv
from resnav.rl.presets import get_preset


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=1024)
    parser.add_argument("--steps", type=int, default=30)
    args = parser.parse_args()

    cfg, _ = get_preset("loco", "rough")
    env = LocomotionEnv(replace(cfg, num_envs=args.envs), verbose=False)
    policy = torch.nn.Sequential(
        torch.nn.Linear(env.actor_obs.dim, 512),
        torch.nn.ELU(),
        torch.nn.Linear(512, 256),
        torch.nn.ELU(),
        torch.nn.Linear(256, 128),
        torch.nn.ELU(),
        torch.nn.Linear(128, 12),
    )
    timers = {"physics": 0.0, "policy": 0.0}
    sim_step = env.sim.step

    def timed_sim_step(*a, **k):
        t = time.perf_counter()
        out = sim_step(*a, **k)
        timers["physics"] += time.perf_counter() - t
        return out

    env.sim.step = timed_sim_step
    obs = env.get_observations()
    with torch.inference_mode():
        for _ in range(5):
            obs, *_ = env.step(0.1 * policy(obs["actor"]))
        timers = dict.fromkeys(timers, 0.0)
        start = time.perf_counter()
        for _ in range(args.steps):
            t = time.perf_counter()
            actions = 0.1 * policy(obs["actor"])
            timers["policy"] += time.perf_counter() - t
            obs, *_ = env.step(actions)
        total = time.perf_counter() - start
    obs_time = timeit_observations(env, repeats=5)
    steps = args.envs * args.steps
    print(f"locomotion env, {args.envs} envs, {args.steps} steps (decimation {cfg.decimation})")
    print(f"  env steps/s              {steps / total:,.0f}")
    print(f"  physics steps/s          {steps * cfg.decimation / total:,.0f}")
    print(f"  physics share            {timers['physics'] / total:.0%}")
    print(f"  observations per step    {1e3 * obs_time:.1f} ms ({1e6 * obs_time / args.envs:.1f} us/env)")
    print(f"  policy MLP per step      {1e3 * timers['policy'] / args.steps:.1f} ms")


def timeit_observations(env: LocomotionEnv, repeats: int) -> float:
    start = time.perf_counter()
    for _ in range(repeats):
        env.get_observations()
    return (time.perf_counter() - start) / repeats


if __name__ == "__main__":
    main()
