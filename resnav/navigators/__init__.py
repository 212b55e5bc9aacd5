"""Navigators: the learned policy and the RMP planner behind one interface."""

from resnav.navigators.base import NavBatch, Navigator

__all__ = ["NavBatch", "Navigator"]
