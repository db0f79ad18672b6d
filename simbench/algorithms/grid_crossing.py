"""Fermat's surface crossing on a gridded height field, compiled: ``fermat``'s 2-D Newton as
one numba kernel over the points.

For every point the same equations as ``fermat._height_field_crossing`` on a
``surface.GridSurface``: start at the flat-water crossing (z = 0), then Newton on the
horizontal position of Q for a stationary path length |Q - C| + n |S - Q|, the gradient
analytic and, unlike the NumPy path's forward differences (``fermat``'s step), its Jacobian
analytic too (one evaluation per step instead of three; the same root), to |dq| <= TOL in
both components; the height field's elevation and slopes are bilinear in the grid's cells, the
edge values held outside (``GridSurface._cells``). NaN where Newton does not converge.

Large inputs run in chunks on ``exact_flat``'s thread pool (the kernel releases the GIL; the
same bits however cut); not numba's parallel loop, whose spinning threads slowed the NumPy
work around them.
Used by ``fermat.surface_crossing`` when numba is installed (``exact_flat.AVAILABLE``).
"""

from __future__ import annotations

import math

import numpy as np

from . import exact_flat
from .surface import FlatSurface

TOL = 1e-10
"""Convergence: both components of the Newton step (m) at most this (as the NumPy path)."""
MAX_ITER = 50
"""Newton steps at most (``fermat._MAX_ITER // 2``)."""
QUADRATIC = 1e-12
"""``apparent_and_crossing``'s Newton also stops once the error it leaves, estimated from
quadratic convergence, is at most this (m) (see ``_newton``); ``grid_crossings`` goes on to
TOL, as NumPy."""


def _cell(x, y, grid):
    """(row i, column j, fractions u along y, v along x) of (x, y) in the grid:
    grid = (x0, y0, dx, dy, ny, nx, 1 / dx, 1 / dy)."""
    x0, y0, ny, nx = grid[0], grid[1], grid[4], grid[5]
    fx = min(max((x - x0) * grid[6], 0.0), nx - 1.000001)
    fy = min(max((y - y0) * grid[7], 0.0), ny - 1.000001)
    if fx != fx:
        fx = 0.0
    if fy != fy:
        fy = 0.0
    i, j = int(fy), int(fx)
    return i, j, fy - i, fx - j


def _lerp(a, i, j, u, v):
    return ((1 - u) * ((1 - v) * a[i, j] + v * a[i, j + 1])
            + u * ((1 - v) * a[i + 1, j] + v * a[i + 1, j + 1]))


def _d_lerp(a, i, j, u, v, grid):
    """(d/dx, d/dy) (per m) of the bilinear interpolant of ``a`` in cell (i, j) at (u, v)."""
    ddx = ((1 - u) * (a[i, j + 1] - a[i, j]) + u * (a[i + 1, j + 1] - a[i + 1, j])) * grid[6]
    ddy = ((1 - v) * (a[i + 1, j] - a[i, j]) + v * (a[i + 1, j + 1] - a[i, j + 1])) * grid[7]
    return ddx, ddy


