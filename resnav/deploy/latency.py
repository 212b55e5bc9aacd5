"""``resnav bench latency``: batch-1 policy latency on one CPU thread (torch and onnxruntime), and the
cost of assembling the observation.

Latency depends on the architecture, not the weights: the benchmark exports a freshly initialised
actor of the setting to a temporary file. Each figure is over ``calls`` calls after ``warmup``; the
ONNX figure is ``OnnxPolicy.step`` (input checks included), fed back its own LSTM state.
"""

from __future__ import annotations

import json
import os
import platform
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch
from rsl_rl.models import MLPModel
from rsl_rl.utils import resolve_class
from tensordict import TensorDict

from resnav.deploy.assembler import ElevationGrid, ObservationAssembler, RobotInputs
from resnav.deploy.export import GroupInputPolicy, export_onnx
from resnav.deploy.layout import PolicyMetadata, config_metadata
from resnav.deploy.runtime import OnnxPolicy


def fresh_actor(setting: str) -> MLPModel:
    """A randomly initialised actor of ``setting`` (the preset's architecture), built without an env."""
    from resnav.rl.presets import get_preset

    env_cfg, train_cfg = get_preset("nav", setting)
    dims = config_metadata(setting, env_cfg, (), False).group_dims()
    obs = TensorDict({g: torch.zeros(1, d) for g, d in dims.items()}, batch_size=[1])
    actor_class, actor_cfg = resolve_class(dict(train_cfg["actor"]))
    return actor_class(obs, train_cfg["obs_groups"], "actor", 3, **actor_cfg).eval()


def fresh_policy(setting: str) -> tuple[GroupInputPolicy, PolicyMetadata]:
    """``fresh_actor`` ready for export, and its metadata."""
    from resnav.rl.presets import get_preset

    policy = GroupInputPolicy(fresh_actor(setting)).eval()
    env_cfg, _ = get_preset("nav", setting)
    return policy, config_metadata(setting, env_cfg, policy.state_shape, policy.recurrent)


def synthetic_inputs(meta: PolicyMetadata, seed: int = 0) -> RobotInputs:
    """A standing robot at the origin on a random 4 m x 4 m elevation grid (4 cm), goal 3 m ahead."""
    rng = np.random.default_rng(seed)
    feet = np.array([[0.35, 0.2, 0.0], [0.35, -0.2, 0.0], [-0.35, 0.2, 0.0], [-0.35, -0.2, 0.0]])
    cells = meta.map_cells
    return RobotInputs(
        base_pos=np.array([0.0, 0.0, 0.55]),
        base_quat=np.array([1.0, 0.0, 0.0, 0.0]),
        base_lin_vel=rng.normal(0, 0.1, 3),
        base_ang_vel=rng.normal(0, 0.1, 3),
        joint_pos=np.asarray(meta.default_joint_pos) + rng.normal(0, 0.05, len(meta.joint_names)),
        joint_vel=rng.normal(0, 0.5, len(meta.joint_names)),
        foot_pos=feet,
        elevation=ElevationGrid(rng.normal(0, 0.02, (101, 101)), 0.04, (-2.0, -2.0)),
        traversability=rng.uniform(0, 1, (cells, cells)),
        target_pos=np.array([3.0, 1.0]),
        target_yaw=0.5,
        time_left=12.0,
        velocity_limit=1.0,
    )


def percentiles_ms(fn: Callable[[], object], calls: int, warmup: int) -> dict[str, float]:
    """p50 and p99 [ms] of ``fn()`` over ``calls`` calls after ``warmup`` untimed ones: wall clock
    (``p50``, ``p99``) and this thread's CPU time (``cpu_p50``, ``cpu_p99``: the cost without the
    waits of a preempted thread; both runtimes compute on the calling thread with 1 thread)."""
    for _ in range(warmup):
        fn()
    wall, cpu = np.empty(calls), np.empty(calls)
    for i in range(calls):
        start, start_cpu = time.perf_counter_ns(), time.thread_time_ns()
        fn()
        cpu[i] = time.thread_time_ns() - start_cpu
        wall[i] = time.perf_counter_ns() - start
    (p50, p99), (cpu_p50, cpu_p99) = np.percentile(wall, [50, 99]) * 1e-6, np.percentile(cpu, [50, 99]) * 1e-6
    return {"p50": float(p50), "p99": float(p99), "cpu_p50": float(cpu_p50), "cpu_p99": float(cpu_p99)}


def _stepper(step: Callable, state: object) -> Callable[[], None]:
    """``fn()`` that calls ``step(state) -> (action, state)`` and keeps the new state."""
    box = [state]

    def fn() -> None:
        box[0] = step(box[0])[1]

    return fn


def measure(setting: str = "ours", calls: int = 1000, warmup: int = 100) -> dict[str, float | str | int]:
    torch_threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        policy, meta = fresh_policy(setting)
        assembler = ObservationAssembler(meta)
        inputs = synthetic_inputs(meta)
        assembler.push_imu(np.array([0.0, 0.0, 9.81]))
        obs = assembler.assemble(inputs)
        with tempfile.TemporaryDirectory() as tmp:
            onnx_policy = OnnxPolicy(export_onnx(policy, meta, Path(tmp) / "policy.onnx"), threads=1)
        timings = {
            "onnx": percentiles_ms(
                _stepper(lambda s: onnx_policy.step(obs, s), onnx_policy.initial_state()), calls, warmup
            )
        }
        obs_t = tuple(torch.from_numpy(obs[g])[None] for g in policy.groups)

        def torch_step(state: tuple[torch.Tensor, ...]) -> tuple[torch.Tensor, tuple[torch.Tensor, ...]]:
            out = policy(*obs_t, *state)
            return (out[0], tuple(out[1:])) if policy.recurrent else (out, ())

        state0 = tuple(torch.zeros(policy.state_shape) for _ in range(2)) if policy.recurrent else ()
        with torch.inference_mode():
            timings["torch"] = percentiles_ms(_stepper(torch_step, state0), calls, warmup)
        timings["assemble"] = percentiles_ms(lambda: assembler.assemble(inputs), calls, warmup)
    finally:
        torch.set_num_threads(torch_threads)
    result: dict[str, float | str | int] = {
        f"{name}_{stat}_ms": value for name, stats in timings.items() for stat, value in stats.items()
    }
    return result | {"setting": setting, "calls": calls, "cpu": _cpu_model(), "load_1min": os.getloadavg()[0]}


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main(setting: str = "ours", calls: int = 1000, as_json: bool = False) -> int:
    result = measure(setting, calls)
    if as_json:
        print(json.dumps(result))
        return 0
    print(f"navigation policy '{setting}', batch 1, 1 CPU thread, {calls} calls ({result['cpu']})")
    for name in ("onnx", "torch", "assemble"):
        wall = f"p50 {result[f'{name}_p50_ms']:.3f} ms  p99 {result[f'{name}_p99_ms']:.3f} ms"
        cpu = f"p50 {result[f'{name}_cpu_p50_ms']:.3f} ms  p99 {result[f'{name}_cpu_p99_ms']:.3f} ms"
        print(f"  {name:9s} wall {wall}   thread CPU {cpu}")
    print(f"  load average (1 min): {result['load_1min']:.2f}")
    return 0
