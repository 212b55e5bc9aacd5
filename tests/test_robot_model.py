"""The ANYmal C model: mass, kinematics, actuation and configuration."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from resnav.robot import DEFAULT_JOINT_POS, JOINT_NAMES, TOTAL_MASS, XML_PATH, RobotConfig, robot_spec
from resnav.robot.build_mjcf import build_xml


def test_shipped_xml_is_generated_from_the_numbers():
    assert XML_PATH.read_text() == build_xml(), "run `python -m resnav.robot.build_mjcf`"


def test_model_loads_with_published_mass():
    model = mujoco.MjModel.from_xml_path(str(XML_PATH))
    assert model.nu == 12 and model.njnt == 13
    assert abs(model.body_mass.sum() - TOTAL_MASS) / TOTAL_MASS < 0.01


def test_joint_axes_limits_and_order():
    model = mujoco.MjModel.from_xml_path(str(XML_PATH))
    for name in JOINT_NAMES:
        joint = model.joint(name)
        expected_axis = [1, 0, 0] if name.endswith("HAA") else [0, 1, 0]
        np.testing.assert_allclose(joint.axis, expected_axis)
    np.testing.assert_allclose(model.joint("LF_HAA").range, [-0.72, 0.49])
    np.testing.assert_allclose(model.joint("RH_HAA").range, [-0.49, 0.72])
    np.testing.assert_allclose(model.joint("LH_KFE").range, [-3 * math.pi, 3 * math.pi], atol=1e-4)
    assert [model.joint(i).name for i in range(1, 13)] == list(JOINT_NAMES)


def test_default_pose_puts_feet_at_published_positions():
    model = mujoco.MjModel.from_xml_path(str(XML_PATH))
    data = mujoco.MjData(model)
    data.qpos[7:] = DEFAULT_JOINT_POS
    mujoco.mj_kinematics(model, data)
    base = data.body("base").xpos
    for leg, (sx, sy) in {"LF": (1, 1), "RF": (1, -1), "LH": (-1, 1), "RH": (-1, -1)}.items():
        np.testing.assert_allclose(data.site(f"{leg}_foot").xpos - base, [sx * 0.461, sy * 0.301, -0.5395], atol=2e-3)


def test_config_sets_pd_gains_and_torque_limit():
    model = robot_spec(RobotConfig(kp=40.0, kd=5.0, torque_limit=60.0)).compile()
    np.testing.assert_allclose(model.actuator_gainprm[:, 0], 40.0)
    np.testing.assert_allclose(model.actuator_biasprm[:, 1:3], [[-40.0, -5.0]] * 12)
    np.testing.assert_allclose(model.actuator_forcerange, [[-60.0, 60.0]] * 12)


def test_pd_torque_is_clipped_at_the_limit():
    model = robot_spec(RobotConfig()).compile()
    data = mujoco.MjData(model)
    data.qpos[2] = 5.0  # in the air
    data.qpos[7:] = DEFAULT_JOINT_POS
    data.ctrl[:] = DEFAULT_JOINT_POS + 2.0  # 2 rad error: kp * err = 160 N m
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(np.abs(data.actuator_force), 80.0)


def test_bad_config_is_rejected_with_its_name():
    with pytest.raises(ValueError, match="kp"):
        RobotConfig(kp=-1.0)
