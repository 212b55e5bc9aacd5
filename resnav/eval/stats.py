"""Statistics across training seeds: per-seed metric lists, mean ± std, one-sided Welch t-tests.

Table I reports mean ± std over the three training seeds (std: sample std, ddof = 1, the one the
t-test uses; 0 for a single seed) and the p-value of Welch's t-test that Ours is better than
Oracle: higher success, fewer base collisions, lower time cost. ``success_interval`` gives the
binomial (Wilson) 95 % interval of a success rate over robots, the only spread a single seed has.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal

import numpy as np
from scipy import stats

from resnav.eval.runner import RunResult

METRICS = ("success", "collisions", "time")
BETTER: dict[str, Literal["greater", "less"]] = {"success": "greater", "collisions": "less", "time": "less"}

SeedTable = dict[str, dict[str, dict[str, list[float]]]]  # env -> setting -> metric -> value per seed


def per_seed(results: Sequence[RunResult]) -> SeedTable:
    """Run means per environment, setting and metric, one value per seed in ascending seed order."""
    table: SeedTable = {}
    for r in sorted(results, key=lambda r: r.key.seed):
        row = table.setdefault(r.key.env.name, {}).setdefault(r.key.setting, {m: [] for m in METRICS})
        summary = r.summary
        for m in METRICS:
            row[m].append(summary[m])
    return table


def mean_std(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample std (ddof = 1; 0 for one value)."""
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        raise ValueError("mean_std of no values")
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0


def welch_p(ours: Sequence[float], other: Sequence[float], metric: str) -> float | None:
    """One-sided Welch t-test p-value that ``ours`` is better than ``other`` on ``metric``.

    None when it is undefined: fewer than two values on a side, or no variance on either side.
    """
    if metric not in BETTER:
        raise ValueError(f"unknown metric {metric!r}; expected one of {METRICS}")
    a, b = np.asarray(ours, dtype=np.float64), np.asarray(other, dtype=np.float64)
    if a.size < 2 or b.size < 2:
        return None
    p = stats.ttest_ind(a, b, equal_var=False, alternative=BETTER[metric]).pvalue
    return None if math.isnan(p) else float(p)


def ours_vs_oracle(table: SeedTable, ours: str = "ours", oracle: str = "oracle") -> dict[str, dict[str, float | None]]:
    """p-values env -> metric of ``ours`` better than ``oracle`` (environments holding both)."""
    return {
        env: {m: welch_p(row[ours][m], row[oracle][m], m) for m in METRICS}
        for env, row in table.items()
        if ours in row and oracle in row
    }


def success_interval(successes: int, robots: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a success rate, ``successes`` of ``robots``, as fractions.

    It treats robots as independent draws; the lanes of one course differ in layout and visibility,
    the policy and the course seed do not, so it is the spread over robots, not over training seeds.
    """
    if robots <= 0:
        raise ValueError(f"success_interval needs at least one robot, got {robots}")
    if not 0 <= successes <= robots:
        raise ValueError(f"successes must lie in [0, {robots}], got {successes}")
    ci = stats.binomtest(successes, robots).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)
