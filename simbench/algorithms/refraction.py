"""Depth correction for underwater points seen from air (paper Section III-B, IV-B).

Three pieces:
- ``rectify_depth``: the paper's correction, Eq. 2-5 (and Eq. 10 with a rotation angle beta),
  in the paper frame P (origin on the water below the camera, z = depth, positive down).
- ``apparent_point``: the forward model. What a rectified stereo pair reports for a true
  underwater point: each camera sees it through the surface (Fermat's principle), the pair
  measures the horizontal disparity, and the point lands on the left pixel's ray at
  Z = f B / d. Not the paper's: our truth generator.
- ``rectify_exact``: the inverse of that forward model.
"""

from __future__ import annotations

import numpy as np

from . import N_WATER, exact_flat
from .camera import StereoRig, to_paper_frame
from .fermat import surface_crossing
from .surface import FlatSurface, GridSurface, WaterSurface, intersect_ray, normals, refract

PAPER_N_WATER = 1.33
"""The index the paper uses in Eq. 3 (gamma = 1.33)."""


def _check_h_n(h, n_water) -> None:
    if not np.all(np.asarray(h) > 0):
        raise ValueError(f"h must be > 0 m (camera height above the water), got {h}")
    if not np.all(np.asarray(n_water) > 1):
        raise ValueError(f"n_water must be > 1, got {n_water}")


def rectify_depth(x, y, z_apparent, h, beta=0.0, n_water=PAPER_N_WATER):
    """True depth of an underwater point from its apparent position (Eq. 5; Eq. 10 if beta).

    x, y: apparent horizontal position in the paper frame P (m); z_apparent: apparent depth
    below the water (m, positive down); h: camera height above the water (m);
    beta: boat rotation angle of Eq. 10 (rad); n_water: refractive index (paper: 1.33).
    Returns the rectified depth (m), broadcast over the inputs.

    Eq. 2-5 give z = z' tan(theta) / tan(phi) with tan(theta) = r / (h + z') and Snell's
    sin(theta) = n sin(phi); we evaluate the algebraically identical
    z = z' sqrt(n^2 H^2 + (n^2 - 1) r^2) / H,  H = h + z',
    which is finite and exact straight below the camera (r = 0, where Eq. 5 is 0/0 and the
    limit is n z') and at grazing incidence. Eq. 10 is the same with r -> r - h sin(beta),
    H -> h cos(beta) + z' (the incidence angle taken from those rotated lengths; this reading
    reproduces the paper's Table IV, but only with beta's sign flipped: see
    ``simbench.bench.experiments.replication``). NaN stays NaN; points at or above the surface
    (z' <= 0) are not seen through water and are returned unchanged.
    """
    _check_h_n(h, n_water)
    shape = np.broadcast_shapes(*(np.shape(a) for a in (x, y, z_apparent, h, beta)))
    x, y, z = (np.broadcast_to(np.asarray(a, float), shape).reshape(-1)
               for a in (x, y, z_apparent))
    n2 = float(n_water) ** 2
    if np.ndim(h) == 0 and np.ndim(beta) == 0 and beta == 0:
        r2 = x * x
        r2 += y * y
        H = z + h
    else:
        h, beta = (np.broadcast_to(a, shape).reshape(-1) for a in (h, beta))
        r = np.hypot(x, y) - h * np.sin(beta)
        r2, H = r * r, h * np.cos(beta) + z
    with np.errstate(invalid="ignore", divide="ignore"):
        r2 *= n2 - 1.0
        root = H * H
        root *= n2
        root += r2
        np.sqrt(root, out=root)
        root *= z
        root /= H
    out = np.where(z > 0, root, z).reshape(shape)
    return out[()] if out.ndim == 0 else out


def _underwater(points_w, surface: WaterSurface | None):
    p = np.asarray(points_w, float)
    level = 0.0 if surface is None else surface.elevation(p[..., 0], p[..., 1])
    return p[..., 2] < level


def _seen_at(camera, points_w, under, n_water, surface):
    """(u, v) pixel at which ``camera`` sees each point, through the water where ``under``,
    and the point it looks at: the surface crossing, or the point itself above water."""
    q = np.array(points_w, dtype=float)
    if np.any(under):  # only the points under water have a crossing to find
        q[under] = surface_crossing(camera.center, q[under], n_water, surface)
    u, v, _ = camera.project(q)
    return u, v, q


def apparent_point(true_points_w, rig: StereoRig, n_water: float = N_WATER,
                   surface: WaterSurface | None = None):
    """What a rectified stereo pair measures for true points (forward model).

    true_points_w: true points (..., 3) in W (m); rig: the stereo rig (pose in W);
    n_water: refractive index; surface: water height field (flat z = 0 when None).
    Returns (apparent points (..., 3) in W (m), vertical disparity v_L - v_R (px)).
    Points above the water are returned as they are (zero vertical disparity); NaN where
    the disparity is not positive or a surface crossing was not found.
    """
    apparent, vertical, _ = apparent_point_and_crossing(true_points_w, rig, n_water, surface)
    return apparent, vertical


