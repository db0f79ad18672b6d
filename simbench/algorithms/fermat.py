"""Where light from an underwater point crosses the surface on its way to a camera.

Fermat's principle: the crossing Q minimises |Q - C| + n |S - Q| for camera centre C in
air and point S in water (all in W, metres). On flat water this is a 1-D problem in the
vertical plane through C and S (bracketed Newton on Snell's law); on a height field it is
a 2-D Newton on the horizontal position of Q.
"""

from __future__ import annotations

import numpy as np

from . import exact_flat
from .surface import FlatSurface, GridSurface, WaterSurface

_MAX_ITER = 100


def _offset_residual(u, D, hc, d, n):
    """F(u) = hc tan(theta) + d tan(phi) - D for u = sin(phi), and dF/du (flat water, m)."""
    ca, cw = np.sqrt(1.0 - (n * u) ** 2), np.sqrt(1.0 - u * u)
    f = hc * n * u / ca + d * u / cw - D
    df = hc * n / ca**3 + d / cw**3
    return f, df


def flat_crossing_distance(D, hc, d, n):
    """Horizontal distance (m) from the camera's foot to the crossing on flat water.

    D: horizontal camera-to-point distance (m); hc: camera height above the water (m);
    d: point depth below the water (m, > 0); n: refractive index of water.
    Solves hc tan(theta) + d tan(phi) = D with sin(theta) = n sin(phi) for u = sin(phi):
    F(u) is increasing and convex, so Newton started where F >= 0 descends monotonically
    to the root (no bracketing needed, also at grazing incidence). Iterates only on the
    points not yet converged.
    """
    D, hc, d = np.broadcast_arrays(*(np.asarray(a, float) for a in (D, hc, d)))
    shape = D.shape
    D, hc, d = D.ravel(), hc.ravel(), d.ravel()
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.minimum.reduce([D / (n * np.hypot(hc, D)), D / np.hypot(d, D), D / (hc * n + d)])
    act = np.flatnonzero(np.isfinite(u) & (D > 0) & (d > 0))
    for _ in range(_MAX_ITER):
        if act.size == 0:
            break
        ua = u[act]
        f, df = _offset_residual(ua, D[act], hc[act], d[act], n)
        u_new = np.maximum(ua - f / df, 0.0)
        u[act] = u_new
        act = act[~(ua - u_new <= 4 * np.finfo(float).eps * ua)]
    return _distance_from_angle(u, D, hc, d, n).reshape(shape)


def _distance_from_angle(u, D, hc, d, n):
    """q from sin(phi): the air leg hc tan(theta) or D - d tan(phi), whichever is less
    sensitive to rounding in u."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ca, cw = np.sqrt(1.0 - (n * u) ** 2), np.sqrt(1.0 - u * u)
        air = hc * n / ca**3 <= d / cw**3
        q = np.where(air, hc * n * u / ca, D - d * u / cw)
    return np.where(D > 0, q, 0.0)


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


def _height_field_crossing(c, s, n, surface, tol=1e-10, step=1e-7):
    """2-D Newton on the path-length gradient from the flat-water crossing, iterating only on
    the points not yet converged (finite-difference Jacobian of the analytic gradient)."""
    q = _flat_crossing(c, s, n, 0.0)[..., :2].reshape(-1, 2)
    cf, sf = c.reshape(-1, 3), s.reshape(-1, 3)
    done = np.zeros(len(q), bool)
    act = np.flatnonzero(np.isfinite(q).all(-1))
    for _ in range(_MAX_ITER // 2):
        if act.size == 0:
            break
        qa, ca, sa = q[act], cf[act], sf[act]
        g, _ = _path_gradient(qa, ca, sa, n, surface)
        gx, _ = _path_gradient(qa + [step, 0.0], ca, sa, n, surface)
        gy, _ = _path_gradient(qa + [0.0, step], ca, sa, n, surface)
        j00, j10 = (gx - g)[:, 0] / step, (gx - g)[:, 1] / step
        j01, j11 = (gy - g)[:, 0] / step, (gy - g)[:, 1] / step
        with np.errstate(divide="ignore", invalid="ignore"):
            det = j00 * j11 - j01 * j10
            dq = np.stack([(j11 * g[:, 0] - j01 * g[:, 1]) / det,
                           (j00 * g[:, 1] - j10 * g[:, 0]) / det], -1)
        q[act] = qa - dq
        conv = np.all(np.abs(dq) <= tol, axis=-1)
        done[act[conv]] = True
        act = act[~conv & np.isfinite(dq).all(-1)]
    _, point = _path_gradient(q, cf, sf, n, surface)
    return np.where(done[:, None], point, np.nan).reshape(s.shape)


def numpy_height_field_crossing(camera_center, points_w, n_water: float, surface) -> np.ndarray:
    """``surface_crossing`` on a height field by the NumPy 2-D Newton alone (no kernel):
    camera_center broadcast against points_w (..., 3) in W (m)."""
    s = np.asarray(points_w, float)
    return _height_field_crossing(np.broadcast_to(np.asarray(camera_center, float), s.shape), s,
                                  n_water, surface)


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
    if isinstance(surface, GridSurface) and exact_flat.AVAILABLE and np.ndim(camera_center) == 1:
        from .grid_crossing import grid_crossings  # the compiled kernel: the same Newton

        out = grid_crossings(np.asarray(camera_center, float), s, n_water, surface)
        flat, q = s.reshape(-1, 3), out.reshape(-1, 3)
        lost = np.flatnonzero(np.isnan(q).any(-1) & np.isfinite(flat).all(-1))
        if lost.size:  # the few the compiled arithmetic loses (grid_crossings) get NumPy's
            q[lost] = numpy_height_field_crossing(camera_center, flat[lost], float(n_water), surface)
        return out
    return _height_field_crossing(c, s, n_water, surface)
