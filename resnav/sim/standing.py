"""Joint targets that let the PD servos hold the default standing pose against gravity."""

from __future__ import annotations

import mujoco
import numpy as np

from resnav.robot import DEFAULT_JOINT_POS, FOOT_SITES, RobotConfig, robot_spec
from resnav.robot.build_mjcf import FOOT_RADIUS, FOOT_SPHERE_OFFSET_Z


def standing_joint_targets(robot: RobotConfig | None = None) -> np.ndarray:
    """Default pose plus the gravity feed-forward offset ``tau_static / kp`` [12].

    With kp = 80 a plain default-pose target sags: the knees need about 27 N m
    to carry the robot, i.e. 0.34 rad of servo error, and the robot folds onto
    its thighs. ``tau_static`` is the joint torque of static equilibrium in the
    default pose when the four feet carry the weight with purely vertical
    forces (minimum-norm split that balances force and moments), so the
    servos create no internal lateral forces that the feet would have to hold
    by friction. A trained policy learns the same offset by itself.
    """
    robot = robot or RobotConfig()
    model = robot_spec(robot).compile()
    data = mujoco.MjData(model)
    data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
    data.qpos[7:] = DEFAULT_JOINT_POS
    mujoco.mj_forward(model, data)  # qfrc_bias = gravity at zero velocity

    jacobians, points = [], []
    for site in FOOT_SITES:
        point = data.site(site).xpos + np.array([0.0, 0.0, FOOT_SPHERE_OFFSET_Z - FOOT_RADIUS])
        jacp = np.zeros((3, model.nv))
        mujoco.mj_jac(model, data, jacp, None, point, int(model.site(site).bodyid[0]))
        jacobians.append(jacp[2])  # vertical force only
        points.append(point)
    jac_z = np.stack(jacobians)  # [4, nv]

    # Base rows: vertical forces must balance base z force and the roll/pitch moments.
    base_rows = [2, 3, 4]
    forces, *_ = np.linalg.lstsq(jac_z[:, base_rows].T, data.qfrc_bias[base_rows], rcond=None)
    tau = data.qfrc_bias[6:] - jac_z[:, 6:].T @ forces
    return DEFAULT_JOINT_POS + tau / robot.kp
