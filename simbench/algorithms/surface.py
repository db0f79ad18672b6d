"""The water surface as the refraction code sees it: a height field z = eta(x, y) in W.

Anything with ``elevation(x, y)`` (m) and ``slope(x, y)`` -> (d eta/dx, d eta/dy) works,
e.g. a wave field frozen at one time. ``FlatSurface`` is calm water at a fixed level.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


class WaterSurface(Protocol):
    """A single-valued water surface in W: heights and slopes at horizontal points (m)."""

    def elevation(self, x: np.ndarray, y: np.ndarray) -> np.ndarray: ...

    def slope(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class FlatSurface:
    """Calm water at z = level (m, W)."""

    level: float = 0.0

    def elevation(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.full(np.broadcast(x, y).shape, self.level)

    def slope(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        zero = np.zeros(np.broadcast(x, y).shape)
        return zero, zero


def normals(surface: WaterSurface, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Unit upward normals (..., 3) of the surface at horizontal points (x, y) in W."""
    sx, sy = surface.slope(x, y)
    n = np.stack(np.broadcast_arrays(-sx, -sy, np.ones_like(sx)), -1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def refract(direction: np.ndarray, normal: np.ndarray, eta: float) -> np.ndarray:
    """Snell's law in vector form.

    direction: unit incident directions (..., 3); normal: unit normals (..., 3) facing the
    incident side (direction . normal < 0); eta = n_incident / n_transmitted.
    Returns unit transmitted directions; NaN where light is totally reflected.
    """
    cos_i = -np.sum(direction * normal, axis=-1, keepdims=True)
    k = 1.0 - eta**2 * (1.0 - cos_i**2)
    with np.errstate(invalid="ignore"):
        t = eta * direction + (eta * cos_i - np.sqrt(k)) * normal
    return np.where(k >= 0, t, np.nan)


def intersect_ray(origin: np.ndarray, direction: np.ndarray, surface: WaterSurface,
                  iterations: int = 50, tol: float = 1e-13) -> np.ndarray:
    """Distance (m) along downward rays origin + s * direction (W) to the surface.

    Newton on f(s) = z(s) - eta(x(s), y(s)) from the flat-water guess; NaN where it fails
    to converge or the ray does not point down.
    """
    o, d = np.broadcast_arrays(np.asarray(origin, float), np.asarray(direction, float))
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(d[..., 2] < 0, -o[..., 2] / d[..., 2], np.nan)
        for _ in range(iterations):
            p = o + s[..., None] * d
            sx, sy = surface.slope(p[..., 0], p[..., 1])
            f = p[..., 2] - surface.elevation(p[..., 0], p[..., 1])
            step = f / (d[..., 2] - sx * d[..., 0] - sy * d[..., 1])
            s = s - step
            if np.all(~(np.abs(step) > tol)):
                return s
    return np.where(np.abs(step) <= 1e3 * tol, s, np.nan)
