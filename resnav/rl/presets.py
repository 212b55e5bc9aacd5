"""Named training presets: an env config and an rsl-rl train config per task."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from resnav.envs.loco_controller import SHIPPED_POLICY_DIR
from resnav.envs.locomotion import LocomotionEnvCfg, default_terminations
from resnav.envs.managers import DoneTerm, ObsTerm, RewTerm
from resnav.envs.mdp import anchor, pits
from resnav.envs.mdp import rewards as rew
from resnav.envs.mdp import terminations as term
from resnav.envs.mdp.commands import VelocityCommandCfg
from resnav.envs.mdp.pit_starts import PitStartCfg, PitWalkInCfg
from resnav.envs.nav_driven_locomotion import SHIPPED_NAVIGATOR, NavDrivenLocomotionEnvCfg
from resnav.envs.navigation import NavigationEnvCfg, navigation_observations
from resnav.sim import PhysicsConfig
from resnav.terrain import TerrainConfig

# the anchored locomotion policy 1720 (rsl-rl checkpoint) that every shipped navigator drives
ANCHORED_LOCO_CHECKPOINT = (
    SHIPPED_POLICY_DIR.parent / "navigation" / "candidates" / "ours_on_loco_anchored" / "seed_0" / "loco_model_1720.pt"
)


def ppo_algorithm_cfg(class_name: str, **overrides) -> dict:
    """legged_gym's PPO hyper-parameters for ``class_name``, with ``overrides``."""
    return {
        "class_name": class_name,
        "num_learning_epochs": 5,
        "num_mini_batches": 4,
        "clip_param": 0.2,
        "gamma": 0.99,
        "lam": 0.95,
        "value_loss_coef": 1.0,
        "entropy_coef": 0.01,
        "learning_rate": 1e-3,
        "max_grad_norm": 1.0,
        "schedule": "adaptive",
        "desired_kl": 0.01,
        **overrides,
    }


def ppo_mlp_cfg(hidden: list[int], steps: int, iterations: int, save_interval: int) -> dict:
    """legged_gym's PPO settings for an MLP actor-critic (rsl-rl-lib 5.x config dict).

    The initial action std is legged_gym's 1.0: with 0.5 the policy learned to stand but never
    found a stepping gait (feet in contact 97 % of the time after 10 M steps).
    """
    return {
        "num_steps_per_env": steps,
        "max_iterations": iterations,
        "save_interval": save_interval,
        "obs_groups": {"actor": ["actor"], "critic": ["critic"]},
        "check_for_nan": True,
        "algorithm": ppo_algorithm_cfg("PPO"),
        "actor": {
            "class_name": "MLPModel",
            "hidden_dims": hidden,
            "activation": "elu",
            "obs_normalization": True,
            "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": 1.0},
        },
        "critic": {"class_name": "MLPModel", "hidden_dims": hidden, "activation": "elu", "obs_normalization": True},
    }


def loco_rough() -> tuple[LocomotionEnvCfg, dict]:
    """The shipped locomotion policy: 1024 envs on the curriculum terrain.

    Physics without noslip (25 % faster on the heightfield): a walking robot re-plants its
    feet long before MuJoCo's contact creep (a few mm per second at stance) matters.

    Half the envs track a sampled heading (legged_gym), half a sampled yaw rate directly: the
    navigator commands (vx, vy, wz) freely, turning in place included. Iterations 0-980 ran with
    every walking env in heading mode, which left the policy unable to turn in place.
    """
    env = LocomotionEnvCfg(
        num_envs=1024, physics=PhysicsConfig(noslip_iterations=0), commands=VelocityCommandCfg(heading_share=0.5)
    )
    return env, ppo_mlp_cfg([512, 256, 128], steps=24, iterations=1500, save_interval=20)