def _gradient_jacobian(qx, qy, c, sx_, sy_, sz_, n, grid, z, gx, gy):
    """The path length's gradient g = (d/dqx, d/dqy) |Q - C| + n |S - Q| at the horizontal
    position q (Q on the bilinear height field) and its analytic Jacobian d g_i / d q_j (per m):
    with w = a / |a| - n b / |b| (a = Q - C, b = S - Q) and Q moving by m_j = (e_j, dz/dq_j),
    d w = (m - a^ (a^ . m)) / |a| + n (m - b^ (b^ . m)) / |b|, and g_i = w_i + w_z s_i with
    the bilinear slopes s and their cell derivatives. Outside the grid (edge values held) the
    derivatives along the clamped axis are 0."""
    i, j, u, v = _cell(qx, qy, grid)
    qz = _lerp(z, i, j, u, v)
    slx, sly = _lerp(gx, i, j, u, v), _lerp(gy, i, j, u, v)
    zx, zy = _d_lerp(z, i, j, u, v, grid)
    sxx, sxy = _d_lerp(gx, i, j, u, v, grid)
    syx, syy = _d_lerp(gy, i, j, u, v, grid)
    fx = (qx - grid[0]) * grid[6]
    fy = (qy - grid[1]) * grid[7]
    if not (0.0 <= fx <= grid[5] - 1.000001):
        zx = sxx = syx = 0.0
    if not (0.0 <= fy <= grid[4] - 1.000001):
        zy = sxy = syy = 0.0
    ax, ay, az = qx - c[0], qy - c[1], qz - c[2]
    bx, by, bz = sx_ - qx, sy_ - qy, sz_ - qz
    ia = 1.0 / math.sqrt(ax * ax + ay * ay + az * az)  # 1 / |a|, 1 / |b|
    ib = 1.0 / math.sqrt(bx * bx + by * by + bz * bz)
    ax, ay, az, bx, by, bz = ax * ia, ay * ia, az * ia, bx * ib, by * ib, bz * ib
    nb = n * ib
    wx, wy, wz = ax - n * bx, ay - n * by, az - n * bz
    g0, g1 = wx + wz * slx, wy + wz * sly
    # column j = 0 (m = (1, 0, zx)) and j = 1 (m = (0, 1, zy))
    pa, pb = ax + az * zx, bx + bz * zx
    dwx0 = (1.0 - ax * pa) * ia + (1.0 - bx * pb) * nb
    dwy0 = (-ay * pa) * ia + (-by * pb) * nb
    dwz0 = (zx - az * pa) * ia + (zx - bz * pb) * nb
    pa, pb = ay + az * zy, by + bz * zy
    dwx1 = (-ax * pa) * ia + (-bx * pb) * nb
    dwy1 = (1.0 - ay * pa) * ia + (1.0 - by * pb) * nb
    dwz1 = (zy - az * pa) * ia + (zy - bz * pb) * nb
    j00 = dwx0 + dwz0 * slx + wz * sxx
    j01 = dwx1 + dwz1 * slx + wz * sxy
    j10 = dwy0 + dwz0 * sly + wz * syx
    j11 = dwy1 + dwz1 * sly + wz * syy
    return g0, g1, j00, j01, j10, j11


def _flat_start(c, sx_, sy_, sz_, n):
    """The crossing's horizontal position on flat water at z = 0 (``fermat._flat_crossing``)."""
    hc, d = c[2], -sz_
    dx, dy = sx_ - c[0], sy_ - c[1]
    big_d = math.hypot(dx, dy)
    if not big_d > 0:
        return c[0], c[1]
    u = min(big_d / (n * math.hypot(hc, big_d)), big_d / math.hypot(d, big_d), big_d / (hc * n + d))
    if math.isfinite(u) and d > 0:
        u = _crossing_sin(u, big_d, hc, d, n)
    ca, cw = math.sqrt(1.0 - (n * u) ** 2), math.sqrt(1.0 - u * u)
    q = hc * n * u / ca if hc * n / ca**3 <= d / cw**3 else big_d - d * u / cw
    return c[0] + q * dx / big_d, c[1] + q * dy / big_d


def _newton(qx, qy, c, sx_, sy_, sz_, n, grid, z, gx, gy, quadratic):
    """2-D Newton from (qx, qy) for the crossing of the light from S = (sx_, sy_, sz_) to the
    camera centre c: (x, y, z) of Q (W, m), NaN when it does not converge in MAX_ITER steps.
    Stops after a step of at most TOL in both components, or (``quadratic`` > 0) after a step
    of at most 1e-5 m whose quadratic-convergence estimate of the error left, C step^2 with
    C = step / last^2 measured from the step before, is at most ``quadratic`` (m): where
    convergence is only linear the estimate is large and Newton goes on. Also the Jacobian
    (j00, j01, j10, j11) of the last step, for ``_moved_start``."""
    last = math.inf
    for _ in range(MAX_ITER):
        g0, g1, j00, j01, j10, j11 = _grad_jac(qx, qy, c, sx_, sy_, sz_, n, grid, z, gx, gy)
        det = j00 * j11 - j01 * j10
        d0 = (j11 * g0 - j01 * g1) / det
        d1 = (j00 * g1 - j10 * g0) / det
        qx, qy = qx - d0, qy - d1
        step = max(abs(d0), abs(d1))
        quadratic_done = (step <= 1e-5 and last < 1.0
                          and step * step * step <= quadratic * last * last)
        if step <= TOL or quadratic_done:
            i, j, u, v = _cell(qx, qy, grid)
            return qx, qy, _lerp(z, i, j, u, v), j00, j01, j10, j11
        if not (math.isfinite(d0) and math.isfinite(d1)):
            break
        last = step
    return math.nan, math.nan, math.nan, math.nan, math.nan, math.nan, math.nan


