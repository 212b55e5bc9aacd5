"""ANYmal C: names, default pose and the configurable MuJoCo spec."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from resnav.robot import build_mjcf as _numbers

XML_PATH = _numbers.XML_PATH
LEGS = _numbers.LEGS
JOINT_NAMES: tuple[str, ...] = tuple(f"{leg}_{j}" for leg in LEGS for j in _numbers.JOINTS_PER_LEG)
FOOT_SITES: tuple[str, ...] = tuple(f"{leg}_foot" for leg in LEGS)
THIGH_BODIES: tuple[str, ...] = tuple(f"{leg}_THIGH" for leg in LEGS)
SHANK_BODIES: tuple[str, ...] = tuple(f"{leg}_SHANK" for leg in LEGS)
FOOT_BODIES: tuple[str, ...] = tuple(f"{leg}_FOOT" for leg in LEGS)
# Bodies with a net-contact-force sensor, in the order of ``SimState.contact_force_w``.
CONTACT_BODIES: tuple[str, ...] = ("base", *THIGH_BODIES, *SHANK_BODIES, *FOOT_BODIES)

DEFAULT_JOINT_POS = np.array(
    [v for leg in LEGS for v in (0.0, _numbers.DEFAULT_HFE[leg], _numbers.DEFAULT_KFE[leg])], dtype=np.float64
)
STAND_BASE_HEIGHT = _numbers.STAND_BASE_HEIGHT
TOTAL_MASS = 52.135  # URDF total [kg]


@dataclass
class RobotConfig:
    """Actuation and contact parameters applied on top of ``anymal_c.xml``.

    The defaults are legged_gym's PD fallback for ANYmal C (kp 80, kd 2,
    torques clipped at 80 N m). ``armature`` is a small reflected rotor inertia
    that keeps the light shanks stable at dt = 5 ms; the URDF has none.
    """

    kp: float = _numbers.KP
    kd: float = _numbers.KD
    torque_limit: float = _numbers.TORQUE_LIMIT
    armature: float = 0.01
    friction: float = 1.0
    self_collision: bool = False

    def __post_init__(self) -> None:
        for name in ("kp", "kd", "torque_limit", "armature", "friction"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"RobotConfig.{name} must be finite and >= 0, got {value}")


def robot_spec(cfg: RobotConfig | None = None) -> mujoco.MjSpec:
    """The ANYmal C spec with ``cfg`` applied; compile it or add a world to it."""
    cfg = cfg or RobotConfig()
    spec = mujoco.MjSpec.from_file(str(XML_PATH))
    for actuator in spec.actuators:
        # Position servo: force = kp (target - q) - kd qd, clipped at the torque limit.
        actuator.gainprm[0] = cfg.kp
        actuator.biasprm[1] = -cfg.kp
        actuator.biasprm[2] = -cfg.kd
        actuator.forcerange = [-cfg.torque_limit, cfg.torque_limit]
    for joint in spec.joints:
        if joint.type == mujoco.mjtJoint.mjJNT_HINGE:
            joint.armature = cfg.armature
    for geom in spec.geoms:
        geom.friction[0] = cfg.friction
        if cfg.self_collision:
            geom.contype, geom.conaffinity = 3, 3
    return spec
