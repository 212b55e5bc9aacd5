"""Base terrains of one tile: discrete boxes and pyramid stairs (as in legged_gym) and hilly
fractal Perlin noise.

Each function returns heights [m] on an ``(n, n)`` tile grid that fall to 0 at the tile edge,
so neighbouring tiles and the flat border meet without a seam.
"""

from __future__ import annotations

import numpy as np

from resnav.terrain.config import BoxesConfig, HillyConfig, StairsConfig


def perlin(rng: np.random.Generator, shape: tuple[int, int], period: float) -> np.ndarray:
    """Gradient (Perlin) noise in about [-1, 1], with one random gradient every ``period`` cells."""
    nx, ny = shape
    gx, gy = int(np.ceil(nx / period)) + 1, int(np.ceil(ny / period)) + 1
    angles = rng.uniform(0.0, 2.0 * np.pi, size=(gx + 1, gy + 1))
    grad = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    u = np.arange(nx) / period
    v = np.arange(ny) / period
    i0, j0 = np.floor(u).astype(int), np.floor(v).astype(int)
    fu, fv = (u - i0)[:, None], (v - j0)[None, :]

    def corner(di: int, dj: int) -> np.ndarray:
        g = grad[(i0 + di)[:, None], (j0 + dj)[None, :]]
        return g[..., 0] * (fu - di) + g[..., 1] * (fv - dj)

    def fade(t: np.ndarray) -> np.ndarray:
        return t * t * t * (t * (6.0 * t - 15.0) + 10.0)

    su, sv = fade(fu), fade(fv)
    bottom = corner(0, 0) + su * (corner(1, 0) - corner(0, 0))
    top = corner(0, 1) + su * (corner(1, 1) - corner(0, 1))
    return np.sqrt(2.0) * (bottom + sv * (top - bottom))


def edge_taper(n: int, resolution: float, width: float = 0.6) -> np.ndarray:
    """[n, n] weights: 1 inside, falling smoothly to 0 within ``width`` of the tile edge."""
    d = np.minimum(np.arange(n), np.arange(n)[::-1]) * resolution
    t = np.clip(d / width, 0.0, 1.0)
    w = t * t * (3.0 - 2.0 * t)
    return np.minimum(w[:, None], w[None, :])


def hilly(rng: np.random.Generator, n: int, resolution: float, difficulty: float, cfg: HillyConfig) -> np.ndarray:
    """Fractal Perlin hills whose peak height and roughness grow with ``difficulty``."""
    persistence = cfg.persistence.at(difficulty)
    noise = np.zeros((n, n))
    for octave in range(cfg.octaves):
        period = cfg.wavelength / resolution / 2**octave
        noise += persistence**octave * perlin(rng, (n, n), max(period, 2.0))
    noise *= cfg.amplitude.at(difficulty) / max(np.abs(noise).max(), 1e-9)
    return noise * edge_taper(n, resolution)


def discrete_boxes(
    rng: np.random.Generator, n: int, resolution: float, difficulty: float, cfg: BoxesConfig
) -> np.ndarray:
    """Axis-aligned rectangles of height uniform in [-h, h], h growing with ``difficulty``."""
    heights = np.zeros((n, n))
    h = cfg.step_height.at(difficulty)
    tile = n * resolution
    count = round(cfg.num_boxes * (tile / 8.0) ** 2)
    lo, hi = (round(s / resolution) for s in cfg.size)
    margin = round(0.3 / resolution)
    for _ in range(count):
        wx, wy = rng.integers(lo, hi + 1, size=2)
        x0 = rng.integers(margin, max(n - margin - wx, margin + 1))
        y0 = rng.integers(margin, max(n - margin - wy, margin + 1))
        heights[x0 : x0 + wx, y0 : y0 + wy] = rng.uniform(-h, h)
    heights[:margin] = heights[-margin:] = 0.0
    heights[:, :margin] = heights[:, -margin:] = 0.0
    return heights


def pyramid_stairs(
    rng: np.random.Generator, n: int, resolution: float, difficulty: float, cfg: StairsConfig
) -> np.ndarray:
    """Square rings ``cfg.step_width`` wide, each ``h`` higher than the one outside it (``h`` growing
    with ``difficulty``; lower instead in ``cfg.down_share`` of the tiles), up to a flat platform in
    the middle. The outermost ring is at 0, so the tile meets its neighbours without a seam."""
    h = cfg.step_height.at(difficulty) * (-1.0 if rng.uniform() < cfg.down_share else 1.0)
    ring = np.minimum(np.arange(n), np.arange(n)[::-1])  # cells from the nearest edge, per axis
    from_edge = np.minimum(ring[:, None], ring[None, :]) * resolution
    steps_max = max(int(((n * resolution - cfg.platform) / 2) // cfg.step_width), 0)
    steps = np.minimum(from_edge // cfg.step_width, steps_max)
    return steps * h
