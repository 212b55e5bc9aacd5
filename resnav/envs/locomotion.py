"""Rough-terrain velocity tracking for ANYmal C: an rsl-rl ``VecEnv`` with auto-reset.

Step order (``step``):
 1. action -> joint targets ``q0 + action_scale * action``;
 2. ``decimation`` physics substeps in the batched sim (all envs at once);
 3. commands advance (resample, heading -> wz; walk-in starts keep pointing at their pit); pushes;
 4. terminations, then rewards (on the post-step state);
 5. finished envs: curriculum update, reset (new tile spawn, command, visibility, physics variant);
 6. observations (reset envs observe their fresh state).
Reward terms read ``prev_actions``/``prev_joint_vel`` from before this step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from resnav.envs.managers import DoneTerm, ObservationGroup, ObsTerm, RewardManager, RewTerm, evaluate_terminations
from resnav.envs.mdp import observations as obs
from resnav.envs.mdp import rewards as rew
from resnav.envs.mdp import terminations as term
from resnav.envs.mdp.commands import VelocityCommand, VelocityCommandCfg
from resnav.envs.mdp.curriculum import TerrainCurriculum
from resnav.envs.mdp.pit_starts import PitEdgeStarts, PitStartCfg, PitWalkInCfg
from resnav.robot import DEFAULT_JOINT_POS, JOINT_NAMES, STAND_BASE_HEIGHT, RobotConfig
from resnav.sim import MujocoCpuBackend, PhysicsConfig, terrain_world
from resnav.sim.randomization import model_variants
from resnav.terrain import FeatureVisibility, FootHeightScan, TerrainConfig, generate_terrain, height_layers
from resnav.terrain.config import Ramp
from resnav.utils.rotations import quat_from_yaw, yaw_from_quat


def default_observations(perceived: bool, noise: bool) -> dict[str, ObsTerm]:
    """legged_gym's proprioception plus the 208-point foot scan (replacing the base height grid)."""
    n = 1.0 if noise else 0.0
    return {
        "base_lin_vel": ObsTerm(obs.base_lin_vel, scale=2.0, noise=0.2 * n),
        "base_ang_vel": ObsTerm(obs.base_ang_vel, scale=0.25, noise=0.05 * n),
        "projected_gravity": ObsTerm(obs.projected_gravity, noise=0.05 * n),
        "velocity_command": ObsTerm(obs.velocity_command),
        "joint_pos": ObsTerm(obs.joint_pos_rel, noise=0.01 * n),
        "joint_vel": ObsTerm(obs.joint_vel, scale=0.05, noise=0.075 * n),
        "last_action": ObsTerm(obs.last_action),
        "foot_scan": ObsTerm(obs.foot_scan, params={"perceived": perceived}, scale=5.0, noise=0.1 * n),
    }


def default_rewards() -> dict[str, RewTerm]:
    """legged_gym's ANYmal C rough-terrain rewards (scales are per second; the manager multiplies by dt)."""
    return {
        "track_lin_vel_xy": RewTerm(rew.track_lin_vel_xy_exp, 1.0),
        "track_ang_vel_z": RewTerm(rew.track_ang_vel_z_exp, 0.5),
        "lin_vel_z": RewTerm(rew.lin_vel_z_l2, -2.0),
        "ang_vel_xy": RewTerm(rew.ang_vel_xy_l2, -0.05),
        "torques": RewTerm(rew.joint_torques_l2, -1e-5),
        "dof_acc": RewTerm(rew.joint_acc_l2, -2.5e-7),
        "action_rate": RewTerm(rew.action_rate_l2, -0.01),
        "collision": RewTerm(rew.undesired_contacts, -1.0),
        "feet_air_time": RewTerm(rew.FeetAirTime, 1.0),
        "joint_limits": RewTerm(rew.joint_pos_limits, -1.0),
    }


def default_terminations() -> dict[str, DoneTerm]:
    """legged_gym's: any base contact, tipping over; plus an unstable simulation and leaving the grid."""
    return {
        "base_contact": DoneTerm(term.base_contact),
        "bad_orientation": DoneTerm(term.bad_orientation),
        "physics_unstable": DoneTerm(term.physics_unstable),
        "out_of_terrain": DoneTerm(term.out_of_terrain),
    }


