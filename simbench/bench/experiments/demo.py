"""``simbench demo``: a preset (default ``harbor``) end to end, scored against the truth.

The hull floats in the preset's water (MuJoCo) among the obstacle layout of that water
(``LAYOUTS``: the pool's or the harbor's); its IMU stream over the last 2 s gives the heave
range R_h (each configured heave estimator; the first one's R_h is the one the chain uses,
by default ``algorithm1_debiased``: Algorithm 1, window mean removed) and roll / pitch
(gravity direction of the smoothed acceleration, less the known mount tilt; the window's
largest) hence the draft change (Eq. 11); at a few frame times the stereo pair riding the
hull is rendered (Mitsuba), matched, corrected (each depth method), scanned and graded.

Truths (``bench.motion.truth``, docs/DESIGN.md, "Truths and scores"), over the same 2 s window:
heave, the range of the centre of flotation's vertical displacement (in full and in the wave
band); draft change, the rotation-only drop of the lowest keel corner; dynamic draft, the depth
of the deepest keel corner below the mean water level. An obstacle's true level grades its top's
true depth against that dynamic draft with the paper's thresholds.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from simbench.algorithms import N_WATER
from simbench.algorithms.attitude import tilt_from_accel
from simbench.algorithms.draft import draft_change
from simbench.bench.chain import scans as fig11
from simbench.bench.chain.frames import render_frame, top_masks, top_medians
from simbench.algorithms.camera import to_paper_frame
from simbench.bench.chain.pipeline import (ORACLE, TRUTH, Chain, assessments, error_stats,
                                           oracle_assessments, oracle_depth, process, scans_for)
from simbench.bench.chain.verdict import (COSTS, HEADLINE_COLUMNS, associate, headline, headline_cells,
                                          judged_obstacles, verdict)
from simbench.bench.chain.scoring import (confusion, obstacle_confusion, predicted_obstacle_levels,
                                          true_obstacle_levels)
from simbench.bench.config import DEFAULT_METHODS
from simbench.bench.motion.heave_score import heave_truth_band, imu_window_inputs
from simbench.bench.motion.simulate import simulate
from simbench.bench.motion.truth import window_truth
from simbench.bench.registry import HEAVE_ESTIMATOR, resolve
from simbench.io import file_stem, write_json, write_report, write_table
from simbench.scenes import Hull, InitialPose
from simbench.scenes.layout import family_kinds, harbor_layout, pool_layout
from simbench.scenes.presets import get_preset

FRAME_TIMES_S = (4.0, 6.0, 8.0)
WINDOW_S = 2.0
HEAVE_ESTIMATORS = ("algorithm1_debiased",)
"""The demo's heave estimators when none are named (DemoConfig's default); the first one's
R_h is the one the chain uses."""
LAYOUTS = {"pool": pool_layout, "sea": harbor_layout}
"""The obstacle layout (seed -> Layout) of a preset's water, keyed on ``Preset.paper_row``."""