def loco_stairs() -> tuple[LocomotionEnvCfg, dict]:
    """``rough`` with legged_gym's pyramid stairs (a fine-tune of ``rough``): two more type columns,
    obstacles and pits on stairs whose steps grow from 0.05 to 0.23 m with the row, up or down.
    A box stands at most 0.16 m above or below the ground; a foot that dropped into an unseen hole
    0.2-0.4 m deep has to climb a step that high to get out, which no policy trained here has
    learnt to do blind (locomotion TRAINING.md, items 5-8)."""
    env, train = loco_rough()
    terrain = replace(env.terrain, types=(*env.terrain.types, "obstacles_stairs", "pits_stairs"))
    return replace(env, terrain=terrain), train


def loco_recovery() -> tuple[LocomotionEnvCfg, dict]:
    """``rough`` with recovery-state initialisation (a fine-tune of ``rough``): 40 % of the resets on a
    pit tile start on the rim of a pit the robot cannot see. A base that sinks onto the rim touches it
    at once, so those episodes do not end on base contact but as the navigation env's do (base within
    0.25 m of the pit-filled ground, or tipped over); base contact costs 2 per second instead."""
    env, train = loco_rough()
    terminations = default_terminations()
    terminations["base_contact"] = DoneTerm(term.base_contact, {"exempt_rim_starts": True})
    terminations["base_below_ground"] = DoneTerm(term.base_below_ground)
    rewards = {**env.rewards, "base_contact": RewTerm(rew.base_contact, -2.0)}
    return replace(env, pit_starts=PitStartCfg(share=0.4), terminations=terminations, rewards=rewards), train


def loco_misstep() -> tuple[LocomotionEnvCfg, dict]:
    """``recovery`` with no base-contact termination in any episode (a fine-tune of ``rough``): a robot
    that walks into an unseen pit and touches its rim goes on, as in the navigation env, and learns
    to get out instead of ending there. 20 % of the pit-tile resets start on a rim."""
    env, train = loco_recovery()
    terminations = {k: t for k, t in env.terminations.items() if k != "base_contact"}
    return replace(env, pit_starts=PitStartCfg(share=0.2), terminations=terminations), train


def loco_walk_in() -> tuple[LocomotionEnvCfg, dict]:
    """``misstep`` with walk-in starts (a fine-tune of ``rough``): of the resets on a pit tile, 10 %
    start on a rim and 40 % of the rest 0.3-1.0 m short of an unseen pit, facing it, told to walk
    toward it at 0.4-1.0 m/s for 3 s: the blind misstep a navigator walks the robot into, at speed.

    A fall costs 5 (``rewards.fall``, added after the clipping of negative step totals, as legged_gym
    adds its termination reward): without it a fall costs only the ~2 s of reward that the 0.99
    discount at 50 Hz looks ahead, about what stopping short of the pit costs in velocity tracking.
    The first run of this preset trained iterations 1500-1660 without the penalty."""
    env, train = loco_misstep()
    rewards = {**env.rewards, "fall": RewTerm(rew.fall, -5.0, after_clip=True)}
    walk_ins = PitWalkInCfg(share=0.4)
    return replace(env, pit_starts=PitStartCfg(share=0.1), pit_walk_ins=walk_ins, rewards=rewards), train


def loco_walk_in_shallow() -> tuple[LocomotionEnvCfg, dict]:
    """``walk_in`` on pits 0.1-0.6 m deep instead of 0.3-0.6 m (a fine-tune of ``walk_in``): a blind
    walker told to go on can step through a shallow unseen pit, and tracking pays it to learn that;
    out of a deep one it cannot, and the fall penalty pays it to stop."""
    env, train = loco_walk_in()
    terrain = replace(env.terrain, pits=replace(env.terrain.pits, depth=(0.1, 0.6)))
    return replace(env, terrain=terrain), train


