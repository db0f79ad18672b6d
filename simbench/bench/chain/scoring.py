"""Scores of one processed frame against its truth (docs/DESIGN.md, "Truths and scores"), per
obstacle class.

Classes: 'seabed', each obstacle kind under water ('rock', 'box', 'pillar_wet') and above
it ('stone', 'pillar_dry'). Depths compared in the paper frame P (m below the water).
"""

from __future__ import annotations

import numpy as np

from simbench.algorithms.camera import StereoRig, to_paper_frame
from simbench.algorithms.detection import ScanParams
from simbench.algorithms.risk import SafetyLevel, assess
from simbench.scenes.layout import Layout

from simbench.bench.chain.pipeline import Corrected, error_stats


def class_map(object_ids: np.ndarray, underwater: np.ndarray, layout: Layout) -> np.ndarray:
    """Class name per pixel ('' = nothing) from object ids and the under-water flag."""
    names = np.full(object_ids.shape, "", dtype=object)
    names[(object_ids == 0) & underwater] = "seabed"
    for ob in layout.obstacles:
        sel = object_ids == ob.obj_id
        if ob.kind == "pillar":
            names[sel & underwater] = "pillar_wet"
            names[sel & ~underwater] = "pillar_dry"
        else:
            names[sel] = ob.kind
    return names


def score_frame(truth, c: Corrected, rig: StereoRig, layout: Layout) -> dict:
    """Per class: truth pixels, the matcher's valid fraction, and the error statistics (m)
    of the stereo depth against the apparent depth (the matcher's own error) and of each
    method's depth against the true depth (``<method>_vs_true``)."""
    true_p = to_paper_frame(truth.true_points, rig)[..., 2]
    z_stereo = rig.left.to_camera(c.raw_points_w)[..., 2]
    names = class_map(truth.object_ids, truth.underwater, layout)
    out = {}
    for name in sorted(set(names.ravel()) - {""}):
        sel = (names == name) & truth.valid
        if not sel.any():
            continue
        got = sel & c.matched
        out[name] = {
            "truth_pixels": int(sel.sum()),
            "valid_fraction": float(got.sum() / sel.sum()),
            "stereo_vs_apparent": error_stats(z_stereo[got], truth.apparent_depth[got]),
            **{f"{m}_vs_true": error_stats(d[got], true_p[got]) for m, d in c.depth.items()},
        }
    return out


def confusion(true_depth: np.ndarray, est_depth: np.ndarray, params: ScanParams) -> dict:
    """3x3 counts [true level][predicted level] and the false-safe rate over the pixels with
    both depths (m in P), both graded with the same R_h, D_change, D_draft, S_c of ``params``
    (so it isolates the depth error). False-safe: true DEADZONE graded SEMISAFE or SAFE."""
    risk = dict(heave_range=params.heave_range, draft_change=params.draft_change,
                draft=params.draft, safety_coefficient=params.safety_coefficient)
    ok = np.isfinite(true_depth) & np.isfinite(est_depth)
    t = assess(true_depth[ok], **risk)
    p = assess(np.maximum(est_depth[ok], 0.0), **risk)
    m = np.zeros((3, 3), dtype=int)
    np.add.at(m, (t, p), 1)
    dead = m[SafetyLevel.DEADZONE].sum()
    fs = (m[SafetyLevel.DEADZONE, 1:].sum() / dead) if dead else None
    return {"matrix": m.tolist(), "false_safe_rate": None if fs is None else float(fs),
            "pixels": int(ok.sum())}


def finite_json(x):
    """NaN -> None, recursively, so metrics.json is plain JSON."""
    if isinstance(x, dict):
        return {k: finite_json(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [finite_json(v) for v in x]
    if isinstance(x, float) and x != x:
        return None
    return x


OBSTACLE_DEPTH_PERCENTILE = 5.0
"""An obstacle's measured depth: this low percentile of a method's depth over its matched
underwater pixels (robust to outliers, yet led by the shallowest part that matters)."""
MIN_OBSTACLE_PIXELS = 20
"""An underwater obstacle with fewer matched pixels is 'unseen' and not graded."""


def true_obstacle_levels(layout: Layout, params: ScanParams) -> dict[int, SafetyLevel]:
    """{id: true level} of every underwater obstacle: its top's true depth below the mean
    water level graded with ``params`` (R_h, D_change, D_draft, S_c): the true dynamic draft
    is ``draft + heave_range + draft_change`` (pass heave_range = 0 and draft_change = the
    true draft excursion to grade on a simulated hull's truth)."""
    return {o.obj_id: SafetyLevel(int(assess(max(-o.top_z, 0.0), params.heave_range,
                                             params.draft_change, params.draft,
                                             params.safety_coefficient)))
            for o in layout.obstacles if o.bottom_z < 0}


def predicted_obstacle_levels(depth: np.ndarray, object_ids: np.ndarray, underwater: np.ndarray,
                              ids, params: ScanParams) -> dict[int, SafetyLevel | None]:
    """{id: level graded from a method's depth (m in P, H x W)}: its OBSTACLE_DEPTH_PERCENTILE
    over the obstacle's matched underwater pixels (``underwater``: truth's valid & under
    water mask), with the estimated R_h, D_change of ``params``; None if unseen."""
    out = {}
    for k in ids:
        d = depth[(object_ids == k) & underwater & np.isfinite(depth)]
        if d.size < MIN_OBSTACLE_PIXELS:
            out[k] = None
            continue
        measured = max(float(np.percentile(d, OBSTACLE_DEPTH_PERCENTILE)), 0.0)
        out[k] = SafetyLevel(int(assess(measured, params.heave_range, params.draft_change,
                                        params.draft, params.safety_coefficient)))
    return out


def obstacle_confusion(true: dict[int, SafetyLevel], predicted: dict[int, SafetyLevel | None]) -> dict:
    """The 3x3 counts [true level][predicted level] over the seen obstacles and the headline
    pair: false-safe rate (graded safer than true, among those not truly SAFE) and false-alarm
    rate (graded more dangerous than true, among those not truly DEADZONE); None where
    undefined. ``unseen``: obstacles the method could not grade. ``graded``: [id, true level,
    predicted level or -1 if unseen] per obstacle, in id order, for paired tests between
    methods (simbench.bench.stats)."""
    m = np.zeros((3, 3), dtype=int)
    for k, t in true.items():
        p = predicted.get(k)
        if p is not None:
            m[t, p] += 1
    can_be_safer = m[:2].sum()
    can_be_worse = m[1:].sum()
    safer = sum(m[i, j] for i in range(3) for j in range(3) if j > i)
    worse = sum(m[i, j] for i in range(3) for j in range(3) if j < i)
    return {"matrix": m.tolist(), "n": int(m.sum()),
            "unseen": sum(predicted.get(k) is None for k in true),
            "graded": [[int(k), int(t), -1 if predicted.get(k) is None else int(predicted[k])]
                       for k, t in sorted(true.items())],
            "false_safe_rate": float(safer / can_be_safer) if can_be_safer else None,
            "false_alarm_rate": float(worse / can_be_worse) if can_be_worse else None}
