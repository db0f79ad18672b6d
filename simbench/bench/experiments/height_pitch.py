"""The camera height x pitch x sea-state sweep: one case renders the paper's benchmark tops
(Table II depths at their recovered ranges) seen from one camera pose, runs the chain and
scores it (DESIGN.md section 8):

- depth error ratio per benchmark (paper): |median over the top - truth| / truth, for each
  configured depth method (default raw, Eq. 5, exact; plug-ins alike), averaged over the
  benchmarks in view;
- per-pixel statistics of every valid underwater pixel;
- the risk confusion matrix per method: predicted level from the estimated depth against
  the true level from the true depth, both with the paper's R_h, D_change, D_draft and S_c
  (so it isolates the depth error); headline: the false-safe rate, true DEADZONE graded
  SEMISAFE or SAFE;
- precision and recall of each scan (the rectified scan fed by each method) against the
  truly dangerous benchmarks.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simbench.algorithms import N_WATER
from simbench.algorithms.camera import StereoRig, to_paper_frame
from simbench.bench.chain.frames import jonswap_sea, render_frame, top_masks, top_medians
from simbench.bench.chain.pipeline import Chain, error_stats, process, scans_for
from simbench.bench.chain.scans import PAPER_SCAN, expected, score_scans
from simbench.bench.chain.scoring import confusion, finite_json
from simbench.scenes.layout import benchmark_layout

TASK = "simbench.bench.experiments.height_pitch:run_case"


def _frame(cfg: dict):
    b = cfg["benchmarks"]
    layout = benchmark_layout(np.array(b["depths_m"]), np.array(b["ranges_m"]),
                              np.array(b["bearings_rad"]), top_size=b["top_size_m"],
                              seabed_depth=b["seabed_depth_m"], seed=cfg["seed"])
    rig = StereoRig.d435i(cfg["height_m"], np.radians(cfg["pitch_deg"]),
                          resolution=tuple(cfg["resolution"]))
    wave = jonswap_sea(cfg["sea"]["hs_m"], cfg["sea"]["tp_s"], cfg["seed"])
    return layout, rig, render_frame(layout, rig, wave, cfg["time_s"], cfg["spp"], cfg["seed"])


def run_case(cfg: dict, case_dir: Path) -> dict:
    """Render, process and score one camera pose (the sweep task). ``cfg["code"]`` (the
    algorithms' identities) is part of the case key only."""
    layout, rig, frame = _frame(cfg)
    t = frame.truth
    chain = Chain(cfg["matcher"], tuple(cfg["methods"]))
    c = process(frame.left, frame.right, rig, chain, N_WATER)
    true_p = to_paper_frame(t.true_points, rig)[..., 2]
    medians, _ = top_medians(c.depth, c.matched, top_masks(t, layout))
    truth = {ob.obj_id: -ob.top_z for ob in layout.obstacles}
    under = t.valid & t.underwater
    out = {"variant": frame.variant,
           "benchmarks_visible": int(sum(np.isfinite(v) for v in medians[chain.methods[0]].values())),
           "valid_fraction": float((under & c.matched).sum() / max(under.sum(), 1))}
    for m in chain.methods:
        ratios = [abs(v - truth[k]) / truth[k] for k, v in medians[m].items() if np.isfinite(v)]
        out[m] = {"error_ratio": float(np.mean(ratios)) if ratios else None,
                  "pixels": error_stats(c.depth[m][under], true_p[under]),
                  "risk": confusion(true_p[under], c.depth[m][under], PAPER_SCAN)}
    want = expected(layout, PAPER_SCAN)
    out["scans"] = {m: {k: {"precision": v.precision, "recall": v.recall}
                        for k, v in score_scans(scans_for(c, rig, m, PAPER_SCAN),
                                                t.object_ids, want).items()}
                    for m in chain.methods}
    return finite_json(out)
