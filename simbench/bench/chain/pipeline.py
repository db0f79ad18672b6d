"""The perception chain on one stereo frame, with any matcher and depth methods.

matcher (left, right) -> disparity -> raw depth (Eq. 1) -> stereo points in W (rig pose) ->
each depth method's true points in W -> depth in the paper frame P (below the mean water
level, positive down; m) -> the three scans and the risk levels. Every method, built-in or
plug-in, is treated alike: depth, scans and risk follow from the points it returns.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from simbench.algorithms import N_WATER
from simbench.algorithms.camera import StereoRig, to_paper_frame
from simbench.algorithms.detection import ScanParams, Scans, scan
from simbench.algorithms.stereo import depth_from_disparity, horizontal_texture
from simbench.bench.registry import DEPTH_METHOD, MATCHER, RISK_ASSESSOR, identities, resolve


@dataclass(frozen=True)
class Chain:
    """The algorithms of one run, resolved: a matcher and depth methods by config name.

    matcher: name (registered or ``"module:function"``); methods: names, in table order.
    """

    matcher: str
    methods: tuple[str, ...]

    @classmethod
    def of(cls, cfg) -> "Chain":
        """The chain a config (with ``matcher`` and ``methods`` fields) names."""
        return cls(cfg.matcher, tuple(cfg.methods))

    def match(self, left: np.ndarray, right: np.ndarray) -> np.ndarray:
        """Disparity (H, W) float32 px, NaN where invalid, checked against the contract."""
        disp = np.asarray(resolve(MATCHER, self.matcher)(left, right), dtype=np.float32)
        if disp.shape != np.shape(left):
            raise ValueError(f"matcher {self.matcher!r} returned shape {disp.shape}, "
                             f"expected {np.shape(left)}")
        return disp

    def method_functions(self) -> dict[str, Callable]:
        return {m: resolve(DEPTH_METHOD, m) for m in self.methods}

    def identities(self) -> dict:
        """Code identity of every algorithm the chain runs (for cache keys and metrics)."""
        return {"matcher": identities(MATCHER, [self.matcher]),
                "methods": identities(DEPTH_METHOD, self.methods)}


@dataclass(frozen=True, eq=False)
class Corrected:
    """Per-pixel results of one frame (H, W), NaN where the matcher found no match.

    left: the left image the matcher was given (8-bit); disparity (px); raw_points_w (H, W, 3): stereo points in W; raw_points_p: the same in P;
    points_w: {method: its true points (H, W, 3) in W}; depth: {method: depth (H, W) in P, m}.
    """

    left: np.ndarray
    disparity: np.ndarray
    raw_points_w: np.ndarray
    raw_points_p: np.ndarray
    points_w: Mapping[str, np.ndarray]
    depth: Mapping[str, np.ndarray]

    @property
    def matched(self) -> np.ndarray:
        """(H, W) bool: the matcher gave a finite point."""
        return np.isfinite(self.raw_points_p[..., 2])


def stereo_points(disparity: np.ndarray, rig: StereoRig) -> np.ndarray:
    """Stereo points (H, W, 3) in W from a disparity image (px) of the rig's left camera."""
    z = depth_from_disparity(disparity, rig.baseline, rig.left.fx)
    u, v = np.meshgrid(np.arange(disparity.shape[1], dtype=float),
                       np.arange(disparity.shape[0], dtype=float))
    return rig.left.back_project(u, v, z)


