"""Motion cases of the regression suite: one preset's hull + IMU run per (preset, seed),
every heave estimator and the draft-change estimate scored against the physical truths
(``motion.truth``) over sliding analysis windows.

Per estimator and window: the median over windows of |R_h - truth| / truth against the full
heave truth and against its wave-band part, and the median signed relative error; the causal
``HeaveTracker`` (``tracker_online``) is scored sample by sample after its warm-up. Draft:
Eq. 11 on the roll / pitch estimated from the accelerometer (``algorithms.attitude``)
against the rotation-only keel-corner drop; Eq. 11 on the true angles against the same
truth (the formula's own error); and R_h + D_change (Algorithm 1, debiased) against the
true dynamic draft excursion.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simbench.algorithms.attitude import tilt_from_accel
from simbench.algorithms.draft import draft_change
from simbench.algorithms.heave import algorithm1_debiased
from simbench.bench.motion.heave_score import (heave_truth_band, imu_window_inputs, series,
                                               tracker_online)
from simbench.bench.motion.simulate import simulate
from simbench.bench.motion.truth import window_truth
from simbench.bench.registry import (HEAVE_ESTIMATOR, MOTION_CASE_CODE, MOTION_CASE_STACK,
                                     case_identity, identities)
from simbench.bench.sweep.cases import Case
from simbench.scenes import Hull, get_preset

TASK = "simbench.bench.motion.suite:run_case"


def cases(motion) -> list[Case]:
    """One case per (preset, seed) of a ``MotionSuite`` config."""
    code = {"heave_estimators": identities(HEAVE_ESTIMATOR, motion.heave_estimators),
            "motion_case": case_identity(TASK, MOTION_CASE_CODE, MOTION_CASE_STACK)}
    return [Case({"preset": p, "seed": s, "duration_s": motion.duration_s,
                  "windows_s": list(motion.windows_s), "step_s": motion.step_s,
                  "heave_estimators": list(motion.heave_estimators), "code": code},
                 f"motion {get_preset(p).name} seed={s}")
            for p in motion.presets for s in motion.seeds]


def _relative(est: np.ndarray, true: np.ndarray) -> dict:
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = (np.asarray(est) - np.asarray(true)) / np.asarray(true)
    rel = rel[np.isfinite(rel)]
    if not rel.size:
        return {"median_relative_error": None, "median_signed_relative_error": None, "n": 0}
    return {"median_relative_error": float(np.median(np.abs(rel))),
            "median_signed_relative_error": float(np.median(rel)), "n": int(rel.size)}


def draft_scores(run, window_s: float, step_s: float) -> dict:
    """Eq. 11 from the IMU attitude, Eq. 11 on the true angles, and R_h + D_change against the
    physical truths over windows of ``window_s`` every ``step_s``."""
    hull, tr = Hull(), run.trajectory
    acc, _, fs = imu_window_inputs(run, clean=False)
    band_heave, _ = heave_truth_band(run)
    n, step = int(round(window_s * fs)), max(1, int(round(step_s * fs)))
    t0 = tr.t[0]
    est, eq11_true, truth, excursion_est, excursion_true = [], [], [], [], []
    for i in range(n, acc.shape[0] + 1, step):
        t_end = t0 + (i - 1) / fs
        roll, pitch = tilt_from_accel(acc[i - n:i], run.preset.imu_tilt)
        change = float(np.max(draft_change(hull.length_m, hull.width_m, roll, pitch)))
        m = window_truth(tr.t, tr.position, tr.quaternion, hull, t_end, window_s, band_heave=band_heave)
        w = (tr.t > t_end - window_s) & (tr.t <= t_end)
        est.append(change)
        eq11_true.append(float(np.max(draft_change(hull.length_m, hull.width_m, tr.roll[w], tr.pitch[w]))))
        truth.append(m.draft_change)
        excursion_est.append(algorithm1_debiased(acc[i - n:i], None, fs) + change)
        excursion_true.append(m.draft_excursion)
    return {"draft_change": _relative(est, truth), "eq11_true_angles": _relative(eq11_true, truth),
            "draft_excursion": _relative(excursion_est, excursion_true)}


def run_case(cfg: dict, case_dir: Path) -> dict:
    """Simulate one (preset, seed) and score every estimator and window (the sweep task)."""
    run = simulate(get_preset(cfg["preset"]), cfg["duration_s"], cfg["seed"])
    out = {"heave": {}, "draft": {}}
    for name in cfg["heave_estimators"]:
        out["heave"][name] = {}
        for w in cfg["windows_s"]:
            s = series(run, name, w, clean=False, step_s=cfg["step_s"])
            rel = _relative(s.estimated, s.true)
            band = _relative(s.estimated, s.true_band)
            out["heave"][name][f"w{w:g}s"] = {**rel, "band_median_relative_error": band["median_relative_error"],
                                              "mean_true_m": float(np.mean(s.true)) if s.true.size else None}
    out["heave"]["tracker_online"] = {}
    for w in cfg["windows_s"]:
        s = tracker_online(run, w)
        out["heave"]["tracker_online"][f"w{w:g}s"] = {
            **_relative(s.estimated, s.true),
            "band_median_relative_error": _relative(s.estimated, s.true_band)["median_relative_error"],
            "mean_true_m": float(np.mean(s.true)) if s.true.size else None}
        out["draft"][f"w{w:g}s"] = draft_scores(run, w, cfg["step_s"])
    return out