def locomotion_terrain() -> TerrainConfig:
    """Boxes and hills with a few obstacles and (partly invisible) pits at the higher levels."""
    base = TerrainConfig()
    return TerrainConfig(
        tile_size=8.0,
        num_rows=10,
        types=("obstacles_hilly", "obstacles_boxes", "pits_hilly", "pits_boxes"),
        repeats=1,
        obstacles=type(base.obstacles)(count=Ramp(0, 4)),
        pits=type(base.pits)(count=Ramp(0, 4), depth=(0.3, 0.6)),
    )


@dataclass
class LocomotionEnvCfg:
    num_envs: int = 1024
    seed: int = 0
    episode_length_s: float = 20.0
    decimation: int = 4
    action_scale: float = 0.5
    action_clip: float = 100.0
    robot: RobotConfig = field(default_factory=RobotConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    terrain: TerrainConfig = field(default_factory=locomotion_terrain)
    commands: VelocityCommandCfg = field(default_factory=VelocityCommandCfg)
    actor_obs: dict[str, ObsTerm] = field(default_factory=lambda: default_observations(perceived=True, noise=True))
    critic_obs: dict[str, ObsTerm] = field(default_factory=lambda: default_observations(perceived=False, noise=False))
    rewards: dict[str, RewTerm] = field(default_factory=default_rewards)
    terminations: dict[str, DoneTerm] = field(default_factory=default_terminations)  # "out_of_terrain": not a fall
    # legged_gym: a negative step total is clipped to 0, so ending an episode early never pays.
    clip_negative_reward: bool = True
    curriculum: bool = True
    max_init_level: int = 4
    fixed_level: int | None = None  # pin every env to this row (evaluation)
    visibility: float = 0.5  # share of features the robot perceives
    frictions: tuple[float, ...] = (0.5, 0.75, 1.0, 1.25)
    added_base_masses: tuple[float, ...] = (-5.0, -1.7, 1.7, 5.0)
    push_interval_s: float = 15.0
    push_velocity: float = 1.0
    reset_joint_scale: tuple[float, float] = (0.5, 1.5)
    reset_base_velocity: float = 0.5
    pit_starts: PitStartCfg = field(default_factory=PitStartCfg)  # recovery-state initialisation (off: share 0)
    pit_walk_ins: PitWalkInCfg = field(default_factory=PitWalkInCfg)  # walk into an unseen pit (off: share 0)
    # Observation groups besides "actor" and "critic", noise-free, stored with the rollout for the
    # algorithm (e.g. "anchor" for ``resnav.rl.anchored_ppo.AnchoredPPO``); no model reads them.
    extra_obs: dict[str, dict[str, ObsTerm]] = field(default_factory=dict)
    nthread: int | None = None


class LocomotionEnv(VecEnv):
    """N ANYmal C robots on the training terrain tracking velocity commands."""

    def __init__(self, cfg: LocomotionEnvCfg, device: str = "cpu", verbose: bool = True) -> None:
        self.cfg = cfg
        self.device = torch.device(device)
        self.num_envs = cfg.num_envs
        self.num_actions = len(JOINT_NAMES)
        self.step_dt = cfg.physics.timestep * cfg.decimation
        self.max_episode_length = math.ceil(cfg.episode_length_s / self.step_dt)
        self.gen = torch.Generator(device=self.device).manual_seed(cfg.seed)

        # Terrain, physics, perception.
        self.training_terrain = generate_terrain(cfg.terrain)
        terrain = self.training_terrain.terrain
        model = terrain_world(terrain, cfg.robot, cfg.physics)
        self.sim = MujocoCpuBackend(model, self.num_envs, nthread=cfg.nthread)
        variants, self.variant_table = model_variants(model, cfg.frictions, cfg.added_base_masses)
        self.sim.set_model_variants(variants)
        self.scan = FootHeightScan(height_layers(terrain, self.device))
        self.visibility = FeatureVisibility(terrain, self.num_envs, seed=cfg.seed, device=self.device)
        grid = terrain.true
        self.terrain_bounds = (
            torch.tensor(grid.origin, device=self.device),
            torch.tensor(grid.origin, device=self.device) + torch.tensor(grid.size, device=self.device),
        )
        self.spawn_points = torch.as_tensor(self.training_terrain.spawn_points, dtype=torch.float32, device=self.device)
        self.curriculum = TerrainCurriculum(
            self.num_envs,
            cfg.terrain.num_rows,
            self.spawn_points.shape[1],
            cfg.terrain.tile_size,
            cfg.max_init_level,
            self.gen,
            self.device,
            enabled=cfg.curriculum and cfg.fixed_level is None,
        )
        if cfg.fixed_level is not None:
            self.curriculum.levels[:] = cfg.fixed_level
        self.pit_starts = None
        if cfg.pit_starts.share > 0:
            self.pit_starts = PitEdgeStarts(self.training_terrain, cfg.pit_starts, cfg.seed, self.device)
        self.started_on_rim = torch.zeros(self.num_envs, dtype=torch.bool, device=self.device)
        self.rim_pit = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)  # rim/walk-in pit (id)
        self.pit_walk_ins = None
        if cfg.pit_walk_ins.share > 0:
            candidates = cfg.pit_walk_ins.candidates()
            self.pit_walk_ins = PitEdgeStarts(self.training_terrain, candidates, cfg.seed, self.device)
        self.started_walk_in = torch.zeros(self.num_envs, dtype=torch.bool, device=self.device)
        self.walk_in_dir_w = torch.zeros(self.num_envs, 2, device=self.device)  # unit vector toward its pit
        self.walk_in_speed = torch.zeros(self.num_envs, device=self.device)
        self.walk_in_steps_left = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
        self.back_out_speed = torch.zeros(self.num_envs, device=self.device)
        self.back_out_steps_left = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
        episode_s = cfg.pit_walk_ins.episode_s
        self.walk_in_max_steps = None if episode_s is None else math.ceil(episode_s / self.step_dt)

        # Buffers read by the MDP terms.
        self.default_joint_pos = torch.tensor(DEFAULT_JOINT_POS, dtype=torch.float32, device=self.device)
        self.joint_limits = torch.tensor(model.jnt_range[1:], dtype=torch.float32, device=self.device)
        self.actions = torch.zeros(self.num_envs, self.num_actions, device=self.device)
        self.prev_actions = torch.zeros_like(self.actions)
        self.prev_joint_vel = torch.zeros(self.num_envs, self.num_actions, device=self.device)
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
        self.terminated = torch.zeros(self.num_envs, dtype=torch.bool, device=self.device)
        self.spawn_xy = torch.zeros(self.num_envs, 2, device=self.device)
        self.commanded_distance = torch.zeros(self.num_envs, device=self.device)
        self.push_timer = torch.zeros(self.num_envs, device=self.device)
        self.command = VelocityCommand(cfg.commands, self.num_envs, self.device, self.gen)
        self.state = self.sim.state
        self._reset_envs(torch.arange(self.num_envs, device=self.device))

        # Managers (built on a valid state, so term dimensions can be probed).
        self.actor_obs = ObservationGroup("actor", cfg.actor_obs, self)
        self.critic_obs = ObservationGroup("critic", cfg.critic_obs, self, add_noise=False)
        reserved = {"actor", "critic"} & set(cfg.extra_obs)
        if reserved:
            raise ValueError(f"LocomotionEnvCfg.extra_obs: group names {sorted(reserved)} are taken")
        self.extra_obs = {k: ObservationGroup(k, terms, self, add_noise=False) for k, terms in cfg.extra_obs.items()}
        self.rewards = RewardManager(cfg.rewards, self, self.step_dt, cfg.clip_negative_reward)
        self.extras: dict = {"log": {}}
        if verbose:
            print(self.actor_obs.table(), self.critic_obs.table(), self.rewards.table(), sep="\n")

    # ------------------------------------------------------------------ VecEnv
    @property
    def base_yaw(self) -> torch.Tensor:
        return yaw_from_quat(self.state.base_quat_w)

    def base_ground(self, xy: torch.Tensor) -> torch.Tensor:
        """Height [N, M] of the base terrain (pits filled, obstacles removed) under world points ``xy`` [N, M, 2]."""
        return self.scan.heights.sample_base(xy)

    def get_observations(self) -> TensorDict:
        groups = {"actor": self.actor_obs.compute(self), "critic": self.critic_obs.compute(self)}
        groups.update({k: group.compute(self) for k, group in self.extra_obs.items()})
        return TensorDict(
            groups,
            batch_size=[self.num_envs],
            device=self.device,
        )

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        self.prev_actions = self.actions
        self.prev_joint_vel = self.state.joint_vel
        self.actions = actions.to(self.device).clamp(-self.cfg.action_clip, self.cfg.action_clip)
        targets = self.default_joint_pos + self.cfg.action_scale * self.actions
        self.state = self.sim.step(targets, self.cfg.decimation)
        self.episode_length_buf += 1
        self.commanded_distance += self.command.value[:, :2].norm(dim=1) * self.step_dt
        self.command.update(self.step_dt, self.base_yaw)
        self._hold_walk_in_commands()
        self._push()

        self.termination_reasons, self.terminated = evaluate_terminations(self.cfg.terminations, self)
        time_outs = self.episode_length_buf >= self.max_episode_length
        if self.walk_in_max_steps is not None:
            time_outs |= self.started_walk_in & (self.episode_length_buf >= self.walk_in_max_steps)
        rewards = self.rewards.compute(self)
        dones = self.terminated | time_outs
        self.extras = {"time_outs": time_outs, "log": {}}
        done_ids = torch.nonzero(dones).flatten()
        if len(done_ids):
            self.extras["log"] = self._episode_log(done_ids)
            self._reset_envs(done_ids)
        return self.get_observations(), rewards, dones, self.extras

    # ------------------------------------------------------------------ resets
    def _episode_log(self, env_ids: torch.Tensor) -> dict[str, float]:
        distance = (self.state.base_pos_w[env_ids, :2] - self.spawn_xy[env_ids]).norm(dim=1)
        walk_in = self.started_walk_in[env_ids]  # told to walk into a pit: says nothing about the level
        self.curriculum.update(env_ids[~walk_in], distance[~walk_in], self.commanded_distance[env_ids][~walk_in])
        log = self.rewards.reset(env_ids, self.episode_length_buf[env_ids].float() * self.step_dt)
        log["Curriculum/terrain_level"] = float(self.curriculum.levels.float().mean())
        log["Episode_Termination/failure"] = float(self.terminated[env_ids].float().mean())
        rim = self.started_on_rim[env_ids]
        if rim.any():
            log["Episode_Termination/failure_after_rim_start"] = float(self.terminated[env_ids][rim].float().mean())
        if walk_in.any():
            log["Episode_Termination/failure_after_walk_in"] = float(self.terminated[env_ids][walk_in].float().mean())
        return log

    def _reset_envs(self, env_ids: torch.Tensor) -> None:
        n = len(env_ids)
        levels, types = self.curriculum.levels[env_ids], self.curriculum.types[env_ids]
        choice = torch.randint(0, self.spawn_points.shape[2], (n,), generator=self.gen, device=self.device)
        spawn = self.spawn_points[levels, types, choice]
        on_rim = torch.zeros(n, dtype=torch.bool, device=self.device)
        if self.pit_starts is not None:
            on_rim, rim, pit = self.pit_starts.draw(levels, types, self.gen)
            spawn = torch.where(on_rim[:, None], rim, spawn)
        yaw = (2 * torch.rand(n, generator=self.gen, device=self.device) - 1) * math.pi
        walk_in = torch.zeros(n, dtype=torch.bool, device=self.device)
        if self.pit_walk_ins is not None:
            walk_in, start, walk_pit = self.pit_walk_ins.draw(levels, types, self.gen)
            walk_in &= ~on_rim
            spawn = torch.where(walk_in[:, None], start, spawn)
            pit = walk_pit if self.pit_starts is None else torch.where(walk_in, walk_pit, pit)
            yaw = torch.where(walk_in, self._face_walk_in_pit(env_ids, spawn, walk_pit, walk_in), yaw)
        pos = spawn.clone()
        pos[:, 2] += STAND_BASE_HEIGHT + 0.05
        low, high = self.cfg.reset_joint_scale
        scale = low + (high - low) * torch.rand(n, self.num_actions, generator=self.gen, device=self.device)
        joints = self.default_joint_pos * scale
        v = self.cfg.reset_base_velocity
        lin = v * (2 * torch.rand(n, 3, generator=self.gen, device=self.device) - 1)
        ang = v * (2 * torch.rand(n, 3, generator=self.gen, device=self.device) - 1)
        self.sim.reset(env_ids, pos, quat_from_yaw(yaw), joints, root_lin_vel=lin, root_ang_vel=ang)
        variant = torch.randint(0, len(self.variant_table), (n,), generator=self.gen, device=self.device)
        self.sim.assign_model_variant(env_ids, variant)
        self.state = self.sim.state
        self.visibility.resample(env_ids, self.cfg.visibility)
        hidden = on_rim | walk_in
        if hidden.any():
            self.visibility.visible[env_ids[hidden], pit[hidden]] = False  # the pit it stands at (walks to) is unseen
        self.started_on_rim[env_ids] = on_rim
        self.started_walk_in[env_ids] = walk_in
        if self.pit_starts is not None or self.pit_walk_ins is not None:
            self.rim_pit[env_ids] = pit
        self.command.resample(env_ids)
        self.walk_in_steps_left[env_ids] = torch.where(walk_in, round(self.cfg.pit_walk_ins.hold_s / self.step_dt), 0)
        self.back_out_steps_left[env_ids] = 0
        if walk_in.any():
            fresh = torch.zeros(self.num_envs, dtype=torch.bool, device=self.device)
            fresh[env_ids] = walk_in
            self.command.point(fresh, self.walk_in_dir_w, self.walk_in_speed, self.base_yaw)
        self.spawn_xy[env_ids] = spawn[:, :2]
        self.commanded_distance[env_ids] = 0.0
        self.episode_length_buf[env_ids] = 0
        self.actions[env_ids] = 0.0
        self.prev_actions[env_ids] = 0.0
        self.push_timer[env_ids] = self.cfg.push_interval_s
        if hasattr(self, "actor_obs"):
            for group in (self.actor_obs, self.critic_obs, *self.extra_obs.values()):
                group.reset(env_ids)

    def _face_walk_in_pit(
        self, env_ids: torch.Tensor, spawn: torch.Tensor, pit: torch.Tensor, walk_in: torch.Tensor
    ) -> torch.Tensor:
        """Start yaw [n] facing each walk-in pit's centre (with noise); store direction and speed."""
        walk = self.cfg.pit_walk_ins
        offset = self.pit_walk_ins.pit_centres[pit] - spawn[:, :2]
        direction = offset / offset.norm(dim=1, keepdim=True).clamp_min(1e-6)
        n = len(env_ids)
        noise = walk.yaw_noise * (2 * torch.rand(n, generator=self.gen, device=self.device) - 1)
        low, high = walk.speed
        speed = low + (high - low) * torch.rand(n, generator=self.gen, device=self.device)
        low, high = walk.back_out_speed
        back = low + (high - low) * torch.rand(n, generator=self.gen, device=self.device)
        self.walk_in_dir_w[env_ids] = torch.where(walk_in[:, None], direction, 0.0)
        self.walk_in_speed[env_ids] = torch.where(walk_in, speed, 0.0)
        self.back_out_speed[env_ids] = torch.where(walk_in, back, 0.0)
        return torch.atan2(direction[:, 1], direction[:, 0]) + noise

    def _hold_walk_in_commands(self) -> None:
        """Walk-in envs keep commanding their pit's direction for ``hold_s``, then (``back_out_s``)
        the opposite direction; then a regular command."""
        holding, backing = self.walk_in_steps_left > 0, self.back_out_steps_left > 0
        if not (holding | backing).any():
            return
        self.walk_in_steps_left -= holding.long()
        self.back_out_steps_left -= backing.long()
        walked_in = holding & (self.walk_in_steps_left == 0)
        finished = backing & (self.back_out_steps_left == 0)
        back_out_steps = round(self.cfg.pit_walk_ins.back_out_s / self.step_dt)
        if back_out_steps > 0:
            self.back_out_steps_left[walked_in] = back_out_steps
        else:
            finished |= walked_in
        away = self.back_out_steps_left > 0
        direction = torch.where(away[:, None], -self.walk_in_dir_w, self.walk_in_dir_w)
        speed = torch.where(away, self.back_out_speed, self.walk_in_speed)
        self.command.point(away | (self.walk_in_steps_left > 0), direction, speed, self.base_yaw)
        self.command.resample(torch.nonzero(finished).flatten())

    def _push(self) -> None:
        self.push_timer -= self.step_dt
        ids = torch.nonzero(self.push_timer <= 0).flatten()
        if len(ids) == 0 or self.cfg.push_velocity <= 0:
            return
        self.push_timer[ids] = self.cfg.push_interval_s
        lin = self.state.base_lin_vel_w[ids].clone()
        lin[:, :2] = self.cfg.push_velocity * (2 * torch.rand(len(ids), 2, generator=self.gen, device=self.device) - 1)
        self.sim.write_root_velocity(ids, lin, self.state.base_ang_vel_w[ids])

    # ------------------------------------------------------------------ checkpoint state
    def state_dict(self) -> dict:
        return {"curriculum": self.curriculum.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        """Restore the curriculum and respawn every robot on its restored tile (see
        ``NavigationEnv.load_state_dict``)."""
        self.curriculum.load_state_dict(state["curriculum"])
        self._reset_envs(torch.arange(self.num_envs, device=self.device))
