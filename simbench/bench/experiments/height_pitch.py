"""The camera height x pitch x sea-state sweep: one case renders the paper's benchmark tops
(Table II depths at their recovered ranges) seen from one camera pose, runs the chain and
scores it (DESIGN.md section 8):

- depth error ratio per benchmark (paper): |median over the top - truth| / truth, raw,
  Eq. 5 and exact, averaged over the benchmarks in view;
- per-pixel statistics of every valid underwater pixel;
- the risk confusion matrix per method: predicted level from the estimated depth against
  the true level from the true depth, both with the paper's R_h, D_change, D_draft and S_c
  (so it isolates the depth error); headline: the false-safe rate, true DEADZONE graded
  SEMISAFE or SAFE;
- precision and recall of each scan against the truly dangerous benchmarks.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simbench.algorithms.camera import StereoRig
from simbench.algorithms.risk import SafetyLevel, assess

from simbench.bench.chain.scans import PAPER_SCAN, expected, score_scans
from simbench.bench.chain.pipeline import error_stats, process, scans_for

TASK = "simbench.bench.experiments.height_pitch:run_case"
METHODS = ("raw", "eq5", "exact")
RISK = dict(heave_range=PAPER_SCAN.heave_range, draft_change=PAPER_SCAN.draft_change,
            draft=PAPER_SCAN.draft, safety_coefficient=PAPER_SCAN.safety_coefficient)


def confusion(true_depth: np.ndarray, est_depth: np.ndarray) -> dict:
    """3x3 counts [true level][predicted level] and the false-safe rate over pixels with both."""
    ok = np.isfinite(true_depth) & np.isfinite(est_depth)
    t = assess(true_depth[ok], **RISK)
    p = assess(np.maximum(est_depth[ok], 0.0), **RISK)
    m = np.zeros((3, 3), dtype=int)
    np.add.at(m, (t, p), 1)
    dead = m[SafetyLevel.DEADZONE].sum()
    fs = (m[SafetyLevel.DEADZONE, 1:].sum() / dead) if dead else None
    return {"matrix": m.tolist(), "false_safe_rate": None if fs is None else float(fs),
            "pixels": int(ok.sum())}


def _frame(cfg: dict):
    from simbench.render import render_stereo, scene_parts
    from simbench.render.parts import TRUTH_GRID_M, truth_surface
    from simbench.scenes.layout import benchmark_layout
    from simbench.wave import Spectrum, WaveField

    b = cfg["benchmarks"]
    layout = benchmark_layout(np.array(b["depths_m"]), np.array(b["ranges_m"]),
                              np.radians(b["bearings_deg"]), top_size=b["top_size_m"],
                              seabed_depth=b["seabed_depth_m"], seed=cfg["seed"])
    rig = StereoRig.d435i(cfg["height_m"], np.radians(cfg["pitch_deg"]),
                          resolution=tuple(cfg["resolution"]))
    wave, surface = None, None
    if cfg["sea"]["hs_m"] > 0:
        wave = WaveField.from_spectrum(Spectrum.jonswap(cfg["sea"]["hs_m"], cfg["sea"]["tp_s"]),
                                       64, seed=cfg["seed"])
        surface = truth_surface(wave, cfg["time_s"], layout.extent, TRUTH_GRID_M)
    frame = render_stereo(scene_parts(layout, wave, cfg["time_s"]), rig, cfg["spp"],
                          seed=cfg["seed"], surface=surface)
    return layout, rig, frame


def _tops(truth, layout) -> list[np.ndarray]:
    return [(truth.object_ids == ob.obj_id) & (np.abs(truth.true_points[..., 2] - ob.top_z) < 1e-3)
            for ob in layout.obstacles]


def run_case(cfg: dict, case_dir: Path) -> dict:
    """Render, process and score one camera pose (the sweep task)."""
    from simbench.algorithms.camera import to_paper_frame

    layout, rig, frame = _frame(cfg)
    t = frame.truth
    c = process(frame.left, frame.right, rig, 1.333, matcher=cfg["matcher"])
    depth = {"raw": c.depth_raw, "eq5": c.depth_eq5, "exact": c.depth_exact}
    true_p = to_paper_frame(t.true_points, rig)[..., 2]
    ratios = {m: [] for m in METHODS}
    visible = 0
    for top, ob in zip(_tops(t, layout), layout.obstacles):
        sel = top & np.isfinite(c.depth_raw)
        if sel.sum() < 10:
            continue
        visible += 1
        for m in METHODS:
            ratios[m].append(abs(float(np.median(depth[m][sel])) + ob.top_z) / -ob.top_z)
    under = t.valid & t.underwater
    out = {"variant": frame.variant, "benchmarks_visible": visible,
           "valid_fraction": float((under & np.isfinite(c.depth_raw)).sum() / max(under.sum(), 1))}
    for m in METHODS:
        out[m] = {"error_ratio": float(np.mean(ratios[m])) if ratios[m] else None,
                  "pixels": error_stats(depth[m][under], true_p[under]),
                  "risk": confusion(true_p[under], depth[m][under])}
    want = expected(layout, PAPER_SCAN)
    out["scans"] = {meth: {k: {"precision": v.precision, "recall": v.recall}
                           for k, v in score_scans(scans_for(c, rig, meth, PAPER_SCAN),
                                                   t.object_ids, want).items()}
                    for meth in ("eq5", "exact")}
    return _finite(out)


def _finite(x):
    """NaN -> None, recursively, so metrics.json is plain JSON."""
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, float) and x != x:
        return None
    return x
