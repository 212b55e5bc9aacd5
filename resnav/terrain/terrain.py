"""The generated terrain: true and base height grids, the feature id map and the feature table."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from resnav.terrain.features import KIND_CODE, Feature
from resnav.terrain.grid import HeightGrid


@dataclass
class Terrain:
    """What physics and perception share.

    ``true`` is the physical ground (the MuJoCo heightfield, and what the critic sees). ``base``
    is the same ground with every feature removed: obstacles flattened and pits filled to the
    surrounding ground. ``feature_ids[i, j]`` is ``k`` where cell (i, j) belongs to
    ``features[k - 1]`` and 0 elsewhere, so ``true == base`` wherever ``feature_ids == 0``.
    """

    true: HeightGrid
    base: HeightGrid
    feature_ids: np.ndarray
    features: tuple[Feature, ...]

    def __post_init__(self) -> None:
        if self.true.shape != self.base.shape or self.feature_ids.shape != self.true.shape:
            raise ValueError(
                f"Terrain grids differ in shape: true {self.true.shape}, base {self.base.shape}, "
                f"feature_ids {self.feature_ids.shape}"
            )
        self.feature_ids = np.ascontiguousarray(self.feature_ids, dtype=np.int32)
        top = int(self.feature_ids.max(initial=0))
        if top > len(self.features):
            raise ValueError(f"feature_ids refers to feature {top} but only {len(self.features)} exist")

    @property
    def num_features(self) -> int:
        return len(self.features)

    @property
    def feature_kind(self) -> np.ndarray:
        """[F + 1] int: 0 for the 'no feature' slot, 1 obstacle, 2 pit (index = feature id)."""
        return np.array([0] + [KIND_CODE[f.kind] for f in self.features], dtype=np.int64)

    @property
    def feature_group(self) -> np.ndarray:
        """[F + 1] int: the tile or lane of each feature (-1 for the 'no feature' slot)."""
        return np.array([-1] + [f.group for f in self.features], dtype=np.int64)

    def feature_mask(self, kind: str | None = None) -> np.ndarray:
        """Boolean [nx, ny] mask of all features, or of those of one ``kind``."""
        if kind is None:
            return self.feature_ids > 0
        if kind not in ("obstacle", "pit"):
            raise ValueError(f"feature kind must be 'obstacle' or 'pit', got {kind!r}")
        return (self.feature_kind == KIND_CODE[kind])[self.feature_ids]
