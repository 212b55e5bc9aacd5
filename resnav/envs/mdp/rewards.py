"""Reward terms: ``f(env) -> Tensor[N]``, weighted and scaled by dt in the reward manager."""

from __future__ import annotations

import torch

from resnav.envs.mdp import terminations as term
from resnav.envs.mdp.contacts import BASE_ID, FOOT_IDS, LEG_COLLISION_IDS


def track_lin_vel_xy_exp(env, std: float = 0.5) -> torch.Tensor:
    error = (env.command.value[:, :2] - env.state.base_lin_vel_b[:, :2]).square().sum(dim=1)
    return torch.exp(-error / std**2)


def track_ang_vel_z_exp(env, std: float = 0.5) -> torch.Tensor:
    error = (env.command.value[:, 2] - env.state.base_ang_vel_b[:, 2]).square()
    return torch.exp(-error / std**2)


def lin_vel_z_l2(env) -> torch.Tensor:
    return env.state.base_lin_vel_b[:, 2].square()


def ang_vel_xy_l2(env) -> torch.Tensor:
    return env.state.base_ang_vel_b[:, :2].square().sum(dim=1)


def joint_torques_l2(env) -> torch.Tensor:
    """Squared torques, averaged over the substeps of the step."""
    return env.state.joint_torque.square().sum(dim=2).mean(dim=1)


def joint_acc_l2(env) -> torch.Tensor:
    return ((env.state.joint_vel - env.prev_joint_vel) / env.step_dt).square().sum(dim=1)


def action_rate_l2(env) -> torch.Tensor:
    return (env.actions - env.prev_actions).square().sum(dim=1)


def base_contact(env, threshold: float = 1.0) -> torch.Tensor:
    """1 while the base touches anything with more than ``threshold`` newtons."""
    return (env.state.contact_force_w[:, BASE_ID].norm(dim=-1) > threshold).float()


def fall(env) -> torch.Tensor:
    """1 per step that ends in a fall: a termination other than leaving the terrain (not a timeout)."""
    return term.fell(env).float() / env.step_dt


def undesired_contacts(env, threshold: float = 0.1) -> torch.Tensor:
    """Number of thighs and shanks touching anything with more than ``threshold`` newtons."""
    forces = env.state.contact_force_w[:, LEG_COLLISION_IDS].norm(dim=-1)
    return (forces > threshold).float().sum(dim=1)


def joint_pos_limits(env, soft_ratio: float = 0.9) -> torch.Tensor:
    """How far joints go beyond ``soft_ratio`` of their range (the HAA limits matter)."""
    low, high = env.joint_limits[:, 0], env.joint_limits[:, 1]
    mid, half = (low + high) / 2, (high - low) / 2 * soft_ratio
    q = env.state.joint_pos
    return ((mid - half - q).clamp(min=0) + (q - mid - half).clamp(min=0)).sum(dim=1)


class FeetAirTime:
    """legged_gym's air-time reward: sum of (air time - ``target``) at each foot's first touchdown.

    Zero when the commanded planar speed is below ``min_command``, so that standing is not
    pushed into stepping.
    """

    def __init__(self, env, target: float = 0.5, min_command: float = 0.1, threshold: float = 1.0) -> None:
        self.target = target
        self.min_command = min_command
        self.threshold = threshold
        self.air_time = torch.zeros(env.num_envs, len(FOOT_IDS), device=env.device)
        self.was_in_contact = torch.ones(env.num_envs, len(FOOT_IDS), dtype=torch.bool, device=env.device)

    def reset(self, env_ids: torch.Tensor) -> None:
        self.air_time[env_ids] = 0.0
        self.was_in_contact[env_ids] = True

    def __call__(self, env) -> torch.Tensor:
        contact = env.state.contact_force_w[:, FOOT_IDS, 2] > self.threshold
        touchdown = contact & ~self.was_in_contact
        self.air_time += env.step_dt
        reward = ((self.air_time - self.target) * touchdown).sum(dim=1)
        self.air_time *= ~contact
        self.was_in_contact = contact
        moving = env.command.value[:, :2].norm(dim=1) > self.min_command
        return reward * moving
