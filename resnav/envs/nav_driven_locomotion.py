"""Locomotion fine-tuning under a frozen navigation policy's commands: an rsl-rl ``VecEnv`` at 50 Hz.

Every locomotion fine-tune before this one drew its commands from a distribution (random
velocities, or walk-ins told to go straight at an unseen pit). A navigation policy commands
something else: it slows, turns and backs off as its proprioception tells it that a foot
found no ground. Here the navigation env's robots, training terrain, goals, visibility and falls
are kept, a frozen navigation policy (Ours) sends its command at 10 Hz as in deployment, and the
learning policy is the locomotion policy, which turns that command into joint targets at 50 Hz.
So the gait learns to survive the missteps the navigator actually leads it into, at the speeds
it actually asks for.

Step order (``step``, one locomotion step):
 1. at the start of each navigation step (every ``nav_decimation`` locomotion steps, the same
    phase for all envs): the navigator's observation, its action, the locomotion command (speed
    limit, deadband, speed floor);
 2. the learning policy's action -> joint targets -> ``loco_decimation`` physics steps; histories
    and step statistics as in ``NavigationEnv``;
 3. the navigation clock advances at the end of each navigation step; terminations (the
    navigation env's falls) every locomotion step; locomotion rewards;
 4. finished envs: navigation episode end (success, curriculum), reset, the navigator's memory;
 5. locomotion observation groups (``actor``, ``critic``, ``extra_obs``).

A reset env stands on a zero command until the next navigation step (at most 80 ms). The end of
a navigation episode is a time-out for the locomotion policy, which does not observe the clock.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import torch
import yaml
from tensordict import TensorDict

from resnav.envs.loco_controller import LocomotionView
from resnav.envs.locomotion import default_observations, default_rewards
from resnav.envs.managers import ObservationGroup, ObsTerm, RewardManager, RewTerm, evaluate_terminations
from resnav.envs.navigation import NavigationEnv, NavigationEnvCfg
from resnav.navigators.policy import PolicyNavigator
from resnav.robot import JOINT_NAMES

ENV_STATE_TAG = "nav_driven_locomotion"  # marks the checkpoint env state this env wrote
SHIPPED_NAVIGATOR = Path(__file__).resolve().parents[2] / "checkpoints/navigation/ours/seed_0/model_360.pt"


@dataclass
class NavDrivenLocomotionEnvCfg(NavigationEnvCfg):
    """``NavigationEnvCfg`` (robots, terrain, goals, falls) plus the locomotion task on top of it.

    ``rewards`` (the navigation rewards) are unused: the learner is rewarded by ``loco_rewards``.
    """

    navigator_checkpoint: str = str(SHIPPED_NAVIGATOR)  # an rsl-rl model_<it>.pt with config.yaml next to it
    action_scale: float = 0.5  # joint target = q0 + action_scale * action, as LocomotionEnvCfg
    loco_action_clip: float = 100.0
    actor_obs: dict[str, ObsTerm] = field(default_factory=lambda: default_observations(perceived=True, noise=True))
    critic_obs: dict[str, ObsTerm] = field(default_factory=lambda: default_observations(perceived=False, noise=False))
    extra_obs: dict[str, dict[str, ObsTerm]] = field(default_factory=dict)  # e.g. "anchor" for AnchoredPPO
    loco_rewards: dict[str, RewTerm] = field(default_factory=default_rewards)
    clip_negative_reward: bool = True  # legged_gym's, as LocomotionEnvCfg
    rewards: dict[str, RewTerm] = field(default_factory=dict)


class _LocomotionTaskView(LocomotionView):
    """``LocomotionView`` plus what the locomotion rewards and anchor read: this task's step, previous
    action and joint velocities, and the joint limits; the command is the host's."""

    def __init__(self, host: NavDrivenLocomotionEnv, joint_limits: torch.Tensor) -> None:
        super().__init__(host, host.num_envs, host.device)
        self.command.value = host.command
        self.step_dt = host.loco_dt
        self.joint_limits = joint_limits
        self.prev_actions = torch.zeros_like(self.actions)
        self.prev_joint_vel = torch.zeros_like(self.actions)
        self.started_walk_in = torch.zeros(host.num_envs, dtype=torch.bool, device=host.device)  # none here


def load_frozen_navigator(checkpoint: Path, obs: TensorDict) -> PolicyNavigator:
    """The navigator of an rsl-rl checkpoint, its actor rebuilt from the ``config.yaml`` beside it."""
    if not checkpoint.is_file():
        raise FileNotFoundError(f"navigator_checkpoint: no such file {checkpoint} (expected a model_<it>.pt)")
    config = checkpoint.parent / "config.yaml"
    if not config.is_file():
        raise FileNotFoundError(f"navigator_checkpoint: no config.yaml next to {checkpoint} to rebuild its actor")
    return PolicyNavigator.from_checkpoint(checkpoint, yaml.safe_load(config.read_text())["train"], obs)


