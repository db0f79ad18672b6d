"""Where a stereo rig can see the water: the convex footprint of its cameras' frusta on the
sea, grown by the distance the renderer's secondary rays travel under the surface.

The water mesh (``meshes.water_mesh``) is only needed where a ray meets the surface: the
cameras' rays (their whole view, down to the lowest trough and out to ``far``), the rays
reflected or refracted there, and, from every underwater point those reach, the split
integrator's ray towards the refracted sun, which leaves the water within
``SUN_REACH`` x depth of it horizontally (tan of the critical angle, 1.14 at n = 1.333, with
room). So the hull of the cameras' frustum sections between the deepest trough and the
mean level (out to ``far``), grown by 2 x SUN_REACH x the deepest water, covers every ray
that can meet the water in a frame. Frames W, metres.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

from simbench.algorithms.camera import PinholeCamera

SUN_REACH = 1.25
"""Horizontal reach per metre of depth of a ray leaving the water (> tan(asin(1 / n)))."""
DISC_SIDES = 64
"""Sides of the polygon circumscribing the disc of radius ``far``."""


def _side_planes(cam: PinholeCamera) -> np.ndarray:
    """Inward normals (4, 3) in W of the frustum's side planes (each through the camera
    centre and two adjacent corner rays of the image's outer edge, at -0.5 and size - 0.5)."""
    u = np.array([-0.5, cam.width - 0.5, cam.width - 0.5, -0.5])
    v = np.array([-0.5, -0.5, cam.height - 0.5, cam.height - 0.5])
    d = cam.ray_directions(u, v)
    n = np.cross(d, np.roll(d, -1, axis=0))
    axis = cam.rotation[:, 2]
    return n * np.where(n @ axis > 0, 1.0, -1.0)[:, None]


def _clip(poly: np.ndarray, a: float, b: float, c: float) -> np.ndarray:
    """The convex polygon (k, 2) cut to a x + b y + c >= 0 (Sutherland-Hodgman)."""
    if len(poly) == 0:
        return poly
    f = poly @ np.array([a, b]) + c
    out = []
    for k in range(len(poly)):
        p, q, fp, fq = poly[k], poly[(k + 1) % len(poly)], f[k], f[(k + 1) % len(poly)]
        if fp >= 0:
            out.append(p)
        if (fp >= 0) != (fq >= 0):
            out.append(p + (q - p) * (fp / (fp - fq)))
    return np.array(out).reshape(-1, 2)


def section(cam: PinholeCamera, z: float, far: float) -> np.ndarray:
    """Vertices (k, 2) of the convex polygon where the camera's frustum meets the plane at
    height z (m, W), within a polygon circumscribing the disc of radius ``far`` (m) about the
    camera's foot; empty when the frustum does not reach the plane."""
    c = np.asarray(cam.center, float)
    if not z < c[2]:
        return np.zeros((0, 2))
    ang = 2.0 * np.pi * np.arange(DISC_SIDES) / DISC_SIDES
    r = far / np.cos(np.pi / DISC_SIDES)
    poly = c[:2] + r * np.column_stack([np.cos(ang), np.sin(ang)])
    for n in _side_planes(cam):  # n . ((x, y, z) - C) >= 0
        poly = _clip(poly, n[0], n[1], n[2] * (z - c[2]) - n[0] * c[0] - n[1] * c[1])
    return poly


def footprint(cameras, z_low: float, far: float) -> np.ndarray | None:
    """Hull inequalities (k, 3) [a, b, c] with a x + b y + c <= 0 inside, (a, b) a unit normal,
    of what the cameras' frusta can see of water between z_low and 0 (m, W), out to ``far``
    (m from each camera's foot): the frustum is a cone, so its sections at heights between
    z_low and 0 are shrunk copies about the foot and their union lies in the hull of the two
    end sections. None when no camera sees any of it."""
    pts = np.concatenate([section(cam, z, far) for cam in cameras for z in (z_low, 0.0)])
    if len(pts) < 3:
        return None
    return ConvexHull(pts).equations


def inside(equations: np.ndarray, x: np.ndarray, y: np.ndarray, margin: float) -> np.ndarray:
    """True where (x, y) (m, W) lies within ``margin`` (m) of the hull (``footprint``): its
    largest signed distance to the hull's edge lines is at most ``margin`` (at most the
    Euclidean distance, so this keeps a little more than the hull grown by ``margin``)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    dist = np.full(np.broadcast(x, y).shape, -np.inf)
    for a, b, c in equations:
        np.maximum(dist, a * x + b * y + c, out=dist)
    return dist <= margin


def visible_water(rig, layout, wave=None):
    """``water_mesh``'s ``keep``: keep(x, y, r) is True where the disc of radius r (m) about
    (x, y) (m, W) comes within reach of what ``rig``'s two cameras see of the sea over
    ``layout`` (through waves of ``wave``, None: calm):
    the footprint down to the deepest trough (the sum of the wave amplitudes), out to the
    extent's far corner, grown by 2 x SUN_REACH x the deepest water plus the trough."""
    trough = 0.0 if wave is None else float(np.sum(np.abs(wave.amplitude)))
    x0, x1, y0, y1 = (float(v) for v in layout.extent)
    corners = np.array([[x0, y0], [x0, y1], [x1, y0], [x1, y1]])
    far = max(float(np.max(np.linalg.norm(corners - np.asarray(c.center)[:2], axis=-1)))
              for c in (rig.left, rig.right)) + 1.0
    equations = footprint((rig.left, rig.right), -trough, far)
    if equations is None:  # no water in view: keep the whole sea (what it costs is moot)
        return lambda x, y, r: np.ones(np.shape(x), bool)
    margin = 2.0 * SUN_REACH * (float(layout.seabed_depth) + trough)
    return lambda x, y, r: inside(equations, x, y, margin + r)