def loco_back_out() -> tuple[LocomotionEnvCfg, dict]:
    """``walk_in_shallow`` whose walk-ins back out (a fine-tune of ``walk_in_shallow``): half the
    pit-tile resets that do not start on a rim walk toward an unseen pit for 2 s, then are told to
    back away from it at 0.3-0.8 m/s for 3 s. A robot with a foot in an unseen hole that is told
    to back off must lift that foot higher than its scan says it needs to; the navigation policy
    can only ask for that, the locomotion policy has to do it.

    A foot hanging more than 0.1 m in a pit costs 2 per metre and second (``foot_in_pit``), added
    after the clipping like the fall penalty: a stuck robot tracks badly, its step totals clip to 0,
    and a penalty clipped with them would vanish exactly when it should teach the lift. The first
    run of this preset trained iterations 2081-2260 without it."""
    env, train = loco_walk_in_shallow()
    walk_ins = replace(env.pit_walk_ins, share=0.5, hold_s=2.0, back_out_s=3.0, back_out_speed=(0.3, 0.8))
    rewards = {**env.rewards, "foot_in_pit": RewTerm(pits.foot_in_pit, -2.0, after_clip=True)}
    return replace(env, pit_walk_ins=walk_ins, rewards=rewards), train


def loco_climb_out() -> tuple[LocomotionEnvCfg, dict]:
    """``back_out`` whose walk-ins start with the front feet already over the hole (a fine-tune
    of ``rough``): half the pit-tile resets that do not start on a rim put the base centre 0-0.25 m
    outside the rim of an unseen pit, facing it, so the front feet drop in as the robot lands; after
    0.4 s toward the pit it is told to back away from it at 0.3-0.8 m/s for 4 s. Every such episode
    practises the one step ``back_out`` showed no policy here can take: lifting a foot out of a
    hole backwards, over the rim its shank rests on.

    A hanging foot costs 2 per metre and second (``foot_in_pit``, as in ``back_out``), and the lift
    pays 4 per metre at once (``foot_lift``, potential-based: a foot that drops in costs what lifting
    it back out pays).
    Both are added after the clipping, so a stuck robot whose step totals clip to 0 still feels them.
    Its first run (iterations 1500-1800 from 1499) did not learn to get out (locomotion TRAINING.md,
    item 8)."""
    env, train = loco_back_out()
    walk_ins = PitWalkInCfg(
        share=0.5, distance=(0.0, 0.25), speed=(0.2, 0.5), hold_s=0.4, back_out_s=4.0, back_out_speed=(0.3, 0.8)
    )
    rewards = {**env.rewards, "foot_lift": RewTerm(pits.FootLiftProgress, 4.0, after_clip=True)}
    return replace(env, pit_walk_ins=walk_ins, rewards=rewards), train


def loco_anchored_back_out(
    reference: str = str(SHIPPED_POLICY_DIR / "model.pt"), anchor_mini_batches: int = 4, slow_weight: float = 1.0
) -> tuple[LocomotionEnvCfg, dict]:
    """``back_out`` anchored to the shipped policy (a fine-tune of it): the walk-ins are practised
    as in ``back_out``, while ``AnchoredPPO`` holds every other step (``anchor.ordinary_step``) to
    what ``reference`` does there, so that a navigation policy trained on ``reference`` still finds
    the locomotion policy it knows everywhere but at an unseen pit.

    Walk-in episodes end after 5 s (2 s toward the pit, 2.5 s backing away) and make up 80 % of the
    pit-tile resets that do not start on a rim: about 25 misstep episodes per iteration at 1024 envs,
    against about 5 in ``back_out``, whose 20 s walk-in episodes walk on for 15 s after the back-out.
    """
    env, train = loco_back_out()
    walk_ins = replace(env.pit_walk_ins, share=0.8, hold_s=2.0, back_out_s=2.5, episode_s=5.0)
    anchor_weight = ObsTerm(anchor.ordinary_step, {"slow_weight": slow_weight})
    env = replace(env, pit_walk_ins=walk_ins, extra_obs={"anchor": {"ordinary": anchor_weight}})
    train["algorithm"] = ppo_algorithm_cfg(
        "resnav.rl.anchored_ppo:AnchoredPPO",
        anchor_checkpoint=reference,
        anchor_coef=1.0,
        anchor_mini_batches=anchor_mini_batches,
    )
    return env, train


