"""Randomized collision bodies: the resized base box collides where the nominal body does not."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from resnav.envs.mdp.nav_events import _refit_bvh, randomize_base_collision
from resnav.sim import build_world
from resnav.sim.randomization import model_variants


@pytest.fixture(scope="module")
def world() -> mujoco.MjModel:
    return build_world()


def base_contacts_lying_on_its_side(model: mujoco.MjModel) -> set[str]:
    """Base geoms touching the ground with the robot rolled 90 degrees, base 0.25 m up."""
    data = mujoco.MjData(model)
    data.qpos[2] = 0.25
    data.qpos[3:7] = [np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0]
    mujoco.mj_forward(model, data)
    names = {model.geom(g).name for c in data.contact[: data.ncon] for g in (c.geom1, c.geom2)}
    return {n for n in names if n.startswith("base")}


def test_refit_reproduces_the_compiled_tree(world: mujoco.MjModel) -> None:
    (model,), _ = model_variants(world, (1.0,), (0.0,))
    body = model.body("base").id
    nodes = slice(model.body_bvhadr[body], model.body_bvhadr[body] + model.body_bvhnum[body])
    compiled = model.bvh_aabb[nodes].copy()
    _refit_bvh(model, model.geom("base_box").id)
    np.testing.assert_allclose(model.bvh_aabb[nodes], compiled, atol=1e-9)


def test_wide_base_box_collides(world: mujoco.MjModel) -> None:
    variants, _ = model_variants(world, (1.0,), (0.0, 1.0))
    sizes = randomize_base_collision(variants, np.random.default_rng(0), half_width=(0.3, 0.3))
    assert sizes.shape == (2, 2) and (sizes[:, 1] == 0.3).all()
    assert world.geom("base_box").size[1] == pytest.approx(0.07), "the source model must stay nominal"
    assert base_contacts_lying_on_its_side(world) == set()
    assert base_contacts_lying_on_its_side(variants[0]) == {"base_box"}
