"""``simbench demo``: the harbor preset end to end, scored against the truth.

The hull floats in the harbor sea (MuJoCo); its IMU stream gives the heave range R_h
(Algorithm 1, window mean removed) and roll / pitch (gravity direction of the smoothed
acceleration, less the known mount tilt; the window's largest) hence the draft change (Eq. 11); at a few frame
times the stereo pair riding the hull is rendered (Mitsuba), matched, corrected (Eq. 5 and
exact), scanned and graded; everything is compared with the truth (true heave range of
the IMU site, true attitude, true depths).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from simbench.algorithms import N_WATER
from simbench.algorithms.draft import draft_change
from simbench.algorithms.heave import estimate
from simbench.bench.chain import scans as fig11
from simbench.bench.chain.frames import render_frame
from simbench.bench.chain.pipeline import Chain, process, scans_for
from simbench.bench.chain.scoring import confusion
from simbench.bench.config import DEFAULT_METHODS
from simbench.bench.motion.simulate import simulate
from simbench.io import file_stem, write_json, write_report, write_table
from simbench.scenes import Hull, InitialPose
from simbench.scenes.presets import get_preset

FRAME_TIMES_S = (4.0, 6.0, 8.0)
WINDOW_S = 2.0


def _attitude_from_imu(acc: np.ndarray, tilt: tuple[float, float], smooth: int = 50):
    """(roll, pitch) series in rad of the body from the gravity direction of the specific
    force (sensor frame, z down) smoothed over ``smooth`` samples, less the mount tilt."""
    kernel = np.ones(smooth) / smooth
    a = np.column_stack([np.convolve(acc[:, k], kernel, mode="valid") for k in range(3)])
    g = np.linalg.norm(a, axis=1)
    return np.arcsin(a[:, 1] / g) - tilt[0], np.arcsin(a[:, 0] / g) - tilt[1]


def _motion(run, t: float, preset) -> dict:
    """Estimated and true heave range (m) and draft change (m) over the window ending at t."""
    acc = run.streams.accel
    fs = acc.rate_hz
    i = int(round(t * fs))
    win = acc.values[max(0, i - int(WINDOW_S * fs)):i]
    est = estimate(win[:, 2], fs, WINDOW_S, 5, gravity="mean")
    roll, pitch = _attitude_from_imu(win, preset.imu_tilt)
    tr = run.trajectory
    seg = (tr.t > t - est.period_s) & (tr.t <= t)
    hull = Hull()
    w = (tr.t > t - WINDOW_S) & (tr.t <= t)
    true_change = float(np.max(draft_change(hull.length_m, hull.width_m, tr.roll[w], tr.pitch[w])))
    return {"heave_range_est": est.range_m, "heave_range_true": float(np.ptp(tr.imu_heave[seg])),
            "draft_change_est": float(np.max(draft_change(hull.length_m, hull.width_m, roll, pitch))),
            "draft_change_true": true_change}


def _frame(run, layout, t: float, k: int, preset, resolution):
    from simbench.algorithms.camera import StereoRig

    rig = StereoRig.d435i(preset.mount.height_m, preset.mount.pitch_rad, resolution=resolution)
    rig = rig.moved(*run.camera_pose(t))
    return rig, render_frame(layout, rig, run.wave_field, t, 4, seed=k)


def run_demo(out: Path | str, seed: int = 0, resolution=(848, 480),
             chain: Chain = Chain("multirow", DEFAULT_METHODS)) -> dict:
    """Run the demo into ``out``; its metrics (also metrics.json, report.md, tables, figures)."""
    from simbench.algorithms.camera import to_paper_frame
    from simbench.scenes.layout import harbor_layout

    out = Path(out)
    preset = get_preset("harbor")
    run = simulate(preset, max(FRAME_TIMES_S) + 0.1, seed, initial=InitialPose(x_m=-preset.mount.x_m))
    layout = harbor_layout(seed)
    rows, frames = [], []
    for k, t in enumerate(FRAME_TIMES_S):
        motion = _motion(run, t, preset)
        rig, frame = _frame(run, layout, t, k, preset, resolution)
        c = process(frame.left, frame.right, rig, chain, N_WATER)
        params = replace(fig11.PAPER_SCAN, heave_range=motion["heave_range_est"],
                         draft_change=motion["draft_change_est"])
        truth_params = replace(fig11.PAPER_SCAN, heave_range=motion["heave_range_true"],
                               draft_change=motion["draft_change_true"])
        want = fig11.expected(layout, truth_params)
        true_p = to_paper_frame(frame.truth.true_points, rig)[..., 2]
        under = frame.truth.valid & frame.truth.underwater
        entry = {"t_s": t, **motion, "variant": frame.variant, "scans": {}, "risk": {}}
        for meth in chain.methods:
            scans = scans_for(c, rig, meth, params)
            entry["scans"][meth] = {s: v.__dict__ for s, v in
                                    fig11.score_scans(scans, frame.truth.object_ids, want).items()}
            fig11.figure(out / "figures" / f"demo_t{t:g}_{file_stem(meth)}.png", frame.left, scans,
                         c.raw_points_p, layout, rig.height)
            entry["risk"][meth] = confusion(true_p[under], c.depth[meth][under], fig11.PAPER_SCAN)
        frames.append(entry)
        rows.append(_row(entry))
    _tables(out, rows, chain.methods)
    metrics = {"preset": preset.name, "seed": seed, "frames": frames}
    _report(out, preset, seed)
    write_json(out / "metrics.json", metrics)
    return metrics


def _row(e: dict) -> list:
    f = lambda v: "" if v is None or v != v else round(100 * v, 1)  # noqa: E731
    row = [e["t_s"], round(100 * e["heave_range_est"], 2), round(100 * e["heave_range_true"], 2),
           round(100 * e["draft_change_est"], 2), round(100 * e["draft_change_true"], 2)]
    row += [f(r["false_safe_rate"]) for r in e["risk"].values()]
    for scan in e["scans"].values():
        green = scan["underwater_rectified"]
        row += [f(green["precision"]), f(green["recall"])]
    return row


def _tables(out: Path, rows, methods) -> None:
    header = ["t (s)", "R_h est (cm)", "R_h true (cm)", "D_change est (cm)", "D_change true (cm)"]
    header += [f"false-safe {m} %" for m in methods]
    header += [h for m in methods for h in (f"rectified scan precision % ({m})", f"recall % ({m})")]
    write_table(out, "demo", header, rows,
                "**Harbor demo, per frame**: heave range and draft change from the IMU against "
                "the truth; false-safe rate of underwater pixels (true DEADZONE graded safer) "
                "per depth method; each method's rectified scan against the truly dangerous obstacles.")


def _report(out: Path, preset, seed: int) -> None:
    write_report(out, [f"# simbench demo: {preset.name}, seed {seed}\n", (__doc__ or "") + "\n"])