def loco_anchored_back_out_firm() -> tuple[LocomotionEnvCfg, dict]:
    """``anchored_back_out`` with four times the anchor's gradient steps (16 per update against
    PPO's 20; a fine-tune of an ``anchored_back_out`` run): its first run let the anchor loss creep
    from 0.003 to 0.027 over 240 iterations, and the navigation policy lost obstacle success as it
    did. The pass still reads each anchored step once, so it costs about what the weaker one does."""
    return loco_anchored_back_out(anchor_mini_batches=16)


def loco_anchored_back_out_slow() -> tuple[LocomotionEnvCfg, dict]:
    """``anchored_back_out`` with 30 % of the commands slow (0.2-0.45 m/s, any direction; a
    fine-tune of an ``anchored_back_out`` run). Its iteration 1720 reaches 0.37 of such commands
    on average (``resnav eval loco --creep``; 1499: 0.62), so Ours, commanding a creep near its
    target, ends 0.5-0.75 m short of it in 14 % of the Pits-50 test runs (1499: 5 %)."""
    env, train = loco_anchored_back_out()
    return replace(env, commands=replace(env.commands, slow_share=0.3)), train


def loco_anchored_back_out_creep() -> tuple[LocomotionEnvCfg, dict]:
    """``anchored_back_out_slow`` plus a sharp planar tracking term (``track_lin_vel_xy_exp`` with
    std 0.15 m/s, weight 1; a fine-tune of an ``anchored_back_out`` run): under legged_gym's
    std of 0.5 m/s a robot that stands when told 0.25 m/s keeps 78 % of the tracking reward; under
    this term it keeps 6 %."""
    env, train = loco_anchored_back_out_slow()
    sharp = RewTerm(rew.track_lin_vel_xy_exp, 1.0, {"std": 0.15})
    return replace(env, rewards={**env.rewards, "track_lin_vel_xy_sharp": sharp}), train


def loco_anchored_back_out_held_creep() -> tuple[LocomotionEnvCfg, dict]:
    """``anchored_back_out_slow`` with the anchor weighted 3x on slow commands (nonzero, at most
    0.45 m/s) and 16 anchor steps per update (a fine-tune of an ``anchored_back_out`` run): the
    reference creeps (``resnav eval loco --creep``: 0.62 of the command) where the first anchored
    run, whose anchor weighed those steps like any other, lost it (0.37). It did not pay: 0.48-0.50
    after 80 iterations, and Ours fell in unseen pits as on 1499 (locomotion ``TRAINING.md``, item 15).
    """
    env, train = loco_anchored_back_out(anchor_mini_batches=16, slow_weight=3.0)
    return replace(env, commands=replace(env.commands, slow_share=0.3)), train


def loco_anchored_back_out_deep() -> tuple[LocomotionEnvCfg, dict]:
    """``anchored_back_out`` on pits 0.4-1.0 m deep instead of 0.1-0.6 m (a fine-tune of an
    ``anchored_back_out`` run): the test courses draw 0.5-1.0 m (``PitConfig.depth``), where a foot
    finds no floor to stand on, and a blind walk at 0.5 m/s into them falls 48 % of the time on the
    anchored policy (0.7-0.9 m deep; 30 % at 0.3-0.5 m; ``diagnostics/straight_walk_in.py
    --pit-depth``). Every walk-in practised so far had a floor within a leg's reach. Its first run
    (1721-1833 from 1720) fell a little less on its own and more under Ours 360 (validation
    Pits-0 48 % against 84 % at 1780), also after 24 iterations of fine-tuning Ours on it
    (locomotion ``TRAINING.md``, item 16)."""
    env, train = loco_anchored_back_out()
    terrain = replace(env.terrain, pits=replace(env.terrain.pits, depth=(0.4, 1.0)))
    return replace(env, terrain=terrain), train


