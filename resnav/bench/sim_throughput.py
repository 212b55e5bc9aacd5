"""Batched physics throughput: the raw C rollout against the backend with full state extraction."""

from __future__ import annotations

import json
import time

import mujoco
import torch

from resnav.robot import DEFAULT_JOINT_POS, STAND_BASE_HEIGHT, RobotConfig
from resnav.sim import MujocoCpuBackend, PhysicsConfig, build_world

SUBSTEPS = 4


def make_standing_batch(model: mujoco.MjModel, envs: int, threads: int | None, seed: int = 0) -> MujocoCpuBackend:
    """``envs`` robots dropped in the default pose with a little joint noise."""
    sim = MujocoCpuBackend(model, envs, nthread=threads)
    gen = torch.Generator().manual_seed(seed)
    ids = torch.arange(envs)
    pos = torch.zeros(envs, 3)
    pos[:, 2] = STAND_BASE_HEIGHT
    quat = torch.zeros(envs, 4)
    quat[:, 0] = 1.0
    joints = torch.tensor(DEFAULT_JOINT_POS).repeat(envs, 1) + 0.05 * torch.randn(envs, 12, generator=gen)
    sim.reset(ids, pos, quat, joints)
    return sim


def measure(
    model: mujoco.MjModel, envs: int, threads: int | None, steps: int, repeats: int = 3, warmup: int = 10
) -> tuple[float, float, int]:
    """(raw physics steps/s, backend physics steps/s, threads), best of ``repeats`` interleaved runs.

    Both paths replay the same start states and target sequence, so they do the
    same physics; the raw path only runs the C rollout and advances the state
    vectors, the backend also checks stability and extracts every tensor.
    """
    gen = torch.Generator().manual_seed(1)
    targets = torch.tensor(DEFAULT_JOINT_POS, dtype=torch.float32).repeat(envs, 1)
    sequence = [targets + 0.1 * torch.randn(envs, 12, generator=gen) for _ in range(warmup + steps)]
    raw_sequence = [t.double().numpy() for t in sequence]
    raw_best = backend_best = float("inf")
    nthread = 1
    for _ in range(repeats):
        raw_sim = make_standing_batch(model, envs, threads)
        raw_best = min(raw_best, _time_steps(lambda t, sim=raw_sim: sim.rollout_raw(t, SUBSTEPS), raw_sequence, warmup))
        sim = make_standing_batch(model, envs, threads)
        backend_best = min(backend_best, _time_steps(lambda t, sim=sim: sim.step(t, SUBSTEPS), sequence, warmup))
        nthread = sim.nthread
    physics_steps = envs * SUBSTEPS * steps
    return physics_steps / raw_best, physics_steps / backend_best, nthread


def _time_steps(step, targets: list, warmup: int) -> float:
    """Seconds to run ``step`` over ``targets[warmup:]`` after ``warmup`` untimed steps."""
    for t in targets[:warmup]:
        step(t)
    start = time.perf_counter()
    for t in targets[warmup:]:
        step(t)
    return time.perf_counter() - start


def main(envs: int = 256, threads: int | None = None, steps: int = 50, as_json: bool = False) -> int:
    if envs < 1 or steps < 1:
        raise SystemExit(f"--envs and --steps must be >= 1, got envs={envs}, steps={steps}")
    model = build_world(robot=RobotConfig(), physics=PhysicsConfig())
    raw, backend, nthread = measure(model, envs, threads, steps)
    result = {
        "raw_physics_steps_per_s": round(raw, 1),
        "backend_physics_steps_per_s": round(backend, 1),
        "ratio": round(backend / raw, 4),
        "envs": envs,
        "threads": nthread,
        "us_per_physics_step_per_core": round(1e6 * nthread / raw, 2),
    }
    if as_json:
        print(json.dumps(result))
    else:
        print(f"ANYmal C on flat ground, {envs} envs x {SUBSTEPS} substeps x {steps} steps, {nthread} threads")
        for key, value in result.items():
            print(f"  {key:30s} {value}")
    return 0


if __name__ == "__main__":
    main(as_json=True)