def apply_methods(points_w: np.ndarray, rig: StereoRig, methods: Mapping[str, Callable],
                  n_water: float = N_WATER, surface=None,
                  mask: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """{name: true points (H, W, 3) in W} of each method on the finite stereo points (inside
    ``mask`` if given; NaN elsewhere). A method must return one point per point given."""
    sel = np.isfinite(points_w).all(-1)
    if mask is not None:
        sel &= mask
    given = points_w[sel]
    out = {}
    for name, fn in methods.items():
        got = np.asarray(fn(given, rig, n_water=n_water, surface=surface), dtype=float)
        if got.shape != given.shape:
            raise ValueError(f"depth method {name!r} returned shape {got.shape} for points of "
                             f"shape {given.shape}")
        full = np.full(points_w.shape, np.nan)
        full[sel] = got
        out[name] = full
    return out


def process(left, right, rig: StereoRig, chain: Chain, n_water: float = N_WATER, surface=None,
            mask: np.ndarray | None = None) -> Corrected:
    """The whole chain on one rectified pair; the methods run only inside ``mask`` if given
    (default: every matched pixel)."""
    disp = chain.match(left, right)
    pts = stereo_points(disp, rig)
    points = apply_methods(pts, rig, chain.method_functions(), n_water, surface, mask)
    depth = {m: to_paper_frame(p, rig)[..., 2] for m, p in points.items()}
    return Corrected(np.asarray(left), disp, pts, to_paper_frame(pts, rig), points, depth)


def scans_for(c: Corrected, rig: StereoRig, method: str, params: ScanParams) -> Scans:
    """The three scans, the rectified (green) scan fed by ``method``'s depth; the surface scan's
    texture rule measured on the left image."""
    return scan(c.raw_points_p, rig.height, rectified_depth=c.depth[method], params=params,
                texture=horizontal_texture(c.left, params.texture_window))


def assessments(c: Corrected, rig: StereoRig, assessors, params: ScanParams) -> dict[str, dict]:
    """{method: {assessor: Assessment}}: every method's corrected points (in P, as the rig
    the boat knows places them) through every risk assessor, with ``params``' R_h, D_change."""
    fns = {a: resolve(RISK_ASSESSOR, a) for a in assessors}
    return {m: {a: fn(to_paper_frame(p, rig), params=params) for a, fn in fns.items()}
            for m, p in c.points_w.items()}


TRUTH = "truth"
"""The true depth field as a method: the simulator's true points on every pixel the truth
holds (not only where the matcher matched), through each assessor. A bound on what a perfect depth method gets, reported beside
the methods, never instead of them (an oracle, like ORACLE)."""


def oracle_assessments(true_points_w: np.ndarray, valid: np.ndarray, rig: StereoRig, assessors,
                       params: ScanParams) -> dict:
    """{assessor: Assessment} of TRUTH (see there): ``true_points_w`` (H, W, 3) in W kept
    where ``valid``."""
    pts = np.where(valid[..., None], np.asarray(true_points_w, float), np.nan)
    return {a: resolve(RISK_ASSESSOR, a)(to_paper_frame(pts, rig), params=params) for a in assessors}


ORACLE = "exact+true_pose"
"""The exact inverse given the simulator's true camera pose: an upper bound, reported beside
the realistic methods, never instead of them."""


def oracle_depth(disparity: np.ndarray, true_rig: StereoRig, n_water: float = N_WATER,
                 mask: np.ndarray | None = None) -> np.ndarray:
    """Depth (H, W) in P of the ORACLE: the same disparity back-projected from the TRUE rig and
    corrected by ``exact`` there (NaN outside ``mask`` if given)."""
    pts = apply_methods(stereo_points(disparity, true_rig), true_rig,
                        {ORACLE: resolve(DEPTH_METHOD, "exact")}, n_water, mask=mask)[ORACLE]
    return to_paper_frame(pts, true_rig)[..., 2]


def error_stats(est: np.ndarray, truth: np.ndarray) -> dict:
    """Per-pixel error statistics (m): n, median |e|, RMSE, p95 |e|, median signed e."""
    e = (np.asarray(est) - np.asarray(truth)).ravel()
    e = e[np.isfinite(e)]
    if e.size == 0:
        return {"n": 0, "median_abs": None, "rmse": None, "p95_abs": None, "median": None}
    a = np.abs(e)
    return {"n": int(e.size), "median_abs": float(np.median(a)), "rmse": float(np.sqrt(np.mean(e**2))),
            "p95_abs": float(np.percentile(a, 95)), "median": float(np.median(e))}
