"""The ``regression`` kind: the height x pitch x sea sweep (depth, risk, scans per method)
plus the motion cases (each heave estimator, the draft change), all cases in one
``metrics["cases"]`` so ``simbench regress`` compares every metric alike."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from simbench.bench.experiments.sweep_height_pitch import run_sweep
from simbench.bench.motion import suite
from simbench.bench.sweep.cases import run_cases
from simbench.io import percent, write_table



def run(cfg, out: Path, ctx) -> dict:
    """Sweep cases then motion cases (both reusing COMPLETE folders); merged metrics."""
    metrics = run_sweep(cfg, out, ctx.workers, ctx.scheduler)
    motion = suite.cases(cfg.motion)
    results = run_cases(motion, suite.TASK, out, workers=ctx.workers, scheduler=ctx.scheduler) if motion else []
    for case, r in zip(motion, results):
        metrics["cases"][case.hash] = {"label": case.label, "status": r.status, "metrics": r.metrics}
    metrics["failed"] += [f"{r.hash}: {r.error}" for r in results if r.status == "failed"]
    metrics["n_cases"] += len(motion)
    if motion:
        metrics["code"] = {**metrics.get("code", {}), **motion[0].config["code"]}
        _motion_table(out, motion, results)
    return metrics



def _motion_table(out: Path, cases, results) -> None:
    """tables/regression_motion: per preset, estimator and window, the median over seeds of
    each case's median relative error (full and wave-band truth) and signed error."""
    cells = defaultdict(list)
    for case, r in zip(cases, results):
        if r.metrics is None:
            continue
        preset = case.label.split()[1]
        for est, windows in r.metrics["heave"].items():
            for w, m in windows.items():
                cells[(preset, est, w)].append(m)
        for w, parts in r.metrics["draft"].items():
            for name, m in parts.items():
                cells[(preset, name, w)].append(m)

    def med(ms, key):
        v = [m[key] for m in ms if m.get(key) is not None]
        return float(np.median(v)) if v else None

    rows = [[p, name, w, len(ms), percent(med(ms, "median_relative_error"), 1),
             percent(med(ms, "band_median_relative_error"), 1),
             percent(med(ms, "median_signed_relative_error"), 1)]
            for (p, name, w), ms in sorted(cells.items())]
    write_table(out, "regression_motion", ["Preset", "Estimate", "Window", "Seeds",
                                           "median |rel. error| %", "vs wave band %",
                                           "median signed %"], rows,
                "**Motion estimates against the physical truths** (median over seeds of each run's "
                "median over windows). Heave estimators against the range of the centre of "
                "flotation's vertical displacement over the same window (tracker_online: the "
                "causal HeaveTracker, sample by sample after warm-up); draft_change: Eq. 11 on the "
                "IMU attitude against the rotation-only keel-corner drop; eq11_true_angles: Eq. 11 "
                "on the true angles, same truth; draft_excursion: R_h + D_change against the "
                "deepest keel corner's excursion below the rest draft.")
