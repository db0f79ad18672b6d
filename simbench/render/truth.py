"""Per-pixel ground truth of the left camera, by casting pixel-centre rays in the Mitsuba scene.

For each pixel: the first opaque surface along the refracted path (true 3-D point in W,
z-depth in the left camera frame, object id, under or above water), and the depth a
rectified stereo pair measures there (the apparent point of ``algorithms.refraction``:
the true point seen by both cameras through the water by Fermat's principle, horizontal
disparity, Z = f B / d), its vertical disparity, and a validity mask.

A pixel is invalid when the ray misses, when a refracted ray meets the surface again from
below, when the right camera does not see the true point (out of its image, or occluded
on either leg of its light path), or when the Fermat path found does not lead back to the
left pixel (a wavy surface can give several solutions or none).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simbench.algorithms.camera import StereoRig
from simbench.algorithms.refraction import apparent_point_and_crossing
from simbench.algorithms.surface import refract

PIXEL_TOL = 0.5
"""Largest distance (px) between a pixel and where its apparent point projects."""


@dataclass(frozen=True, eq=False)
class Hits:
    """Ray-cast results: distance t (m, inf = miss), point p (N, 3) W, shading normal n
    (N, 3), Mitsuba shape id (0 = miss)."""

    t: np.ndarray
    p: np.ndarray
    n: np.ndarray
    shape: np.ndarray


def cast(mi, scene, origins: np.ndarray, dirs: np.ndarray) -> Hits:
    """Intersect rays (N, 3) in W with the scene (float32 inside Mitsuba)."""
    if mi.variant().startswith("scalar"):
        return _cast_scalar(mi, scene, origins, dirs)
    si = scene.ray_intersect(_rays(mi, origins, dirs))
    t, shape, (p, n) = _evaluated(mi, si, si.p, si.sh_frame.n)
    return Hits(t, p.T, n.T, shape)


def cast_distance(mi, scene, origins: np.ndarray, dirs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distance t (m, inf = miss), Mitsuba shape id (0 = miss)) of rays (N, 3) in W: the
    preliminary intersection only (no shading frame; what an occlusion test needs, at a
    fraction of ``cast``'s cost), the same t and shape as ``cast``."""
    if mi.variant().startswith("scalar"):
        hits = _cast_scalar(mi, scene, origins, dirs)
        return hits.t, hits.shape
    t, shape, _ = _evaluated(mi, scene.ray_intersect_preliminary(_rays(mi, origins, dirs)))
    return t, shape


def _rays(mi, origins: np.ndarray, dirs: np.ndarray):
    """Mitsuba rays (float32) from origins and directions (N, 3) in W."""
    return mi.Ray3f(mi.Point3f(origins.T.astype(np.float32)), mi.Vector3f(dirs.T.astype(np.float32)))


def _evaluated(mi, hit, *extra):
    """(t (m, inf = miss), shape id (0 = miss), [each of ``extra`` as a float array]) of an
    intersection, all evaluated in one Dr.Jit kernel: converting each lazily would trace the
    intersection once per output (3-6x the cost, measured on an 848x480 frame)."""
    import drjit as dr

    fields = (hit.is_valid(), dr.reinterpret_array(mi.UInt32, hit.shape), hit.t, *extra)
    dr.eval(*fields)
    valid = np.array(fields[0], bool)
    return (np.where(valid, np.array(fields[2], float), np.inf), np.where(valid, np.array(fields[1]), 0),
            [np.array(f, float) for f in fields[3:]])


def _cast_scalar(mi, scene, origins: np.ndarray, dirs: np.ndarray) -> Hits:
    """``cast`` under scalar_rgb: one ray at a time (slow; for machines without a JIT backend)."""
    from .mitsuba_scene import shape_ids

    sid = shape_ids(mi, scene)
    n = len(dirs)
    t, p, nrm, shape = np.full(n, np.inf), np.full((n, 3), np.nan), np.full((n, 3), np.nan), np.zeros(n, np.int64)
    o32, d32 = np.asarray(origins, np.float32), np.asarray(dirs, np.float32)
    for i in range(n):
        si = scene.ray_intersect(mi.Ray3f(mi.Point3f(*map(float, o32[i])), mi.Vector3f(*map(float, d32[i]))))
        if si.is_valid():
            t[i], shape[i] = float(si.t), sid[si.shape.id()]
            p[i], nrm[i] = np.array(si.p, float), np.array(si.sh_frame.n, float)
    return Hits(t, p, nrm, shape)


