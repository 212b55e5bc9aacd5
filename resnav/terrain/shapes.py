"""Planar footprints of terrain features, as signed distance functions (negative inside)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Box:
    """A rectangle of half-sides ``half_x``, ``half_y`` in its own frame, turned by ``yaw``."""

    cx: float
    cy: float
    half_x: float
    half_y: float
    yaw: float = 0.0

    def sdf(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        dx, dy = x - self.cx, y - self.cy
        u = np.abs(c * dx + s * dy) - self.half_x
        v = np.abs(-s * dx + c * dy) - self.half_y
        outside = np.hypot(np.maximum(u, 0.0), np.maximum(v, 0.0))
        return outside + np.minimum(np.maximum(u, v), 0.0)

    @property
    def radius(self) -> float:
        """Radius of the circumscribed circle."""
        return float(np.hypot(self.half_x, self.half_y))


@dataclass(frozen=True)
class Disc:
    cx: float
    cy: float
    r: float

    def sdf(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.hypot(x - self.cx, y - self.cy) - self.r

    @property
    def radius(self) -> float:
        return self.r


Shape = Box | Disc
