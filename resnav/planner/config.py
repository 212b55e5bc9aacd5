"""Settings of the Planner baseline: field construction, motion policies and the robot footprint.

Defaults are those of the locally reactive controller of Mattamala et al. (RA-L 2022), as
listed in ``reference/method_and_baseline_facts.md`` section 4.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

MetricKind = Literal["logistic", "inverse_logistic", "constant"]


@dataclass(frozen=True)
class MetricConfig:
    """Activation of a motion policy's metric as a function of a scalar ``x`` (a distance).

    ``logistic``: ``1 / (1 + exp(-steepness (x - offset)))``, on far from ``offset``;
    ``inverse_logistic``: one minus that, on near; ``constant``: 1. Floored at ``floor``.
    """

    kind: MetricKind = "constant"
    offset: float = 0.0
    steepness: float = 1.0
    floor: float = 0.01

    def __post_init__(self) -> None:
        if self.kind not in ("logistic", "inverse_logistic", "constant"):
            raise ValueError(
                f"MetricConfig.kind must be 'logistic', 'inverse_logistic' or 'constant', got {self.kind!r}"
            )
        if self.floor < 0:
            raise ValueError(f"MetricConfig.floor must be >= 0, got {self.floor}")


@dataclass(frozen=True)
class TermConfig:
    """One motion policy: its ``gain`` k, the ``weight`` of its metric in the sum, and the metric."""

    gain: float
    metric: MetricConfig = field(default_factory=MetricConfig)
    weight: float = 1.0


@dataclass(frozen=True)
class FieldConfig:
    """How the signed distance and geodesic fields are built from a traversability map."""

    obstacle_below: float = 0.1  # traversability under this is untraversable (SDF threshold)
    sdf_blur_cells: int = 5  # box blur of the SDF [cells], odd; 1 disables
    geodesic_clearance: float = 0.4  # cells nearer than this [m] to untraversable space cost as untraversable
    cost_untraversable: float = 20.0  # geodesic cost = cost_untraversable (1 - trav) + 1 + cost_unknown [unknown]
    cost_unknown: float = 2.0
    fmm_order: int = 1  # scikit-fmm's finite-difference order (1 or 2)
    geodesic_margin: float = 1.5  # unknown space [m] the geodesic domain may add around the map for a far goal
    geodesic_pool: int = 2  # the geodesic field is marched on blocks of pool x pool cells (their highest cost)

    def __post_init__(self) -> None:
        if self.sdf_blur_cells < 1 or self.sdf_blur_cells % 2 == 0:
            raise ValueError(f"FieldConfig.sdf_blur_cells must be odd and >= 1, got {self.sdf_blur_cells}")
        if self.fmm_order not in (1, 2):
            raise ValueError(f"FieldConfig.fmm_order must be 1 or 2, got {self.fmm_order}")
        if self.geodesic_margin < 0:
            raise ValueError(f"FieldConfig.geodesic_margin must be >= 0, got {self.geodesic_margin}")
        if self.geodesic_pool < 1:
            raise ValueError(f"FieldConfig.geodesic_pool must be >= 1, got {self.geodesic_pool}")
        if self.cost_untraversable < 0 or self.cost_unknown < 0:
            raise ValueError(
                f"FieldConfig costs must be >= 0, got cost_untraversable {self.cost_untraversable}, "
                f"cost_unknown {self.cost_unknown}"
            )


def _far(offset: float, steepness: float) -> MetricConfig:
    return MetricConfig("logistic", offset, steepness)


def _near(offset: float, steepness: float) -> MetricConfig:
    return MetricConfig("inverse_logistic", offset, steepness)


@dataclass(frozen=True)
class RmpConfig:
    """Motion policies, body control points, output integration and limits."""

    geodesic_goal: TermConfig = TermConfig(2.0, _far(0.5, 10.0))
    geodesic_heading: TermConfig = TermConfig(2.0, _far(0.5, 10.0))
    goal_position: TermConfig = TermConfig(2.0, _near(0.5, 10.0))
    goal_orientation: TermConfig = TermConfig(2.0, _near(0.5, 10.0))
    damping: TermConfig = TermConfig(0.01)
    sdf_obstacle: TermConfig = TermConfig(0.025, _near(0.2, 1.0))
    sdf_obstacle_damping: TermConfig = TermConfig(0.1, _near(0.2, 1.0))
    # Obstacle control points on the footprint, (x, y) in the base frame [m], with their radius.
    obstacle_points: tuple[tuple[float, float], ...] = ((0.3, 0.075), (0.3, -0.075), (-0.3, 0.075), (-0.3, -0.075))
    obstacle_radius: float = 0.3
    inflation: float = 1.2  # the obstacle terms see d = sdf - inflation * obstacle_radius
    min_distance: float = 0.01  # floor of d [m]
    integration_time: float = 1.0  # velocity = acceleration x integration_time [s]
    max_lin_vel: float = 1.0  # per axis (x, y) [m/s]
    max_ang_vel: float = 1.0  # [rad/s]
    goal_distance_tol: float = 0.1  # within both tolerances the command is zero [m]
    goal_yaw_tol: float = 0.1  # [rad]

    def __post_init__(self) -> None:
        for name in ("obstacle_radius", "inflation", "min_distance", "integration_time", "max_lin_vel", "max_ang_vel"):
            if not getattr(self, name) > 0:
                raise ValueError(f"RmpConfig.{name} must be > 0, got {getattr(self, name)}")
        if any(len(p) != 2 for p in self.obstacle_points):
            raise ValueError(f"RmpConfig.obstacle_points must be (x, y) pairs, got {self.obstacle_points}")


@dataclass(frozen=True)
class PlannerConfig:
    """Everything ``RmpPlanner`` needs: how fields are built and how the policies combine.

    Maps finer than ``map_resolution`` are min-pooled to it first (a 200 x 200 map at 4 cm
    becomes 100 x 100 at 8 cm), where the pool divides the map; ``None`` keeps the input.
    """

    map_resolution: float | None = 0.08
    fields: FieldConfig = field(default_factory=FieldConfig)
    rmp: RmpConfig = field(default_factory=RmpConfig)

    def __post_init__(self) -> None:
        if self.map_resolution is not None and not self.map_resolution > 0:
            raise ValueError(f"PlannerConfig.map_resolution must be > 0 or None, got {self.map_resolution}")
