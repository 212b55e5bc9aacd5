"""Left-right mirror of the navigation observations, checked against the robot's kinematics and
the scan and map geometry, and mirror augmentation in ``LatentPPO``'s recurrent minibatches."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import torch
from tensordict import TensorDict

from resnav.envs.mdp import nav_observations as nav_obs
from resnav.envs.mdp import observations as obs
from resnav.envs.mdp.contacts import BASE_ID, THIGH_IDS
from resnav.envs.mdp.mirror import (
    JOINTS,
    LEG_SWAP,
    LeftRightMirror,
    SignedPermutation,
    foot_scan_mirror,
    force_directions_mirror,
    map_mirror,
)
from resnav.robot import CONTACT_BODIES, DEFAULT_JOINT_POS, FOOT_SITES, JOINT_NAMES, LEGS, XML_PATH
from resnav.terrain.height_scan import FootHeightScan, ring_pattern
from resnav.terrain.maps import cell_offsets
from tests import test_nav_latent as latent

FLIP_Y = torch.tensor([1.0, -1.0])


def test_mirrored_joint_angles_mirror_the_legs_in_the_robot_model() -> None:
    """Random joint angles, then their mirror: every body and foot lands at its mirror image (y -> -y)."""
    model = mujoco.MjModel.from_xml_path(str(XML_PATH))
    data = mujoco.MjData(model)
    q_rel = torch.from_numpy(np.random.default_rng(0).uniform(-0.4, 0.4, 12))

    def leg_points(q: torch.Tensor) -> dict[str, np.ndarray]:
        data.qpos[:] = 0.0
        data.qpos[3] = 1.0
        data.qpos[7:] = DEFAULT_JOINT_POS + q.numpy()
        mujoco.mj_kinematics(model, data)
        points = {f"{site}": data.site(site).xpos.copy() for site in FOOT_SITES}
        for leg in LEGS:
            for part in ("HIP", "THIGH", "SHANK"):
                points[f"{leg}_{part}"] = data.body(f"{leg}_{part}").xpos.copy()
        return points

    original, mirrored = leg_points(q_rel), leg_points(JOINTS(q_rel))
    assert set(original) == set(mirrored) and len(original) == 16
    for name, position in original.items():
        image = {"L": "R", "R": "L"}[name[0]] + name[1:]
        np.testing.assert_allclose(mirrored[image], position * [1.0, -1.0, 1.0], atol=1e-6, err_msg=name)


def test_joint_mirror_swaps_legs_and_negates_abduction_only() -> None:
    mirrored = [JOINT_NAMES[i] for i in JOINTS.index]
    assert mirrored[:3] == ["RF_HAA", "RF_HFE", "RF_KFE"] and mirrored[6:9] == ["RH_HAA", "RH_HFE", "RH_KFE"]
    assert [name for name, s in zip(JOINT_NAMES, JOINTS.sign, strict=True) if s < 0] == [f"{leg}_HAA" for leg in LEGS]


def test_foot_scan_mirror_matches_the_scan_points_of_the_mirrored_feet() -> None:
    """The scan of the mirrored feet samples, point by point, the mirror images of the original points."""
    scan = FootHeightScan.__new__(FootHeightScan)  # only its geometry: no height grid needed
    scan.pattern = ring_pattern()
    feet = torch.tensor([[[0.45, 0.3, 0.0], [0.47, -0.28, 0.0], [-0.44, 0.31, 0.0], [-0.46, -0.3, 0.0]]])
    mirrored_feet = feet[:, LEG_SWAP] * torch.tensor([1.0, -1.0, 1.0])
    yaw = torch.zeros(1)
    points, mirrored_points = scan.points(feet, yaw), scan.points(mirrored_feet, yaw)
    index = foot_scan_mirror().index
    torch.testing.assert_close(mirrored_points[0], points[0, index] * FLIP_Y, atol=1e-6, rtol=0)


def test_map_mirror_reflects_the_cell_centres() -> None:
    offsets = cell_offsets(25, 0.12)
    torch.testing.assert_close(offsets[map_mirror(25).index], offsets * FLIP_Y)


def test_force_mirror_follows_the_contact_body_order() -> None:
    names = [CONTACT_BODIES[i] for i in [BASE_ID, *THIGH_IDS]]
    mirror = force_directions_mirror()
    slots = mirror.index[::2] // 2
    assert [names[s] for s in slots] == ["base", "RF_THIGH", "LF_THIGH", "RH_THIGH", "LH_THIGH"]
    assert mirror.sign.tolist() == [1.0, -1.0] * 5


def test_every_mirror_is_an_involution() -> None:
    groups = {
        "proprio": [("v", obs.base_lin_vel, 3), ("w", obs.base_ang_vel, 3), ("acc", nav_obs.base_acc_history, 15)],
        "joints": [("q", obs.joint_pos_rel, 12), ("tau", nav_obs.joint_torque_history, 96)],
        "scan": [("scan", obs.foot_scan, 208)],
        "map": [("map", nav_obs.traversability_map, 625)],
        "nav": [("a", nav_obs.last_nav_action, 3), ("p", nav_obs.target_position_b, 2)],
        "force": [("f", nav_obs.external_force_directions, 10)],
    }
    mirror = LeftRightMirror(groups)
    x = TensorDict({g: torch.randn(7, sum(d for *_, d in t)) for g, t in groups.items()}, batch_size=[7])
    twice = mirror.observations(mirror.observations(x))
    for group in groups:
        torch.testing.assert_close(twice[group], x[group])
        assert not torch.equal(mirror.observations(x)[group], x[group])


def test_unknown_or_misfit_terms_are_refused_by_name() -> None:
    with pytest.raises(ValueError, match="proprio/mystery"):
        LeftRightMirror({"proprio": [("mystery", lambda env: None, 3)]})
    with pytest.raises(ValueError, match="nav/a has 3 values, the term has 4"):
        LeftRightMirror({"nav": [("a", nav_obs.last_nav_action, 4)]})
    with pytest.raises(ValueError, match="permutation"):
        SignedPermutation(torch.tensor([0, 0]), torch.ones(2))


def test_the_mirror_preset_trains_on_the_navigation_env(tmp_path) -> None:
    """The tiny preset with mirror augmentation: the runner hands LatentPPO the env's mirror, which
    covers every observation group, and an iteration trains with it."""
    from resnav.rl.presets import mirror_augmented, nav_tiny
    from resnav.rl.runner import ResnavRunner
    from resnav.rl.train import make_env

    env_cfg, train_cfg = nav_tiny()
    env = make_env("nav", env_cfg, verbose=False)
    runner = ResnavRunner(env, mirror_augmented(train_cfg), log_dir=str(tmp_path), device="cpu")
    mirror = runner.alg.mirror
    assert isinstance(mirror, LeftRightMirror)
    observed = env.get_observations()
    mirrored = mirror.observations(observed)
    assert set(mirrored.keys()) == set(observed.keys()) == set(mirror.groups)
    target = slice(3, 5)  # the target in the base frame: left and right swap
    torch.testing.assert_close(mirrored["nav"][:, target], observed["nav"][:, target] * FLIP_Y)
    runner.learn(1)
    assert (tmp_path / "model_0.pt").exists()
    assert runner.alg._mirrored_hidden is not None, "the rollout kept no memory of the mirrored observations"


# ------------------------------------------------------------------ LatentPPO augmentation
class NegateMirror:
    """A stand-in mirror for the fake env of ``test_nav_latent``: negate the first half of every group."""

    def __init__(self, env=None) -> None:
        self.groups = {g: SignedPermutation(torch.arange(d), _half_negated(d)) for g, d in latent.GROUPS.items()}

    def observations(self, x: TensorDict) -> TensorDict:
        return TensorDict({g: self.groups[g](x[g]) for g in list(x.keys())}, batch_size=x.batch_size)

    @staticmethod
    def actions(a: torch.Tensor) -> torch.Tensor:
        return a * torch.tensor([1.0, -1.0, -1.0])


def _half_negated(d: int) -> torch.Tensor:
    return torch.tensor([-1.0 if i < d // 2 else 1.0 for i in range(d)])


def build_mirrored(memory: bool = True, lr: float = 1e-3):
    alg = latent.build(memory=memory, lr=lr)
    alg.mirror = NegateMirror()
    return alg


def test_recurrent_mirrored_samples_start_from_the_memory_of_the_mirrored_rollout() -> None:
    """The mirrored half of a recurrent minibatch gives, step by step, the LSTM outputs of the actor
    driven through the rollout on the mirrored observations (with the same episode resets)."""
    alg = build_mirrored()
    latent.rollout(alg)
    mirror = alg.mirror
    expected = []
    alg.actor.reset()
    with torch.no_grad():
        for step in range(latent.T):
            alg.actor(mirror.observations(latent.observations(step)))
            expected.append(alg.actor.latent.clone())
            alg.actor.reset(latent.dones_at(step))
    batch = next(alg.storage.recurrent_mini_batch_generator(num_mini_batches=1, num_epochs=1))
    augmented = alg._with_mirrored_samples(batch, sample_dim=1)
    with torch.no_grad():
        alg.actor(augmented.observations, masks=augmented.masks, hidden_state=augmented.hidden_states[0])
    assert alg.actor.latent.shape == (latent.T, 2 * latent.N, 12)
    torch.testing.assert_close(alg.actor.latent[:, latent.N :], torch.stack(expected), rtol=1e-5, atol=1e-5)
    torch.testing.assert_close(augmented.actions[:, latent.N :], mirror.actions(batch.actions))


def symmetry_error(alg) -> float:
    """Mean gap between the actor's action on mirrored inputs and the mirror of its action."""
    x = latent.observations(99)
    with torch.no_grad():
        alg.actor.reset()
        own = alg.actor(x)
        alg.actor.reset()
        mirrored = alg.actor(alg.mirror.observations(x))
    return (mirrored - alg.mirror.actions(own)).abs().mean().item()


@pytest.mark.parametrize("memory", [True, False])
def test_mirror_augmentation_makes_the_policy_symmetric(memory: bool) -> None:
    """The same PPO iterations with and without the mirrored samples: only the augmented policy
    comes to answer a mirrored input with the mirrored action."""
    errors = {}
    for augmented in (False, True):
        alg = latent.build(memory=memory, lr=3e-3)
        mirror = NegateMirror()
        if augmented:
            alg.mirror = mirror
        for _ in range(15):
            latent.rollout(alg)
            alg.update()
        alg.mirror = mirror
        errors[augmented] = symmetry_error(alg)
    assert errors[True] < 0.5 * errors[False], errors


def test_symmetry_cfg_is_checked() -> None:
    from resnav.rl.latent_ppo import _resolve_mirror

    critic = latent.build().critic
    assert _resolve_mirror(None, critic) is None
    with pytest.raises(ValueError, match="only 'mirror'"):
        _resolve_mirror({"mirror": "x:y", "env": object(), "use_mirror_loss": True}, critic)
    built = _resolve_mirror({"mirror": f"{__name__}:NegateMirror", "env": object()}, critic)
    assert isinstance(built, NegateMirror)
