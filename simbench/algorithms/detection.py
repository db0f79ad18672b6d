"""The paper's three scans (Section V-D) on a point cloud in the paper frame P.

- surface (purple): points above the water plane within range, on image texture a
  horizontal search can lock onto (not the sky's reflection), seen at least
  ``surface_min_depression_deg`` below the horizontal, in clusters that reach the water;
- underwater on raw depth (yellow) and on rectified depth (green): points below the
  surface whose risk level (Algorithm 1) is not SAFE, i.e. DEADZONE or SEMISAFE.

Each scan clusters its points into obstacles on a top-down occupancy grid (8-connected
cells), which is how the paper draws the scans (Fig. 11, bottom right).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from .refraction import PAPER_N_WATER, rectify_depth
from .risk import SafetyLevel, assess


@dataclass(frozen=True)
class Obstacle:
    """One detected obstacle.

    range_m: horizontal distance from the P origin to its nearest point (m).
    bearing_rad: atan2(y, x) of its centroid in P (rad, positive to the right).
    top_depth_m: depth of its shallowest point (m, P z; negative = height above water).
    level: worst safety level of its points (surface obstacles are DEADZONE).
    n_points: number of points; centroid: mean point in P (m).
    """

    label: int
    range_m: float
    bearing_rad: float
    top_depth_m: float
    level: SafetyLevel
    n_points: int
    centroid: tuple[float, float, float]


@dataclass(frozen=True, eq=False)
class Scan:
    """One scan: its obstacles and, per input point, the obstacle label (-1 = none)."""

    name: str
    obstacles: tuple[Obstacle, ...]
    labels: np.ndarray


@dataclass(frozen=True, eq=False)
class Scans:
    """The three scans of Section V-D."""

    surface: Scan
    underwater_raw: Scan
    underwater_rectified: Scan

    def __iter__(self):
        return iter((self.surface, self.underwater_raw, self.underwater_rectified))


@dataclass(frozen=True)
class ScanParams:
    """Scan settings. Lengths in m.

    max_range: horizontal range limit of all scans; surface_margin: points higher than this
    above the water are surface points, the rest are underwater (depth clipped at 0);
    cell: top-down grid cell for clustering; min_points: smallest obstacle kept.
    heave_range, draft_change, draft, safety_coefficient: Algorithm 1's R_h, D_change,
    D_draft (USV-G: 6.5 cm) and S_c (the paper's case study: 2).
    surface_min_texture: a surface point is kept only where the left image's mean absolute
    horizontal gradient over ``texture_window`` px (``stereo.horizontal_texture``) is at
    least this (grey levels / px; 0 keeps all). Near the horizon the water mirrors a
    textureless sky and the far wall's horizontal edge: a matcher still returns points there,
    mostly false (on the harbor demo frames at 848x480, 94-96 % of the 14-20 thousand points
    above the water that belong to no obstacle lie below 3; 99 % of the true obstacles'
    points lie above). Applied only when ``scan`` is given the texture.
    surface_min_depression_deg: a surface point is kept only if the camera sees it at least
    this far below the horizontal (deg; -90 keeps all). The default 0 keeps points below
    the camera's height: the false points of the horizon rows sit at eye level, and an
    obstacle standing in the water is always seen where it meets the water, below the
    horizontal.
    surface_max_base: a surface cluster must reach down to the water: the 5th percentile of
    its points' heights above the water at most this (m); clusters floating in the air
    (mismatches in the rows near the horizon, 5.6-7.2 cm up on our harbor renders, where real
    obstacles' bases measure 1.0-1.3 cm) are dropped; None keeps all. An obstacle whose base
    is hidden behind another is lost with them.
    An (H, W) cloud is an image: a surface cluster must also hold ``min_points`` pixels that
    are 8-connected in the image. Mismatched pixels scattered over the frame can fall into
    one top-down cell group (on the fig11 render, 40 pixels spread over 143 x 490 px landed
    0.18 m ahead); a real obstacle is one patch of the image.
    """

    max_range: float = 3.0
    surface_margin: float = 0.01
    cell: float = 0.05
    min_points: int = 20
    heave_range: float = 0.0
    draft_change: float = 0.0
    draft: float = 0.065
    safety_coefficient: float = 2.0
    surface_min_texture: float = 3.0
    texture_window: int = 5
    surface_min_depression_deg: float = 0.0
    surface_max_base: float | None = 0.03

    def __post_init__(self) -> None:
        for name in ("max_range", "cell", "draft"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 m, got {getattr(self, name)}")
        if self.surface_margin < 0:
            raise ValueError(f"surface_margin must be >= 0 m, got {self.surface_margin}")
        if self.min_points < 1:
            raise ValueError(f"min_points must be >= 1, got {self.min_points}")
        if not -90.0 <= self.surface_min_depression_deg < 90.0:
            raise ValueError("surface_min_depression_deg must be in [-90, 90) deg, got "
                             f"{self.surface_min_depression_deg}")
        if not self.surface_min_texture >= 0:
            raise ValueError("surface_min_texture must be >= 0 grey levels / px, got "
                             f"{self.surface_min_texture}")
        if self.texture_window < 1 or self.texture_window % 2 == 0:
            raise ValueError(f"texture_window must be an odd number of px >= 1, got "
                             f"{self.texture_window}")


PAPER_SCAN = ScanParams(heave_range=0.0138, draft_change=0.0357, draft=0.065,
                        safety_coefficient=2.0, min_points=40, max_range=2.5)
"""The paper's case study (Section V-D, Obj_1): R_h 1.38 cm, D_change 3.57 cm, D_draft
6.5 cm, S_c 2; scans to 2.5 m, obstacles of at least 40 points."""


def cluster(xy: np.ndarray, mask: np.ndarray, p: ScanParams) -> np.ndarray:
    """Cluster labels (0.., -1 = none) of the masked points on a top-down grid: xy (N, 2)
    plan-view positions in P (m), mask (N,) the points to cluster; cells of ``p.cell`` m,
    8-connected, out to ``p.max_range``; clusters under ``p.min_points`` points dropped."""
    n = int(np.ceil(p.max_range / p.cell))
    ij = np.floor(xy / p.cell).astype(np.int64) + n
    ij = np.clip(ij, 0, 2 * n - 1)
    grid = np.zeros((2 * n, 2 * n), bool)
    grid[ij[mask, 0], ij[mask, 1]] = True
    cells, _ = ndimage.label(grid, structure=np.ones((3, 3), bool))
    labels = np.where(mask, cells[ij[:, 0], ij[:, 1]] - 1, -1)
    counts = np.bincount(labels[labels >= 0], minlength=1)
    small = np.flatnonzero(counts < p.min_points)
    labels[np.isin(labels, small)] = -1
    if not np.any(labels >= 0):
        return labels
    _, dense = np.unique(labels, return_inverse=True)
    return np.where(labels >= 0, dense - (labels.min() < 0), -1)


def _obstacles(points: np.ndarray, depth: np.ndarray, levels: np.ndarray,
               labels: np.ndarray) -> tuple[Obstacle, ...]:
    out = []
    for k in range(labels.max() + 1 if labels.size else 0):
        sel = labels == k
        pts = points[sel]
        c = pts.mean(axis=0)
        out.append(Obstacle(
            label=k,
            range_m=float(np.hypot(pts[:, 0], pts[:, 1]).min()),
            bearing_rad=float(np.arctan2(c[1], c[0])),
            top_depth_m=float(depth[sel].min()),
            level=SafetyLevel(int(levels[sel].min())),
            n_points=int(sel.sum()),
            centroid=(float(c[0]), float(c[1]), float(c[2])),
        ))
    return tuple(out)


def _scan(name, points, depth, levels, mask, p, shape, surface_rules=False):
    labels = cluster(points[:, :2], mask, p)
    if surface_rules:
        height = -points[:, 2]
        keep = lambda k: ((p.surface_max_base is None  # noqa: E731
                           or np.percentile(height[labels == k], 5) <= p.surface_max_base)
                          and _largest_blob(labels.reshape(shape) == k) >= p.min_points)
        labels = _kept(labels, keep)
    return Scan(name, _obstacles(points, depth, levels, labels), labels.reshape(shape))


def _largest_blob(in_cluster: np.ndarray) -> int:
    """Pixels in the largest 8-connected piece of a cluster's (H, W) label image; for a cloud
    that is not an image (any other number of dimensions), the cluster's size."""
    if in_cluster.ndim != 2:
        return int(in_cluster.sum())
    pieces, n = ndimage.label(in_cluster, structure=np.ones((3, 3), bool))
    return int(np.bincount(pieces.ravel())[1:].max()) if n else 0


def _kept(labels: np.ndarray, keep) -> np.ndarray:
    """The labels of the clusters k with keep(k), renumbered 0.. in order."""
    if not np.any(labels >= 0):
        return labels
    out = np.full(labels.shape, -1)
    for new, k in enumerate(k for k in range(labels.max() + 1) if keep(k)):
        out[labels == k] = new
    return out


def scan(points_p, h: float, *, rectified_depth=None, beta: float = 0.0,
         n_water: float = PAPER_N_WATER, params: ScanParams = ScanParams(),
         texture=None) -> Scans:
    """The three scans of Section V-D.

    points_p: measured (raw, refraction-distorted) points (..., 3) in the paper frame P (m),
    NaN rows = invalid pixels, discarded as the paper does; h: camera height (m);
    rectified_depth: corrected depth (...) per point (m), or None to apply Eq. 5 / Eq. 10
    (``beta``, ``n_water``); params: ranges, clustering and Algorithm 1's constants;
    texture: per point (...) the left image's horizontal texture (grey levels / px,
    ``stereo.horizontal_texture``) for the surface scan's texture rule, or None (no rule).
    Returns Scans(surface, underwater_raw, underwater_rectified); per-point labels keep
    the input's leading shape (an (H, W) cloud gives (H, W) label images).
    """
    pts = np.asarray(points_p, float)
    shape = pts.shape[:-1]
    pts = pts.reshape(-1, 3)
    valid = np.isfinite(pts).all(axis=1)
    in_range = valid & (np.hypot(pts[:, 0], pts[:, 1]) <= params.max_range)
    safe = np.where(valid[:, None], pts, 0.0)
    above = in_range & (safe[:, 2] < -params.surface_margin)
    below = in_range & ~above
    depression = np.arctan2(safe[:, 2] + h, np.hypot(safe[:, 0], safe[:, 1]))
    seen_surface = above & (depression >= np.radians(params.surface_min_depression_deg))
    if texture is not None:
        tex = np.asarray(texture, float).reshape(-1)
        if tex.size != len(pts):
            raise ValueError(f"texture has {tex.size} values for {len(pts)} points")
        seen_surface &= tex >= params.surface_min_texture
    raw_depth = np.maximum(safe[:, 2], 0.0)
    if rectified_depth is None:
        rect = rectify_depth(safe[:, 0], safe[:, 1], raw_depth, h, beta, n_water)
    else:
        rect = np.maximum(np.asarray(rectified_depth, float).reshape(-1), 0.0)
    dead = np.full(len(pts), int(SafetyLevel.DEADZONE), np.int8)

    def risky(depth):
        lv = assess(depth, params.heave_range, params.draft_change, params.draft,
                    params.safety_coefficient)
        return lv, below & (lv >= 0) & (lv < SafetyLevel.SAFE)

    raw_lv, raw_mask = risky(raw_depth)
    rect_lv, rect_mask = risky(np.where(below, rect, np.nan))
    return Scans(
        surface=_scan("surface", safe, safe[:, 2], dead, seen_surface, params, shape,
                      surface_rules=True),
        underwater_raw=_scan("underwater_raw", safe, raw_depth, raw_lv, raw_mask, params, shape),
        underwater_rectified=_scan("underwater_rectified", safe, rect, rect_lv, rect_mask,
                                   params, shape),
    )
