"""Reward terms of the navigation env (paper Sec. III-E): ``f(env) -> Tensor[N]``.

The reward manager multiplies each term by ``weight * dt`` (dt = 0.1 s at 10 Hz). Three kinds:

- task terms, ``c1 / (1 + |e / c2|^2)`` received only in the last ``window_s`` seconds
  (``T - t < T_r``), divided by ``window_s``: a config weight is the reward of spending the
  whole window at zero error, independent of T_r and of the policy rate;
- event terms return ``events / dt``: their weight is the reward per event (per 0.1 s step);
- regularizers are rates: their weight is the reward per second per unit of the term;
- ``TargetProgress``, not in the paper, is shaping: its weight is the reward per metre of
  approach (see its docstring).
"""

from __future__ import annotations

import torch

from resnav.envs.mdp.contacts import BASE_ID, THIGH_IDS
from resnav.utils.rotations import wrap_angle


def target_distance(env) -> torch.Tensor:
    """Planar distance [m] from the base to the target: [N]."""
    return (env.target_pos_w[:, :2] - env.state.base_pos_w[:, :2]).norm(dim=1)


def _window(env, window_s: float) -> torch.Tensor:
    """``1 / window_s`` in the last ``window_s`` seconds of the episode, else 0."""
    return (env.time_left < window_s - 1e-6).float() / window_s


def _bell(error: torch.Tensor, scale: float) -> torch.Tensor:
    return 1.0 / (1.0 + (error / scale).square())


# ---------------------------------------------------------------------------- task terms
def position_tracking(env, std: float, window_s: float) -> torch.Tensor:
    """Distance to the target, in the last ``window_s`` seconds (tight: small std; soft: large)."""
    return _window(env, window_s) * _bell(target_distance(env), std)


def heading_tracking(env, std: float, window_s: float, max_distance: float) -> torch.Tensor:
    """Yaw error to the target heading, in the last seconds and within ``max_distance`` of the target."""
    near = (target_distance(env) < max_distance).float()
    error = wrap_angle(env.target_yaw - env.base_yaw).abs()
    return _window(env, window_s) * near * _bell(error, std)


def stand_still(env, std: float, window_s: float, max_distance: float) -> torch.Tensor:
    """Planar base speed, in the last seconds and within ``max_distance`` of the target."""
    near = (target_distance(env) < max_distance).float()
    speed = env.state.base_lin_vel_b[:, :2].norm(dim=1)
    return _window(env, window_s) * near * _bell(speed, std)


# ---------------------------------------------------------------------------- events
def termination(env) -> torch.Tensor:
    """1 per step that ends in a fall (not a timeout)."""
    return env.terminated.float() / env.step_dt


def base_collision(env, threshold: float = 1.0) -> torch.Tensor:
    """1 per navigation step (0.1 s) in which the base touched anything."""
    return (env.contact_peak[:, BASE_ID] > threshold).float() / env.step_dt


def thigh_collision(env, threshold: float = 1.0) -> torch.Tensor:
    """Number of thighs that touched anything during the step."""
    return (env.contact_peak[:, THIGH_IDS] > threshold).float().sum(dim=1) / env.step_dt


def time_penalty(env, radius: float) -> torch.Tensor:
    """1 per second while the base is farther than ``radius`` from the target."""
    return (target_distance(env) > radius).float()


# ---------------------------------------------------------------------------- shaping
class TargetProgress:
    """Planar approach to the target per second, ``(d_prev - d) / dt``: not a term of the paper.

    Potential-based shaping with the potential -d (Ng et al. 1999, with gamma ~ 1) leaves the
    optimal policy unchanged but gives a direction long before the final window pays; this
    project adds it so that PPO learns within a 2-core CPU budget. Weight 0 restores the
    paper's reward. The first step of an episode (no previous distance) pays nothing.
    """

    def __init__(self, env) -> None:
        self.previous = torch.full((env.num_envs,), float("nan"), device=env.device)

    def __call__(self, env) -> torch.Tensor:
        distance = target_distance(env)
        progress = torch.nan_to_num(self.previous - distance, nan=0.0)
        self.previous = distance
        return progress / env.step_dt

    def reset(self, env_ids: torch.Tensor) -> None:
        self.previous[env_ids] = float("nan")


# ---------------------------------------------------------------------------- regularizers
def energy(env) -> torch.Tensor:
    """Mechanical power sum |tau * qd| [W], averaged over the step's locomotion steps."""
    return env.mean_power


def action_rate(env) -> torch.Tensor:
    return (env.actions - env.prev_actions).square().sum(dim=1)


def action_magnitude(env) -> torch.Tensor:
    return env.actions.square().sum(dim=1)


def locomotion_tracking_error(env) -> torch.Tensor:
    """Squared error between the command and the base twist (vx, vy, wz), averaged over the step."""
    return env.mean_tracking_error


def overspeed(env) -> torch.Tensor:
    """Squared excess of the commanded planar speed over the episode's limit v_bar."""
    return (env.actions[:, :2].norm(dim=1) - env.velocity_limit).clamp(min=0).square()


def yaw_rate(env) -> torch.Tensor:
    return env.state.base_ang_vel_b[:, 2].square()


def heading_misalignment(env, min_speed: float = 0.1) -> torch.Tensor:
    """1 - cos(angle between the commanded planar velocity and the base x axis), when moving."""
    v = env.command[:, :2]
    speed = v.norm(dim=1)
    return torch.where(speed > min_speed, 1.0 - v[:, 0] / speed.clamp(min=1e-6), torch.zeros_like(speed))


def small_command(env, min_speed: float, radius: float) -> torch.Tensor:
    """How far the commanded planar speed falls below ``min_speed`` (in [0, 1]) while far from the target."""
    far = (target_distance(env) > radius).float()
    return far * (1.0 - env.command[:, :2].norm(dim=1) / min_speed).clamp(min=0)