def loco_nav_driven(
    reference: str = str(ANCHORED_LOCO_CHECKPOINT),
    navigator: str = str(SHIPPED_NAVIGATOR),
    anchor_mini_batches: int = 4,
) -> tuple[NavDrivenLocomotionEnvCfg, dict]:
    """``anchored_back_out``'s rewards and anchor, with the commands of the frozen navigator Ours
    instead of drawn ones (a fine-tune of ``reference``, the anchored policy 1720 that Ours ships on):
    ``resnav.envs.nav_driven_locomotion``. 512 robots on the navigation training terrain at 50 %
    visibility, every level from the start, with Ours' speed floor of 0.45 m/s; a fall is the
    navigation env's. The anchor holds plain walking to ``reference``, so the navigator still finds
    the locomotion policy it knows everywhere but with a foot in a pit. Ours on its iterations 1780
    and 1840 fell more in unseen pits than on 1720 (locomotion ``TRAINING.md``, item 17)."""
    back_out, train = loco_anchored_back_out(reference=reference, anchor_mini_batches=anchor_mini_batches)
    anchor_weight = ObsTerm(anchor.ordinary_step)
    env = NavDrivenLocomotionEnvCfg(
        num_envs=512,
        visibility=0.5,
        planar_speed_floor=0.45,
        max_init_level=9,
        loco_policy=str(Path(navigator).parent / "loco_policy.pt"),  # the host env's controller, unused here
        navigator_checkpoint=navigator,
        extra_obs={"anchor": {"ordinary": anchor_weight}},
        loco_rewards=back_out.rewards,
    )
    train.update(num_steps_per_env=48, save_interval=5)
    return env, train


def loco_nav_driven_firm() -> tuple[NavDrivenLocomotionEnvCfg, dict]:
    """``nav_driven`` with 16 anchor steps per update instead of 4 (a fine-tune of 1720): its first
    run's anchor loss rose from 0.002 to 0.027 in 127 iterations while Ours' validation Pits-50 fell
    from 76 % to 55-59 %, so plain walking has to stay closer to 1720. It held the anchor loss at
    0.005-0.011, and Ours still reached only 69-71 % (locomotion ``TRAINING.md``, item 17)."""
    return loco_nav_driven(anchor_mini_batches=16)


def loco_tiny() -> tuple[LocomotionEnvCfg, dict]:
    """A few envs and iterations: smoke tests and CI."""
    env, train = loco_rough()
    env = replace(env, num_envs=16)
    train.update(num_steps_per_env=8, max_iterations=2, save_interval=1)
    train["actor"]["hidden_dims"] = train["critic"]["hidden_dims"] = [32, 32]
    return env, train


def nav_ppo_cfg(memory: bool = True, latent_loss_coef: float = 1.0, steps: int = 48, iterations: int = 2000) -> dict:
    """Asymmetric actor-critic for navigation: per-group encoders and a mixing layer in both; an LSTM
    (or, ``memory=False``, one MLP layer) in the actor; the latent loss of ``LatentPPO``.

    48 steps per env (4.8 s at 10 Hz) bound truncated BPTT: long enough to remember a collision
    while walking around the obstacle. The alignment head maps the 256-d LSTM output onto the
    critic's 128-d mixing feature.
    """
    mix_actor, mix_critic, memory_dim = 256, 128, 256
    actor: dict = {
        "class_name": "resnav.rl.models:NavActor" if memory else "resnav.rl.models:NavActorMLP",
        "hidden_dims": [128],
        "activation": "elu",
        "obs_normalization": True,
        "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": 0.5},
        "encoders": {"scan": [128, 64], "proprio": [128, 64], "map": [256, 64]},
        "mix_dim": mix_actor,
        "latent_target_dim": mix_critic,
    }
    if memory:
        actor.update(rnn_type="lstm", rnn_hidden_dim=memory_dim, rnn_num_layers=1)
    else:
        actor["memory_dim"] = memory_dim
    return {
        "num_steps_per_env": steps,
        "max_iterations": iterations,
        "save_interval": 5,  # 5-10 min at 512 envs x 48 steps on 2 cores; the runner also saves by time
        "obs_groups": {
            "actor": ["scan", "proprio", "map", "nav"],
            "critic": ["priv_proprio", "ext_force", "priv_map", "nav"],
        },
        "check_for_nan": True,
        "algorithm": ppo_algorithm_cfg(
            "resnav.rl.latent_ppo:LatentPPO", latent_loss_coef=latent_loss_coef, entropy_coef=0.005
        ),
        "actor": actor,
        "critic": {
            "class_name": "resnav.rl.models:NavCritic",
            "hidden_dims": [256, 128],
            "activation": "elu",
            "obs_normalization": True,
            "encoders": {"priv_proprio": [64], "priv_map": [256, 64]},
            "mix_dim": mix_critic,
        },
    }


