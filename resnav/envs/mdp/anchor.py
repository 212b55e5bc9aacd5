"""Which locomotion steps a fine-tune should keep as the reference policy had them.

``AnchoredPPO`` (``resnav.rl.anchored_ppo``) pulls the fine-tuned actor toward a frozen reference
policy on the steps this term marks with 1: plain walking, where the navigation policy trained on
the reference expects its old behaviour. Steps of episodes that start at a pit on purpose (rim or
walk-in starts), and any step with a foot hanging in a pit, are left free (0): that is the skill
being fine-tuned. Slow commands, the creep a navigation policy needs near its target, may weigh more than 1.
"""

from __future__ import annotations

import torch

from resnav.envs.mdp.pits import deepest_foot


def ordinary_step(
    env, tolerance: float = 0.1, spread: float = 0.08, slow_weight: float = 1.0, slow_speed: float = 0.45
) -> torch.Tensor:
    """[N, 1] the anchor weight: 0.0 on rim and walk-in starts and where a foot is more than
    ``tolerance`` [m] below the ground with pits filled (``deepest_foot`` with ``spread``); else
    ``slow_weight`` where the planar command is nonzero and at most ``slow_speed`` [m/s] (the creep
    a navigation policy asks for near its target), and 1.0 elsewhere."""
    in_pit = deepest_foot(env, spread) > tolerance
    ordinary = ~(env.started_on_rim | env.started_walk_in | in_pit)
    planar = env.command.value[:, :2].norm(dim=1)
    slow = (planar > 0.0) & (planar <= slow_speed)
    weight = torch.where(slow, torch.full_like(planar, slow_weight), torch.ones_like(planar))
    return (ordinary.float() * weight)[:, None]
