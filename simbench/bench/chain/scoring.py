"""Scores of one processed frame against its truth (DESIGN.md section 8), per obstacle class.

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


def depth_error_ratio(samples: np.ndarray, truth: float) -> float:
    """The paper's error ratio |mean(samples) - truth| / truth."""
    return float(abs(np.nanmean(samples) - truth) / truth)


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