def apparent_point_and_crossing(true_points_w, rig: StereoRig, n_water: float = N_WATER,
                                surface: WaterSurface | None = None, left_hint=None):
    """``apparent_point``'s (apparent points, vertical disparity) and, (..., 3) in W (m), the
    point the right camera looks at for each: where its light path crosses the surface (the
    true point itself above water; NaN where no crossing was found). For callers that trace
    the right camera's path further (the renderer's occlusion test).

    On flat water or a GridSurface with numba installed this is
    ``grid_crossing.apparent_and_crossing``, one compiled pass; on a GridSurface its left
    crossings start from ``left_hint`` (..., 2), horizontal positions near them in W (m)
    (e.g. where each pixel's ray met the rendered water; NaN: no hint): where a wavy surface
    has several stationary paths it finds the one nearest the hint. Elsewhere the hint is
    not used."""
    _check_h_n(rig.height, n_water)
    s = np.asarray(true_points_w, float)
    compiled = surface is None or isinstance(surface, (FlatSurface, GridSurface))
    if exact_flat.AVAILABLE and compiled:
        from .grid_crossing import apparent_and_crossing

        return apparent_and_crossing(s, rig, n_water, surface, left_hint)
    under = _underwater(s, surface)
    ul, vl, _ = _seen_at(rig.left, s, under, n_water, surface)
    ur, vr, q_right = _seen_at(rig.right, s, under, n_water, surface)
    disparity = ul - ur
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(disparity > 0, rig.focal_baseline / disparity, np.nan)
    return rig.left.back_project(ul, vl, z), vl - vr, q_right


def _eq5_start(apparent_w, rig, n_water):
    """Eq. 5 depth (m, positive down) of apparent points, for Newton's first guess."""
    p = to_paper_frame(apparent_w, rig)
    return rectify_depth(p[..., 0], p[..., 1], p[..., 2], rig.height, n_water=n_water)


def _right_column(s, rig, n_water, surface):
    return _seen_at(rig.right, s, np.ones(s.shape[:-1], bool), n_water, surface)[0]


def _solve_along_ray(origin, direction, target_u, s0, rig, n_water, surface, tol=1e-12):
    """Distance s (m) along the refracted left rays (N, 3) where the right camera sees column
    ``target_u``. Newton with a finite-difference slope, kept in the bracket (0, inf), on the
    rays not yet converged; NaN where it does not converge."""
    s = np.where(np.isfinite(s0) & (s0 > 0), s0, 0.1)
    lo, hi = np.zeros_like(s), np.full_like(s, np.inf)
    done = np.zeros(s.shape, bool)
    act = np.flatnonzero(np.isfinite(target_u))
    for _ in range(60):
        if act.size == 0:
            break
        o, d, sa, ta = origin[act], direction[act], s[act], target_u[act]
        ds = 1e-7 * np.maximum(sa, 1e-3)
        both = np.concatenate([sa, sa + ds])
        cols = _right_column(np.concatenate([o, o]) + both[:, None] * np.concatenate([d, d]),
                             rig, n_water, surface)
        f, f2 = cols[: act.size] - ta, cols[act.size:] - ta
        la, ha = np.where(f < 0, sa, lo[act]), np.where(f > 0, sa, hi[act])
        with np.errstate(divide="ignore", invalid="ignore"):
            s_new = sa - f * ds / (f2 - f)
        fallback = np.where(np.isinf(ha), 2.0 * sa, 0.5 * (la + ha))
        s_new = np.where((s_new > la) & (s_new < ha), s_new, fallback)
        s[act], lo[act], hi[act] = s_new, la, ha
        conv = np.abs(s_new - sa) <= tol
        done[act[conv]] = True
        act = act[~conv]
    return np.where(done, s, np.nan)


def rectify_exact(apparent_points_w, rig: StereoRig, n_water: float = N_WATER,
                  surface: WaterSurface | None = None):
    """True points (..., 3) in W (m) whose ``apparent_point`` is the observed one.

    apparent_points_w: what the stereo pair measured (..., 3) in W (m); rig, n_water and
    surface as in ``apparent_point``. The true point lies on the left pixel's ray refracted
    at the surface (the left pixel is exact in the forward model), so the inverse is a 1-D
    search along that refracted ray for the depth at which the right camera sees the
    measured disparity, started from Eq. 5's estimate. This keeps the vertical disparity
    the forward model has (intersecting two same-row refracted rays drops it).
    Points whose ray meets no water before them are returned as they are.
    """
    _check_h_n(rig.height, n_water)
    a = np.asarray(apparent_points_w, float)
    surf = FlatSurface() if surface is None else surface
    if exact_flat.AVAILABLE and isinstance(surf, FlatSurface):  # the compiled, fused kernel
        return exact_flat.rectify_flat(a, rig, n_water, surf.level).reshape(a.shape)
    flat = a.reshape(-1, 3)
    out = flat.copy()
    cam = rig.left
    ul, vl, za = cam.project(flat)
    ray = cam.ray_directions(ul, vl)
    c = np.broadcast_to(cam.center, flat.shape)
    s_q = intersect_ray(c, ray, surf)
    under = s_q < np.linalg.norm(flat - cam.center, axis=-1)
    if np.any(under):
        q = c[under] + s_q[under, None] * ray[under]
        t = refract(ray[under], normals(surf, q[:, 0], q[:, 1]), 1.0 / n_water)
        s0 = (q[:, 2] + _eq5_start(flat[under], rig, n_water)) / -t[:, 2]
        target = ul[under] - rig.focal_baseline / za[under]
        s = _solve_along_ray(q, t, target, s0, rig, n_water, surface)
        out[under] = q + s[:, None] * t
    return out.reshape(a.shape)