def nav_ours() -> tuple[NavigationEnvCfg, dict]:
    """Ours: all observations, LSTM memory, latent regularization; 50 % of features visible.

    The recovery practice of ``nav_recovery_practice`` is off here (the ``ours_recovery`` fine-tune
    has it): on the bare heightfield, fine-tuning the shipped iteration 360 with it lowered
    validation Pits-50 (``checkpoints/navigation/ours/seed_0/TRAINING.md``).
    """
    return NavigationEnvCfg(num_envs=512, visibility=0.5), nav_ppo_cfg()


def nav_recovery_practice(
    env: NavigationEnvCfg, rim_share: float = 0.25, foot_weight: float = -5.0
) -> NavigationEnvCfg:
    """``env`` with recovery practice: ``rim_share`` of the resets on pit tiles start on the rim of an
    unseen pit, and a foot hanging in a pit costs ``-foot_weight`` per metre and second."""
    rewards = {**env.rewards, "foot_in_pit": RewTerm(pits.foot_in_pit, foot_weight)}
    return replace(env, pit_starts=PitStartCfg(share=rim_share), rewards=rewards)


def nav_ours_recovery() -> tuple[NavigationEnvCfg, dict]:
    """Ours with ``nav_recovery_practice``, saved every 5 iterations: a fine-tune of a trained Ours
    checkpoint (resume it in a run folder of its own), whose checkpoints neighbouring by a few
    iterations differ enough on the validation courses to be worth selecting among."""
    env, train = nav_ours()
    train["save_interval"] = 5
    return nav_recovery_practice(env), train


def nav_ours_gentle() -> tuple[NavigationEnvCfg, dict]:
    """Ours for fine-tuning onto another frozen locomotion policy (resume a trained Ours checkpoint
    in a run folder of its own, with ``--loco-policy``): 5 critic-only updates at lr 1e-4 refit the
    value function to the new gait, then PPO at a fixed lr of 2e-5, saving every 2 iterations.

    Resuming the shipped Ours 360 with its own adaptive schedule on the anchored locomotion policy
    lost the 0 %-visibility courses within 4-5 iterations. The warm-up did not stop that: after it,
    25 iterations took the four validation courses' mean from 78 to 25 %
    (``checkpoints/navigation/candidates/ours_on_loco_anchored/seed_0/TRAINING.md``, session 46).
    """
    env, train = nav_ours()
    train["save_interval"] = 2
    train["algorithm"].update(schedule="fixed", learning_rate=2e-5, critic_warmup_updates=5, critic_warmup_lr=1e-4)
    return env, train


def nav_ours_low_noise(max_std: float = 0.1) -> tuple[NavigationEnvCfg, dict]:
    """``ours_gentle`` with the actor's exploration noise capped at ``max_std`` per action (vx, vy, wz).

    The courses run the deterministic mean; PPO improves the sampled policy (std 0.23 at the
    shipped Ours 360). Fine-tuning 360 with ``ours_gentle`` for 23 iterations raised training
    success with sampled actions from 0.58 to 0.64 and lowered it with the mean from 0.50 to 0.48
    (``diagnostics/mean_vs_sampled.py``): the mean stalled against obstacles that the noise
    shook it free of. A cap makes the sampled policy stay close to its mean, so PPO improves what
    is evaluated. The cap clamps the std (``GaussianDistribution.std_range``): a resumed
    checkpoint's larger learned std is kept but not used, and gets no gradient.

    It did not stop the decline on the courses: 31 iterations from 360 took the four validation
    courses' mean from 78.0 to 57.8-72.7 % (``checkpoints/navigation/ours/seed_0/TRAINING.md``,
    session 47), and the mean still trailed the capped samples on the training curriculum.
    """
    env, train = nav_ours_gentle()
    train["actor"]["distribution_cfg"]["std_range"] = [1e-6, max_std]
    return env, train


