"""The perception pipeline on one stereo frame, and its scores against the frame's truth.

SGBM disparity -> raw depth (Eq. 1) -> points in W (rig pose) -> paper frame P ->
Eq. 5 (``rectify_depth``) and the exact inverse (``rectify_exact``) -> the three scans and
the risk levels. Every depth below is in metres; "depth" in P is below the mean water
level, positive down.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simbench.algorithms.camera import StereoRig, to_paper_frame
from simbench.algorithms.detection import ScanParams, Scans, scan
from simbench.algorithms.refraction import rectify_depth, rectify_exact
from simbench.algorithms.stereo import SgbmParams, depth_from_disparity, match, match_multirow


@dataclass(frozen=True, eq=False)
class Corrected:
    """Per-pixel depth estimates (H, W), NaN where SGBM found no match.

    disparity (px); raw_points_w (H, W, 3): stereo points in W; raw_points_p: the same in P;
    depth_raw / depth_eq5 / depth_exact: depth below the water in P by no correction,
    Eq. 5, and the exact stereo inverse; points_exact_w: the exact method's true points.
    """

    disparity: np.ndarray
    raw_points_w: np.ndarray
    raw_points_p: np.ndarray
    depth_raw: np.ndarray
    depth_eq5: np.ndarray
    depth_exact: np.ndarray
    points_exact_w: np.ndarray


MATCHERS = ("multirow", "sgbm")


def stereo_points(left: np.ndarray, right: np.ndarray, rig: StereoRig,
                  sgbm: SgbmParams = SgbmParams(), matcher: str = "multirow"):
    """(disparity (H, W) px, stereo points (H, W, 3) in W) from a rectified 8-bit pair;
    ``matcher``: 'multirow' (tolerates refraction's vertical disparity) or plain 'sgbm'."""
    if matcher not in MATCHERS:
        raise ValueError(f"matcher must be one of {MATCHERS}, got {matcher!r}")
    disp = match_multirow(left, right, params=sgbm) if matcher == "multirow" else match(left, right, sgbm)
    z = depth_from_disparity(disp, rig.baseline, rig.left.fx)
    u, v = np.meshgrid(np.arange(disp.shape[1], dtype=float), np.arange(disp.shape[0], dtype=float))
    return disp, rig.left.back_project(u, v, z)


def correct(points_w: np.ndarray, rig: StereoRig, n_water: float, surface=None,
            exact_mask: np.ndarray | None = None) -> tuple:
    """(points in P, Eq. 5 depth, exact depth, exact points in W) for stereo points in W.

    The exact inverse runs only where ``exact_mask`` (default: every finite point).
    Eq. 5 uses the same n_water as the simulation so the methods differ only in geometry.
    """
    p = to_paper_frame(points_w, rig)
    eq5 = rectify_depth(p[..., 0], p[..., 1], p[..., 2], rig.height, n_water=n_water)
    finite = np.isfinite(points_w).all(-1)
    mask = finite if exact_mask is None else finite & exact_mask
    exact_w = np.full(points_w.shape, np.nan)
    exact_w[mask] = rectify_exact(points_w[mask], rig, n_water, surface)
    return p, eq5, to_paper_frame(exact_w, rig)[..., 2], exact_w


def process(left, right, rig: StereoRig, n_water: float, surface=None,
            exact_mask: np.ndarray | None = None, sgbm: SgbmParams = SgbmParams(),
            matcher: str = "multirow") -> Corrected:
    """The whole correction chain on one rectified pair."""
    disp, pts = stereo_points(left, right, rig, sgbm, matcher)
    p, eq5, exact, exact_w = correct(pts, rig, n_water, surface, exact_mask)
    return Corrected(disp, pts, p, np.where(np.isfinite(p[..., 2]), p[..., 2], np.nan), eq5,
                     exact, exact_w)


def scans_for(c: Corrected, rig: StereoRig, method: str, params: ScanParams) -> Scans:
    """The three scans with the rectified scan fed by ``method``: 'eq5' or 'exact'."""
    rect = {"eq5": c.depth_eq5, "exact": c.depth_exact}[method]
    return scan(c.raw_points_p, rig.height, rectified_depth=rect, params=params)


def error_stats(est: np.ndarray, truth: np.ndarray) -> dict:
    """Per-pixel error statistics (m): n, median |e|, RMSE, p95 |e|, median signed e."""
    e = (np.asarray(est) - np.asarray(truth)).ravel()
    e = e[np.isfinite(e)]
    if e.size == 0:
        return {"n": 0, "median_abs": None, "rmse": None, "p95_abs": None, "median": None}
    a = np.abs(e)
    return {"n": int(e.size), "median_abs": float(np.median(a)), "rmse": float(np.sqrt(np.mean(e**2))),
            "p95_abs": float(np.percentile(a, 95)), "median": float(np.median(e))}
