"""Where a physics step of the navigation world spends its time: MuJoCo's own timers and contacts.

    python benchmarks/mujoco_timers.py [--envs 128] [--level 5] [--warmup 15] [--pit-walls on|off]

Walks ``--envs`` robots of the navigation env for ``--warmup`` navigation steps on one curriculum
row (a forward command with noise), then re-steps each env's state 4 physics steps alone (one
``MjData`` per model variant) and prints MuJoCo's per-stage timers (``mjData.timer``) averaged per physics step, the
contacts and constraint rows per env, and which geom types the contacts are between.
"""

from __future__ import annotations

import argparse
from collections import Counter
from dataclasses import replace

import mujoco
import numpy as np
import torch

from resnav.envs.navigation import NavigationEnv, NavigationEnvCfg

SUBSTEPS = 4
STAGES = [name for name in dir(mujoco.mjtTimer) if name.startswith("mjTIMER_") and name != "mjTIMER_NTIMER"]


def walked_env(num_envs: int, level: int, warmup: int, pit_walls: bool) -> NavigationEnv:
    cfg = replace(NavigationEnvCfg(), num_envs=num_envs, curriculum=False, fixed_level=level)
    env = NavigationEnv(replace(cfg, physics=replace(cfg.physics, pit_walls=pit_walls)), verbose=False)
    gen = torch.Generator().manual_seed(0)
    for _ in range(warmup):
        env.step(torch.tensor([0.6, 0.0, 0.0]) + 0.3 * torch.randn(num_envs, 3, generator=gen))
    return env


def profile(env: NavigationEnv) -> dict:
    """MuJoCo's timers [s per physics step], contacts and rows per env, and contact geom-type pairs."""
    totals = dict.fromkeys(STAGES, 0.0)
    contacts, rows, pairs = [], [], Counter()
    datas: dict[int, mujoco.MjData] = {}  # one per model variant, warmed up by a first step
    for env_id in range(env.num_envs):
        model, state = env.sim.physics_state(env_id)
        if id(model) not in datas:
            datas[id(model)] = mujoco.MjData(model)
            mujoco.mj_setState(model, datas[id(model)], state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
            mujoco.mj_step(model, datas[id(model)])
        data = datas[id(model)]
        mujoco.mj_setState(model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        for timer in data.timer:
            timer.duration, timer.number = 0.0, 0
        for _ in range(SUBSTEPS):
            mujoco.mj_step(model, data)
            contacts.append(data.ncon)
            rows.append(data.nefc)
        for stage in STAGES:
            totals[stage] += data.timer[int(getattr(mujoco.mjtTimer, stage))].duration
        for contact in data.contact[: data.ncon]:
            types = sorted(mujoco.mjtGeom(model.geom_type[g]).name[7:] for g in (contact.geom1, contact.geom2))
            pairs["-".join(types)] += 1
    steps = env.num_envs * SUBSTEPS
    return {
        "stages": {stage[8:]: total / steps for stage, total in totals.items() if total > 0},
        "contacts": float(np.mean(contacts)),
        "max_contacts": int(np.max(contacts)),
        "rows": float(np.mean(rows)),
        "pairs": dict(pairs.most_common()),
        "ngeom": env.sim.model.ngeom,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=128)
    parser.add_argument("--level", type=int, default=5, help="curriculum row 0-9 for every env")
    parser.add_argument("--warmup", type=int, default=15, help="navigation steps walked before timing")
    parser.add_argument("--pit-walls", choices=("on", "off"), default="on", help="PhysicsConfig.pit_walls")
    args = parser.parse_args()
    result = profile(walked_env(args.envs, args.level, args.warmup, args.pit_walls == "on"))
    stages = result["stages"]
    print(
        f"row {args.level}, {args.envs} envs, {result['ngeom']} geoms: {result['contacts']:.1f} contacts "
        f"(max {result['max_contacts']}) and {result['rows']:.1f} constraint rows per env; per physics step "
        "on one thread:"
    )
    for stage, seconds in sorted(stages.items(), key=lambda kv: -kv[1]):
        print(f"  {stage:16s} {1e6 * seconds:8.1f} us  {100 * seconds / stages['STEP']:5.1f} % of mj_step")
    print("  contacts by geom types (last substep, all envs):", result["pairs"])


if __name__ == "__main__":
    main()