def nav_ours_floor(speed_floor: float = 0.45) -> tuple[NavigationEnvCfg, dict]:
    """``ours_gentle`` with a planar speed floor in the env: commands from the 0.2 m/s deadband up
    to ``speed_floor`` reach the locomotion policy raised to it (``planar_speed_floor``).

    A fine-tune of the shipped Ours 360 onto the anchored locomotion policy 1720 (``--loco-policy``),
    which barely moves on slow commands. Evaluated with a 0.45 m/s floor, 360 on 1720 went from 64
    to 74 % on test Pits-50 and from 90 to 95 % on Obstacles-50 with no retraining
    (``checkpoints/navigation/candidates/ours_on_loco_anchored/seed_0/TRAINING.md``, session 47);
    here the policy learns the interface it is evaluated through.

    It did not beat 360 with the floor at evaluation only: 44 iterations gave validation means of
    59-91 % against 360's 87.5, and the best of them equals 360 on the test courses (Pits-50 74 %,
    300 robots; ``checkpoints/navigation/ours/seed_0/TRAINING.md``, session 49).
    """
    env, train = nav_ours_gentle()
    return replace(env, planar_speed_floor=speed_floor), train


def nav_ours_bare() -> tuple[NavigationEnvCfg, dict]:
    """Ours on the bare heightfield (no boxes lining the pits), the physics the shipped Ours seed 0
    was trained on: a second seed of it tells a lucky checkpoint from a cost of the lined pits."""
    env, train = nav_ours()
    return replace(env, physics=replace(env.physics, pit_walls=False)), train


def nav_ours_bare_capped() -> tuple[NavigationEnvCfg, dict]:
    """``ours_bare`` with the pit types' curriculum capped at level 4 of 9.

    Ours seed 1's validation Pits-50 fell from 51-64 % at iterations 115-175 to 22-51 % later,
    while the mean level of its hilly pit tiles climbed from about 4 to 5.8 at 250 and 6.1 at 359
    (``checkpoints/navigation/ours/seed_1/TRAINING.md``). A fine-tune of its iteration 175 with
    this cap tests whether the denser pits of the upper levels cost it. It did not help: its best
    pick scored below the uncapped one on the test courses, so the idea is dropped
    (``checkpoints/navigation/in_progress/ours_bare_capped/seed_1/TRAINING.md``).
    """
    env, train = nav_ours_bare()
    return replace(env, level_caps={"pits_hilly": 4, "pits_boxes": 4}), train


def mirror_augmented(train: dict) -> dict:
    """``train`` with left-right mirror augmentation of every PPO minibatch (``LatentPPO``)."""
    train["algorithm"]["symmetry_cfg"] = {"mirror": "resnav.envs.mdp.mirror:navigation_mirror"}
    return train


def nav_ours_bare_mirror() -> tuple[NavigationEnvCfg, dict]:
    """``ours_bare`` with left-right mirror augmentation: a fine-tune of a trained Ours.

    Every test and validation lane staggers its second feature to +y and its third to -y, and the
    trained policies bow out to one side of their own choosing (Ours to +y, NoMem to -y), which
    the courses reward or punish by side (`docs/results.md`, "The courses have a side"). Mirror augmentation
    makes the policy the same on both sides, so that neither its score nor checkpoint selection
    depends on which way it happens to lean.
    """
    env, train = nav_ours_bare()
    return env, mirror_augmented(train)


def nav_oracle() -> tuple[NavigationEnvCfg, dict]:
    """Oracle: as Ours with every obstacle and pit visible in training."""
    env, train = nav_ours()
    return replace(env, visibility=1.0), train


def nav_oracle_bare() -> tuple[NavigationEnvCfg, dict]:
    """Oracle on the bare heightfield, the physics the shipped Oracle seed 0 was trained on: its
    further training seeds, so that Table I can give Oracle a spread and Ours a p-value."""
    env, train = nav_ours_bare()
    return replace(env, visibility=1.0), train


