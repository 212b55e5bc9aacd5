"""resnav: resilient legged local navigation (ANYmal C, MuJoCo, rsl-rl PPO)."""

import os

# Offscreen rendering needs MuJoCo's GL backend chosen before mujoco is first imported;
# EGL (Mesa) works headless. A user's own MUJOCO_GL wins.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
