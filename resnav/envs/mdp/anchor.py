"""Which locomotion steps a fine-tune should keep as the reference policy had them.

``AnchoredPPO`` (``resnav.rl.anchored_ppo``) pulls the fine-tuned actor toward a frozen reference
policy on the steps this term marks with 1: plain walking, where the navigation policy trained on
the reference expects its old behaviour. Steps of episodes that start at a pit on purpose (rim or
walk-in starts), and any step with a foot hanging in a pit, are left free (0): that is the skill
being fine-tuned.
"""

from __future__ import annotations

import torch

from resnav.envs.mdp.pits import deepest_foot


def ordinary_step(env, tolerance: float = 0.1, spread: float = 0.08) -> torch.Tensor:
    """[N, 1] 1.0 where the episode is not a rim or walk-in start and no foot is more than
    ``tolerance`` [m] below the ground with pits filled (``deepest_foot`` with ``spread``), else 0.0."""
    in_pit = deepest_foot(env, spread) > tolerance
    ordinary = ~(env.started_on_rim | env.started_walk_in | in_pit)
    return ordinary.float()[:, None]