def nav_nopro() -> tuple[NavigationEnvCfg, dict]:
    """NoPro: base acceleration, projected gravity, joint states and torques zeroed for the actor."""
    env, train = nav_ours()
    return replace(env, observations=navigation_observations(zero_proprio=True)), train


def nav_noext() -> tuple[NavigationEnvCfg, dict]:
    """NoExt: the foot height scan zeroed for the actor."""
    env, train = nav_ours()
    return replace(env, observations=navigation_observations(zero_scan=True)), train


def nav_nomem() -> tuple[NavigationEnvCfg, dict]:
    """NoMem: the actor's LSTM replaced by one MLP layer of the same width."""
    env, _ = nav_ours()
    return env, nav_ppo_cfg(memory=False)


def nav_noreg() -> tuple[NavigationEnvCfg, dict]:
    """NoReg: no latent loss (the latent distance is still logged)."""
    env, _ = nav_ours()
    return env, nav_ppo_cfg(latent_loss_coef=0.0)


def nav_tiny() -> tuple[NavigationEnvCfg, dict]:
    """Ours on 8 envs, a 2-row terrain and small networks: smoke tests and CI."""
    env, train = nav_ours()
    env = replace(env, num_envs=8, terrain=TerrainConfig(num_rows=2))
    train.update(num_steps_per_env=8, max_iterations=2, save_interval=1)
    train["algorithm"].update(num_learning_epochs=2, num_mini_batches=2)
    actor, critic = train["actor"], train["critic"]
    actor.update(hidden_dims=[32], mix_dim=32, rnn_hidden_dim=32, latent_target_dim=16)
    actor["encoders"] = {"scan": [16], "proprio": [16], "map": [16]}
    critic.update(hidden_dims=[32], mix_dim=16)
    critic["encoders"] = {"priv_proprio": [16], "priv_map": [16]}
    return env, train


PRESETS: dict[str, dict[str, Callable[[], tuple[object, dict]]]] = {
    "loco": {
        "rough": loco_rough,
        "stairs": loco_stairs,
        "recovery": loco_recovery,
        "misstep": loco_misstep,
        "walk_in": loco_walk_in,
        "walk_in_shallow": loco_walk_in_shallow,
        "back_out": loco_back_out,
        "climb_out": loco_climb_out,
        "anchored_back_out": loco_anchored_back_out,
        "anchored_back_out_firm": loco_anchored_back_out_firm,
        "anchored_back_out_slow": loco_anchored_back_out_slow,
        "anchored_back_out_creep": loco_anchored_back_out_creep,
        "anchored_back_out_held_creep": loco_anchored_back_out_held_creep,
        "anchored_back_out_deep": loco_anchored_back_out_deep,
        "nav_driven": loco_nav_driven,
        "nav_driven_firm": loco_nav_driven_firm,
        "tiny": loco_tiny,
    },
    "nav": {
        "ours": nav_ours,
        "ours_recovery": nav_ours_recovery,
        "ours_gentle": nav_ours_gentle,
        "ours_low_noise": nav_ours_low_noise,
        "ours_floor": nav_ours_floor,
        "ours_bare": nav_ours_bare,
        "ours_bare_capped": nav_ours_bare_capped,
        "ours_bare_mirror": nav_ours_bare_mirror,
        "oracle": nav_oracle,
        "oracle_bare": nav_oracle_bare,
        "nopro": nav_nopro,
        "noext": nav_noext,
        "nomem": nav_nomem,
        "noreg": nav_noreg,
        "tiny": nav_tiny,
    },
}


def get_preset(task: str, name: str) -> tuple[object, dict]:
    if task not in PRESETS:
        raise ValueError(f"unknown task {task!r}; expected one of {sorted(PRESETS)}")
    if name not in PRESETS[task]:
        raise ValueError(f"unknown {task} preset {name!r}; expected one of {sorted(PRESETS[task])}")
    return PRESETS[task][name]()
