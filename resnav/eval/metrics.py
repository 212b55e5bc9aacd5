"""Per-robot test metrics of the paper (Sec. IV-C), as pure functions of recorded trajectories.

- **Success**: the base comes within ``radius`` (0.5 m, planar) of the target at some navigation
  step of the 18 s episode, before any fall. A fall (tipping over, dropping into a pit, leaving the
  course, unstable physics) before that is a failure. The threshold is this project's choice: the
  paper says "reach the target" and the navigation env's ``success_radius`` is 0.5 m as well.
- **Base collisions**: the number of 0.1 s navigation steps in which the base touched anything,
  summed over the episode up to and including a fall step (a robot lying on the ground is not
  colliding any more).
- **Time cost**: the time of the first arrival, or ``failure_time`` (30 s) on failure.

Beyond the paper, each failure is split by how it ended: **fell**, or **stalled** (upright, but
within ``stall_distance`` of its final position for the last ``stall_window_s``: stuck at a pit's
edge or against an obstacle, or standing still), or neither (still moving when the time ran out).
A stalled robot is **stuck in a pit** if a foot ends the episode more than ``pit_foot_depth``
below the ground with the pits filled: the locomotion policy did not pull it out. A robot
**misstepped** if a foot went that deep before it reached its target: the misstep a resilient
navigator has to recover from (robots that reached the target after one recovered).

Arrays are numpy; a step index ``t`` in [0, T) is the navigation step that ends at time
``(t + 1) * dt``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NEVER = -1  # step index of an event that did not happen


@dataclass(frozen=True)
class MetricsConfig:
    radius: float = 0.5  # [m] planar distance to the target that counts as reached
    failure_time: float = 30.0  # [s] time cost of a failed episode (paper: any value >= 18 s)
    stall_window_s: float = 5.0  # [s] final stretch of the episode a stalled robot stays put in
    stall_distance: float = 0.25  # [m] planar radius around its final position a stalled robot stays in
    pit_foot_depth: float = 0.1  # [m] a foot this far below the pit-filled ground at the end is stuck in a pit


@dataclass
class Trajectories:
    """One episode of N robots over T navigation steps.

    ``pos`` [T + 1, N, 2] planar base positions (row 0: the start), ``yaw`` [T + 1, N],
    ``base_contact`` [T, N] and ``fell`` [T, N] booleans per step, ``target`` [N, 2], ``dt`` [s],
    ``foot_depth`` [T, N]: the lowest foot's depth below the ground with pits filled [m] (about 0
    when standing, positive in a pit).
    """

    pos: np.ndarray
    yaw: np.ndarray
    base_contact: np.ndarray
    fell: np.ndarray
    target: np.ndarray
    dt: float
    foot_depth: np.ndarray

    def __post_init__(self) -> None:
        steps, n = self.base_contact.shape
        expected = {
            "pos": (steps + 1, n, 2),
            "yaw": (steps + 1, n),
            "fell": (steps, n),
            "target": (n, 2),
            "foot_depth": (steps, n),
        }
        for name, shape in expected.items():
            if getattr(self, name).shape != shape:
                raise ValueError(f"Trajectories.{name} must have shape {shape}, got {getattr(self, name).shape}")

    @property
    def num_steps(self) -> int:
        return self.base_contact.shape[0]

    @property
    def num_robots(self) -> int:
        return self.base_contact.shape[1]


def first_step(flags: np.ndarray) -> np.ndarray:
    """Index [N] of the first True along axis 0 of ``flags`` [T, N], or ``NEVER``."""
    hit = flags.any(axis=0)
    return np.where(hit, flags.argmax(axis=0), NEVER)


def first_fall(traj: Trajectories) -> np.ndarray:
    """Step [N] of each robot's first fall, or ``NEVER``."""
    return first_step(traj.fell)


