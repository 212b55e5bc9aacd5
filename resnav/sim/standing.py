"""Joint targets that let the PD servos hold the default standing pose against gravity."""

from __future__ import annotations

import mujoco
import numpy as np

from resnav.robot import DEFAULT_JOINT_POS, STAND_BASE_HEIGHT, RobotConfig
from resnav.sim.world import PhysicsConfig, build_world

_STIFF_KP, _STIFF_KD = 5000.0, 100.0


def standing_joint_targets(robot: RobotConfig | None = None, physics: PhysicsConfig | None = None) -> np.ndarray:
    """Default pose plus the gravity feed-forward offset ``tau_static / kp`` [12].

    With kp = 80 a plain default-pose target sags: the knees need about 27 N m
    to carry the robot, i.e. 0.34 rad of servo error, and the robot folds onto
    its thighs. The static torques are read off a stiff-servo copy of the
    robot standing on flat ground, then turned into target offsets for the
    configured gains. A trained policy learns the same offset by itself.
    """
    robot = robot or RobotConfig()
    stiff = RobotConfig(**{**robot.__dict__, "kp": _STIFF_KP, "kd": _STIFF_KD, "torque_limit": 1e4})
    model = build_world(robot=stiff, physics=physics)
    data = mujoco.MjData(model)
    data.qpos[:3] = (0.0, 0.0, STAND_BASE_HEIGHT)
    data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
    data.qpos[7:] = DEFAULT_JOINT_POS
    data.ctrl[:] = DEFAULT_JOINT_POS
    for _ in range(int(2.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    return DEFAULT_JOINT_POS + data.actuator_force / robot.kp
