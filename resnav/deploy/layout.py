"""What an exported policy expects: observation layout, rates and robot conventions.

The layout travels inside the ONNX file (``metadata_props["resnav"]``, one JSON object), so a
robot-side node reads the exact term order, widths and scales of the policy it runs, including
the terms a setting zeroes (scale 0, e.g. NoPro's joint states).
"""

from __future__ import annotations

import inspect
import json
from dataclasses import asdict, dataclass, field
from importlib import metadata as importlib_metadata
from typing import Any

from resnav.robot import DEFAULT_JOINT_POS, FOOT_SITES, JOINT_NAMES
from resnav.terrain import POLICY_MAP
from resnav.terrain.height_scan import RING_POINTS, RING_RADII

METADATA_KEY = "resnav"
FORMAT_VERSION = 1


@dataclass(frozen=True)
class TermSpec:
    """One observation term: ``clip(func(**params) * scale)``, ``dim`` values wide."""

    name: str  # the key in the env's group config, e.g. "joint_torque_history"
    func: str  # the term function, e.g. "joint_torque_history" (``resnav.envs.mdp``)
    dim: int
    scale: float = 1.0
    clip: float | None = None
    params: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Rates:
    """Loop periods [s] and history lengths the observation was trained with."""

    nav_dt: float = 0.1  # navigation policy (10 Hz)
    loco_dt: float = 0.02  # locomotion policy (50 Hz): spacing of the acceleration history
    physics_dt: float = 0.005  # physics (200 Hz): spacing of the torque history
    acc_frames: int = 5
    torque_frames: int = 8


@dataclass(frozen=True)
class PolicyMetadata:
    """Everything a runtime needs besides the weights; ``to_json``/``from_json`` round-trip."""

    setting: str
    groups: dict[str, list[TermSpec]]  # actor groups in input order
    rates: Rates = field(default_factory=Rates)
    recurrent: bool = True
    state_shape: tuple[int, ...] = (1, 1, 256)  # LSTM (layers, batch, hidden) of h and c
    action_names: tuple[str, ...] = ("vx", "vy", "wz")
    action_clip: float = 5.0  # the env clips the action to +-this; the clipped action is observed
    max_yaw_rate: float = 1.0  # [rad/s] the env's clip of wz before the locomotion policy
    min_planar_speed: float = 0.2  # [m/s] planar commands below it are zeroed (the locomotion deadband)
    planar_speed_floor: float = 0.0  # [m/s] planar commands from the deadband up to it are raised to it
    joint_names: tuple[str, ...] = JOINT_NAMES
    default_joint_pos: tuple[float, ...] = tuple(float(q) for q in DEFAULT_JOINT_POS)
    foot_names: tuple[str, ...] = FOOT_SITES
    scan_ring_points: tuple[int, ...] = RING_POINTS
    scan_ring_radii: tuple[float, ...] = RING_RADII
    map_cells: int = POLICY_MAP.cells
    map_cell_size: float = POLICY_MAP.cell_size
    checkpoint: str = ""
    iteration: int = -1
    resnav_version: str = field(default_factory=lambda: _package_version())
    format_version: int = FORMAT_VERSION

    def group_dims(self) -> dict[str, int]:
        return {g: sum(t.dim for t in terms) for g, terms in self.groups.items()}

    def to_json(self) -> str:
        return json.dumps(asdict(self))  # key order is the input order

    @classmethod
    def from_json(cls, text: str) -> PolicyMetadata:
        raw = json.loads(text)
        if raw.get("format_version") != FORMAT_VERSION:
            found = raw.get("format_version")
            raise ValueError(f"policy metadata format {found!r}; this resnav reads format {FORMAT_VERSION}")
        raw["groups"] = {g: [TermSpec(**t) for t in terms] for g, terms in raw["groups"].items()}
        raw["rates"] = Rates(**raw["rates"])
        for key in ("state_shape", "action_names", "joint_names", "default_joint_pos", "foot_names"):
            raw[key] = tuple(raw[key])
        raw["scan_ring_points"], raw["scan_ring_radii"] = tuple(raw["scan_ring_points"]), tuple(raw["scan_ring_radii"])
        return cls(**raw)


def _package_version() -> str:
    try:
        return importlib_metadata.version("resnav")
    except importlib_metadata.PackageNotFoundError:
        return "unknown"