def first_arrival(traj: Trajectories, radius: float = 0.5) -> np.ndarray:
    """Step [N] at which each robot first ends within ``radius`` of its target, before any fall; else ``NEVER``."""
    near = np.linalg.norm(traj.pos[1:] - traj.target[None], axis=-1) < radius
    arrived, fell = first_step(near), first_fall(traj)
    upright = (fell == NEVER) | (arrived < fell)
    return np.where((arrived != NEVER) & upright, arrived, NEVER)


def success(traj: Trajectories, radius: float = 0.5) -> np.ndarray:
    """Bool [N]: reached the target within the episode, before any fall."""
    return first_arrival(traj, radius) != NEVER


def base_collisions(traj: Trajectories) -> np.ndarray:
    """Int [N]: navigation steps (0.1 s) with base contact, up to and including a fall step."""
    fell = first_fall(traj)
    last = np.where(fell == NEVER, traj.num_steps - 1, fell)
    counted = np.arange(traj.num_steps)[:, None] <= last[None]
    return (traj.base_contact & counted).sum(axis=0)


def time_cost(traj: Trajectories, radius: float = 0.5, failure_time: float = 30.0) -> np.ndarray:
    """Float [N]: time of the first arrival [s], or ``failure_time`` for failed robots."""
    arrived = first_arrival(traj, radius)
    return np.where(arrived != NEVER, (arrived + 1) * traj.dt, failure_time)


def stalled(traj: Trajectories, radius: float = 0.5, window_s: float = 5.0, distance: float = 0.25) -> np.ndarray:
    """Bool [N]: failed without a fall, staying within ``distance`` of the final position for the last ``window_s``."""
    steps = min(traj.num_steps, max(1, round(window_s / traj.dt)))
    final = traj.pos[-1]
    extent = np.linalg.norm(traj.pos[-steps - 1 :] - final[None], axis=-1).max(axis=0)
    return (extent < distance) & ~success(traj, radius) & (first_fall(traj) == NEVER)


def final_distance(traj: Trajectories) -> np.ndarray:
    """Float [N]: planar distance [m] from the final base position to the target."""
    return np.linalg.norm(traj.pos[-1] - traj.target, axis=-1)


def stuck_in_pit(traj: Trajectories, cfg: MetricsConfig) -> np.ndarray:
    """Bool [N]: stalled (per ``cfg``) with a foot more than ``cfg.pit_foot_depth`` down in a pit at the end."""
    stuck = stalled(traj, cfg.radius, cfg.stall_window_s, cfg.stall_distance)
    return stuck & (traj.foot_depth[-1] > cfg.pit_foot_depth)


def misstepped(traj: Trajectories, cfg: MetricsConfig) -> np.ndarray:
    """Bool [N]: a foot went more than ``cfg.pit_foot_depth`` below the pit-filled ground before the
    robot first reached its target (at any step if it never did)."""
    arrived = first_arrival(traj, cfg.radius)
    until = np.where(arrived == NEVER, traj.num_steps, arrived)
    before = np.arange(traj.num_steps)[:, None] < until[None]
    return ((traj.foot_depth > cfg.pit_foot_depth) & before).any(axis=0)


def robot_metrics(traj: Trajectories, cfg: MetricsConfig | None = None) -> dict[str, np.ndarray]:
    """Per-robot ``success``, ``collisions``, ``time``, ``fell`` (any fall in the episode), ``stalled``,
    ``in_pit`` (stalled with a foot stuck in a pit) and ``misstep`` (a foot in a pit on the way)."""
    cfg = cfg or MetricsConfig()
    return {
        "success": success(traj, cfg.radius),
        "collisions": base_collisions(traj),
        "time": time_cost(traj, cfg.radius, cfg.failure_time),
        "fell": first_fall(traj) != NEVER,
        "stalled": stalled(traj, cfg.radius, cfg.stall_window_s, cfg.stall_distance),
        "in_pit": stuck_in_pit(traj, cfg),
        "misstep": misstepped(traj, cfg),
    }


def summarize(metrics: dict[str, np.ndarray]) -> dict[str, float]:
    """Means over robots: success rate, mean base collisions, mean time cost, fall, stall, in-pit and
    misstep rates."""
    return {k: float(np.mean(v)) for k, v in metrics.items()}
