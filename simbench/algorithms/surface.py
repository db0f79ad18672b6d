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


class GridSurface:
    """A height field sampled on a regular grid (W, m): elevation and slope by bilinear
    interpolation of samples taken from an analytic field (slopes are the analytic ones at
    the nodes, not differences of the elevations). With node spacing <= wavelength / 15
    the elevation error is ~2 % of the wave amplitude; outside the grid the edge values hold.

    x0, y0: first node (m); dx, dy: spacing (m); z, sx, sy: (n_y, n_x) elevation and slopes.
    """

    def __init__(self, x0: float, y0: float, dx: float, dy: float, z, sx, sy):
        self.x0, self.y0, self.dx, self.dy = float(x0), float(y0), float(dx), float(dy)
        self.z, self.sx, self.sy = (np.asarray(a, float) for a in (z, sx, sy))

    @classmethod
    def from_wave_grid(cls, grid) -> "GridSurface":
        """From a ``WaveGrid`` (x, y, z, unit normals on a meshgrid)."""
        n = grid.normals
        return cls(grid.x[0, 0], grid.y[0, 0], grid.x[0, 1] - grid.x[0, 0],
                   grid.y[1, 0] - grid.y[0, 0], grid.z, -n[..., 0] / n[..., 2], -n[..., 1] / n[..., 2])

    def _cells(self, x, y):
        ny, nx = self.z.shape
        fx = np.clip((np.asarray(x, float) - self.x0) / self.dx, 0.0, nx - 1.000001)
        fy = np.clip((np.asarray(y, float) - self.y0) / self.dy, 0.0, ny - 1.000001)
        fx, fy = np.nan_to_num(fx), np.nan_to_num(fy)
        i, j = fy.astype(np.intp), fx.astype(np.intp)
        return i, j, fy - i, fx - j

    def _lerp(self, a, i, j, u, v):
        return ((1 - u) * ((1 - v) * a[i, j] + v * a[i, j + 1])
                + u * ((1 - v) * a[i + 1, j] + v * a[i + 1, j + 1]))

    def elevation(self, x, y):
        bad = ~(np.isfinite(x) & np.isfinite(y))
        return np.where(bad, np.nan, self._lerp(self.z, *self._cells(x, y)))

    def slope(self, x, y):
        cells = self._cells(x, y)
        return self._lerp(self.sx, *cells), self._lerp(self.sy, *cells)
