"""Linear (Airy) dispersion relation omega^2 = g k tanh(k d), vectorized.

omega in rad/s, k in rad/m, depth d in m (None or inf is deep water), speeds in m/s.
"""

from __future__ import annotations

import numpy as np

G = 9.80665  # standard gravity (m/s^2)
_MAX_NEWTON = 60


def _depth_array(depth: np.ndarray | float | None) -> np.ndarray:
    """Depth as a float array (m); None -> inf (deep). Raises ValueError unless > 0."""
    d = np.asarray(np.inf if depth is None else depth, dtype=float)
    if np.any(~(d > 0)):
        raise ValueError(f"depth must be > 0 m (or None / inf for deep water), got {depth!r}")
    return d


def _solve_kd(y: np.ndarray) -> np.ndarray:
    """Solve x tanh(x) = y for x >= 0 (y = omega^2 d / g >= 0) by Newton from Eckart's guess."""
    x = y / np.sqrt(np.tanh(np.where(y > 0, y, 1.0)))
    x = np.where(y > 0, x, 0.0)
    live = y > 0
    for _ in range(_MAX_NEWTON):
        th = np.tanh(x[live])
        step = (x[live] * th - y[live]) / (th + x[live] * (1.0 - th * th))
        x[live] -= step
        done = np.abs(step) <= 1e-10 * x[live]  # quadratic: the next error is ~1e-20
        if done.all():
            break
        live[np.flatnonzero(live)[done]] = False
    return x


def wavenumber(omega: np.ndarray | float, depth: np.ndarray | float | None = None) -> np.ndarray:
    """Wavenumber k (rad/m) for angular frequency omega (rad/s, >= 0) at water depth (m).

    Solves omega^2 = g k tanh(k d); depth None or inf gives the deep-water k = omega^2 / g.
    omega and depth broadcast.
    """
    w = np.asarray(omega, dtype=float)
    if np.any(~(w >= 0)):
        raise ValueError(f"omega must be >= 0 rad/s, got {omega!r}")
    w, d = np.broadcast_arrays(w, _depth_array(depth))
    deep = np.isinf(d)
    k = np.array(w**2 / G, dtype=float)  # a writable copy, 0-d for scalars
    if not deep.all():
        shallow = ~deep
        k[shallow] = _solve_kd(k[shallow] * d[shallow]) / d[shallow]
    return k


def phase_speed(omega: np.ndarray | float, depth: np.ndarray | float | None = None) -> np.ndarray:
    """Phase speed c = omega / k (m/s); its omega -> 0 limit sqrt(g d) where omega = 0."""
    w = np.asarray(omega, dtype=float)
    k = wavenumber(w, depth)
    w, d = np.broadcast_arrays(w, _depth_array(depth))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(k > 0, w / k, np.sqrt(G * d))


def group_speed(omega: np.ndarray | float, depth: np.ndarray | float | None = None) -> np.ndarray:
    """Group speed c_g = c / 2 (1 + 2 k d / sinh(2 k d)) (m/s); c / 2 in deep water."""
    w = np.asarray(omega, dtype=float)
    k = wavenumber(w, depth)
    d = np.broadcast_to(_depth_array(depth), k.shape)
    with np.errstate(invalid="ignore"):
        kd2 = 2.0 * k * d  # inf in deep water
    small = kd2 < 700.0
    safe = np.where(small & (kd2 > 0), kd2, 1.0)
    ratio = np.where(small, np.where(kd2 > 0, safe / np.sinh(safe), 1.0), 0.0)
    return 0.5 * phase_speed(w, depth) * (1.0 + ratio)
