"""The exact inverse on flat water, compiled: ``rectify_exact``'s 1-D search as one numba kernel.

For every point the same computation as the NumPy path (``refraction._solve_along_ray`` with
``fermat.flat_crossing_distance`` inside): along the left pixel's refracted ray
S(s) = q + s t, find the distance s (m) at which the right camera sees S at the measured
column. Newton kept in the bracket (0, inf), to |ds| <= tol, with the analytic slope (the
NumPy path takes a finite difference: one more crossing per step);
the right camera's view of S is Fermat's crossing of the flat surface (Newton on
u = sin(phi), monotone from its start), then the pinhole projection. ``rectify_flat`` fuses
the whole of ``rectify_exact`` on flat water (left projection, refraction, Eq. 5's start,
the search) into one pass with no temporaries, and splits large frames over threads.

Used when numba is installed (``AVAILABLE``); ``refraction.rectify_exact`` falls back to the
NumPy path otherwise, and on a height-field surface always.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache

import numpy as np

try:
    import numba
except ImportError:  # pragma: no cover - depends on the install
    numba = None

AVAILABLE = numba is not None
MAX_OUTER = 60
"""Newton steps along the ray at most (as the NumPy path)."""
MAX_INNER = 100
"""Newton steps of the surface crossing at most (as ``fermat._MAX_ITER``)."""

_EPS = float(np.finfo(float).eps)
QUADRATIC_INNER = 1e-9
"""The crossing's Newton also stops after a step of at most this fraction of sin(phi) when
the air ray is not grazing (n sin(phi) < QUADRATIC_SIN): F is smooth and convex there, so the
error left is of order the step's square (1e-18 of sin(phi)); near grazing the curvature
blows up and only the rounding-level test stops it."""
QUADRATIC_SIN = 0.95
QUADRATIC_OUTER = 1e-7
"""The search along the ray accepts a Newton (not bisection) step shorter than this (m) and
than 1e-3 of the step before, or whose error estimated from quadratic convergence
(step^3 / last^2) is at most ``tol``: its error is then of order (f'' / 2 f') ds^2
~ 1e-14 m, far inside ``tol``; otherwise it goes on to |ds| <= tol. Each step's crossing
starts from the one before carried to first order along the ray (d sin(phi) / ds)."""


def crossing_sin(u, big_d, hc, d, n):
    """Newton on F(u) = hc tan(theta) + d tan(phi) - D, u = sin(phi), from ``u``: from the
    cold start (F >= 0) it descends monotonically; from a warm start left of the root the
    first step lands right of it (F is convex), then descends."""
    last = math.inf
    for _ in range(MAX_INNER):
        ca, cw = math.sqrt(1.0 - (n * u) ** 2), math.sqrt(1.0 - u * u)
        f = hc * n * u / ca + d * u / cw - big_d
        df = hc * n / ca**3 + d / cw**3
        u_new = max(u - f / df, 0.0)
        step = abs(u - u_new)
        # at rounding level; or, away from grazing incidence (n u < QUADRATIC_SIN), a step
        # so small that Newton's quadratic convergence leaves an error of its square, or
        # whose error estimated from that convergence (step^3 / last^2) is at rounding level
        estimated = last < 1.0 and step * step * step <= 4 * _EPS * u * last * last
        done = step <= 4 * _EPS * u or (n * u_new < QUADRATIC_SIN and (
            step <= QUADRATIC_INNER * u or estimated))
        last = step
        u = u_new
        if done or u != u:
            break
    return u


def _cold_sin(big_d, hc, d, n):
    """The cold start of ``fermat.flat_crossing_distance``: a sin(phi) where F >= 0."""
    return min(big_d / (n * math.hypot(hc, big_d)), big_d / math.hypot(d, big_d),
               big_d / (hc * n + d))


def _column(sx, sy, sz, tx, ty, tz, cam, fx, cx, n, level, warm):
    """(column (px) at which the camera (cam: centre x, y, z, then the world-from-camera
    rotation row-major) sees the underwater point S through the flat surface z = level, and
    the crossing's sin(phi)). ``warm``: sin(phi) of a nearby point's crossing (the previous
    step along the same ray), or NaN for the cold start of ``fermat.flat_crossing_distance``;
    also d(column)/ds (px / m) as S moves along the unit direction t, by implicit
    differentiation of Snell's crossing (NaN where it is undefined), and d sin(phi) / ds
    (per m) from the same differentiation: the next step's warm start."""
    hc = cam[2] - level
    d = level - sz
    dx, dy = sx - cam[0], sy - cam[1]
    big_d = math.hypot(dx, dy)
    if big_d > 0:
        ex, ey = dx / big_d, dy / big_d
    else:
        ex, ey = 0.0, 0.0
    u_max = min(1.0 / n, 1.0)
    if big_d > 0 and d > 0 and 0.0 < warm < u_max and math.isfinite(big_d + hc):
        u = crossing_sin(warm, big_d, hc, d, n)
        if not (0.0 <= u < u_max):  # a warm start that overshot: start cold
            u = crossing_sin(_cold_sin(big_d, hc, d, n), big_d, hc, d, n)
    else:
        u = _cold_sin(big_d, hc, d, n)
        if math.isfinite(u) and big_d > 0 and d > 0:
            u = crossing_sin(u, big_d, hc, d, n)
    if big_d > 0:
        ca, cw = math.sqrt(1.0 - (n * u) ** 2), math.sqrt(1.0 - u * u)
        q = hc * n * u / ca if hc * n / ca**3 <= d / cw**3 else big_d - d * u / cw
    else:
        q = 0.0
    # the crossing Q in the camera frame: (Q - C) @ R
    px, py, pz = ex * q, ey * q, level - cam[2]
    x = px * cam[3] + py * cam[6] + pz * cam[9]
    z = px * cam[5] + py * cam[8] + pz * cam[11]
    if not z > 0:
        return math.nan, u, math.nan, math.nan
    # slope: dD = e . t_xy, dd = -t_z per metre along t; G(u, D, d) = 0 gives du, then dq
    # (the air leg) and de = (t_xy - e dD) / D
    ca, cw = math.sqrt(1.0 - (n * u) ** 2), math.sqrt(1.0 - u * u)
    d_big = ex * tx + ey * ty
    du = (d_big + (u / cw) * tz) / (hc * n / ca**3 + d / cw**3)
    dq = hc * n / ca**3 * du
    if big_d > 0:
        dex, dey = (tx - ex * d_big) / big_d, (ty - ey * d_big) / big_d
    else:
        dex, dey = math.nan, math.nan
    dpx, dpy = dq * ex + q * dex, dq * ey + q * dey
    dx_c = dpx * cam[3] + dpy * cam[6]
    dz_c = dpx * cam[5] + dpy * cam[8]
    return fx * x / z + cx, u, fx * (dx_c * z - x * dz_c) / (z * z), du


def _solve_one(qx, qy, qz, tx, ty, tz, ta, s, cam, fx, cx, n, level, tol):
    """The search along one refracted left ray: s (m) along q + s t where the camera sees column ``ta``, from
    the guess ``s``; NaN if it does not converge."""
    if not (math.isfinite(s) and s > 0):
        s = 0.1
    lo, hi = 0.0, math.inf
    # the right camera's crossing starts from the left ray's own sin(phi) (the cameras are
    # centimetres apart, so the two crossings' angles are close); a start that overshoots
    # falls back to the cold start in _column
    warm = math.sqrt(tx * tx + ty * ty)
    last = math.inf
    for _ in range(MAX_OUTER):
        col, u, slope, du = _col(qx + s * tx, qy + s * ty, qz + s * tz,
                                 tx, ty, tz, cam, fx, cx, n, level, warm)
        f = col - ta
        la = s if f < 0 else lo
        ha = s if f > 0 else hi
        s_new = s - f / slope
        newton = s_new > la and s_new < ha
        if not newton:
            s_new = 2.0 * s if math.isinf(ha) else 0.5 * (la + ha)
        step = abs(s_new - s)
        # the next crossing starts from this one carried to first order along the ray
        # (its own Newton then needs a step or two fewer; the answer is the same)
        warm = u + du * (s_new - s)
        if not math.isfinite(warm):
            warm = u
        s, lo, hi = s_new, la, ha
        if step <= tol or (newton and step <= QUADRATIC_OUTER and (
                step <= 1e-3 * last or step * step * step <= tol * last * last)):
            return s
        last = step
    return math.nan


def _rectify(a, left, lfx, lfy, lcx, lcy, right, rfx, rcx, focal_baseline, n, level, tol, out):
    """``refraction.rectify_exact`` on flat water for every apparent point a[i] (W), fused:
    the left pixel and z-depth of a[i], its ray refracted at z = level, Eq. 5's start (depth
    below z = 0 as the NumPy path takes it), the target column u_L - f b / z and the 1-D
    Newton search; out[i] = a[i] where the ray meets no water before a[i]."""
    for i in _prange(a.shape[0]):
        ax, ay, az = a[i, 0], a[i, 1], a[i, 2]
        out[i, 0], out[i, 1], out[i, 2] = ax, ay, az
        wx, wy, wz = ax - left[0], ay - left[1], az - left[2]
        x = wx * left[3] + wy * left[6] + wz * left[9]
        y = wx * left[4] + wy * left[7] + wz * left[10]
        z = wx * left[5] + wy * left[8] + wz * left[11]
        if not z > 0:
            continue
        ul, vl = lfx * x / z + lcx, lfy * y / z + lcy
        cx_, cy_ = (ul - lcx) / lfx, (vl - lcy) / lfy
        dx = left[3] * cx_ + left[4] * cy_ + left[5]
        dy = left[6] * cx_ + left[7] * cy_ + left[8]
        dz = left[9] * cx_ + left[10] * cy_ + left[11]
        norm = math.sqrt(dx * dx + dy * dy + dz * dz)
        dx, dy, dz = dx / norm, dy / norm, dz / norm
        if not dz < 0:
            continue
        s_q = -left[2] / dz
        s_q -= (left[2] + s_q * dz - level) / dz  # intersect_ray's Newton step on flat water
        if not s_q < math.sqrt(wx * wx + wy * wy + wz * wz):
            continue
        qx, qy, qz = left[0] + s_q * dx, left[1] + s_q * dy, left[2] + s_q * dz
        eta = 1.0 / n
        cos_i = -dz
        k = 1.0 - eta * eta * (1.0 - cos_i * cos_i)
        tx, ty = eta * dx, eta * dy
        tz = eta * dz + (eta * cos_i - math.sqrt(k))
        za = -az  # Eq. 5 (refraction.rectify_depth) in the paper frame: depth below z = 0
        if za > 0:
            r2 = (ax - left[0]) ** 2 + (ay - left[1]) ** 2
            big_h = za + left[2]
            eq5 = za * math.sqrt(n * n * big_h * big_h + (n * n - 1.0) * r2) / big_h
        else:
            eq5 = za
        s0 = (qz + eq5) / -tz
        ta = ul - focal_baseline / z
        if not math.isfinite(ta):
            out[i, 0] = out[i, 1] = out[i, 2] = math.nan
            continue
        s = _one(qx, qy, qz, tx, ty, tz, ta, s0, right, rfx, rcx, n, level, tol)
        out[i, 0], out[i, 1], out[i, 2] = qx + s * tx, qy + s * ty, qz + s * tz


if AVAILABLE:
    crossing_sin = numba.njit(crossing_sin, cache=True, error_model="numpy")
    _cold_sin = numba.njit(_cold_sin, cache=True, error_model="numpy")
    _col = numba.njit(_column, cache=True, error_model="numpy", fastmath=False)
    _prange = range
    _one = numba.njit(_solve_one, cache=True, error_model="numpy", fastmath=False)
    _rectify_kernel = numba.njit(_rectify, cache=True, error_model="numpy", fastmath=False,
                                 nogil=True)
else:  # pragma: no cover
    _col, _prange, _one, _rectify_kernel = _column, range, _solve_one, _rectify


def camera_array(cam) -> np.ndarray:
    """(12,) centre (W, m) then world-from-camera rotation row-major, as the kernels take it."""
    return np.concatenate([np.asarray(cam.center, float).ravel(),
                           np.asarray(cam.rotation, float).ravel()])


CHUNK_POINTS = 32768
"""Points per task when ``rectify_flat`` splits a frame over threads."""


@lru_cache(maxsize=1)
def _pool(workers: int) -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=workers, thread_name_prefix="exact_flat")


def _workers() -> int:
    """Threads for ``rectify_flat``: the CPUs this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def rectify_flat(apparent_points_w: np.ndarray, rig, n_water: float, level: float = 0.0,
                 tol: float = 1e-12) -> np.ndarray:
    """``refraction.rectify_exact`` on the flat surface z = level, as one compiled pass:
    true points (N, 3) in W (m) of the apparent points (N, 3) in W; the same answers as the
    NumPy path (tests hold them within 1e-9 m).

    Large inputs are cut into CHUNK_POINTS pieces run on a thread pool (the kernel releases
    the GIL): every point is solved on its own, so the result is the same bits however it
    is cut. Plain threads rather than numba's parallel loop, whose OpenMP workers spin after
    each call and slowed the next OpenBLAS product 6 -> 160 ms on 2 cores (measured), and
    whose workqueue layer must not be entered from two threads at once (Dask workers)."""
    a = np.ascontiguousarray(apparent_points_w, float).reshape(-1, 3)
    out = np.empty_like(a)
    lc, rc = rig.left, rig.right
    args = (camera_array(lc), float(lc.fx), float(lc.fy), float(lc.cx), float(lc.cy),
            camera_array(rc), float(rc.fx), float(rc.cx), float(rig.focal_baseline),
            float(n_water), float(level), float(tol))
    return run_chunked(_rectify_kernel, a, args, out)


def run_chunked(kernel, points: np.ndarray, args: tuple, out: np.ndarray) -> np.ndarray:
    """``kernel(points, *args, out)`` for a nogil kernel whose rows are independent, cut into
    CHUNK_POINTS rows per task over the module's thread pool when there are several CPUs
    (the same bits however it is cut); returns ``out``."""
    workers = _workers()
    if workers == 1 or points.shape[0] <= CHUNK_POINTS:
        kernel(points, *args, out)
        return out
    jobs = [_pool(workers).submit(kernel, points[i:i + CHUNK_POINTS], *args,
                                  out[i:i + CHUNK_POINTS])
            for i in range(0, points.shape[0], CHUNK_POINTS)]
    for job in jobs:
        job.result()
    return out
