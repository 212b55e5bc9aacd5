"""Indices into ``SimState.contact_force_w`` (order ``resnav.robot.CONTACT_BODIES``)."""

from __future__ import annotations

from resnav.robot import CONTACT_BODIES

BASE_ID = CONTACT_BODIES.index("base")
THIGH_IDS = [i for i, b in enumerate(CONTACT_BODIES) if b.endswith("_THIGH")]
SHANK_IDS = [i for i, b in enumerate(CONTACT_BODIES) if b.endswith("_SHANK")]
FOOT_IDS = [i for i, b in enumerate(CONTACT_BODIES) if b.endswith("_FOOT")]
LEG_COLLISION_IDS = THIGH_IDS + SHANK_IDS
