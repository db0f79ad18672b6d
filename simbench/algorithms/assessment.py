"""Risk assessment as a stage: a method's corrected points -> detected obstacles, each with
its plan-view position and footprint, its obstacle depth D_ob and its level (Algorithm 1).

An assessor is ``assessor(points_p, *, params) -> Assessment``:

- points_p: a depth method's corrected points (H, W, 3) in the paper frame P (m; x forward,
  y right, z down from the mean water level), NaN where the matcher found nothing;
- params: ScanParams with the boat's own estimates of R_h and D_change, D_draft, S_c,
  the scan range and the clustering settings (``min_points`` is for 848 x 480 and scales
  with the image: ``min_points_for``).

No truth reaches an assessor: it sees what the boat has. Built-ins (entry-point group
``simbench.risk_assessors``):

- ``paper``: the paper's underwater scan on the rectified depth (Section V-D, green): the
  points below the water whose own level is not SAFE, clustered on the top-down grid;
  D_ob = the MEAN depth of a cluster's points (the paper's "mean value of rectified depth",
  20.3 cm for Obj_1) and the level is Algorithm 1 on that mean. Side faces, seabed fringe
  and noise all enter the mean, so D_ob sits below an irregular or small top.
- ``top``: the same risky points, clustered in the image (8-neighbours whose points lie
  within TOP_LINK_M: neighbouring obstacles that share a plan-view cell stay apart), each
  graded from the top the cluster shows: the depth of its
  densest TOP_LAYER_M-thick layer among the layers holding at least TOP_MIN_SHARE of its
  points, shallowest first (a flat top is one dense layer; faces spread over many), read
  as the TOP_PERCENTILE of the points in that layer (a rock's rounded cap fills its upper
  layer from the pole down: the median would sit below the pole). An obstacle top is the shallowest part that
  is really there, not a mean over what lies below it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .detection import ScanParams, cluster
from .risk import SafetyLevel, assess

TOP_LAYER_M = 0.01
"""Thickness of the depth layers ``top`` sorts a cluster's points into (m)."""
TOP_MIN_SHARE = 0.15
"""A layer holding less than this share of the cluster's largest layer is noise to ``top``."""
TOP_PERCENTILE = 10.0
"""``top`` reads the top as this percentile of its top layer's depths: on a flat top the
layer is the top (a low percentile sits about 1.3 noise sigmas above it, on the safe side);
on a rounded one (a rock) the layer spans the cap's upper 1-2 cm and the percentile stays
within millimetres of the pole, where a median would sit a centimetre below it."""


@dataclass(frozen=True)
class Detection:
    """One detected underwater obstacle.

    label: its value in Assessment.labels; position_m: plan-view centroid (x, y) in P (m);
    footprint_m: largest plan-view distance of its points from the centroid (m);
    d_ob_m: the obstacle depth it is graded by (m below the mean water level);
    level: Algorithm 1 on d_ob_m; n_points: its points.
    """

    label: int
    position_m: tuple[float, float]
    footprint_m: float
    d_ob_m: float
    level: SafetyLevel
    n_points: int


@dataclass(frozen=True, eq=False)
class Assessment:
    """An assessor's output: its detections and, per pixel (H, W), the detection label
    (-1 = none)."""

    detections: tuple[Detection, ...]
    labels: np.ndarray


def _candidates(points_p: np.ndarray, params: ScanParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(points (N, 3), depth (N,) clipped at 0, mask of the underwater points within range
    whose own level is not SAFE)."""
    pts = np.asarray(points_p, float).reshape(-1, 3)
    valid = np.isfinite(pts).all(axis=1)
    safe = np.where(valid[:, None], pts, 0.0)
    depth = np.maximum(safe[:, 2], 0.0)
    below = valid & (safe[:, 2] >= -params.surface_margin) & \
        (np.hypot(safe[:, 0], safe[:, 1]) <= params.max_range)
    lv = assess(np.where(below, depth, np.nan), params.heave_range, params.draft_change,
                params.draft, params.safety_coefficient)
    return safe, depth, below & (lv >= 0) & (lv < SafetyLevel.SAFE)


def image_clusters(points: np.ndarray, mask: np.ndarray, shape: tuple[int, int],
                   link_m: float, link_per_m: float, min_points: int) -> np.ndarray:
    """Cluster labels (0.., -1 = none) of the masked points of an (H, W) point image: two
    masked pixels that are 8-neighbours in the image belong together when their points are
    closer than max(``link_m``, ``link_per_m`` x the plan-view range of the first) (m): a
    pixel's footprint grows with range. Two obstacles side by side in plan view stay apart (seabed
    pixels, or a depth step at an occlusion, lie between them); clusters under
    ``min_points`` pixels are dropped. points (H*W, 3), mask (H*W,)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    h, w = shape
    idx = np.arange(h * w).reshape(h, w)
    m = mask.reshape(h, w)
    pts = points.reshape(h, w, 3)
    rows, cols = [], []
    for dv, du in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a = (slice(0, h - dv), slice(max(0, -du), w - max(0, du)))
        b = (slice(dv, h), slice(max(0, du), w + min(0, du)))
        pa, pb = pts[a], pts[b]
        reach = np.maximum(link_m, link_per_m * np.hypot(pa[..., 0], pa[..., 1]))
        ok = m[a] & m[b] & (np.linalg.norm(pa - pb, axis=-1) < reach)
        rows.append(idx[a][ok])
        cols.append(idx[b][ok])
    r, c = np.concatenate(rows), np.concatenate(cols)
    graph = coo_matrix((np.ones(r.size, np.int8), (r, c)), shape=(h * w, h * w))
    _, comp = connected_components(graph, directed=False)
    labels = np.where(mask, comp, -1)
    counts = np.bincount(labels[labels >= 0], minlength=1)
    keep = np.flatnonzero(counts >= min_points)
    dense = np.full(counts.size, -1)
    dense[keep] = np.arange(keep.size)
    return np.where(labels >= 0, dense[np.maximum(labels, 0)], -1)


