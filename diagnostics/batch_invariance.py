"""Why a robot's test episode depends on how many robots run beside it.

    .venv/bin/python diagnostics/batch_invariance.py --env Obstacles-50 --robots 8 --steps 80

``resnav eval --robots 300`` runs lane n with robots n, n + 100 and n + 200, yet robots 0-99 of it
do not end exactly as the 100-robot run's robots do. This probe separates the layers, with
observation noise off (its draws come from one stream for the whole batch, so they differ by
construction):

1. **Env.** The test course env twice on the same ``--robots``-lane course, with ``--robots`` and
   twice as many robots, driven by the same random velocity commands (robot k gets the same in
   both). It prints, at the first steps and every 10, the largest difference over robots
   0..n-1 of each observation group and of the base position.
2. **Policy.** The setting's shipped navigator on the larger env's observations, once for all
   robots and once for the first n, fed the same observations: the largest difference of the
   commands per step.

MuJoCo's batch step itself is bit for bit the same as stepping each env alone
(``tests/test_sim_physics.py``); a difference here comes from the torch code around it, whose
vectorised CPU kernels may round the last bit differently by tensor length, and rollouts with
contacts turn a last-bit difference into centimetres within seconds. On a 2-core AMD EPYC (AVX2)
with the defaults, Ours agrees bit for bit but for 1e-9 in the navigation states until step 38,
when a foot-scan value differs by 7e-5, and the base positions are 3 cm apart by step 59; its
navigator agrees exactly. Run with ``ATEN_CPU_CAPABILITY=default`` (torch's scalar kernels) to see
every difference vanish. Not a test: a probe for `docs/results.md`.
"""

from __future__ import annotations

import argparse
from dataclasses import fields, replace

import torch

from resnav.envs.navigation import NavigationEnvCfg
from resnav.eval.course_env import CourseEnv, EvalConfig, TestEnvSpec, course_env_cfg, load_course, parse_test_envs
from resnav.eval.settings import env_config, load_navigator, run_dir
from resnav.navigators.base import NavBatch


def noiseless(cfg: NavigationEnvCfg) -> NavigationEnvCfg:
    """``cfg`` with every observation term's noise set to zero."""
    groups = {g: {k: replace(t, noise=0.0) for k, t in terms.items()} for g, terms in cfg.observations.items()}
    return replace(cfg, observations=groups)


def course_env(setting: str, spec: TestEnvSpec, robots: int, lanes: int) -> CourseEnv:
    """The test env of ``spec`` with ``robots`` robots on a ``lanes``-lane course, without noise."""
    cfg = EvalConfig(num_robots=robots, num_lanes=lanes)
    course = load_course(spec.kind, cfg.lanes, cfg.course_seed)
    return CourseEnv(course, noiseless(course_env_cfg(env_config(setting, run_dir(setting, 0)), spec, 0, cfg)))


def first_rows(batch: NavBatch, n: int) -> NavBatch:
    """The ``NavBatch`` of the first ``n`` envs."""
    values = {f.name: getattr(batch, f.name) for f in fields(batch)}
    return NavBatch(**{k: v[:n] if hasattr(v, "shape") else v for k, v in values.items()})  # tensors and TensorDicts


def env_gaps(setting: str, spec: TestEnvSpec, n: int, steps: int) -> list[dict[str, float]]:
    """Per navigation step, the largest difference of robots 0..n-1 between batches of n and 2n:
    one entry per observation group, ``base_pos`` [m], and ``travelled`` (the farthest any of them
    has got from its start, so that a caller can tell a robot that moved from one that did not)."""
    small, large = course_env(setting, spec, n, n), course_env(setting, spec, 2 * n, n)
    small.get_observations(), large.get_observations()
    start = small.sim.state.base_pos_w.clone()
    gen = torch.Generator().manual_seed(0)
    gaps = []
    for _ in range(steps):
        command = 0.6 * torch.randn(n, 3, generator=gen)
        obs_small, *_ = small.step(command)
        obs_large, *_ = large.step(torch.cat([command, command]))
        groups = obs_small.keys()  # a TensorDict iterates over its batch, not its keys
        gap = {g: (obs_small[g] - obs_large[g][:n]).abs().max().item() for g in groups}
        pos = small.sim.state.base_pos_w
        gap["base_pos"] = (pos - large.sim.state.base_pos_w[:n]).abs().max().item()
        gap["travelled"] = (pos[:, :2] - start[:, :2]).norm(dim=-1).max().item()
        gaps.append(gap)
    return gaps


def env_differences(setting: str, spec: TestEnvSpec, n: int, steps: int) -> list[str]:
    """``env_gaps`` as Markdown rows: the first steps and every 10th."""
    gaps = env_gaps(setting, spec, n, steps)
    columns = [k for k in gaps[0] if k != "travelled"]
    rows = [
        f"| {t} | " + " | ".join(f"{gap[k]:.1e}" for k in columns) + " |"
        for t, gap in enumerate(gaps)
        if t < 3 or t % 10 == 9 or t == steps - 1
    ]
    header = "| nav step | " + " | ".join(columns).replace("base_pos", "base position [m]") + " |"
    return [header, "|" + "---|" * (len(columns) + 1), *rows]


def policy_differences(setting: str, spec: TestEnvSpec, n: int, steps: int) -> list[str]:
    """Markdown rows: per step, the largest command difference of one navigator on n and on 2n robots."""
    env = course_env(setting, spec, 2 * n, n)
    obs = env.get_observations()
    whole, _ = load_navigator(setting, 0, obs)
    part, source = load_navigator(setting, 0, obs[:n])
    rows = [f"`{source}`", "", "| nav step | max command difference |", "|---|---|"]
    for t in range(steps):
        batch = env.nav_batch()
        action = whole.act(batch)
        diff = (action[:n] - part.act(first_rows(batch, n))).abs().max().item()
        env.step(action)
        if t < 3 or t % 10 == 9 or t == steps - 1:
            rows.append(f"| {t} | {diff:.1e} |")
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setting", default="ours", help="a learned setting with a shipped seed-0 checkpoint")
    parser.add_argument("--env", default="Obstacles-50")
    parser.add_argument("--robots", type=int, default=8, help="n: the smaller batch; the larger has 2n")
    parser.add_argument("--steps", type=int, default=80, help="navigation steps (10 Hz)")
    args = parser.parse_args()
    if args.robots < 1 or args.steps < 1:
        parser.error("--robots and --steps must be positive")
    (spec,) = parse_test_envs(args.env)
    torch.manual_seed(0)
    print(f"## {spec.name}: robots 0-{args.robots - 1} in a batch of {args.robots} and of {2 * args.robots}\n")
    print("Same commands, no observation noise; largest difference per observation group:\n")
    print("\n".join(env_differences(args.setting, spec, args.robots, args.steps)))
    print(f"\n## {args.setting}'s navigator on {args.robots} and on {2 * args.robots} robots, same observations\n")
    print("\n".join(policy_differences(args.setting, spec, args.robots, args.steps)))


if __name__ == "__main__":
    main()
