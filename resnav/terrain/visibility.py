"""Perception failures: which features each env perceives, and the perceived height grid.

Visibility is a boolean [N, F + 1] tensor: column ``k`` says whether env ``n`` perceives feature
``k``; column 0 (the 'no feature' id) is always True. The perceived height at a cell is the
true height where its feature is visible (or there is none) and the base height elsewhere:
invisible obstacles vanish and invisible pits are filled to the surrounding ground.
"""

from __future__ import annotations

import numpy as np
import torch

from resnav.terrain.grid import HeightGrid
from resnav.terrain.terrain import Terrain

_GOLDEN = (5**0.5 - 1) / 2  # the offsets' step: consecutive envs' offsets spread evenly over [0, 1)


def _check_ratio(ratio: torch.Tensor) -> None:
    if ((ratio < 0) | (ratio > 1) | ratio.isnan()).any():
        raise ValueError(f"visibility ratio must lie in [0, 1], got {ratio.tolist()}")


def draw_visibility(
    num_envs: int,
    num_features: int,
    ratio: float | torch.Tensor,
    exact: bool = False,
    groups: torch.Tensor | np.ndarray | None = None,
    generator: torch.Generator | None = None,
    device: torch.device | str = "cpu",
) -> torch.Tensor:
    """Draw [num_envs, num_features + 1] visibility at ``ratio`` (a float or one per env).

    Sampled: each feature is visible with probability ``ratio``. Exact: env ``i`` sees
    ``floor(ratio * n + d_i)`` of the ``n`` features, counted within each group when ``groups``
    ([F + 1] or [F] ints, e.g. the course lane of each feature) is given. The offsets
    ``d_i = frac(1/2 + i / golden ratio)`` spread evenly over [0, 1) for any number of envs, so every
    env sees ``floor(ratio * n)`` or one more and the share over the envs is ``ratio`` to within
    about ``1 / num_envs``: at 50 % with 3 features a lane, half the envs see 1 and half see 2
    (49 and 51 of 100). Which features are hidden is random; env i's draw does not depend on
    how many envs are drawn with it.
    """
    r = torch.as_tensor(ratio, dtype=torch.float32, device=device).reshape(-1)
    if r.numel() not in (1, num_envs):
        raise ValueError(f"ratio must be a float or have num_envs={num_envs} values, got {r.numel()}")
    _check_ratio(r)
    r = r.expand(num_envs)[:, None]
    ones = torch.ones(num_envs, 1, dtype=torch.bool, device=device)
    if num_features == 0:
        return ones
    keys = torch.rand(num_envs, num_features, generator=generator, device=device)
    if not exact:
        feat = keys < r
    else:
        g = torch.zeros(num_features, dtype=torch.long, device=device)
        if groups is not None:
            g = torch.as_tensor(np.asarray(groups), dtype=torch.long, device=device)[-num_features:]
            g = torch.unique(g, return_inverse=True)[1]
        counts = torch.bincount(g)
        start = torch.cumsum(counts, 0) - counts
        order = torch.argsort(g[None, :] * 2.0 + keys.double(), dim=1)  # by group, random inside a group
        g_sorted = g[order]
        rank = torch.arange(num_features, device=device)[None, :] - start[g_sorted]
        # Env i's offset depends on i alone, so an env's draw does not change with the batch size.
        offset = torch.remainder(0.5 + torch.arange(num_envs, device=device).double() * _GOLDEN, 1.0)[:, None]
        quota = torch.floor(r.double() * counts[g_sorted] + offset)
        feat = torch.zeros_like(keys, dtype=torch.bool).scatter_(1, order, rank < quota)
    return torch.cat([ones, feat], dim=1)


class FeatureVisibility:
    """Per-env visibility of a terrain's features, redrawn for the envs that reset.

    Holds ``visible`` [N, F + 1]; call ``resample(env_ids, ratio)`` at episode start.
    """

    def __init__(
        self,
        terrain: Terrain,
        num_envs: int,
        exact: bool = False,
        per_group: bool = False,
        seed: int = 0,
        device: torch.device | str = "cpu",
    ) -> None:
        self.num_features = terrain.num_features
        self.exact = exact
        self.groups = torch.as_tensor(terrain.feature_group, device=device) if per_group else None
        self.generator = torch.Generator(device=device).manual_seed(seed)
        self.device = torch.device(device)
        self.visible = torch.ones(num_envs, self.num_features + 1, dtype=torch.bool, device=device)

    def resample(self, env_ids: torch.Tensor, ratio: float | torch.Tensor) -> None:
        """Redraw visibility of ``env_ids`` at ``ratio`` (a float or one per env in ``env_ids``)."""
        self.visible[env_ids] = draw_visibility(
            len(env_ids), self.num_features, ratio, self.exact, self.groups, self.generator, self.device
        )


def perceived_grid(terrain: Terrain, visible: np.ndarray | torch.Tensor) -> HeightGrid:
    """The whole perceived grid for one env's visibility vector [F + 1] (for tests and pictures)."""
    vis = np.asarray(visible.cpu() if isinstance(visible, torch.Tensor) else visible, dtype=bool)
    if vis.shape != (terrain.num_features + 1,):
        raise ValueError(f"visible must have shape ({terrain.num_features + 1},), got {vis.shape}")
    heights = np.where(vis[terrain.feature_ids], terrain.true.heights, terrain.base.heights)
    return HeightGrid(heights, terrain.true.resolution, terrain.true.origin)