class NavDrivenLocomotionEnv(NavigationEnv):
    """N robots on the navigation terrain, commanded by a frozen navigator; the actions are joint targets."""

    def __init__(self, cfg: NavDrivenLocomotionEnvCfg, device: str = "cpu", verbose: bool = True) -> None:
        super().__init__(cfg, device=device, verbose=False)
        self.num_actions = len(JOINT_NAMES)
        self.nav_phase = 0  # locomotion steps done in the current navigation step
        self.loco_steps = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)  # in this episode
        self.navigator = load_frozen_navigator(Path(cfg.navigator_checkpoint), self.obs_buf)
        self.navigator.reset(torch.arange(self.num_envs, device=self.device))
        joint_limits = torch.tensor(self.sim.model.jnt_range[1:], dtype=torch.float32, device=self.device)
        self.task = _LocomotionTaskView(self, joint_limits)
        reserved = {"actor", "critic"} & set(cfg.extra_obs)
        if reserved:
            raise ValueError(f"NavDrivenLocomotionEnvCfg.extra_obs: group names {sorted(reserved)} are taken")
        groups = {"actor": cfg.actor_obs, "critic": cfg.critic_obs, **cfg.extra_obs}
        self.loco_obs = {
            name: ObservationGroup(name, terms, self.task, add_noise=name == "actor") for name, terms in groups.items()
        }
        self.loco_rewards = RewardManager(cfg.loco_rewards, self.task, self.loco_dt, cfg.clip_negative_reward)
        if verbose:
            print(*(g.table() for g in self.loco_obs.values()), self.loco_rewards.table(), sep="\n")

    def get_observations(self) -> TensorDict:
        return TensorDict(
            {name: group.compute(self.task) for name, group in self.loco_obs.items()},
            batch_size=[self.num_envs],
            device=self.device,
        )

    @torch.inference_mode()
    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        if self.nav_phase == 0:
            self._navigate()
        task = self.task
        task.prev_actions = task.actions
        task.prev_joint_vel = self.state.joint_vel
        task.actions = actions.to(self.device).clamp(-self.cfg.loco_action_clip, self.cfg.loco_action_clip)
        targets = self.default_joint_pos + self.cfg.action_scale * task.actions
        self.state = self.sim.step(targets, self.cfg.loco_decimation)
        self._record_locomotion_step()
        self.loco_steps += 1
        self.nav_phase = (self.nav_phase + 1) % self.cfg.nav_decimation
        if self.nav_phase == 0:
            self.episode_length_buf += 1

        self.termination_reasons, self.terminated = evaluate_terminations(self.cfg.terminations, self)
        time_outs = (self.episode_length_buf >= self.goal.episode_steps) & ~self.terminated
        rewards = self.loco_rewards.compute(task)
        dones = self.terminated | time_outs
        self.extras = {"time_outs": time_outs, "log": {}}
        done_ids = torch.nonzero(dones).flatten()
        if len(done_ids):
            seconds = self.loco_steps[done_ids].float() * self.loco_dt  # a reset mid-step has a short first step
            self.extras["log"] = {**self._end_episodes(done_ids), **self.loco_rewards.reset(done_ids, seconds)}
            self._reset_envs(done_ids)
        return self.get_observations(), rewards, dones, self.extras

    def _navigate(self) -> None:
        """Start a navigation step: the frozen navigator's action on its own observation, as the command."""
        groups = self.navigator.actor.obs_groups  # the actor's only: the critic's go unused here
        obs = TensorDict({g: self.obs_groups[g].compute(self) for g in groups}, batch_size=[self.num_envs])
        self.prev_actions = self.actions
        mean = self.navigator.actor(obs, stochastic_output=False)  # as in evaluation
        self.actions = mean.clamp(-self.cfg.action_clip, self.cfg.action_clip)
        self.command = self.locomotion_command(self.actions)
        self.task.command.value = self.command
        self._clear_step_stats()

    def _reset_envs(self, env_ids: torch.Tensor) -> None:
        super()._reset_envs(env_ids)
        if not hasattr(self, "task"):  # the first reset, inside NavigationEnv.__init__
            return
        self.navigator.reset(env_ids)
        self.loco_steps[env_ids] = 0
        self.task.actions[env_ids] = 0.0
        self.task.prev_actions[env_ids] = 0.0
        for group in self.loco_obs.values():
            group.reset(env_ids)

    # ------------------------------------------------------------------ checkpoint state
    def state_dict(self) -> dict:
        return {**super().state_dict(), "env": ENV_STATE_TAG}

    def load_state_dict(self, state: dict) -> None:
        """Restore a run of this env. The state of a ``LocomotionEnv`` checkpoint, the usual start of a
        fine-tune, holds levels of another terrain: it is ignored, and the robots keep their fresh levels."""
        if state.get("env") != ENV_STATE_TAG:
            print("NavDrivenLocomotionEnv: the checkpoint's env state is not this env's; curriculum levels start fresh")
            return
        super().load_state_dict(state)