def _crossings(s, c, n, grid, z, gx, gy, out):
    for k in range(s.shape[0]):
        out[k, 0] = out[k, 1] = out[k, 2] = math.nan
        sx_, sy_, sz_ = s[k, 0], s[k, 1], s[k, 2]
        qx, qy = _start(c, sx_, sy_, sz_, n)
        if not (math.isfinite(qx) and math.isfinite(qy)):
            continue
        q = _newton(qx, qy, c, sx_, sy_, sz_, n, grid, z, gx, gy, 0.0)
        out[k, 0], out[k, 1], out[k, 2] = q[0], q[1], q[2]


def _warm_crossing(hx, hy, c, sx_, sy_, sz_, n, grid, z, gx, gy):
    """``_newton``'s (Q's x, y, z, the Jacobian) from the hint (hx, hy) when it is finite,
    else (or when that fails) from the flat-water crossing; NaN when neither converges."""
    nan = math.nan
    q = (nan, nan, nan, nan, nan, nan, nan)
    if math.isfinite(hx) and math.isfinite(hy):
        q = _newton(hx, hy, c, sx_, sy_, sz_, n, grid, z, gx, gy, QUADRATIC)
    if q[0] != q[0]:
        fx, fy = _start(c, sx_, sy_, sz_, n)
        if math.isfinite(fx) and math.isfinite(fy):
            q = _newton(fx, fy, c, sx_, sy_, sz_, n, grid, z, gx, gy, QUADRATIC)
    return q


def _moved_start(q, c, c2, grid, gx, gy):
    """Where the light from the same point to a camera at c2 near c crosses, to first order
    in c2 - c, from c's crossing q (``_newton``'s result, with its Jacobian J): the gradient
    g(Q, C) = 0 of the path length moves by dg = (dw_x + dw_z s_x, dw_y + dw_z s_y) with
    dw = -(dC - a^ (a^ . dC)) / |a| (a = Q - C; the slopes s are Q's), so Q moves by
    -J^-1 dg (the implicit function theorem). A Newton start (NaN when q is)."""
    qx, qy, qz, j00, j01, j10, j11 = q
    ax, ay, az = qx - c[0], qy - c[1], qz - c[2]
    la = math.sqrt(ax * ax + ay * ay + az * az)
    ax, ay, az = ax / la, ay / la, az / la
    ex, ey, ez = c2[0] - c[0], c2[1] - c[1], c2[2] - c[2]
    dot = ax * ex + ay * ey + az * ez
    wx, wy, wz = -(ex - ax * dot) / la, -(ey - ay * dot) / la, -(ez - az * dot) / la
    i, j, u, v = _cell(qx, qy, grid)
    g0, g1 = wx + wz * _lerp(gx, i, j, u, v), wy + wz * _lerp(gy, i, j, u, v)
    det = j00 * j11 - j01 * j10
    return qx - (j11 * g0 - j01 * g1) / det, qy - (j00 * g1 - j10 * g0) / det


