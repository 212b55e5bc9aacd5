"""The six test environments (paper Sec. IV-C): the navigation env on a test course.

``CourseEnv`` is ``NavigationEnv`` with its episode hooks pointed at a ``TestCourse``: robot ``n``
runs lane ``n % L``, starting at the lane's start facing along it, with the lane's target (heading
along the lane) as its goal; one speed limit and one episode length for all; nominal physics (one
model variant, the nominal base box); ``floor(v * n)`` or one more of the ``n`` features of each
robot's lane visible, ``v`` of them over the robots (``FeatureVisibility`` in exact, per-lane mode:
3 of 3 at 100 %, 1 or 2 of 3 at 50 % (half the robots each), none at 0 %).

There is one episode per robot: after the first reset ``_reset_envs`` does nothing, so a robot that
falls stays down (the metrics stop at its fall) and the state at the end of the episode stays there
to be read. Everything random is drawn from ``seed``: the visibility (its own generator, drawn once
at construction), the env's generator and torch's global one (observation noise, seeded by the
runner), so every navigator meets the same course, starts, targets and visible features.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cache

import torch

from resnav.envs.mdp.nav_commands import NavigationGoalCfg
from resnav.envs.mdp.pit_starts import PitStartCfg
from resnav.envs.navigation import NavigationEnv, NavigationEnvCfg
from resnav.terrain import CourseConfig, Terrain, TestCourse, TraversabilityLayers, build_course
from resnav.terrain.config import CourseKind

VISIBILITIES = (1.0, 0.5, 0.0)


@dataclass(frozen=True)
class TestEnvSpec:
    """One test environment: a course kind at a visibility (share of visible features)."""

    __test__ = False  # not a pytest class

    kind: CourseKind
    visibility: float

    @property
    def name(self) -> str:
        return f"{self.kind.capitalize()}-{round(100 * self.visibility)}"


TEST_ENVS = tuple(TestEnvSpec(kind, v) for kind in ("obstacles", "pits") for v in VISIBILITIES)
TEST_ENV_NAMES = tuple(spec.name for spec in TEST_ENVS)


def parse_test_envs(names: str | list[str] | None) -> tuple[TestEnvSpec, ...]:
    """Test environments by name (``"Obstacles-50,Pits-0"``, case-insensitive); None: all six."""
    if names is None:
        return TEST_ENVS
    items = names.split(",") if isinstance(names, str) else names
    by_name = {spec.name.lower(): spec for spec in TEST_ENVS}
    unknown = [n for n in items if n.strip().lower() not in by_name]
    if unknown:
        raise ValueError(f"unknown test environments {unknown}; expected some of {list(TEST_ENV_NAMES)}")
    return tuple(by_name[n.strip().lower()] for n in items)


@dataclass(frozen=True)
class EvalConfig:
    """How the test episodes are run (shared by every setting and seed)."""

    num_robots: int = 100  # robot n runs lane n % L; L = min(num_robots, 100) lanes are built
    episode_s: float = 18.0
    velocity_limit: float = 1.0  # [m/s] the speed limit every robot is given (the top of training's range)
    course_seed: int = 0  # the course layout; the eval seed draws visibility and noise
    lane_walls: float = 0.0  # [m] walls along the lane boundaries (``CourseConfig.lane_walls``; 0: none)
    mirror: bool = False  # every lane reflected across its centre line (``CourseConfig.mirror``)
    num_lanes: int = 100  # lanes of the full course
    loco_policy: str | None = None  # None: the shipped checkpoints/locomotion/policy.pt
    planar_speed_floor: float | None = None  # ``NavigationEnvCfg.planar_speed_floor``; None: the setting's own
    nthread: int | None = None  # MuJoCo rollout threads (None: one per core)

    def __post_init__(self) -> None:
        if self.planar_speed_floor is not None and self.planar_speed_floor < 0:
            raise ValueError(f"--speed-floor must be >= 0 m/s (0: off), got {self.planar_speed_floor}")

    @property
    def lanes(self) -> int:
        return min(self.num_robots, self.num_lanes)


@cache
def load_course(
    kind: CourseKind, lanes: int, seed: int = 0, lane_walls: float = 0.0, mirror: bool = False
) -> TestCourse:
    """The ``kind`` course with its first ``lanes`` lanes (a lane depends only on its index and the seed,
    so a smaller course is the start of the full one), walled by ``lane_walls`` metres if > 0 and
    mirrored if ``mirror``. Cached: a full course takes about a minute."""
    return build_course(CourseConfig(kind=kind, num_lanes=lanes, seed=seed, lane_walls=lane_walls, mirror=mirror))


def eval_course(kind: CourseKind, cfg: EvalConfig) -> TestCourse:
    """The ``kind`` course that ``cfg`` evaluates on."""
    return load_course(kind, cfg.lanes, cfg.course_seed, cfg.lane_walls, cfg.mirror)


def course_env_cfg(base: NavigationEnvCfg, spec: TestEnvSpec, seed: int, cfg: EvalConfig) -> NavigationEnvCfg:
    """``base`` (a setting's env config: its observation groups) turned into a test env config."""
    v, t = cfg.velocity_limit, cfg.episode_s
    return replace(
        base,
        num_envs=cfg.num_robots,
        seed=seed,
        visibility=spec.visibility,
        visibility_exact=True,
        visibility_per_group=True,
        goal=NavigationGoalCfg(velocity_limit=(v, v), episode_length_s=(t, t)),
        curriculum=False,
        fixed_level=0,
        frictions=(1.0,),
        added_base_masses=(0.0,),
        randomize_base_collision=False,
        contact_every_substep=True,  # base collisions per 0.1 s: any contact in any physics step
        pit_starts=PitStartCfg(),  # robots start at the lane's start, not on a rim
        loco_policy=cfg.loco_policy if cfg.loco_policy is not None else base.loco_policy,
        planar_speed_floor=base.planar_speed_floor if cfg.planar_speed_floor is None else cfg.planar_speed_floor,
        nthread=cfg.nthread,
    )


class CourseEnv(NavigationEnv):
    """``NavigationEnv`` on a test course: one robot per lane, one episode each (see the module doc)."""

    def __init__(self, course: TestCourse, cfg: NavigationEnvCfg, device: str = "cpu", verbose: bool = False) -> None:
        self.course = course
        self._episode_started = False
        super().__init__(cfg, device, verbose)
        self._episode_started = True

    @property
    def lane(self) -> torch.Tensor:
        """Lane [N] of each robot."""
        return torch.arange(self.num_envs, device=self.device) % len(self.course.starts)

    @property
    def episode_steps(self) -> int:
        return self.goal.max_episode_steps

    def _build_terrain(self) -> tuple[Terrain, TraversabilityLayers]:
        c, dev = self.course, self.device
        # [1, 1, L, 3]: one curriculum tile holding every lane (the curriculum is off)
        self.spawn_points = torch.as_tensor(c.starts, dtype=torch.float32, device=dev)[None, None]
        self.target_points = torch.as_tensor(c.targets, dtype=torch.float32, device=dev)[None, None]
        self.lane_yaw = torch.as_tensor(c.start_yaw, dtype=torch.float32, device=dev)
        return c.terrain, c.layers

    def _draw_spawn(self, env_ids: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        lane = self.lane[env_ids]
        return self.spawn_points[0, 0, lane], self.lane_yaw[lane]

    def _draw_goal(self, env_ids: torch.Tensor, spawn: torch.Tensor) -> None:
        lane, goal = self.lane[env_ids], self.goal
        goal.target_pos_w[env_ids] = self.target_points[0, 0, lane]
        goal.target_yaw[env_ids] = self.lane_yaw[lane]
        goal.velocity_limit[env_ids] = goal.cfg.velocity_limit[1]
        goal.episode_steps[env_ids] = goal.max_episode_steps

    def _reset_envs(self, env_ids: torch.Tensor) -> None:
        if not self._episode_started:
            super()._reset_envs(env_ids)