def _motion(run, t: float, preset, band_heave: np.ndarray, estimators: dict) -> dict:
    """Estimates from the IMU and the physical truths (m) over the window ending at t:
    heave range (true: full and wave band; ``heave_range_est_by``: each of ``estimators``
    {name: fn}, the first one's is ``heave_range_est``), draft change (true: rotation-only
    keel-corner drop; also Eq. 11 on the true angles, the formula's own error), R_h +
    D_change against the true dynamic draft excursion."""
    acc, gyro, fs = imu_window_inputs(run, False)
    i = int(round(t * fs))
    lo = max(0, i - int(WINDOW_S * fs))
    win = acc[lo:i]
    by = {name: float(fn(win, gyro[lo:i], fs)) for name, fn in estimators.items()}
    r_h = next(iter(by.values()))
    roll, pitch = tilt_from_accel(win, preset.imu_tilt)
    i_t = min(max(int(round(t * 1000.0)), 0), run.trajectory.t.size - 1)
    tr = run.trajectory
    hull = Hull()
    truth = window_truth(tr.t, tr.position, tr.quaternion, hull, t, WINDOW_S, band_heave=band_heave)
    w = (tr.t > t - WINDOW_S) & (tr.t <= t)
    change_est = float(np.max(draft_change(hull.length_m, hull.width_m, roll, pitch)))
    return {"heave_range_est": r_h, "heave_range_est_by": by, "heave_range_true": truth.heave_range,
            "heave_range_true_band": truth.heave_range_band,
            "draft_change_est": change_est, "draft_change_true": truth.draft_change,
            "draft_change_eq11_true_angles": float(np.max(draft_change(
                hull.length_m, hull.width_m, tr.roll[w], tr.pitch[w]))),
            "draft_excursion_est": r_h + change_est,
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
             assessors=None, costs=None, preset: str = "harbor", heave_estimators=None) -> dict:
    """Run the demo into ``out``; its metrics (also metrics.json, report.md, tables, figures).
    The chain gets only what the boat has: the IMU streams and the nominal mount. ``times``:
    frame times (s, >= 2); ``assessors``: risk assessors (default ASSESSORS); ``costs``: the
    verdict's error costs (default verdict.COSTS); ``preset``: a preset name or alias (its
    water picks the layout, ``LAYOUTS``); ``heave_estimators``: registered names or
    "module:function" (default HEAVE_ESTIMATORS), each one's R_h recorded per frame, the
    first one's used by the chain. ConfigError for an unknown preset or estimator."""
    assessors = tuple(assessors or ASSESSORS)
    costs = dict(costs or COSTS)
    names = tuple(heave_estimators or HEAVE_ESTIMATORS)
    estimators = {name: resolve(HEAVE_ESTIMATOR, name) for name in names}
    preset = get_preset(preset)

    out = Path(out)
    run = simulate(preset, max(times) + 0.1, seed, initial=InitialPose(x_m=-preset.mount.x_m))
    layout = LAYOUTS[preset.paper_row](seed)
    band_heave, _ = heave_truth_band(run)
    rows, frames = [], []
    for k, t in enumerate(times):
        motion = _motion(run, t, preset, band_heave, estimators)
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
        judged = judged_obstacles(layout, frame.truth.object_ids,
                                  np.where(frame.truth.valid, true_p, np.nan), true_rig, truth_params)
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
        entry["obstacles"] = _judged_tops(frame.truth, layout, judged, depths, c.matched)
        frames.append(entry)
        rows.append(_row(entry))
    _tables(out, rows, (*chain.methods, ORACLE), chain.methods, preset)
    _heave_table(out, frames, names, preset)
    metrics_verdict = _verdict_table(out, frames, preset, resolution, chain, costs)
    _obstacles_table(out, frames, preset, resolution, chain)
    metrics = {"preset": preset.name, "layout": layout.name, "seed": seed,
               "heave_estimators": list(names), "frames": frames, "verdict": metrics_verdict}
    _report(out, preset, seed, layout.name, names)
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


