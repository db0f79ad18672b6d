"""``simbench demo``: the harbor preset end to end, scored against the truth.

The hull floats in the harbor sea (MuJoCo); its IMU stream over the last 2 s gives the
heave range R_h (Algorithm 1, window mean removed) and roll / pitch (gravity direction of
the smoothed acceleration, less the known mount tilt; the window's largest) hence the draft
change (Eq. 11); at a few frame times the stereo pair riding the hull is rendered (Mitsuba),
matched, corrected (each depth method), scanned and graded.

Truths (``bench.motion.truth``, DESIGN.md section 8), over the same 2 s window: heave, the
range of the centre of flotation's vertical displacement (in full and in the wave band);
draft change, the rotation-only drop of the lowest keel corner; dynamic draft, the depth of
the deepest keel corner below the mean water level. An obstacle's true level grades its
top's true depth against that dynamic draft with the paper's thresholds.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from simbench.algorithms import N_WATER
from simbench.algorithms.attitude import tilt_from_accel
from simbench.algorithms.draft import draft_change
from simbench.algorithms.heave import estimate
from simbench.bench.chain import scans as fig11
from simbench.bench.chain.frames import render_frame
from simbench.algorithms.camera import to_paper_frame
from simbench.bench.chain.pipeline import (ORACLE, TRUTH, Chain, assessments, error_stats,
                                           oracle_assessments, oracle_depth, process, scans_for)
from simbench.bench.chain.verdict import (COSTS, HEADLINE_COLUMNS, associate, headline, headline_cells,
                                          judged_obstacles, verdict)
from simbench.bench.chain.scoring import (confusion, obstacle_confusion, predicted_obstacle_levels,
                                          true_obstacle_levels)
from simbench.bench.config import DEFAULT_METHODS
from simbench.bench.motion.heave_score import heave_truth_band
from simbench.bench.motion.simulate import simulate
from simbench.bench.motion.truth import window_truth
from simbench.io import file_stem, write_json, write_report, write_table
from simbench.scenes import Hull, InitialPose
from simbench.scenes.presets import get_preset

FRAME_TIMES_S = (4.0, 6.0, 8.0)
WINDOW_S = 2.0


def _motion(run, t: float, preset, band_heave: np.ndarray) -> dict:
    """Estimates from the IMU and the physical truths (m) over the window ending at t:
    heave range (true: full and wave band), draft change (true: rotation-only keel-corner
    drop; also Eq. 11 on the true angles, the formula's own error), R_h + D_change against
    the true dynamic draft excursion."""
    acc = run.streams.accel
    fs = acc.rate_hz
    i = int(round(t * fs))
    win = acc.values[max(0, i - int(WINDOW_S * fs)):i]
    est = estimate(win[:, 2], fs, WINDOW_S, 5, gravity="mean")
    roll, pitch = tilt_from_accel(win, preset.imu_tilt)
    i_t = min(max(int(round(t * 1000.0)), 0), run.trajectory.t.size - 1)
    tr = run.trajectory
    hull = Hull()
    truth = window_truth(tr.t, tr.position, tr.quaternion, hull, t, WINDOW_S, band_heave=band_heave)
    w = (tr.t > t - WINDOW_S) & (tr.t <= t)
    change_est = float(np.max(draft_change(hull.length_m, hull.width_m, roll, pitch)))
    return {"heave_range_est": est.range_m, "heave_range_true": truth.heave_range,
            "heave_range_true_band": truth.heave_range_band,
            "draft_change_est": change_est, "draft_change_true": truth.draft_change,
            "draft_change_eq11_true_angles": float(np.max(draft_change(
                hull.length_m, hull.width_m, tr.roll[w], tr.pitch[w]))),
            "draft_excursion_est": est.range_m + change_est,
            "draft_excursion_true": truth.draft_excursion, "dynamic_draft_true": truth.dynamic_draft,
            **dict(zip(("roll_est", "pitch_est"), run.imu_attitude(t))),
            "roll_true": float(tr.roll[i_t]), "pitch_true": float(tr.pitch[i_t])}


def _frame(run, layout, t: float, k: int, preset, resolution):
    """(the true rig at t, its rendered frame): the simulator's pose, for rendering and truth."""
    from simbench.algorithms.camera import StereoRig

    rig = StereoRig.d435i(preset.mount.height_m, preset.mount.pitch_rad, resolution=resolution)
    rig = rig.moved(*run.camera_pose(t))
    return rig, render_frame(layout, rig, run.wave_field, t, 4, seed=k)


def run_demo(out: Path | str, seed: int = 0, resolution=(848, 480),
             chain: Chain = Chain("multirow", DEFAULT_METHODS), times=FRAME_TIMES_S,
             assessors=None, costs=None) -> dict:
    """Run the demo into ``out``; its metrics (also metrics.json, report.md, tables, figures).
    The chain gets only what the boat has: the IMU streams and the nominal mount. ``times``:
    frame times (s, >= 2); ``assessors``: risk assessors (default ASSESSORS); ``costs``: the
    verdict's error costs (default verdict.COSTS)."""
    assessors = tuple(assessors or ASSESSORS)
    costs = dict(costs or COSTS)
    from simbench.scenes.layout import harbor_layout

    out = Path(out)
    preset = get_preset("harbor")
    run = simulate(preset, max(times) + 0.1, seed, initial=InitialPose(x_m=-preset.mount.x_m))
    layout = harbor_layout(seed)
    band_heave, _ = heave_truth_band(run)
    rows, frames = [], []
    for k, t in enumerate(times):
        motion = _motion(run, t, preset, band_heave)
        true_rig, frame = _frame(run, layout, t, k, preset, resolution)
        rig = run.boat_rig(t, resolution)
        c = process(frame.left, frame.right, rig, chain, N_WATER)
        depths = {**c.depth, ORACLE: oracle_depth(c.disparity, true_rig)}
        params = replace(fig11.PAPER_SCAN, heave_range=motion["heave_range_est"],
                         draft_change=motion["draft_change_est"])
        # the true level: the top's true depth against the true dynamic draft
        truth_params = replace(fig11.PAPER_SCAN, heave_range=0.0,
                               draft_change=motion["draft_excursion_true"])
        want = fig11.expected(layout, truth_params, frame.truth.object_ids)
        true_p = to_paper_frame(frame.truth.true_points, true_rig)[..., 2]
        under = frame.truth.valid & frame.truth.underwater
        levels = true_obstacle_levels(layout, truth_params)
        entry = {"t_s": t, **motion, "variant": frame.variant, "scans": {}, "risk": {},
                 "risk_pixels": {}, "depth": {}}
        for meth, d in depths.items():
            entry["risk"][meth] = obstacle_confusion(levels, predicted_obstacle_levels(
                d, frame.truth.object_ids, under, levels, params))
            entry["risk_pixels"][meth] = confusion(true_p[under], d[under], fig11.PAPER_SCAN)
            entry["depth"][meth] = error_stats(d[under], true_p[under])
        # the verdict: each method's points through each assessor with the IMU's R_h and
        # D_change; the true depth field (TRUTH) with the true dynamic draft: a perfect boat
        judged = judged_obstacles(layout, frame.truth.object_ids, true_rig, truth_params)
        graded = assessments(c, rig, assessors, params)
        graded[TRUTH] = oracle_assessments(frame.truth.true_points, frame.truth.valid, true_rig,
                                           assessors, truth_params)
        entry["verdict"] = {m: {a: verdict(judged, *associate(got, frame.truth.object_ids, judged),
                                           costs)
                                for a, got in by.items()} for m, by in graded.items()}
        for meth in chain.methods:
            scans = scans_for(c, rig, meth, params)
            entry["scans"][meth] = {s: v.__dict__ for s, v in
                                    fig11.score_scans(scans, frame.truth.object_ids, want).items()}
            fig11.figure(out / "figures" / f"demo_t{t:g}_{file_stem(meth)}.png", frame.left, scans,
                         c.raw_points_p, layout, rig.height,
                         f"{preset.name} t {t:g} s, rectified by {meth} (boat's rig: mount + IMU "
                         f"attitude); {resolution[0]}x{resolution[1]} px, 4 spp, {chain.matcher}")
        frames.append(entry)
        rows.append(_row(entry))
    _tables(out, rows, (*chain.methods, ORACLE), chain.methods)
    metrics_verdict = _verdict_table(out, frames, preset, resolution, chain, costs)
    metrics = {"preset": preset.name, "seed": seed, "frames": frames, "verdict": metrics_verdict}
    _report(out, preset, seed)
    write_json(out / "metrics.json", metrics)
    return metrics


def _rel(est: float, true: float) -> float:
    """Relative error of an estimate, (est - true) / true; NaN for a zero truth."""
    return (est - true) / true if true else float("nan")


def _row(e: dict) -> list:
    f = lambda v: "" if v is None or v != v else round(100 * v, 1)  # noqa: E731
    cm = lambda v: round(100 * v, 2)  # noqa: E731
    row = [e["t_s"], cm(e["heave_range_est"]), cm(e["heave_range_true"]), cm(e["heave_range_true_band"]),
           f(_rel(e["heave_range_est"], e["heave_range_true"])),
           cm(e["draft_change_est"]), cm(e["draft_change_true"]), cm(e["draft_change_eq11_true_angles"]),
           f(_rel(e["draft_change_est"], e["draft_change_true"])),
           cm(e["draft_excursion_est"]), cm(e["draft_excursion_true"]),
           f(_rel(e["draft_excursion_est"], e["draft_excursion_true"])),
           round(float(np.degrees(e["pitch_est"] - e["pitch_true"])), 2)]
    for r in e["risk"].values():
        row += [f(r["false_safe_rate"]), f(r["false_alarm_rate"])]
    row += [cm(d["median_abs"]) if d["median_abs"] is not None else "" for d in e["depth"].values()]
    for scan in e["scans"].values():
        green = scan["underwater_rectified"]
        row += [f(green["precision"]), f(green["recall"])]
    return row


def _tables(out: Path, rows, scored, methods) -> None:
    header = ["t (s)", "R_h est (cm)", "R_h true (cm)", "R_h true, wave band (cm)", "R_h error %",
              "D_change est (cm)", "D_change true (cm)", "Eq. 11 on true angles (cm)",
              "D_change error %", "R_h + D_change est (cm)", "dynamic draft excursion true (cm)",
              "excursion error %", "IMU pitch error (deg)"]
    header += [h for m in scored for h in (f"false-safe {m} %", f"false-alarm {m} %")]
    header += [f"median abs depth error {m} (cm)" for m in scored]
    header += [h for m in methods for h in (f"rectified scan precision % ({m})", f"recall % ({m})")]
    write_table(out, "demo", header, rows,
                "**Harbor demo, per frame** (2 s windows): estimates from the IMU beside the "
                "physical truths. R_h true: range of the centre of flotation's vertical "
                "displacement (in full, and band-passed to the wave band); D_change true: the "
                "rotation-only drop of the lowest keel corner (Eq. 11 on the true angles shows "
                "the formula's own shortfall); excursion true: the deepest keel corner's depth "
                "below the mean water level minus the rest draft. Errors: (est - true) / true. "
                "Every method works from the rig the boat knows (nominal mount, IMU roll / pitch); "
                f"{ORACLE} is the exact inverse given the simulator's pose, an upper bound. Per "
                "obstacle: graded from the method's depth with the IMU's R_h and D_change against "
                "its true level (top depth against the true dynamic draft): false-safe = graded "
                "safer, false-alarm = graded more dangerous; each method's rectified scan against "
                "the truly dangerous obstacles.")


ASSESSORS = ("paper", "top")
"""The risk assessors the demo grades every method through."""


def _verdict_table(out: Path, frames: list, preset, resolution, chain: Chain, costs: dict) -> dict:
    """tables/demo_verdict: per method and assessor the headline pooled over the frames,
    every rate with its 95 % Wilson interval; returns the pooled headlines."""
    pooled, rows = {}, []
    for m in frames[0]["verdict"]:
        for a in frames[0]["verdict"][m]:
            got = [f["verdict"][m][a] for f in frames]
            h = headline(sum(np.asarray(g["matrix"]) for g in got),
                         sum(g["false_detections"] for g in got), len(got), costs)
            pooled.setdefault(m, {})[a] = h
            rows.append([m, a, *headline_cells(h)])
    write_table(out, "demo_verdict",
                ["method", "assessor", *HEADLINE_COLUMNS], rows,
                f"**The verdict per obstacle** ({preset.name}, {len(frames)} frames, "
                f"{resolution[0]}x{resolution[1]}, {chain.matcher}): each method's points through "
                "each risk assessor with the IMU's R_h and D_change; the judge matches detections "
                "to the true obstacles by the truth's ids (an obstacle no detection matches counts "
                "as graded SAFE); true level: the top's true depth against the true dynamic draft. "
                f"{TRUTH}: the true depth field with the true motion (a perfect boat). Cost: "
                f"{costs['false_safe']:g} per false-safe, {costs['false_alarm']:g} per false alarm "
                "or false detection, per obstacle. Intervals: Wilson (rates), bootstrap over the obstacles "
                "(cost). Skill: 1 - cost / the cost of flagging nothing (all SAFE) or everything "
                "(all DEADZONE) on the same obstacles; NO: does not beat both.")
    return pooled


def _report(out: Path, preset, seed: int) -> None:
    write_report(out, [f"# simbench demo: {preset.name}, seed {seed}\n", (__doc__ or "") + "\n"])
