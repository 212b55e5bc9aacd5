"""Startup events of the navigation env: randomized collision bodies (paper Sec. IV-D).

``mujoco.rollout`` takes one model per env, so, like friction and mass, the base's collision
body is randomized per physics variant: each variant gets its own ``base_box`` footprint, drawn
once, and envs pick a variant at every reset. No per-step cost.
"""

from __future__ import annotations

import mujoco
import numpy as np


def randomize_base_collision(
    variants: list[mujoco.MjModel],
    rng: np.random.Generator,
    half_length: tuple[float, float] = (0.29, 0.45),
    half_width: tuple[float, float] = (0.07, 0.22),
    geom: str = "base_box",
) -> np.ndarray:
    """Give the base's central collision box of each variant a random footprint, in place.

    The default box (0.58 x 0.14 m) lies inside the base's side cylinders; the drawn ones reach
    up to 0.9 x 0.44 m, so obstacles touch the body at corners and flanks that the nominal shape
    hides. Robot geoms do not collide with each other, so the box may overlap the legs.
    Returns the [V, 2] half-length and half-width of each variant.
    """
    sizes = np.column_stack([rng.uniform(*half_length, len(variants)), rng.uniform(*half_width, len(variants))])
    for model, (hx, hy) in zip(variants, sizes, strict=True):
        g = model.geom(geom).id
        if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX:
            raise ValueError(f"geom {geom!r} must be a box to randomize its footprint")
        model.geom_size[g, :2] = hx, hy
        model.geom_aabb[g, 3:5] = hx, hy  # local bounding box (centre, half sizes) for the midphase
        model.geom_rbound[g] = float(np.linalg.norm(model.geom_size[g]))
        _refit_bvh(model, g)
    return sizes


def _quat_mat(quat: np.ndarray) -> np.ndarray:
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, quat)
    return mat.reshape(3, 3)


def _refit_bvh(model: mujoco.MjModel, geom: int) -> None:
    """Refit the body's bounding-volume tree around a resized box: its leaf gets the box's new
    bounds, every node above it the union. The tree is compiled in the body's inertial frame, and
    its child indices count from the body's first node."""
    body = model.geom_bodyid[geom]
    corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 3) * model.geom_size[geom]
    in_body = model.geom_pos[geom] + corners @ _quat_mat(model.geom_quat[geom]).T
    in_inertial = (in_body - model.body_ipos[body]) @ _quat_mat(model.body_iquat[body])
    low, high = in_inertial.min(axis=0), in_inertial.max(axis=0)
    first, count = model.body_bvhadr[body], model.body_bvhnum[body]
    parent = {first + int(c): i for i in range(first, first + count) for c in model.bvh_child[i] if c >= 0}
    node = first + int(np.flatnonzero(model.bvh_nodeid[first : first + count] == geom)[0])
    model.bvh_aabb[node] = np.concatenate([(low + high) / 2, (high - low) / 2])
    while node in parent:
        node = parent[node]
        box = model.bvh_aabb[node]
        low, high = np.minimum(low, box[:3] - box[3:]), np.maximum(high, box[:3] + box[3:])
        model.bvh_aabb[node] = np.concatenate([(low + high) / 2, (high - low) / 2])