@dataclass(frozen=True, eq=False)
class PixelTruth:
    """Truth per left pixel, arrays (H, W) or (H, W, 3). Depths in m, NaN where none.

    true_points: first opaque surface along the (refracted) path, W; true_depth: its z in
    the left camera; object_ids: uint16 (0 = seabed or nothing); underwater: the path
    crossed the water; apparent_points / apparent_depth: what rectified stereo measures
    (z in the left camera, Z = f B / d); vertical_disparity: v_L - v_R (px);
    valid: apparent values are meaningful (see module docstring).
    """

    true_points: np.ndarray
    true_depth: np.ndarray
    object_ids: np.ndarray
    underwater: np.ndarray
    apparent_points: np.ndarray
    apparent_depth: np.ndarray
    vertical_disparity: np.ndarray
    valid: np.ndarray


def _first_opaque(mi, built, rig: StereoRig, n_water: float):
    """(first opaque point (N, 3) W (m), NaN where none; its Mitsuba shape id (0 = none);
    the pixel's ray met the water first (N,); where it met the water (N, 2) x, y in W (m),
    NaN where it did not) for every left pixel, row-major: the ray cast in Dr.Jit on the JIT
    variants (``_first_opaque_jit``), ``_first_opaque_numpy`` under scalar_rgb."""
    if mi.variant().startswith("scalar"):
        return _first_opaque_numpy(mi, built, rig, n_water)
    return _first_opaque_jit(mi, built, rig, n_water)


def _first_opaque_numpy(mi, built, rig: StereoRig, n_water: float):
    """``_first_opaque`` by ``cast`` and NumPy (any variant; float64 between the casts)."""
    cam = rig.left
    u, v = np.meshgrid(np.arange(cam.width, dtype=float), np.arange(cam.height, dtype=float))
    d = cam.ray_directions(u, v).reshape(-1, 3)
    o = np.broadcast_to(cam.center, d.shape)
    h1 = cast(mi, built.scene, o, d)
    water = h1.shape == built.water_shape_id
    t_dir = refract(d[water], h1.n[water], 1.0 / n_water)
    o2, d2 = h1.p[water] + 1e-5 * t_dir, np.nan_to_num(t_dir)
    # the refracted leg needs the hit's distance and shape only: o2 + t d2 is the point
    # (float32 t: <= 1 um at 10 m, as Mitsuba's own float32 hit point)
    t2, shape2 = cast_distance(mi, built.scene, o2, d2)
    p = np.where(np.isfinite(h1.t)[:, None], h1.p, np.nan)
    shape = h1.shape.copy()
    ok2 = np.isfinite(t2) & (shape2 != built.water_shape_id) & np.isfinite(t_dir).all(-1)
    p[water] = np.where(ok2[:, None], o2 + np.where(ok2, t2, 0.0)[:, None] * d2, np.nan)
    shape[water] = np.where(ok2, shape2, 0)
    hint = np.where(water[:, None], h1.p[:, :2], np.nan)
    return p, shape, water, hint


def _opaque3(mi, a):
    """A Dr.Jit Point3f of the 3-vector ``a`` kept out of the kernel's code (a per-frame camera
    pose as a literal would compile a new kernel every frame)."""
    import drjit as dr

    return dr.opaque(mi.Point3f, [float(x) for x in a])


