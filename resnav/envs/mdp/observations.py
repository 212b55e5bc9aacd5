"""Observation terms: ``f(env) -> Tensor[N, D]`` (scales and noise live in the configs)."""

from __future__ import annotations

import torch


def base_lin_vel(env) -> torch.Tensor:
    return env.state.base_lin_vel_b


def base_ang_vel(env) -> torch.Tensor:
    return env.state.base_ang_vel_b


def projected_gravity(env) -> torch.Tensor:
    return env.state.projected_gravity_b


def velocity_command(env) -> torch.Tensor:
    return env.command.value


def joint_pos_rel(env) -> torch.Tensor:
    return env.state.joint_pos - env.default_joint_pos


def joint_vel(env) -> torch.Tensor:
    return env.state.joint_vel


def last_action(env) -> torch.Tensor:
    return env.actions


def foot_scan(env, perceived: bool = True, clip: float = 1.0) -> torch.Tensor:
    """The 208-point foot height scan (terrain minus foot height), clipped to +-``clip`` m.

    ``perceived`` samples what the robot perceives (invisible features missing);
    otherwise the true terrain (for the critic).
    """
    visible = env.visibility.visible if perceived else None
    return env.scan(env.state.foot_pos_w, env.base_yaw, visible).clamp(-clip, clip)