def _tables(out: Path, rows, scored, methods, preset) -> None:
    header = ["t (s)", "R_h est (cm)", "R_h true (cm)", "R_h true, wave band (cm)", "R_h error %",
              "D_change est (cm)", "D_change true (cm)", "Eq. 11 on true angles (cm)",
              "D_change error %", "R_h + D_change est (cm)", "dynamic draft excursion true (cm)",
              "excursion error %", "IMU pitch error (deg)"]
    header += [h for m in scored for h in (f"false-safe {m} %", f"false-alarm {m} %")]
    header += [f"median abs depth error {m} (cm)" for m in scored]
    header += [h for m in methods for h in (f"rectified scan precision % ({m})", f"recall % ({m})")]
    write_table(out, "demo", header, rows,
                f"**{preset.name} demo, per frame** (2 s windows): estimates from the IMU beside the "
                "physical truths. R_h est: the first heave estimator's, the one the chain uses "
                "(every configured estimator's: the demo_heave table). R_h true: range of the "
                "centre of flotation's vertical "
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


def _judged_tops(truth, layout, judged: dict, depths: dict, matched) -> list[dict]:
    """Per judged obstacle: its kind, true top depth and level, the truth's pixels of its top
    and how many the matcher matched, and each method's median depth over them (NaN under
    MIN_TOP_PIXELS): what each method's depth error says about the obstacle."""
    tops = top_masks(truth, layout)
    medians, matched_px = top_medians(depths, matched, tops)
    kinds = family_kinds(layout)
    by_id = {o.obj_id: o for o in layout.obstacles}
    return [{"id": k, "kind": kinds[k], "top_m": float(-by_id[k].top_z), "level": int(v),
             "top_pixels": int(tops[k].sum()), "matched_top_pixels": matched_px[k],
             "top_depth_m": {m: medians[m][k] for m in depths}}
            for k, v in sorted(judged.items())]


def _obstacles_table(out: Path, frames: list, preset, resolution, chain: Chain) -> None:
    """tables/demo_obstacles: per frame and judged obstacle, its truth and each method's depth
    over its top beside the level each method's points got through each assessor."""
    methods = list(frames[0]["obstacles"][0]["top_depth_m"]) if frames and frames[0]["obstacles"] else []
    assessors = list(next(iter(frames[0]["verdict"].values()))) if frames else []
    rows = []
    for f in frames:
        graded = {(m, a): {ob: p for ob, _, p in v["graded"]} for m, by in f["verdict"].items()
                  for a, v in by.items()}
        for o in f["obstacles"]:
            row = [f["t_s"], o["id"], o["kind"], round(100 * o["top_m"], 1), LEVEL_NAMES[o["level"]],
                   o["top_pixels"], o["matched_top_pixels"]]
            for m in methods:
                d = o["top_depth_m"][m]
                row.append("-" if d != d else round(100 * d, 1))
            for m in (*chain.methods, TRUTH):
                for a in assessors:
                    p = graded.get((m, a), {}).get(o["id"])
                    row.append("-" if p is None else LEVEL_NAMES[p])
            rows.append(row)
    write_table(out, "demo_obstacles",
                ["t (s)", "id", "kind", "true top (cm)", "true level", "top pixels", "matched",
                 *[f"{m} over the top (cm)" for m in methods],
                 *[f"{m} via {a}" for m in (*chain.methods, TRUTH) for a in assessors]], rows,
                f"**Each judged obstacle** ({preset.name}, {resolution[0]}x{resolution[1]}, "
                f"{chain.matcher}): its true top and level, the truth's pixels of its top and how "
                "many the matcher matched, each method's median depth over those (- under "
                "10 matched pixels: no measurement), and the level each method's points got "
                "through each assessor (SAFE where no detection matched it).")


LEVEL_NAMES = ("DEADZONE", "SEMISAFE", "SAFE")
"""Table names of SafetyLevel 0, 1, 2."""


ASSESSORS = ("paper", "top")
"""The risk assessors the demo grades every method through."""


def _heave_table(out: Path, frames: list, names: tuple, preset) -> None:
    """tables/demo_heave: per frame each heave estimator's R_h against the true range."""
    cm = lambda v: round(100 * v, 2)  # noqa: E731
    rows = []
    for e in frames:
        for name in names:
            r_h, err = e["heave_range_est_by"][name], _rel(e["heave_range_est_by"][name],
                                                            e["heave_range_true"])
            rows.append([e["t_s"], name, "yes" if name == names[0] else "", cm(r_h),
                         cm(e["heave_range_true"]), cm(e["heave_range_true_band"]),
                         "" if err != err else round(100 * err, 1)])
    write_table(out, "demo_heave", ["t (s)", "heave estimator", "used by the chain", "R_h est (cm)",
                                    "R_h true (cm)", "R_h true, wave band (cm)", "R_h error %"], rows,
                f"**{preset.name} demo, heave estimators** (2 s windows of the noisy IMU, "
                "accelerometer and gyro in the IMU frame): each estimator's R_h beside the true "
                "range of the centre of flotation's vertical displacement (in full, and "
                "band-passed to the wave band); error: (est - true) / true. The chain's scans "
                f"and verdicts use the first, {names[0]}.")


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


def _report(out: Path, preset, seed: int, layout: str, names: tuple) -> None:
    write_report(out, [f"# simbench demo: {preset.name}, seed {seed}\n",
                       f"Preset {preset.name} ({preset.paper_row} row of Table III), obstacle "
                       f"layout {layout}; heave estimators: {', '.join(names)} (the chain uses "
                       f"{names[0]}).\n", (__doc__ or "") + "\n"])
