"""Physics domain randomisation as a small pool of model variants.

``mujoco.rollout`` takes one ``MjModel`` per env, so per-env friction and base
mass are a per-env choice among a few pre-built variants: no per-step cost.
"""

from __future__ import annotations

import copy
import itertools
from collections.abc import Sequence

import mujoco
import numpy as np


def model_variants(
    model: mujoco.MjModel, frictions: Sequence[float], added_base_masses: Sequence[float]
) -> tuple[list[mujoco.MjModel], np.ndarray]:
    """One variant per (friction, added base mass) pair, and the [V, 2] table of their values.

    Friction sets the sliding coefficient of every geom (MuJoCo takes the max of the
    two geoms in contact); the added mass sits at the base COM, with the base
    inertia scaled in proportion.
    """
    base = model.body("base").id
    variants, table = [], []
    for friction, added in itertools.product(frictions, added_base_masses):
        if friction <= 0 or model.body_mass[base] + added <= 0:
            raise ValueError(f"invalid variant: friction {friction}, added base mass {added} kg")
        variant = copy.copy(model)
        variant.geom_friction[:, 0] = friction
        scale = (model.body_mass[base] + added) / model.body_mass[base]
        variant.body_mass[base] *= scale
        variant.body_inertia[base] *= scale
        mujoco.mj_setConst(variant, mujoco.MjData(variant))
        variants.append(variant)
        table.append((friction, added))
    return variants, np.array(table)
