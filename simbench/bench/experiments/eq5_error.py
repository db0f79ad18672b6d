"""Beyond the paper: how wrong is Eq. 5 for a real stereo pair?

The truth generator is ``apparent_point`` (what a rectified pair measures for a true point
through flat water); Eq. 5 and ``rectify_exact`` then correct that measurement. All in SI:
points in W, the camera's foot at the origin looking along +x.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simbench.algorithms import N_WATER
from simbench.algorithms.camera import StereoRig, to_paper_frame
from simbench.algorithms.refraction import apparent_point, rectify_depth, rectify_exact


@dataclass(frozen=True, eq=False)
class ErrorGrid:
    """Depth errors over pitch x range x bearing x depth (arrays shaped (P, R, B, D)).

    raw, eq5: signed relative depth error (estimate - truth) / truth of the uncorrected
    stereo depth and of Eq. 5; exact: |rectify_exact - truth| (m, 3-D distance);
    visible: both cameras see the point inside the image.
    """

    pitch_deg: np.ndarray
    range_m: np.ndarray
    bearing_deg: np.ndarray
    depth_m: np.ndarray
    h_m: float
    raw: np.ndarray
    eq5: np.ndarray
    exact: np.ndarray
    visible: np.ndarray


def _visible(rig, apparent, vdisp):
    ul, vl, z = rig.left.project(apparent)
    with np.errstate(invalid="ignore", divide="ignore"):
        ur = ul - rig.focal_baseline / z
    return rig.left.in_image(ul, vl) & rig.right.in_image(ur, vl - vdisp) & np.isfinite(z)


def _one_pitch(pitch_deg, r, b, d, h, n_water, eq5_n_water):
    rig = StereoRig.d435i(h, np.radians(pitch_deg))
    true = np.stack([r * np.cos(b), r * np.sin(b), -d], -1)
    app, vdisp = apparent_point(true, rig, n_water)
    vis = _visible(rig, app, vdisp)
    p = to_paper_frame(app, rig)
    eq5 = rectify_depth(p[..., 0], p[..., 1], p[..., 2], h, n_water=eq5_n_water)
    exact = np.full(true.shape, np.nan)
    exact[vis] = rectify_exact(app[vis], rig, n_water)
    return (p[..., 2] - d) / d, (eq5 - d) / d, np.linalg.norm(exact - true, axis=-1), vis


def error_grid(pitches_deg, ranges_m, bearings_deg, depths_m, h_m: float = 0.085,
               n_water: float = N_WATER, eq5_n_water: float = N_WATER) -> ErrorGrid:
    """Evaluate raw, Eq. 5 and exact errors on the grid (ranges horizontal from the camera's
    foot, bearings to the left of the heading, depths below flat water; m and degrees)."""
    r, b, d = np.meshgrid(np.asarray(ranges_m, float), np.radians(bearings_deg),
                          np.asarray(depths_m, float), indexing="ij")
    parts = [_one_pitch(p, r, b, d, h_m, n_water, eq5_n_water) for p in pitches_deg]
    raw, eq5, exact, vis = (np.stack(x) for x in zip(*parts))
    return ErrorGrid(np.asarray(pitches_deg, float), np.asarray(ranges_m, float),
                     np.asarray(bearings_deg, float), np.asarray(depths_m, float), h_m,
                     raw, eq5, exact, vis)


def breakdown_rows(grid: ErrorGrid, range_edges_m, bearing_edges_deg, threshold: float = 0.05):
    """Rows (pitch, range band, bearing band, visible points, median |raw|, median |Eq. 5|,
    p95 |Eq. 5|, share of |Eq. 5| > threshold, max exact error) for a table."""
    rows = []
    R, B = np.meshgrid(grid.range_m, grid.bearing_deg, indexing="ij")
    for i, pitch in enumerate(grid.pitch_deg):
        for r0, r1 in zip(range_edges_m[:-1], range_edges_m[1:]):
            for b0, b1 in zip(bearing_edges_deg[:-1], bearing_edges_deg[1:]):
                band = ((R >= r0) & (R < r1) & (B >= b0) & (B <= b1))[..., None]
                sel = grid.visible[i] & band
                if not sel.any():
                    rows.append((pitch, f"{r0:.2f}-{r1:.2f}", f"{b0:.0f}-{b1:.0f}", 0,
                                 "", "", "", "", ""))
                    continue
                e5 = np.abs(grid.eq5[i][sel])
                rows.append((pitch, f"{r0:.2f}-{r1:.2f}", f"{b0:.0f}-{b1:.0f}", int(sel.sum()),
                             round(100 * float(np.median(np.abs(grid.raw[i][sel]))), 2),
                             round(100 * float(np.median(e5)), 2),
                             round(100 * float(np.percentile(e5, 95)), 2),
                             round(100 * float((e5 > threshold).mean()), 1),
                             f"{float(grid.exact[i][sel].max()):.1e}"))
    return rows