def _resolved_params(func: Any, params: dict[str, Any]) -> dict[str, Any]:
    """``params`` plus the function's defaults (e.g. the scan's clip), without ``env``."""
    target = func.__call__ if inspect.isclass(func) else func
    bound = inspect.signature(target).bind_partial(**params)
    bound.apply_defaults()
    return {k: v for k, v in bound.arguments.items() if k not in ("env", "self")}


def _term_spec(name: str, cfg: Any, dim: int) -> TermSpec:
    """The ``TermSpec`` of an ``ObsTerm`` config that is ``dim`` values wide."""
    params = _resolved_params(cfg.func, cfg.params)
    return TermSpec(name, cfg.func.__name__, dim, float(cfg.scale), cfg.clip, params)


def observation_layout(env: Any, groups: tuple[str, ...] | list[str]) -> dict[str, list[TermSpec]]:
    """The term layout of ``groups`` as ``env`` (a ``NavigationEnv``) computes them."""
    layout = {}
    for g in groups:
        group = env.obs_groups[g]
        layout[g] = [_term_spec(name, cfg, group.dims[name]) for name, cfg in group.cfgs.items()]
    return layout


def term_dim(func: str, rates: Rates, map_cells: int = POLICY_MAP.cells) -> int:
    """Width of an actor term, known without an env (``observation_layout`` probes the env's)."""
    dims = {
        "foot_scan": len(FOOT_SITES) * sum(RING_POINTS),
        "base_lin_vel": 3,
        "base_ang_vel": 3,
        "base_acc_history": 3 * rates.acc_frames,
        "projected_gravity": 3,
        "joint_pos_rel": len(JOINT_NAMES),
        "joint_vel": len(JOINT_NAMES),
        "joint_torque_history": len(JOINT_NAMES) * rates.torque_frames,
        "traversability_map": map_cells * map_cells,
        "last_nav_action": 3,
        "target_position_b": 2,
        "target_heading_b": 2,
        "time_left": 1,
        "velocity_limit": 1,
    }
    if func not in dims:
        raise ValueError(f"no deployable observation term {func!r}; known: {sorted(dims)}")
    return dims[func]


def config_metadata(setting: str, env_cfg: Any, state_shape: tuple[int, ...], recurrent: bool) -> PolicyMetadata:
    """``env_metadata`` from a ``NavigationEnvCfg`` alone (no env built; widths from ``term_dim``)."""
    from resnav.envs.navigation import ACC_FRAMES, TORQUE_FRAMES

    physics_dt = float(env_cfg.physics.timestep)
    loco_dt = physics_dt * env_cfg.loco_decimation
    rates = Rates(loco_dt * env_cfg.nav_decimation, loco_dt, physics_dt, ACC_FRAMES, TORQUE_FRAMES)
    groups = {
        g: [_term_spec(name, t, term_dim(t.func.__name__, rates)) for name, t in env_cfg.observations[g].items()]
        for g in env_cfg.actor_groups
    }
    return PolicyMetadata(
        setting=setting,
        groups=groups,
        rates=rates,
        recurrent=recurrent,
        state_shape=tuple(state_shape),
        action_clip=float(env_cfg.action_clip),
        max_yaw_rate=float(env_cfg.max_yaw_rate),
    )


def env_metadata(env: Any, setting: str, state_shape: tuple[int, ...], recurrent: bool, **extra: Any) -> PolicyMetadata:
    """The ``PolicyMetadata`` of a policy trained on ``env`` (rates, clips, actor layout)."""
    cfg = env.cfg
    rates = Rates(
        nav_dt=float(env.step_dt),
        loco_dt=float(env.loco_dt),
        physics_dt=float(cfg.physics.timestep),
        acc_frames=int(env.acc_history.shape[1]),
        torque_frames=int(env.torque_history.shape[1]),
    )
    return PolicyMetadata(
        setting=setting,
        groups=observation_layout(env, cfg.actor_groups),
        rates=rates,
        recurrent=recurrent,
        state_shape=tuple(state_shape),
        action_clip=float(cfg.action_clip),
        max_yaw_rate=float(cfg.max_yaw_rate),
        min_planar_speed=float(cfg.min_planar_speed),
        planar_speed_floor=float(cfg.planar_speed_floor),
        **extra,
    )
