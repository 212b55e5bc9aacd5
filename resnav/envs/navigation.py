"""Local navigation under perception failures: an rsl-rl ``VecEnv`` with auto-reset.

Three rates: the navigation action (vx, vy, wz) at 10 Hz (``nav_decimation`` = 5 locomotion
steps), the frozen locomotion policy at 50 Hz (``loco_decimation`` = 4 physics steps), and
physics at 200 Hz.

Step order (``step``):
 1. action -> velocity command: planar speed clipped to the episode's limit v_bar, wz to
    ``max_yaw_rate`` (the raw action is what the overspeed penalty sees);
 2. ``nav_decimation`` times: locomotion policy -> joint targets -> ``loco_decimation`` physics
    steps; after each, the acceleration / torque histories and the step's contact, power and
    tracking statistics are updated;
 3. episode clock, terminations (falls only), rewards (on the post-step state);
 4. finished envs: curriculum (reached the target or not; rim starts leave it alone), reset
    (spawn, on an unseen pit's rim for a share of pit-tile resets with ``pit_starts``; goal,
    visibility, physics variant, locomotion controller);
 5. observation groups (reset envs observe their fresh state).

Episode ends are true terminals: the policy observes the time left T - t, so a time-out is
part of the MDP and ``extras["time_outs"]`` stays False (no value bootstrapping).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from resnav.envs.loco_controller import LocomotionController
from resnav.envs.managers import DoneTerm, ObservationGroup, ObsTerm, RewardManager, RewTerm, evaluate_terminations
from resnav.envs.mdp import nav_observations as nav_obs
from resnav.envs.mdp import nav_rewards as nav_rew
from resnav.envs.mdp import nav_terminations as nav_term
from resnav.envs.mdp import observations as obs
from resnav.envs.mdp import terminations as term
from resnav.envs.mdp.nav_commands import NavigationGoal, NavigationGoalCfg, locomotion_command
from resnav.envs.mdp.nav_curriculum import ReachCurriculum, column_top_levels
from resnav.envs.mdp.nav_events import randomize_base_collision
from resnav.envs.mdp.pit_starts import PitEdgeStarts, PitStartCfg
from resnav.navigators.base import NavBatch
from resnav.robot import DEFAULT_JOINT_POS, STAND_BASE_HEIGHT, RobotConfig
from resnav.sim import MujocoCpuBackend, PhysicsConfig, terrain_world
from resnav.sim.randomization import model_variants
from resnav.terrain import (
    PLANNER_MAP,
    POLICY_MAP,
    FeatureVisibility,
    FootHeightScan,
    Terrain,
    TerrainConfig,
    TraversabilityLayers,
    TraversabilityMap,
    generate_terrain,
    height_layers,
)
from resnav.utils.rotations import quat_from_yaw, yaw_from_quat

ACC_FRAMES = 5  # base acceleration history, one frame per locomotion step (20 ms)
TORQUE_FRAMES = 8  # joint torque history, one frame per physics step (5 ms)

ObsGroups = dict[str, dict[str, ObsTerm]]
ACTOR_GROUPS = ("scan", "proprio", "map", "nav")
CRITIC_GROUPS = ("priv_proprio", "ext_force", "priv_map", "nav")


def _masked(term: ObsTerm, off: bool) -> ObsTerm:
    """The term, or the same term zeroed (scale 0, no noise) so the layout stays the same."""
    return ObsTerm(term.func, term.params, scale=0.0, noise=0.0) if off else term


def navigation_observations(zero_proprio: bool = False, zero_scan: bool = False) -> ObsGroups:
    """Actor (corrupted perception) and critic (privileged) observation groups.

    ``zero_proprio`` (NoPro) zeroes base acceleration, projected gravity, joint states and
    torques; ``zero_scan`` (NoExt) zeroes the foot height scan. Both keep the dimensions.
    """
    p = zero_proprio
    return {
        # actor
        "scan": {"foot_scan": _masked(ObsTerm(obs.foot_scan, {"perceived": True}, scale=5.0, noise=0.1), zero_scan)},
        "proprio": {
            "base_lin_vel": ObsTerm(obs.base_lin_vel, scale=2.0, noise=0.2),
            "base_ang_vel": ObsTerm(obs.base_ang_vel, scale=0.25, noise=0.05),
            "base_acc_history": _masked(ObsTerm(nav_obs.base_acc_history, scale=0.1, noise=0.05), p),
            "projected_gravity": _masked(ObsTerm(obs.projected_gravity, noise=0.05), p),
            "joint_pos": _masked(ObsTerm(obs.joint_pos_rel, noise=0.01), p),
            "joint_vel": _masked(ObsTerm(obs.joint_vel, scale=0.05, noise=0.075), p),
            "joint_torque_history": _masked(ObsTerm(nav_obs.joint_torque_history, scale=0.05, noise=0.05), p),
        },
        "map": {"traversability": ObsTerm(nav_obs.traversability_map, {"perceived": True})},
        "nav": {
            "last_action": ObsTerm(nav_obs.last_nav_action),
            "target_position": ObsTerm(nav_obs.target_position_b, scale=0.2),
            "target_heading": ObsTerm(nav_obs.target_heading_b),
            "time_left": ObsTerm(nav_obs.time_left, scale=0.1),
            "velocity_limit": ObsTerm(nav_obs.velocity_limit),
        },
        # critic (privileged, no noise); "nav" is shared with the actor
        "priv_proprio": {
            "base_lin_vel": ObsTerm(obs.base_lin_vel, scale=2.0),
            "base_ang_vel": ObsTerm(obs.base_ang_vel, scale=0.25),
            "base_acc_history": ObsTerm(nav_obs.base_acc_history, scale=0.1),
            "projected_gravity": ObsTerm(obs.projected_gravity),
            "joint_pos": ObsTerm(obs.joint_pos_rel),
            "joint_vel": ObsTerm(obs.joint_vel, scale=0.05),
        },
        "ext_force": {"directions": ObsTerm(nav_obs.external_force_directions)},
        "priv_map": {"traversability": ObsTerm(nav_obs.traversability_map, {"perceived": False})},
    }


def navigation_rewards() -> dict[str, RewTerm]:
    """Paper Sec. III-E; constants are this project's choice (see the module doc of ``nav_rewards``).

    Task weights are the reward for a whole window at zero error; events are per event
    (per 0.1 s step); regularizers per second. Closest lab practice: ABS (LeCAR-Lab) and
    Rudin et al. 2022 (``reference/method_and_baseline_facts.md`` section 1).
    """
    r = nav_rew
    return {
        "position_tight": RewTerm(r.position_tracking, 10.0, {"std": 0.5, "window_s": 1.0}),
        "position_soft": RewTerm(r.position_tracking, 5.0, {"std": 2.0, "window_s": 2.0}),
        "heading": RewTerm(r.heading_tracking, 3.0, {"std": 1.0, "window_s": 2.0, "max_distance": 1.0}),
        "stand_still": RewTerm(r.stand_still, 3.0, {"std": 0.2, "window_s": 1.0, "max_distance": 0.5}),
        "termination": RewTerm(r.termination, -15.0),
        "base_collision": RewTerm(r.base_collision, -0.5),
        "thigh_collision": RewTerm(r.thigh_collision, -0.2),
        "time": RewTerm(r.time_penalty, -0.25, {"radius": 0.5}),
        "progress": RewTerm(r.TargetProgress, 1.0),  # shaping, not in the paper (see its docstring)
        "energy": RewTerm(r.energy, -2e-4),
        "action_rate": RewTerm(r.action_rate, -0.1),
        "action_magnitude": RewTerm(r.action_magnitude, -0.02),
        "loco_tracking": RewTerm(r.locomotion_tracking_error, -0.5),
        "overspeed": RewTerm(r.overspeed, -2.0),
        "yaw_rate": RewTerm(r.yaw_rate, -0.05),
        "heading_misalignment": RewTerm(r.heading_misalignment, -0.2),
        "small_command": RewTerm(r.small_command, -0.5, {"min_speed": 0.2, "radius": 1.0}),
    }


def navigation_terminations() -> dict[str, DoneTerm]:
    """Falls only (``nav_terminations``' module doc): collisions do not end an episode."""
    return {
        "bad_orientation": DoneTerm(term.bad_orientation),
        "base_below_ground": DoneTerm(term.base_below_ground),
        "physics_unstable": DoneTerm(nav_term.physics_unstable),
        "out_of_terrain": DoneTerm(term.out_of_terrain),
    }


@dataclass
class NavigationEnvCfg:
    num_envs: int = 256
    seed: int = 0
    loco_decimation: int = 4  # physics steps per locomotion step (200 -> 50 Hz)
    nav_decimation: int = 5  # locomotion steps per navigation step (50 -> 10 Hz)
    max_yaw_rate: float = 1.0  # |wz| the locomotion policy is commanded at most [rad/s]
    # planar commands slower than this are zeroed: the locomotion policy only ever saw zero or
    # >= VelocityCommandCfg.min_planar_speed (0.2 m/s), and drifted and sank on 0.05-0.15 m/s
    min_planar_speed: float = 0.2
    # planar commands from min_planar_speed up to this are raised to it, direction kept (0: off): for
    # a locomotion policy that barely moves on slow commands (iteration 1720 covers 0.37 of a
    # 0.2-0.4 m/s command, ``resnav eval loco --creep``)
    planar_speed_floor: float = 0.0
    action_clip: float = 5.0
    robot: RobotConfig = field(default_factory=RobotConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    terrain: TerrainConfig = field(default_factory=TerrainConfig)
    goal: NavigationGoalCfg = field(default_factory=NavigationGoalCfg)
    loco_policy: str | None = None  # TorchScript locomotion policy; None: checkpoints/locomotion/policy.pt
    observations: ObsGroups = field(default_factory=navigation_observations)
    actor_groups: tuple[str, ...] = ACTOR_GROUPS
    critic_groups: tuple[str, ...] = CRITIC_GROUPS
    rewards: dict[str, RewTerm] = field(default_factory=navigation_rewards)
    terminations: dict[str, DoneTerm] = field(default_factory=navigation_terminations)
    visibility: float = 0.5  # share of features the robot perceives (per episode draw)
    visibility_exact: bool = False  # floor(visibility * n) or one more visible, visibility over the envs (else p)
    visibility_per_group: bool = False  # count the exact share within each feature group (a course lane)
    success_radius: float = 0.5  # "reached the target": planar distance at the episode's end [m]
    curriculum: bool = True
    max_init_level: int = 3
    # highest curriculum level per terrain type, e.g. {"pits_hilly": 4}; unlisted types reach the top
    level_caps: dict[str, int] = field(default_factory=dict)
    fixed_level: int | None = None
    frictions: tuple[float, ...] = (0.5, 0.75, 1.0, 1.25)
    added_base_masses: tuple[float, ...] = (-5.0, 0.0, 5.0)
    randomize_base_collision: bool = True  # a random base-box footprint per physics variant (paper IV-D)
    # Contacts (collision rewards and metrics) from every physics step; False: from the last physics
    # step of each locomotion step (every 20 ms), as every shipped policy was trained.
    contact_every_substep: bool = False
    pit_starts: PitStartCfg = field(default_factory=PitStartCfg)  # recovery starts on unseen pit rims (off: share 0)
    nthread: int | None = None  # MuJoCo rollout threads (default: one per core)
    # torch intra-op threads: the batched MuJoCo rollout owns the cores, and torch's own pool
    # fighting it made a step 5x slower on 2 cores (benchmarks/bench_nav_env.py); None: leave as is
    torch_threads: int | None = 1


class NavigationEnv(VecEnv):
    """N ANYmal C robots navigating to local targets on the training terrain."""

    def __init__(self, cfg: NavigationEnvCfg, device: str = "cpu", verbose: bool = True) -> None:
        self.cfg = cfg
        self.device = torch.device(device)
        if cfg.planar_speed_floor < 0:
            raise ValueError(f"planar_speed_floor must be >= 0 m/s (0: off), got {cfg.planar_speed_floor}")
        if cfg.torch_threads is not None and self.device.type == "cpu":
            torch.set_num_threads(cfg.torch_threads)
        self.num_envs = cfg.num_envs
        self.num_actions = 3
        self.loco_dt = cfg.physics.timestep * cfg.loco_decimation
        self.step_dt = self.loco_dt * cfg.nav_decimation
        self.gen = torch.Generator(device=self.device).manual_seed(cfg.seed)
        n, dev = self.num_envs, self.device

        # Terrain, physics, perception.
        self.pit_starts: PitEdgeStarts | None = None  # set by the training terrain's ``_build_terrain``
        terrain, layers = self._build_terrain()
        self.terrain, self.terrain_layers = terrain, layers
        model = terrain_world(terrain, cfg.robot, cfg.physics)
        self.sim = MujocoCpuBackend(model, n, nthread=cfg.nthread)
        variants, self.variant_table = model_variants(model, cfg.frictions, cfg.added_base_masses)
        if cfg.randomize_base_collision:
            self.base_box_sizes = randomize_base_collision(variants, np.random.default_rng(cfg.seed))
        self.sim.set_model_variants(variants)
        self.scan = FootHeightScan(height_layers(terrain, dev))
        self.visibility = FeatureVisibility(
            terrain, n, cfg.visibility_exact, cfg.visibility_per_group, seed=cfg.seed, device=dev
        )
        self.policy_map = TraversabilityMap(terrain, layers, POLICY_MAP, device=dev)
        self._planner_map: TraversabilityMap | None = None
        origin = torch.tensor(terrain.true.origin, device=dev)
        self.terrain_bounds = (origin, origin + torch.tensor(terrain.true.size, device=dev))
        self.curriculum = ReachCurriculum(
            n,
            cfg.terrain.num_rows,
            self.spawn_points.shape[1],
            cfg.terrain.tile_size,
            cfg.max_init_level,
            self.gen,
            dev,
            enabled=cfg.curriculum and cfg.fixed_level is None,
        )
        if cfg.level_caps:
            self.curriculum.cap_levels(column_top_levels(cfg.terrain, cfg.level_caps))
        column_types = [cfg.terrain.column_type(c) for c in range(cfg.terrain.num_cols)]
        self.column_type_index = torch.tensor([cfg.terrain.types.index(t) for t in column_types], device=dev)
        if cfg.fixed_level is not None:
            self.curriculum.levels[:] = cfg.fixed_level
        self.goal = NavigationGoal(cfg.goal, n, self.step_dt, self.gen, dev)
        self.max_episode_length = self.goal.max_episode_steps

        # Buffers read by the MDP terms.
        self.default_joint_pos = torch.tensor(DEFAULT_JOINT_POS, dtype=torch.float32, device=dev)
        self.actions = torch.zeros(n, 3, device=dev)
        self.prev_actions = torch.zeros_like(self.actions)
        self.command = torch.zeros_like(self.actions)
        self.acc_history = torch.zeros(n, ACC_FRAMES, 3, device=dev)
        self.torque_history = torch.zeros(n, TORQUE_FRAMES, 12, device=dev)
        self.contact_force_sum_w = torch.zeros(n, 13, 3, device=dev)
        self.contact_peak = torch.zeros(n, 13, device=dev)
        self.mean_power = torch.zeros(n, device=dev)
        self.mean_tracking_error = torch.zeros(n, device=dev)
        self.unstable_in_step = torch.zeros(n, dtype=torch.bool, device=dev)
        self.terminated = torch.zeros(n, dtype=torch.bool, device=dev)
        self.termination_reasons: dict[str, torch.Tensor] = {}  # per term, where it fired in the last step
        self.episode_reached = torch.zeros(n, dtype=torch.bool, device=dev)  # at the end of each env's last episode
        self.started_on_rim = torch.zeros(n, dtype=torch.bool, device=dev)
        self.rim_pit = torch.zeros(n, dtype=torch.long, device=dev)  # the pit of a rim start (its feature id)
        self.episode_length_buf = torch.zeros(n, dtype=torch.long, device=dev)
        self.state = self.sim.state
        self.loco = LocomotionController(self, cfg.loco_policy)
        self._reset_envs(torch.arange(n, device=dev))

        # Managers (built on a valid state, so term dimensions can be probed).
        missing = set(cfg.actor_groups + cfg.critic_groups) - set(cfg.observations)
        if missing:
            raise ValueError(f"observation groups {sorted(missing)} are listed but not configured")
        self.obs_groups = {g: ObservationGroup(g, terms, self) for g, terms in cfg.observations.items()}
        self.rewards = RewardManager(cfg.rewards, self, self.step_dt)
        self.extras: dict = {"log": {}}
        self.obs_buf = self._compute_observations()
        if verbose:
            print(*(g.table() for g in self.obs_groups.values()), self.rewards.table(), sep="\n")

    # ------------------------------------------------------------------ state views
    @property
    def base_yaw(self) -> torch.Tensor:
        return yaw_from_quat(self.state.base_quat_w)

    @property
    def target_pos_w(self) -> torch.Tensor:
        return self.goal.target_pos_w

    @property
    def target_yaw(self) -> torch.Tensor:
        return self.goal.target_yaw

    @property
    def velocity_limit(self) -> torch.Tensor:
        return self.goal.velocity_limit

    def base_ground(self, xy: torch.Tensor) -> torch.Tensor:
        """Height [N, M] of the base terrain (pits filled, obstacles removed) under world points ``xy`` [N, M, 2]."""
        return self.scan.heights.sample_base(xy)

    @property
    def time_left(self) -> torch.Tensor:
        """T - t [s] per env (0 on the episode's last step)."""
        return (self.goal.episode_steps - self.episode_length_buf).float() * self.step_dt

    # ------------------------------------------------------------------ VecEnv
    def get_observations(self) -> TensorDict:
        return self.obs_buf

    @torch.inference_mode()
    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """Always in inference mode (as rsl-rl's rollout), so the env's buffers are one kind of tensor
        whether it is stepped by the runner, by evaluation or by a test."""
        self.prev_actions = self.actions
        self.actions = actions.to(self.device).clamp(-self.cfg.action_clip, self.cfg.action_clip)
        self.command = self.locomotion_command(self.actions)
        self._clear_step_stats()
        for _ in range(self.cfg.nav_decimation):
            self.state = self.sim.step(self.loco(self.command), self.cfg.loco_decimation)
            self._record_locomotion_step()
        self.mean_power /= self.cfg.nav_decimation
        self.mean_tracking_error /= self.cfg.nav_decimation
        self.episode_length_buf += 1

        self.termination_reasons, self.terminated = evaluate_terminations(self.cfg.terminations, self)
        rewards = self.rewards.compute(self)
        dones = self.terminated | (self.episode_length_buf >= self.goal.episode_steps)
        self.extras = {"time_outs": torch.zeros_like(dones), "log": {}}
        done_ids = torch.nonzero(dones).flatten()
        if len(done_ids):
            self.extras["log"] = self._end_episodes(done_ids)
            self._reset_envs(done_ids)
        self.obs_buf = self._compute_observations()
        return self.obs_buf, rewards, dones, self.extras

    def locomotion_command(self, actions: torch.Tensor) -> torch.Tensor:
        """The command the locomotion policy gets (``nav_commands.locomotion_command`` with this env's
        v_bar, yaw-rate clip, deadband and speed floor)."""
        cfg = self.cfg
        return locomotion_command(
            actions, self.goal.velocity_limit, cfg.max_yaw_rate, cfg.min_planar_speed, cfg.planar_speed_floor
        )

    # ------------------------------------------------------------------ evaluation
    def nav_batch(self, planner_map: bool = False) -> NavBatch:
        """What any ``Navigator`` may read now, for all envs.

        ``planner_map`` adds the perceived 8 m x 8 m map at 4 cm (200 x 200 per env: build it
        only for the planner; its sampler is created on first use).
        """
        grid = None
        if planner_map:
            if self._planner_map is None:
                spec, dev = PLANNER_MAP, self.device
                self._planner_map = TraversabilityMap(self.terrain, self.terrain_layers, spec, device=dev)
            grid = self._planner_map(self.state.base_pos_w, self.base_yaw, self.visibility.visible)
        return NavBatch(
            base_pos_w=self.state.base_pos_w,
            base_yaw=self.base_yaw,
            base_lin_vel_b=self.state.base_lin_vel_b,
            base_ang_vel_b=self.state.base_ang_vel_b,
            target_pos_w=self.goal.target_pos_w,
            target_yaw=self.goal.target_yaw,
            time_left=self.time_left,
            velocity_limit=self.goal.velocity_limit,
            policy_obs=self.obs_buf,
            planner_map=grid,
            planner_map_resolution=PLANNER_MAP.cell_size,
        )

    # ------------------------------------------------------------------ episodes (overridable)
    def _build_terrain(self) -> tuple[Terrain, TraversabilityLayers]:
        """The training terrain; sets ``training_terrain`` and the [rows, cols, P, 3] spawn and target points.

        An evaluation env (``resnav.eval.course_env``) builds a test course here instead.
        """
        self.training_terrain = generate_terrain(self.cfg.terrain)
        t, dev = self.training_terrain, self.device
        self.spawn_points = torch.as_tensor(t.spawn_points, dtype=torch.float32, device=dev)
        self.target_points = torch.as_tensor(t.target_points, dtype=torch.float32, device=dev)
        if self.cfg.pit_starts.share > 0:
            self.pit_starts = PitEdgeStarts(t, self.cfg.pit_starts, self.cfg.seed, dev)
        return t.terrain, t.layers

    def _draw_spawn(self, env_ids: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Spawn ground points [n, 3] and base yaws [n] of ``env_ids``: a random point of each env's
        curriculum tile, facing a random way; with ``pit_starts``, a share of those on pit tiles starts
        on a pit's rim instead (``started_on_rim``, ``rim_pit``)."""
        n = len(env_ids)
        levels, types = self.curriculum.levels[env_ids], self.curriculum.types[env_ids]
        choice = torch.randint(0, self.spawn_points.shape[2], (n,), generator=self.gen, device=self.device)
        yaw = (2 * torch.rand(n, generator=self.gen, device=self.device) - 1) * math.pi
        spawn = self.spawn_points[levels, types, choice]
        if self.pit_starts is not None:
            on_rim, rim, pit = self.pit_starts.draw(levels, types, self.gen)
            spawn = torch.where(on_rim[:, None], rim, spawn)
            self.started_on_rim[env_ids] = on_rim
            self.rim_pit[env_ids] = pit
        return spawn, yaw

    def _draw_goal(self, env_ids: torch.Tensor, spawn: torch.Tensor) -> None:
        """Target, speed limit and episode length of ``env_ids`` (spawned at ``spawn`` [n, 3])."""
        levels, types = self.curriculum.levels[env_ids], self.curriculum.types[env_ids]
        self.goal.resample(env_ids, spawn, self.target_points[levels, types])

    # ------------------------------------------------------------------ internals
    def _compute_observations(self) -> TensorDict:
        return TensorDict(
            {name: group.compute(self) for name, group in self.obs_groups.items()},
            batch_size=[self.num_envs],
            device=self.device,
        )

    def _clear_step_stats(self) -> None:
        self.contact_force_sum_w.zero_()
        self.contact_peak.zero_()
        self.mean_power.zero_()
        self.mean_tracking_error.zero_()
        self.unstable_in_step.zero_()

    def _record_locomotion_step(self) -> None:
        """Histories and statistics after one locomotion step (``loco_decimation`` physics steps)."""
        s = self.state
        self.acc_history = torch.cat([self.acc_history[:, 1:], s.imu_acc[:, -1:]], dim=1)
        self.torque_history = torch.cat([self.torque_history, s.joint_torque], dim=1)[:, -TORQUE_FRAMES:]
        self.contact_force_sum_w += s.contact_force_w
        peak = s.contact_peak if self.cfg.contact_every_substep else s.contact_force_w.norm(dim=-1)
        self.contact_peak = torch.maximum(self.contact_peak, peak)
        self.mean_power += (s.joint_torque * s.joint_vel[:, None]).abs().sum(dim=2).mean(dim=1)
        twist = torch.cat([s.base_lin_vel_b[:, :2], s.base_ang_vel_b[:, 2:]], dim=1)
        self.mean_tracking_error += (self.command - twist).square().sum(dim=1)
        self.unstable_in_step |= s.unstable

    def _end_episodes(self, env_ids: torch.Tensor) -> dict[str, float]:
        distance = nav_rew.target_distance(self)[env_ids]
        reached = (distance < self.cfg.success_radius) & ~self.terminated[env_ids]
        self.episode_reached[env_ids] = reached
        rim = self.started_on_rim[env_ids]
        # a rim start says little about the tile's difficulty: it neither promotes nor demotes
        self.curriculum.update_reached(env_ids[~rim], reached[~rim])
        log = self.rewards.reset(env_ids, self.episode_length_buf[env_ids].float() * self.step_dt)
        log["Curriculum/terrain_level"] = float(self.curriculum.levels.float().mean())
        env_types = self.column_type_index[self.curriculum.types]
        num_types = len(self.cfg.terrain.types)
        counts = torch.bincount(env_types, minlength=num_types)
        sums = torch.bincount(env_types, weights=self.curriculum.levels.float(), minlength=num_types)
        for name, count, total in zip(self.cfg.terrain.types, counts.tolist(), sums.tolist(), strict=True):
            if count:
                log[f"Curriculum/level_{name}"] = total / count
        log["Episode/success"] = float(reached.float().mean())
        log["Episode/final_distance"] = float(distance.mean())
        log["Episode_Termination/fall"] = float(self.terminated[env_ids].float().mean())
        for name, fired in self.termination_reasons.items():
            log[f"Episode_Termination/{name}"] = float(fired[env_ids].float().mean())
        if rim.any():
            log["Episode/success_after_rim_start"] = float(reached[rim].float().mean())
            log["Episode_Termination/fall_after_rim_start"] = float(self.terminated[env_ids][rim].float().mean())
        return log

    def _reset_envs(self, env_ids: torch.Tensor) -> None:
        n = len(env_ids)
        spawn, yaw = self._draw_spawn(env_ids)
        pos = spawn.clone()
        pos[:, 2] += STAND_BASE_HEIGHT + 0.05
        joints = self.default_joint_pos.expand(n, -1)
        self.sim.reset(env_ids, pos, quat_from_yaw(yaw), joints)
        variant = torch.randint(0, len(self.variant_table), (n,), generator=self.gen, device=self.device)
        self.sim.assign_model_variant(env_ids, variant)
        self.state = self.sim.state
        self.visibility.resample(env_ids, self.cfg.visibility)
        rim = env_ids[self.started_on_rim[env_ids]]
        if len(rim):
            self.visibility.visible[rim, self.rim_pit[rim]] = False  # the pit it starts at is unseen
        self._draw_goal(env_ids, spawn)
        self.episode_length_buf[env_ids] = 0
        self.actions[env_ids] = 0.0
        self.prev_actions[env_ids] = 0.0
        self.command[env_ids] = 0.0
        self.acc_history[env_ids] = self.state.imu_acc[env_ids, -1:].expand(-1, ACC_FRAMES, -1)
        self.torque_history[env_ids] = 0.0
        self.loco.reset(env_ids)
        if hasattr(self, "obs_groups"):
            for group in self.obs_groups.values():
                group.reset(env_ids)

    # ------------------------------------------------------------------ checkpoint state
    def state_dict(self) -> dict:
        return {"curriculum": self.curriculum.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        """Restore the curriculum and respawn every robot on its restored tile: otherwise the first
        episode after a resume runs on the levels the env was built with, and its outcome moves the
        restored level."""
        self.curriculum.load_state_dict(state["curriculum"])
        with torch.inference_mode():
            self._reset_envs(torch.arange(self.num_envs, device=self.device))
            self.obs_buf = self._compute_observations()