def _pixel(px, py, pz, cam, fx, fy, cx, cy):
    """(u, v) (px) of the W point p in the camera (cam: centre, then rotation row-major);
    NaN at or behind the camera."""
    ax, ay, az = px - cam[0], py - cam[1], pz - cam[2]
    xc = ax * cam[3] + ay * cam[6] + az * cam[9]
    yc = ax * cam[4] + ay * cam[7] + az * cam[10]
    zc = ax * cam[5] + ay * cam[8] + az * cam[11]
    if not zc > 0:
        return math.nan, math.nan
    return fx * xc / zc + cx, fy * yc / zc + cy


def _apparent(sh, cl, cr, fx, fy, cx, cy, fb, n, level, cls, crs, grid, z, gx, gy, out):
    """Per row of sh = (S x, y, z, hint x, y): out = (apparent point x, y, z, vertical
    disparity, right camera's crossing x, y, z); ``refraction.apparent_point_and_crossing``.
    level: NaN for the gridded sea (grid, z, gx, gy), else flat water at z = level, where
    each crossing is Snell's (``_flat_start``, to rounding; cls, crs: the camera arrays with
    their heights above that level)."""
    for k in range(sh.shape[0]):
        for m in range(7):
            out[k, m] = math.nan
        sx_, sy_, sz_ = sh[k, 0], sh[k, 1], sh[k, 2]
        if not (math.isfinite(sx_) and math.isfinite(sy_) and math.isfinite(sz_)):
            continue
        if level == level:  # flat water
            if sz_ < level:
                lx, ly = _start(cls, sx_, sy_, sz_ - level, n)
                rx, ry = _start(crs, sx_, sy_, sz_ - level, n)
                lz = rz = level
            else:
                lx, ly, lz, rx, ry, rz = sx_, sy_, sz_, sx_, sy_, sz_
        elif sz_ < _lerp(z, *_cell(sx_, sy_, grid)):
            ql = _warm_crossing(sh[k, 3], sh[k, 4], cl, sx_, sy_, sz_, n, grid, z, gx, gy)
            hx, hy = _moved_start(ql, cl, cr, grid, gx, gy)
            qr = _warm_crossing(hx, hy, cr, sx_, sy_, sz_, n, grid, z, gx, gy)
            lx, ly, lz, rx, ry, rz = ql[0], ql[1], ql[2], qr[0], qr[1], qr[2]
        else:
            lx, ly, lz, rx, ry, rz = sx_, sy_, sz_, sx_, sy_, sz_
        out[k, 4], out[k, 5], out[k, 6] = rx, ry, rz
        ul, vl = _pixel(lx, ly, lz, cl, fx, fy, cx, cy)
        ur, vr = _pixel(rx, ry, rz, cr, fx, fy, cx, cy)
        out[k, 3] = vl - vr
        disparity = ul - ur
        if not disparity > 0:
            continue
        zc = fb / disparity
        xc, yc = (ul - cx) / fx * zc, (vl - cy) / fy * zc
        for m in range(3):
            out[k, m] = cl[3 + 3 * m] * xc + cl[4 + 3 * m] * yc + cl[5 + 3 * m] * zc + cl[m]


if exact_flat.AVAILABLE:
    import numba

    _jit = dict(cache=True, error_model="numpy")
    _crossing_sin = exact_flat.crossing_sin
    _cell = numba.njit(_cell, **_jit)
    _lerp = numba.njit(_lerp, **_jit)
    _d_lerp = numba.njit(_d_lerp, **_jit)
    _grad_jac = numba.njit(_gradient_jacobian, **_jit)
    _start = numba.njit(_flat_start, **_jit)
    _newton = numba.njit(_newton, **_jit)
    _kernel = numba.njit(_crossings, nogil=True, **_jit)
    _warm_crossing = numba.njit(_warm_crossing, **_jit)
    _moved_start = numba.njit(_moved_start, **_jit)
    _pixel = numba.njit(_pixel, **_jit)
    _apparent_kernel = numba.njit(_apparent, nogil=True, **_jit)
else:  # pragma: no cover - depends on the install
    _kernel = _apparent_kernel = None


