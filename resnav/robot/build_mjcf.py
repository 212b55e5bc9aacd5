"""Generate ``anymal_c.xml`` from the published ANYmal C numbers.

The MJCF is written from the numeric tables below (ANYbotics' URDF
``anymal_c_simple_description``: merged link masses, COMs and inertias,
joint offsets and limits, primitive collision shapes). Numbers are given for
the left-front leg; the other legs mirror x (hind) and y (right).

Run ``python -m resnav.robot.build_mjcf`` to rewrite the XML after editing a
number; a test checks that the shipped XML is up to date.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

XML_PATH = Path(__file__).with_name("anymal_c.xml")

LEGS = ("LF", "RF", "LH", "RH")
JOINTS_PER_LEG = ("HAA", "HFE", "KFE")

# Default standing pose (legged_gym / Isaac Lab): HAA 0, HFE +-0.4, KFE -+0.8.
DEFAULT_HFE = {"LF": 0.4, "RF": 0.4, "LH": -0.4, "RH": -0.4}
DEFAULT_KFE = {"LF": -0.8, "RF": -0.8, "LH": 0.8, "RH": 0.8}
STAND_BASE_HEIGHT = 0.56  # keyframe base height [m]; the robot settles at about 0.55 m

# ---- kinematics (LF; metres) -------------------------------------------------
BASE_TO_HAA = (0.2999, 0.104, 0.0)
HAA_TO_HFE = (0.0599, 0.08381, 0.0)
HFE_TO_KFE = (0.0, 0.1003, -0.285)
KFE_TO_FOOT = (0.08795, 0.01305, -0.33797)
FOOT_SPHERE_OFFSET_Z = 0.0225
FOOT_RADIUS = 0.03
HAA_RANGE_LEFT = (-0.72, 0.49)
HFE_KFE_RANGE = (-9.42478, 9.42478)

# ---- merged mass properties: mass, COM, (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) -------
BASE_INERTIAL = (26.373, (-0.01779, -0.00018, 0.00850), (0.21671, 1.78516, 1.83370, 0.00922, 0.05893, -0.00016))
HIP_INERTIAL = (2.781, (0.05666, 0.01739, -0.00046), (0.003296, 0.004938, 0.005833, -4.45e-5, -9.79e-5, 1.358e-4))
THIGH_INERTIAL = (
    3.071,
    (-0.00005, 0.03082, -0.24570),
    (0.029904, 0.029564, 0.004861, -4.43e-5, -9.45e-5, 0.004142),
)
SHANK_INERTIAL = (
    0.58842,
    (0.06125, 0.00546, -0.08066),
    (0.008810, 0.010161, 0.001550, 5.36e-5, 0.001819, -2.27e-5),
)

# ---- actuation defaults (legged_gym PD fallback) ---------------------------------
KP, KD, TORQUE_LIMIT = 80.0, 2.0, 80.0

# Collision bits: robot geoms collide with the world (terrain, props), not with each other.
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 2, 1
WORLD_CONTYPE, WORLD_CONAFFINITY = 1, 2


@dataclass(frozen=True)
class Mirror:
    """Sign flips of a leg relative to LF."""

    sx: int
    sy: int

    def vec(self, v: tuple[float, float, float]) -> tuple[float, float, float]:
        return (self.sx * v[0], self.sy * v[1], v[2])

    def inertia(self, i: tuple[float, ...]) -> tuple[float, ...]:
        ixx, iyy, izz, ixy, ixz, iyz = i
        return (ixx, iyy, izz, self.sx * self.sy * ixy, self.sx * ixz, self.sy * iyz)


MIRRORS = {"LF": Mirror(1, 1), "RF": Mirror(1, -1), "LH": Mirror(-1, 1), "RH": Mirror(-1, -1)}


def _f(values: tuple[float, ...]) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _inertial(spec: tuple, m: Mirror) -> str:
    mass, com, inertia = spec
    return f'<inertial mass="{mass}" pos="{_f(m.vec(com))}" fullinertia="{_f(m.inertia(inertia))}"/>'


def _cyl_y(name: str, pos: tuple[float, float, float], radius: float, length: float) -> str:
    return (
        f'<geom name="{name}" type="cylinder" size="{radius} {length / 2:.6g}" pos="{_f(pos)}" '
        'zaxis="0 1 0" class="collision"/>'
    )


def _box(name: str, pos: tuple[float, float, float], full: tuple[float, float, float]) -> str:
    half = tuple(s / 2 for s in full)
    return f'<geom name="{name}" type="box" size="{_f(half)}" pos="{_f(pos)}" class="collision"/>'


def _leg(leg: str) -> str:
    m = MIRRORS[leg]
    haa_lo, haa_hi = HAA_RANGE_LEFT if m.sy > 0 else (-HAA_RANGE_LEFT[1], -HAA_RANGE_LEFT[0])
    hfe = m.vec(HAA_TO_HFE)
    knee = m.vec(HFE_TO_KFE)
    foot = m.vec(KFE_TO_FOOT)
    sy = m.sy
    return f"""
      <body name="{leg}_HIP" pos="{_f(m.vec(BASE_TO_HAA))}">
        {_inertial(HIP_INERTIAL, m)}
        <joint name="{leg}_HAA" axis="1 0 0" range="{haa_lo} {haa_hi}"/>
        {_cyl_y(f"{leg}_hip_hfe_drive", (hfe[0], hfe[1] - sy * 0.07, 0.0), 0.05, 0.14)}
        <body name="{leg}_THIGH" pos="{_f(hfe)}">
          {_inertial(THIGH_INERTIAL, m)}
          <joint name="{leg}_HFE" axis="0 1 0" range="{_f(HFE_KFE_RANGE)}"/>
          {_cyl_y(f"{leg}_thigh_hfe_cover", (0.0, sy * 0.04, 0.0), 0.065, 0.08)}
          {_box(f"{leg}_thigh_link", (0.0, sy * 0.03, -0.1413), (0.075, 0.06, 0.2826))}
          {_cyl_y(f"{leg}_thigh_kfe_drive", (0.0, knee[1] - sy * 0.07, knee[2]), 0.05, 0.14)}
          <body name="{leg}_SHANK" pos="{_f(knee)}">
            {_inertial(SHANK_INERTIAL, m)}
            <joint name="{leg}_KFE" axis="0 1 0" range="{_f(HFE_KFE_RANGE)}"/>
            {_cyl_y(f"{leg}_shank_kfe_cover", (0.0, sy * 0.02, 0.0), 0.06, 0.04)}
            {_box(f"{leg}_shank_link", (m.sx * 0.0575, sy * 0.02, 0.0), (0.115, 0.04, 0.0675))}
            <geom name="{leg}_shank_tube" type="cylinder" size="0.0175 0.14125"
                  pos="{_f((foot[0], foot[1], foot[2] + 0.169))}" class="collision"/>
            <body name="{leg}_FOOT" pos="{_f(foot)}">
              <site name="{leg}_foot" pos="0 0 0" size="0.01"/>
              <geom name="{leg}_foot" type="sphere" size="{FOOT_RADIUS}" pos="0 0 {FOOT_SPHERE_OFFSET_Z}"
                    class="foot"/>
            </body>
          </body>
        </body>
      </body>"""


def _base_geoms() -> str:
    lines = [_box("base_box", (0, 0, 0), (0.58, 0.14, 0.18))]
    for sx in (1, -1):
        for sy in (1, -1):
            tag = f"{'f' if sx > 0 else 'h'}{'l' if sy > 0 else 'r'}"
            lines.append(
                f'<geom name="base_side_cyl_{tag}" type="cylinder" size="0.09 0.0725" '
                f'pos="{_f((sx * 0.2175, sy * 0.07, 0.0))}" zaxis="1 0 0" class="collision"/>'
            )
            lines.append(
                f'<geom name="base_face_cyl_{tag}" type="cylinder" size="0.09 0.055" '
                f'pos="{_f((sx * 0.4695, sy * 0.07, 0.0))}" zaxis="1 0 0" class="collision"/>'
            )
        lines.append(_box(f"base_face_box_{'f' if sx > 0 else 'h'}", (sx * 0.4695, 0, 0), (0.11, 0.14, 0.18)))
    lines.append('<geom name="base_lidar" type="cylinder" size="0.07 0.06" pos="-0.364 0 0.1335" class="collision"/>')
    return "\n      ".join(lines)


def _sensors() -> str:
    lines = [
        '<framepos name="base_pos" objtype="site" objname="base_frame"/>',
        '<framequat name="base_quat" objtype="site" objname="base_frame"/>',
        '<framelinvel name="base_lin_vel_w" objtype="site" objname="base_frame"/>',
        '<frameangvel name="base_ang_vel_w" objtype="site" objname="base_frame"/>',
        '<velocimeter name="base_lin_vel_b" site="base_frame"/>',
        '<gyro name="imu_gyro" site="imu"/>',
        '<accelerometer name="imu_acc" site="imu"/>',
    ]
    for leg in LEGS:
        lines.append(f'<framepos name="{leg}_foot_pos" objtype="site" objname="{leg}_foot"/>')
    for leg in LEGS:
        for j in JOINTS_PER_LEG:
            lines.append(f'<actuatorfrc name="{leg}_{j}_torque" actuator="{leg}_{j}"/>')
    contact_bodies = ["base"] + [f"{leg}_{part}" for part in ("THIGH", "SHANK", "FOOT") for leg in LEGS]
    for body in contact_bodies:
        lines.append(f'<contact name="{body}_contact" body1="{body}" data="force" reduce="netforce"/>')
    return "\n    ".join(lines)


def build_xml() -> str:
    """Return the MJCF text of ANYmal C."""
    actuators = "\n    ".join(
        f'<position name="{leg}_{j}" joint="{leg}_{j}" class="drive"/>' for leg in LEGS for j in JOINTS_PER_LEG
    )
    stand = []
    for leg in LEGS:
        stand += [0.0, DEFAULT_HFE[leg], DEFAULT_KFE[leg]]
    stand_qpos = _f((0.0, 0.0, STAND_BASE_HEIGHT, 1.0, 0.0, 0.0, 0.0, *stand))
    legs = "".join(_leg(leg) for leg in LEGS)
    base_inertial = _inertial(BASE_INERTIAL, MIRRORS["LF"])
    return f"""<!-- ANYmal C, written for resnav from the published URDF numbers
     (ANYbotics anymal_c_simple_description). Generated by resnav/robot/build_mjcf.py: edit that file. -->
