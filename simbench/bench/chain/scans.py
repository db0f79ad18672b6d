"""Fig. 11 from simulation: the three scans on a rendered pool scene, and their precision and
recall against the true obstacles.

Truth for a scan: the surface scan should find every obstacle with a dry part; both
underwater scans should find every underwater obstacle whose TRUE top depth grades DEADZONE
or SEMISAFE (Algorithm 1 with the same R_h, D_change, D_draft, S_c). A cluster is a
false alarm unless most of its pixels belong to wanted obstacles (one cluster over two
neighbouring obstacles is a true detection of both); an obstacle counts as found when some
cluster holds at least MIN_HIT_PIXELS of its pixels. With the frame's truth ids, only the
obstacles in view are wanted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simbench.algorithms.detection import PAPER_SCAN, ScanParams, Scans  # noqa: F401 (re-exported)
from simbench.algorithms.risk import SafetyLevel, assess
from simbench.scenes.layout import Layout

MIN_HIT_PIXELS = 10
COLORS = {"surface": (0.6, 0.2, 0.8), "underwater_raw": (0.95, 0.85, 0.1),
          "underwater_rectified": (0.1, 0.8, 0.3)}


def expected(layout: Layout, params: ScanParams,
             object_ids: np.ndarray | None = None) -> dict[str, set[int]]:
    """Obstacle ids each scan should detect; with the frame's truth ``object_ids``, only the
    obstacles the camera sees (at least MIN_HIT_PIXELS truth pixels): a scan cannot be asked
    for what is out of view or hidden."""
    seen = {o.obj_id for o in layout.obstacles} if object_ids is None else {
        int(k) for k in np.flatnonzero(np.bincount(object_ids.ravel()) >= MIN_HIT_PIXELS) if k}
    dry = {o.obj_id for o in layout.obstacles if o.top_z > 0 and o.obj_id in seen}
    wet = {o.obj_id for o in layout.obstacles if o.bottom_z < 0 and o.obj_id in seen}
    danger = {o.obj_id for o in layout.obstacles if o.obj_id in wet and assess(
        max(-o.top_z, 0.0), params.heave_range, params.draft_change, params.draft,
        params.safety_coefficient) != SafetyLevel.SAFE}
    return {"surface": dry, "underwater_raw": danger, "underwater_rectified": danger}


@dataclass(frozen=True)
class ScanScore:
    """Precision and recall of one scan (NaN where undefined), with the matched ids."""

    precision: float
    recall: float
    detected: tuple[int, ...]
    false_clusters: int
    expected: tuple[int, ...]


def score_scans(scans: Scans, object_ids: np.ndarray, want: dict[str, set[int]]) -> dict:
    """ScanScore per scan; ``object_ids`` is the truth's id image (same shape as labels)."""
    out = {}
    for s in scans:
        hits, false = set(), 0
        for ob in s.obstacles:
            counts = np.bincount(object_ids[s.labels == ob.label])
            wanted = sum(int(counts[k]) for k in want[s.name] if k < counts.size)
            if 2 * wanted <= counts.sum():  # mostly seabed, water or unwanted: a false alarm
                false += 1
            # an obstacle is found by any cluster holding enough of its pixels (merged
            # neighbours count for each of them)
            hits |= {int(i) for i in np.flatnonzero(counts >= MIN_HIT_PIXELS) if int(i) in want[s.name]}
        n_clusters = len(s.obstacles)
        prec = (n_clusters - false) / n_clusters if n_clusters else float("nan")
        rec = len(hits) / len(want[s.name]) if want[s.name] else float("nan")
        out[s.name] = ScanScore(prec, rec, tuple(sorted(hits)), false, tuple(sorted(want[s.name])))
    return out


def overlay(left: np.ndarray, scans: Scans) -> np.ndarray:
    """RGB float image: the left image with each scan's pixels tinted in the paper's colours
    (purple surface, yellow raw underwater, green rectified underwater)."""
    rgb = np.repeat(left[..., None] / 255.0, 3, axis=2)
    for s in scans:
        m = s.labels >= 0
        rgb[m] = 0.45 * rgb[m] + 0.55 * np.array(COLORS[s.name])
    return rgb


def figure(path, left, scans: Scans, raw_points_p, layout: Layout, rig_height: float,
           conditions: str = ""):
    """Fig. 11-like PNG: overlay (left) and top-down view of detections and true obstacles;
    ``conditions`` (camera, sea, resolution, spp, methods) goes in the title."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    from simbench.io import save_figure

    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 4.6), gridspec_kw={"width_ratios": [1.6, 1]})
    a.imshow(overlay(left, scans))
    a.set_title("scans: purple surface, yellow raw underwater, green rectified underwater")
    a.axis("off")
    pts = raw_points_p
    for s in scans:
        m = s.labels >= 0
        b.scatter(pts[m][:, 1], pts[m][:, 0], s=1, color=COLORS[s.name], label=s.name, alpha=0.5)
    for o in layout.obstacles:
        r = o.footprint_radius
        b.add_patch(Circle((-o.center[1], o.center[0]), r, fill=False, color="k", lw=1))
        b.annotate(f"Obj_{o.obj_id}\n{-o.top_z * 100:.0f} cm", (-o.center[1] + r, o.center[0]), fontsize=7)
    b.set(xlabel="lateral (m, right +)", ylabel="forward (m)", aspect="equal",
          title=f"top-down view (camera at origin, h = {rig_height * 100:.1f} cm)")
    b.set_xlim(-1.2, 1.2)
    b.set_ylim(0, 2.0)
    b.legend(loc="upper right", fontsize=7, markerscale=8)
    if conditions:
        fig.suptitle(conditions, fontsize=9)
    save_figure(fig, path)