def grid_crossings(camera_center: np.ndarray, points_w: np.ndarray, n_water: float,
                   surface) -> np.ndarray:
    """Surface points Q (..., 3) in W (m) where the light from each underwater point
    ``points_w`` (..., 3) to ``camera_center`` (3,) crosses the GridSurface ``surface``;
    NaN where Newton did not converge. Far from the root Newton's iterates are sensitive to
    the last bit: on about 1 in 100,000 points (measured on random seas) the compiled
    arithmetic wanders off where NumPy's converges; ``fermat.surface_crossing``, the one
    dispatch point, gives those the NumPy path."""
    s = np.asarray(points_w, float)
    flat = np.ascontiguousarray(s.reshape(-1, 3))
    out = np.empty_like(flat)
    exact_flat.run_chunked(_kernel, flat, (np.ascontiguousarray(camera_center, float),
                                           float(n_water), _grid(surface)) + _fields(surface), out)
    return out.reshape(s.shape)


def _grid(surface) -> np.ndarray:
    """The kernels' grid description (x0, y0, dx, dy, n_y, n_x, 1 / dx, 1 / dy) of a
    GridSurface."""
    return np.array([surface.x0, surface.y0, surface.dx, surface.dy, surface.z.shape[0],
                     surface.z.shape[1], 1.0 / surface.dx, 1.0 / surface.dy], float)


def _fields(surface) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The GridSurface's elevation and slopes, contiguous, as the kernels take them."""
    return tuple(np.ascontiguousarray(a, float) for a in (surface.z, surface.sx, surface.sy))


class _Flat:
    """A stand-in 2 x 2 grid for the kernel's unused gridded-sea arguments on flat water."""

    x0 = y0 = 0.0
    dx = dy = 1.0
    z = sx = sy = np.zeros((2, 2))


_FLAT_GRID = _Flat()


def apparent_and_crossing(points_w: np.ndarray, rig, n_water: float, surface,
                          left_hint: np.ndarray | None = None):
    """``refraction.apparent_point_and_crossing`` on a GridSurface, or on flat water (None or
    a FlatSurface: Snell's crossings, to rounding, the hint unused), as one compiled pass:
    (apparent points (..., 3) W (m), vertical disparity (...) px, the right camera's crossing
    (..., 3) W (m)) of the true points (..., 3) in W.

    The same Fermat crossings as ``grid_crossings``, found from warm starts: the left path's
    Newton starts at ``left_hint`` (..., 2), a horizontal position near its crossing (e.g.
    where the pixel's ray met the rendered water mesh; NaN or None: the flat-water crossing),
    the right path's at the left crossing moved to first order in the baseline
    (``_moved_start``); a start that does not converge is retried from the flat-water
    crossing. Where a wavy surface has several stationary paths, the one nearest the start
    is found; a point
    whose crossing neither start finds gets NaN. Each Newton stops as ``_newton`` with
    QUADRATIC (an error estimated at <= 1e-12 m; tests hold them within 1e-9 m of
    ``grid_crossings``')."""
    s = np.asarray(points_w, float)
    flat = s.reshape(-1, 3)
    level = np.nan
    if surface is None or isinstance(surface, FlatSurface):
        level = 0.0 if surface is None else float(surface.level)
        surface = _FLAT_GRID
    sh = np.empty((flat.shape[0], 5))
    sh[:, :3] = flat
    sh[:, 3:] = np.nan if left_hint is None else np.asarray(left_hint, float).reshape(-1, 2)
    lc, rc = rig.left, rig.right
    cams = [exact_flat.camera_array(c) for c in (lc, rc)]
    lift = np.zeros(12)
    lift[2] = 0.0 if np.isnan(level) else level  # camera heights above the flat water
    shifted = [c - lift for c in cams]
    out = np.empty((flat.shape[0], 7))
    exact_flat.run_chunked(_apparent_kernel, sh, (
        cams[0], cams[1], float(lc.fx), float(lc.fy), float(lc.cx), float(lc.cy),
        float(rig.focal_baseline), float(n_water), level, shifted[0], shifted[1],
        _grid(surface)) + _fields(surface), out)
    shape = s.shape[:-1]
    return out[:, :3].reshape(s.shape), out[:, 3].reshape(shape), out[:, 4:].reshape(s.shape)
