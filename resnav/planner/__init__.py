"""The Planner baseline: a locally reactive controller on an 8 m perceived traversability map.

Fields (``fields``): signed distance of untraversable space and geodesic distance to the goal.
Motion policies (``rmp``, ``controller``): goal, heading, damping and obstacle terms combined by
metric-weighted least squares in SE(2). ``RmpPlanner`` (``navigator``) is the ``Navigator``.
"""

from resnav.planner.config import FieldConfig, MetricConfig, PlannerConfig, RmpConfig, TermConfig
from resnav.planner.controller import RmpController
from resnav.planner.fields import Fields, build_fields, pool_blocks, signed_distance
from resnav.planner.navigator import RmpPlanner, goal_in_yaw_frame
from resnav.planner.rmp import Rmp, activation, combine

__all__ = [
    "FieldConfig",
    "Fields",
    "MetricConfig",
    "PlannerConfig",
    "Rmp",
    "RmpConfig",
    "RmpController",
    "RmpPlanner",
    "TermConfig",
    "activation",
    "build_fields",
    "combine",
    "goal_in_yaw_frame",
    "pool_blocks",
    "signed_distance",
]
