"""A navigation checkpoint with its deterministic mean and with sampled actions, on the training
curriculum and on validation courses.

    .venv/bin/python diagnostics/mean_vs_sampled.py logs/<run>/model_<it>.pt [--envs Obstacles-0,Pits-50] \
        [--train-envs 256] [--loco-policy P]

PPO improves the policy it samples from; the courses run the mean. This prints, as Markdown, both
on two kinds of episode:

- the training env: the first episode of each of ``--train-envs`` envs, on the curriculum levels
  and terrain columns saved in the checkpoint (its first ones), with the run's preset (``--setting``)
  and ``--seed`` for the draws; success, falls and the mean planar speed, and success by the
  target's start distance;
- validation courses (``course_seed`` 1, as ``resnav eval select``): success, falls, stalls and
  base collisions, one 18 s episode of ``--robots`` robots each.

The checkpoint's folder needs the run's ``config.yaml`` (it rebuilds the actor). Not a test and
not part of Table I: a probe of why training statistics and course success part ways.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import torch

from resnav.envs.mdp import nav_rewards as nav_rew
from resnav.envs.navigation import NavigationEnv
from resnav.eval.course_env import EvalConfig, parse_test_envs
from resnav.eval.runner import RunKey, run_one
from resnav.eval.settings import env_config, train_config
from resnav.navigators.policy import PolicyNavigator

DISTANCE_BINS = ((1.5, 3.0), (3.0, 4.5), (4.5, 6.0))  # target distance at the start [m]


def training_episodes(
    checkpoint: Path, setting: str, num_envs: int, sampled: bool, seed: int, loco_policy: str | None
) -> dict[str, float]:
    """Outcomes of the first episode of every env on the checkpoint's curriculum."""
    cfg = replace(env_config(setting, checkpoint.parent), num_envs=num_envs, seed=seed)
    if loco_policy is not None:
        cfg = replace(cfg, loco_policy=loco_policy)
    torch.manual_seed(seed)
    env = NavigationEnv(cfg, verbose=False)
    saved = torch.load(checkpoint, map_location="cpu", weights_only=False)["infos"]["env_state"]["curriculum"]
    if len(saved["levels"]) < num_envs:
        raise ValueError(f"{checkpoint} holds the curriculum of {len(saved['levels'])} envs; ask for at most that")
    env.load_state_dict(
        {"curriculum": {**saved, "levels": saved["levels"][:num_envs], "types": saved["types"][:num_envs]}}
    )
    navigator = PolicyNavigator.from_checkpoint(
        checkpoint, train_config(setting, checkpoint), env.get_observations(), sampled=sampled
    )
    navigator.reset(torch.arange(num_envs))
    start_distance = nav_rew.target_distance(env).clone()
    finished = torch.zeros(num_envs, dtype=torch.bool)
    reached, fell = torch.zeros_like(finished), torch.zeros_like(finished)
    speed_sum, speed_steps = torch.zeros(num_envs), torch.zeros(num_envs)
    with torch.inference_mode():
        for _ in range(env.goal.max_episode_steps):
            _, _, dones, _ = env.step(navigator.act(env.nav_batch()))
            running = ~finished & ~dones  # a finished env now holds its next episode's first state
            speed_sum += running * env.state.base_lin_vel_b[:, :2].norm(dim=1)
            speed_steps += running
            first = dones & ~finished
            reached[first], fell[first] = env.episode_reached[first], env.terminated[first]
            finished |= dones
            navigator.reset(torch.nonzero(dones).flatten())
    row = {
        "success": float(reached.float().mean()),
        "fell": float(fell.float().mean()),
        "speed": float((speed_sum / speed_steps.clamp(min=1)).mean()),
    }
    for low, high in DISTANCE_BINS:
        in_bin = (start_distance >= low) & (start_distance <= high)
        row[f"success {low:g}-{high:g} m"] = float(reached[in_bin].float().mean()) if in_bin.any() else float("nan")
    return row


def course_episodes(
    checkpoint: Path, setting: str, env_name: str, robots: int, sampled: bool, seed: int, loco_policy: str | None
) -> dict[str, float]:
    """One validation-course episode (as ``resnav eval select`` runs it)."""
    cfg = EvalConfig(num_robots=robots, course_seed=1, loco_policy=loco_policy)
    key = RunKey(setting, seed, parse_test_envs(env_name)[0])
    summary = run_one(key, cfg, checkpoint=checkpoint, sampled=sampled).summary
    return {k: summary[k] for k in ("success", "fell", "stalled", "collisions")}


def markdown(rows: list[tuple[str, str, dict[str, float]]]) -> str:
    lines = []
    for where in dict.fromkeys(w for w, _, _ in rows):
        group = [(mode, row) for w, mode, row in rows if w == where]
        keys = list(group[0][1])
        lines += [f"\n{where}\n", "| actions | " + " | ".join(keys) + " |", "|---" * (len(keys) + 1) + "|"]
        lines += [f"| {mode} | " + " | ".join(f"{row[k]:.3g}" for k in keys) + " |" for mode, row in group]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("checkpoint", type=Path)
    parser.add_argument("--setting", default="ours")
    parser.add_argument("--envs", default="Obstacles-0,Pits-50", help="validation courses ('' for none)")
    parser.add_argument("--robots", type=int, default=100)
    parser.add_argument("--train-envs", type=int, default=256, help="training-env episodes (0 for none)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--loco-policy", default=None)
    args = parser.parse_args()
    if not args.checkpoint.is_file():
        parser.error(f"no checkpoint at {args.checkpoint}")
    rows = []
    for sampled in (False, True):
        mode = "sampled" if sampled else "mean"
        if args.train_envs:
            row = training_episodes(
                args.checkpoint, args.setting, args.train_envs, sampled, args.seed, args.loco_policy
            )
            rows.append(("training curriculum", mode, row))
            print(rows[-1], flush=True)
        for name in filter(None, args.envs.split(",")):
            row = course_episodes(
                args.checkpoint, args.setting, name, args.robots, sampled, args.seed, args.loco_policy
            )
            rows.append((f"validation {name}", mode, row))
            print(rows[-1], flush=True)
    print(markdown(rows))


if __name__ == "__main__":
    main()
