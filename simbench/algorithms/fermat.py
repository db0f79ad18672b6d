"""Where light from an underwater point crosses the surface on its way to a camera.

Fermat's principle: the crossing Q minimises |Q - C| + n |S - Q| for camera centre C in
air and point S in water (all in W, metres). On flat water this is a 1-D problem in the
vertical plane through C and S (bracketed Newton on Snell's law); on a height field it is
a 2-D Newton on the horizontal position of Q.
"""

from __future__ import annotations

import numpy as np

from .surface import FlatSurface, WaterSurface

_MAX_ITER = 100


def _snell_residual(q, D, hc, d, n):
    """sin(theta_air) - n sin(theta_water) and its derivative in q (flat water, m)."""
    ra, rw = np.hypot(q, hc), np.hypot(D - q, d)
    g = q / ra - n * (D - q) / rw
    dg = hc**2 / ra**3 + n * d**2 / rw**3
    return g, dg


def flat_crossing_distance(D, hc, d, n):
    """Horizontal distance (m) from the camera's foot to the crossing on flat water.

    D: horizontal camera-to-point distance (m); hc: camera height above the water (m);
    d: point depth below the water (m, > 0); n: refractive index of water.
    Exact to rounding: Newton kept inside the bracket [0, D] (g is increasing in q).
    """
    D, hc, d = np.broadcast_arrays(*(np.asarray(a, float) for a in (D, hc, d)))
    lo, hi = np.zeros_like(D), D.copy()
    q = D * hc / (hc + d / n)  # paraxial start
    for _ in range(_MAX_ITER):
        g, dg = _snell_residual(q, D, hc, d, n)
        lo, hi = np.where(g < 0, q, lo), np.where(g > 0, q, hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            q_new = q - g / dg
        outside = ~((q_new > lo) & (q_new < hi))
        q_new = np.where(outside, 0.5 * (lo + hi), q_new)
        done = np.abs(q_new - q) <= 4 * np.finfo(float).eps * np.maximum(D, 1e-300)
        q = q_new
        if np.all(done | ~np.isfinite(q)):
            break
    return q


def _flat_crossing(c, s, n, level):
    hc, d = c[..., 2] - level, level - s[..., 2]
    dxy = s[..., :2] - c[..., :2]
    D = np.hypot(dxy[..., 0], dxy[..., 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        e = np.where(D[..., None] > 0, dxy / D[..., None], 0.0)
    q = flat_crossing_distance(D, hc, d, n)
    xy = c[..., :2] + q[..., None] * e
    return np.concatenate([xy, np.full(q.shape + (1,), level)], -1)


def _path_gradient(qxy, c, s, n, surface):
    """Gradient of |Q - C| + n |S - Q| with respect to Q's horizontal position."""
    z = surface.elevation(qxy[..., 0], qxy[..., 1])
    sx, sy = surface.slope(qxy[..., 0], qxy[..., 1])
    q = np.concatenate([qxy, z[..., None]], -1)
    a = q - c
    b = s - q
    w = a / np.linalg.norm(a, axis=-1, keepdims=True) - n * b / np.linalg.norm(b, axis=-1, keepdims=True)
    return np.stack([w[..., 0] + w[..., 2] * sx, w[..., 1] + w[..., 2] * sy], -1), q


def _height_field_crossing(c, s, n, surface, tol=1e-12, step=1e-7):
    q = _flat_crossing(c, s, n, 0.0)[..., :2]
    for _ in range(_MAX_ITER // 2):
        g, _ = _path_gradient(q, c, s, n, surface)
        gx, _ = _path_gradient(q + [step, 0.0], c, s, n, surface)
        gy, _ = _path_gradient(q + [0.0, step], c, s, n, surface)
        j00, j10 = (gx - g)[..., 0] / step, (gx - g)[..., 1] / step
        j01, j11 = (gy - g)[..., 0] / step, (gy - g)[..., 1] / step
        with np.errstate(divide="ignore", invalid="ignore"):
            det = j00 * j11 - j01 * j10
            dq = np.stack([(j11 * g[..., 0] - j01 * g[..., 1]) / det,
                           (j00 * g[..., 1] - j10 * g[..., 0]) / det], -1)
        q = q - dq
        if np.all(~(np.abs(dq) > tol)):
            break
    ok = np.all(np.abs(dq) <= 1e3 * tol, axis=-1)
    _, point = _path_gradient(q, c, s, n, surface)
    return np.where(ok[..., None], point, np.nan)


def surface_crossing(camera_center, points_w, n_water: float,
                     surface: WaterSurface | None = None) -> np.ndarray:
    """Surface point Q (..., 3) in W (m) where the light path from each underwater point
    ``points_w`` (..., 3, W, m) to ``camera_center`` (3,) crosses the water.

    Flat water at z = 0 when ``surface`` is None. On a height field NaN marks points where
    Newton did not converge (no stationary path near the flat-water one).
    """
    c = np.asarray(camera_center, float)
    s = np.asarray(points_w, float)
    c = np.broadcast_to(c, s.shape)
    if surface is None or isinstance(surface, FlatSurface):
        level = 0.0 if surface is None else surface.level
        return _flat_crossing(c, s, n_water, level)
    return _height_field_crossing(c, s, n_water, surface)