TOP_LINK_M = 0.03
TOP_LINK_PER_M = 0.05
"""``top`` links neighbouring pixels whose points are closer than max(TOP_LINK_M, TOP_LINK_PER_M
x range) (m). On a flat top seen at grazing incidence consecutive image rows lie far apart
(about 5 cm at 1.4 m range at 424 x 240 from h = 8.5 cm); a fixed 8 cm merges the
threshold layout's tops 5 cm apart at 0.5-0.8 m (4 of 24 graded by a neighbour's), a fixed
5 cm splits the 1.4-1.7 m tops into pieces under min_points."""


REFERENCE_PIXELS = 848 * 480
"""The image size ScanParams.min_points is stated for (the D435i's 848 x 480)."""


def min_points_for(params: ScanParams, shape) -> int:
    """The fewest points an obstacle needs in an image of ``shape`` (H, W): ``params.min_points``
    at 848 x 480, scaled with the pixel count so that it stands for the same solid angle
    (10 at 424 x 240 for the paper's 40); at least 5. A cloud that is not an image keeps it."""
    if len(shape) != 2:
        return params.min_points
    return max(5, round(params.min_points * shape[0] * shape[1] / REFERENCE_PIXELS))


def graded_clusters(points_p, params: ScanParams, d_ob, image: bool = False) -> Assessment:
    """The building block of an assessor: clusters of the risky underwater points (the
    plan-view grid, or ``image`` clusters for an (H, W) point image), each graded by
    ``d_ob(depths (N,) m) -> m``, its obstacle depth."""
    shape = np.shape(points_p)[:-1]
    pts, depth, mask = _candidates(points_p, params)
    need = min_points_for(params, shape)
    if image and len(shape) == 2:
        labels = image_clusters(pts, mask, shape, TOP_LINK_M, TOP_LINK_PER_M, need)
    else:
        labels = cluster(pts[:, :2], mask, replace(params, min_points=need))
    out = []
    for k in range(labels.max() + 1 if labels.size else 0):
        sel = labels == k
        xy = pts[sel, :2]
        c = xy.mean(axis=0)
        d = float(d_ob(depth[sel]))
        out.append(Detection(k, (float(c[0]), float(c[1])),
                             float(np.hypot(*(xy - c).T).max()), d,
                             SafetyLevel(int(assess(d, params.heave_range, params.draft_change,
                                                    params.draft, params.safety_coefficient))),
                             int(sel.sum())))
    return Assessment(tuple(out), labels.reshape(shape))


def top_depth(depths: np.ndarray) -> float:
    """The depth of a cluster's top (m): its shallowest TOP_LAYER_M layer that holds at
    least TOP_MIN_SHARE of the points of its fullest layer (with the next one if that is
    as full: a flat top cut by a layer edge), read as the TOP_PERCENTILE of that layer's
    points (see the module docstring)."""
    d = np.asarray(depths, float)
    bins = np.floor((d - d.min()) / TOP_LAYER_M).astype(int)
    counts = np.bincount(bins)
    first = int(np.flatnonzero(counts >= TOP_MIN_SHARE * counts.max())[0])
    # the layer and its neighbour below: a flat top cut by a layer edge keeps all its points
    layer = (bins == first) | ((bins == first + 1) & (counts[min(first + 1, counts.size - 1)]
                                                      >= TOP_MIN_SHARE * counts.max()))
    return float(np.percentile(d[layer], TOP_PERCENTILE))


def paper(points_p, *, params: ScanParams) -> Assessment:
    """The paper's green scan and D_ob = the mean depth of each cluster (module docstring)."""
    return graded_clusters(points_p, params, np.mean)


def top(points_p, *, params: ScanParams) -> Assessment:
    """Image clusters (``image_clusters``) graded by their top (``top_depth``; module
    docstring)."""
    return graded_clusters(points_p, params, top_depth, image=True)
