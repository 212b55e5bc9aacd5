"""ANYmal C: the MJCF written from published numbers, its names and its default pose."""

from resnav.robot.anymal_c import (
    CONTACT_BODIES,
    DEFAULT_JOINT_POS,
    FOOT_SITES,
    JOINT_NAMES,
    LEGS,
    STAND_BASE_HEIGHT,
    TOTAL_MASS,
    XML_PATH,
    RobotConfig,
    robot_spec,
)

__all__ = [
    "CONTACT_BODIES",
    "DEFAULT_JOINT_POS",
    "FOOT_SITES",
    "JOINT_NAMES",
    "LEGS",
    "STAND_BASE_HEIGHT",
    "TOTAL_MASS",
    "XML_PATH",
    "RobotConfig",
    "robot_spec",
]
