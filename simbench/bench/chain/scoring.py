"""Scores of one processed frame against its truth (DESIGN.md section 8), per obstacle class.

Classes: 'seabed', each obstacle kind under water ('rock', 'box', 'pillar_wet') and above
it ('stone', 'pillar_dry'). Depths compared in the paper frame P (m below the water).
"""

from __future__ import annotations

import numpy as np

from simbench.algorithms.camera import StereoRig, to_paper_frame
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
    """Per class: truth pixels, SGBM valid fraction, and the error statistics (m) of the
    stereo depth against the apparent depth (the matcher's own error), and of the raw,
    Eq. 5 and exact depths against the true depth."""
    true_p = to_paper_frame(truth.true_points, rig)[..., 2]
    z_stereo = rig.left.to_camera(c.raw_points_w)[..., 2]
    names = class_map(truth.object_ids, truth.underwater, layout)
    out = {}
    for name in sorted(set(names.ravel()) - {""}):
        sel = (names == name) & truth.valid
        if not sel.any():
            continue
        got = sel & np.isfinite(c.depth_raw)
        out[name] = {
            "truth_pixels": int(sel.sum()),
            "valid_fraction": float(got.sum() / sel.sum()),
            "stereo_vs_apparent": error_stats(z_stereo[got], truth.apparent_depth[got]),
            "raw_vs_true": error_stats(c.depth_raw[got], true_p[got]),
            "eq5_vs_true": error_stats(c.depth_eq5[got], true_p[got]),
            "exact_vs_true": error_stats(c.depth_exact[got], true_p[got]),
        }
    return out
