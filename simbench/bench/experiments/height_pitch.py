"""The camera height x pitch x sea-state sweep: one case renders flat obstacle tops seen from
one camera pose (by default tops straddling the risk thresholds, a third in each true level;
or the paper's Table II benchmarks), runs the chain and scores it (docs/DESIGN.md,
"Truths and scores"):

- depth error ratio per top (paper): |median over the top - truth| / truth, for each
  configured depth method (default raw, Eq. 5, exact; plug-ins alike), averaged over the
  tops in view (``error_ratio``, the paper's) and its robust twin, the median over the tops
  (``error_ratio_median``): one wrongly matched top moves the mean by its own error / N, and
  on another CPU's renders it may be another top (the regression suite compares the twin);
- per-pixel statistics of every valid underwater pixel;
- risk per obstacle (headline): each underwater obstacle's level graded from the method's
  depth over its pixels (``chain.scoring``) against its true level from its top's true
  depth, both with the paper's R_h, D_change, D_draft and S_c (the camera is fixed, so this
  isolates the depth error): the 3x3 confusion over obstacles, the false-safe rate (graded
  safer than true) and the false-alarm rate (graded more dangerous); the per-pixel
  confusion is kept as ``risk_pixels``;
- precision and recall of each scan (the rectified scan fed by each method) against the
  truly dangerous tops;
- the verdict (``verdict``, ``chain.verdict``): each method's points through each
  configured risk assessor, its detections associated with the true obstacles by the judge,
  two-sided per obstacle with intervals and the cost headline; ``truth`` (the true points on
  the matched pixels) through the same assessors beside the methods.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simbench.algorithms import N_WATER
from simbench.algorithms.camera import StereoRig, to_paper_frame
from simbench.bench.chain.frames import jonswap_sea, render_frame, top_masks, top_medians
from simbench.bench.chain.pipeline import (TRUTH, Chain, assessments, error_stats, oracle_assessments,
                                           process, scans_for)
from simbench.bench.chain.verdict import associate, judged_obstacles, verdict
from simbench.bench.chain.scans import PAPER_SCAN, expected, score_scans
from simbench.bench.config import SurfaceRule
from simbench.algorithms.risk import depth_thresholds
from simbench.bench.chain.scoring import (confusion, finite_json, obstacle_confusion,
                                          predicted_obstacle_levels, true_obstacle_levels)
from simbench.scenes.layout import benchmark_layout, family_kinds, family_layout, threshold_layout

TASK = "simbench.bench.experiments.height_pitch:run_case"


def _layout(cfg: dict):
    """The case's obstacles: a member of the procedural family (``family_layout``), flat tops
    straddling the paper's risk thresholds on a grid, or Table II's benchmarks."""
    b = cfg["benchmarks"]
    dead, safe = depth_thresholds(PAPER_SCAN.heave_range, PAPER_SCAN.draft_change,
                                  PAPER_SCAN.draft, PAPER_SCAN.safety_coefficient)
    if cfg["scenario"] == "family":
        return family_layout(dead, safe, cfg["case_seed"], cfg["tops_per_level"],
                             seabed_depth=b["seabed_depth_m"], pillars=cfg["pillars"],
                             debris=cfg["debris"])
    if cfg["scenario"] == "thresholds":
        return threshold_layout(dead, safe, cfg["case_seed"], cfg["tops_per_level"],
                                seabed_depth=b["seabed_depth_m"], top_size=b["top_size_m"])
    return benchmark_layout(np.array(b["depths_m"]), np.array(b["ranges_m"]),
                            np.array(b["bearings_rad"]), top_size=b["top_size_m"],
                            seabed_depth=b["seabed_depth_m"], seed=cfg["seed"])


def _frame(cfg: dict):
    layout = _layout(cfg)
    rig = StereoRig.d435i(cfg["height_m"], np.radians(cfg["pitch_deg"]),
                          resolution=tuple(cfg["resolution"]))
    seed = cfg["case_seed"] if cfg["scenario"] != "table2" else cfg["seed"]
    wave = jonswap_sea(cfg["sea"]["hs_m"], cfg["sea"]["tp_s"], seed)
    return layout, rig, render_frame(layout, rig, wave, cfg["time_s"], cfg["spp"], seed)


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
    levels = true_obstacle_levels(layout, PAPER_SCAN)
    out["true_levels"] = [int(np.sum(np.array(list(levels.values())) == k)) for k in range(3)]
    out["top_depths_m"] = {str(o.obj_id): float(-o.top_z) for o in layout.obstacles if o.bottom_z < 0}
    out["kinds"] = {str(k): v for k, v in family_kinds(layout).items()}
    # the shallowest true depth the camera sees of each obstacle (its top, unless hidden)
    out["seen_top_depths_m"] = {
        str(k): float(np.min(true_p[(t.object_ids == k) & t.valid]))
        for k in (o.obj_id for o in layout.obstacles if o.bottom_z < 0)
        if np.any((t.object_ids == k) & t.valid)}
    for m in chain.methods:
        ratios = [abs(v - truth[k]) / truth[k] for k, v in medians[m].items() if np.isfinite(v)]
        predicted = predicted_obstacle_levels(c.depth[m], t.object_ids, under, levels, PAPER_SCAN)
        out[m] = {"error_ratio": float(np.mean(ratios)) if ratios else None,
                  "error_ratio_median": float(np.median(ratios)) if ratios else None,
                  "pixels": error_stats(c.depth[m][under], true_p[under]),
                  "risk": obstacle_confusion(levels, predicted),
                  "risk_pixels": confusion(true_p[under], c.depth[m][under], PAPER_SCAN)}
    true_depth = np.where(t.valid, true_p, np.nan)
    judged = judged_obstacles(layout, t.object_ids, true_depth, rig, PAPER_SCAN)
    costs = dict(cfg["costs"])
    graded = assessments(c, rig, cfg["assessors"], PAPER_SCAN)
    graded[TRUTH] = oracle_assessments(t.true_points, t.valid, rig, cfg["assessors"], PAPER_SCAN)
    for m, by_assessor in graded.items():
        out.setdefault(m, {})["verdict"] = {
            a: verdict(judged, *associate(got, t.object_ids, judged), costs)
            for a, got in by_assessor.items()}
    want = expected(layout, PAPER_SCAN, t.object_ids)
    params = SurfaceRule(**cfg["surface"]).params(PAPER_SCAN)
    out["scans"] = {m: {k: {"precision": v.precision, "recall": v.recall,
                            "false_clusters": v.false_clusters}
                        for k, v in score_scans(scans_for(c, rig, m, params),
                                                t.object_ids, want).items()}
                    for m in chain.methods}
    return finite_json(out)