def _first_opaque_jit(mi, built, rig: StereoRig, n_water: float):
    """``_first_opaque`` as Dr.Jit kernels: the pixel rays (``PinholeCamera.ray_directions``),
    the first hit and its shading normal, Snell's refraction at water hits (as
    ``surface.refract``), the refracted leg's preliminary hit, all in float32 (the hit points
    are Mitsuba's float32 ones either way: <= 1 um at 10 m), evaluated at once and copied
    out: the NumPy steps' copies and temporaries cost more than the casts (measured)."""
    import drjit as dr

    cam, water_id = rig.left, built.water_shape_id
    idx = dr.arange(mi.UInt32, cam.width * cam.height)
    u, v = mi.Float(idx % cam.width), mi.Float(idx // cam.width)
    # camera-frame direction ((u - cx) / fx, (v - cy) / fy, 1), then the world-from-camera rotation
    intr = _opaque3(mi, [cam.fx, cam.fy, 0.0]), _opaque3(mi, [cam.cx, cam.cy, 0.0])
    xc, yc = (u - intr[1].x) / intr[0].x, (v - intr[1].y) / intr[0].y
    rows = [_opaque3(mi, r) for r in cam.rotation]
    d = dr.normalize(mi.Vector3f(*(r.x * xc + r.y * yc + r.z for r in rows)))
    centre = _opaque3(mi, cam.center)
    si = built.scene.ray_intersect(mi.Ray3f(centre, d), int(mi.RayFlags.ShadingFrame), False)
    hit = si.is_valid()
    sid = dr.reinterpret_array(mi.UInt32, si.shape)
    water = hit & (sid == water_id)
    # Snell (surface.refract): t = eta d + (eta cos_i - sqrt(k)) n, totally reflected if k < 0
    eta = dr.opaque(mi.Float, 1.0 / n_water)
    nrm = si.sh_frame.n
    cos_i = -dr.dot(d, nrm)
    kk = 1.0 - eta * eta * (1.0 - cos_i * cos_i)
    t_dir = eta * d + (eta * cos_i - dr.safe_sqrt(kk)) * nrm
    leg = water & (kk >= 0)
    o2 = si.p + 1e-5 * t_dir
    pi = built.scene.ray_intersect_preliminary(mi.Ray3f(o2, t_dir), active=leg)
    sid2 = dr.reinterpret_array(mi.UInt32, pi.shape)
    ok2 = leg & pi.is_valid() & (sid2 != water_id)
    nan = dr.nan
    p = dr.select(water, dr.select(ok2, o2 + pi.t * t_dir, nan), dr.select(hit, si.p, nan))
    shape = dr.select(water, dr.select(ok2, sid2, 0), dr.select(hit, sid, 0))
    fields = (p.x, p.y, p.z, shape, water, si.p.x, si.p.y)
    dr.eval(*fields)
    px, py, pz, shape_np, water_np, hx, hy = (np.array(f) for f in fields)
    hint = np.where(water_np[:, None], np.column_stack([hx, hy]).astype(float), np.nan)
    return (np.column_stack([px, py, pz]).astype(float), shape_np.astype(np.int64), water_np,
            hint)


def _occluded(mi, built, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """True where the segment start -> end (N, 3) hits anything but the water first."""
    seg = end - start
    length = np.linalg.norm(seg, axis=-1)
    d = seg / np.where(length > 0, length, 1.0)[:, None]
    t, shape = cast_distance(mi, built.scene, start, d)
    return (t < length - 1e-4) & (shape != built.water_shape_id)


def _right_sees(mi, built, rig, p, under, q):
    """True where the right camera's light path to p is free (both legs; q: where it crosses
    the surface, p itself above water): Dr.Jit on the JIT variants (``_right_sees_jit``),
    ``_right_sees_numpy`` under scalar_rgb. No points: an empty mask (Dr.Jit cannot mix an
    empty array with the camera centre, and empty rays crash Mitsuba's ray casts)."""
    if len(p) == 0:
        return np.zeros(0, bool)
    if mi.variant().startswith("scalar"):
        return _right_sees_numpy(mi, built, rig, p, under, q)
    return _right_sees_jit(mi, built, rig, p, under, q)


def _right_sees_numpy(mi, built, rig, p, under, q):
    """``_right_sees`` by ``_occluded`` (``cast_distance``) and NumPy (any variant)."""
    cr = np.broadcast_to(rig.right.center, p.shape)
    q = np.where(under[:, None], q, p)
    blocked = _occluded(mi, built, cr, q - 1e-4 * (q - cr) / np.linalg.norm(q - cr, axis=-1,
                                                                           keepdims=True))
    blocked[under] |= _occluded(mi, built, q[under] + 1e-4 * (p[under] - q[under]), p[under] * 1.0)
    return ~blocked


def _right_sees_jit(mi, built, rig, p, under, q):
    """``_right_sees``'s two segment tests (``_occluded``) as one Dr.Jit evaluation, float32."""
    import drjit as dr

    water_id = built.water_shape_id
    pt = mi.Point3f(np.ascontiguousarray(p.T, np.float32))
    qt = mi.Point3f(np.ascontiguousarray(np.where(under[:, None], q, p).T, np.float32))
    wet = mi.Bool(np.ascontiguousarray(under))

    def blocked(start, end, active):
        seg = end - start
        length = dr.norm(seg)
        hit = built.scene.ray_intersect_preliminary(mi.Ray3f(start, seg / length), False, active)
        sid = dr.reinterpret_array(mi.UInt32, hit.shape)
        return active & hit.is_valid() & (hit.t < length - 1e-4) & (sid != water_id)

    cr = _opaque3(mi, rig.right.center)
    out = (blocked(cr, qt - 1e-4 * dr.normalize(qt - cr), mi.Bool(True))
           | blocked(qt + 1e-4 * (pt - qt), pt, wet))
    dr.eval(out)
    return ~np.array(out, bool)


def _object_ids(table: dict, shape_ids: np.ndarray) -> np.ndarray:
    """Our object ids (uint16, 0 = none) for Mitsuba shape ids."""
    keys = np.array(sorted(table), dtype=np.int64)
    vals = np.array([table[k] for k in keys], dtype=np.uint16)
    pos = np.clip(np.searchsorted(keys, shape_ids), 0, len(keys) - 1)
    return np.where(keys[pos] == shape_ids, vals[pos], 0).astype(np.uint16)


def pixel_truth(mi, built, rig: StereoRig, n_water: float, surface=None) -> PixelTruth:
    """Truth for every left pixel (see ``PixelTruth``); ``surface`` is the water height field
    at the frame time (None = flat water at z = 0)."""
    cam = rig.left
    shape2 = (cam.height, cam.width)
    p, shape, under, hint = _first_opaque(mi, built, rig, n_water)
    have = np.isfinite(p).all(-1)
    # rows without a point stay NaN through the forward model (no gather and scatter)
    app, vdisp, q_right = apparent_point_and_crossing(p, rig, n_water, surface, left_hint=hint)
    ua, va, za = cam.project(app)
    back = np.hypot(ua - np.tile(np.arange(cam.width, dtype=float), cam.height),
                    va - np.repeat(np.arange(cam.height, dtype=float), cam.width)) <= PIXEL_TOL
    with np.errstate(divide="ignore", invalid="ignore"):
        in_right = rig.right.in_image(ua - rig.focal_baseline / za, va - vdisp)
    valid = have & back & in_right & np.isfinite(za)
    sel = np.flatnonzero(valid)
    valid[sel] = _right_sees(mi, built, rig, p[sel], under[sel], q_right[sel])
    obj = _object_ids(built.shape_obj_ids, shape)
    return PixelTruth(
        true_points=p.reshape(shape2 + (3,)),
        true_depth=cam.to_camera(p)[:, 2].reshape(shape2),
        object_ids=np.where(have, obj, 0).astype(np.uint16).reshape(shape2),
        underwater=(under & have).reshape(shape2),
        apparent_points=app.reshape(shape2 + (3,)),
        apparent_depth=np.where(valid, za, np.nan).reshape(shape2),
        vertical_disparity=np.where(valid, vdisp, np.nan).reshape(shape2),
        valid=valid.reshape(shape2),
    )