<mujoco model="anymal_c">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <option timestep="0.005" integrator="implicitfast" cone="elliptic" solver="Newton"
          iterations="10" ls_iterations="6" noslip_iterations="3">
    <flag autoreset="disable"/>
  </option>

  <default>
    <joint damping="0" armature="0.01" frictionloss="0"/>
    <geom contype="{ROBOT_CONTYPE}" conaffinity="{ROBOT_CONAFFINITY}" condim="3" friction="1.0 0.005 0.0001"
          rgba="0.9 0.55 0.2 1"/>
    <default class="collision"/>
    <default class="foot">
      <geom rgba="0.15 0.15 0.15 1"/>
    </default>
    <default class="drive">
      <position kp="{KP}" kv="{KD}" forcerange="-{TORQUE_LIMIT} {TORQUE_LIMIT}"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0 0 10" dir="0 0 -1" directional="true"/>
    <body name="base" pos="0 0 {STAND_BASE_HEIGHT}">
      <freejoint name="root"/>
      {base_inertial}
      <site name="base_frame" pos="0 0 0" size="0.01"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      {_base_geoms()}{legs}
    </body>
  </worldbody>

  <actuator>
    {actuators}
  </actuator>

  <sensor>
    {_sensors()}
  </sensor>

  <keyframe>
    <key name="stand" qpos="{stand_qpos}" ctrl="{_f(tuple(stand))}"/>
  </keyframe>
</mujoco>
"""


def main() -> None:
    XML_PATH.write_text(build_xml())
    print(f"wrote {XML_PATH}")


if __name__ == "__main__":
    main()
