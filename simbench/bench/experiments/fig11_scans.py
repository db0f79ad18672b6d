"""The ``fig11_scans`` experiment: render the pool scene, run the chain, scan, score, draw."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from simbench.algorithms import N_WATER
from simbench.algorithms.camera import StereoRig
from simbench.algorithms.detection import ScanParams
from simbench.bench.chain import scans as fig11
from simbench.bench.chain.frames import jonswap_sea, render_frame
from simbench.bench.chain.pipeline import Chain, process, scans_for
from simbench.bench.chain.scoring import score_frame
from simbench.bench.motion.simulate import simulate
from simbench.io import file_stem, percent, write_table
from simbench.scenes.layout import fig11_layout



def _params(cfg) -> ScanParams:
    return replace(cfg.surface.params(fig11.PAPER_SCAN), heave_range=cfg.heave_range_m, draft_change=cfg.draft_change_m,
                   draft=cfg.draft_m, safety_coefficient=cfg.safety_coefficient)


def run(cfg, out: Path, ctx) -> dict:
    """The ``fig11_scans`` kind (registry runner): ``run_fig11``."""
    return run_fig11(cfg, out)


def run_fig11(cfg, out: Path) -> dict:
    """Tables ``fig11_scans`` and ``fig11_depth``, a figure per depth method; metrics."""
    layout = fig11_layout(cfg.seed)
    rig = StereoRig.d435i(cfg.camera_height_m, np.radians(cfg.pitch_deg), resolution=cfg.resolution)
    wave = jonswap_sea(cfg.hs_m, cfg.tp_s, cfg.seed)
    true_rig = rig
    if cfg.pose == "hull":
        true_rig, rig, wave = _riding(cfg, rig)
    frame = render_frame(layout, true_rig, wave, cfg.time_s, cfg.spp, cfg.seed)
    chain = Chain.of(cfg)
    c = process(frame.left, frame.right, rig, chain, N_WATER)
    params = _params(cfg)
    want = fig11.expected(layout, params, frame.truth.object_ids)
    metrics = {"variant": frame.variant, "scans": {}, "code": chain.identities(),
               "depth": score_frame(frame.truth, c, rig, layout)}
    rows = []
    for method in chain.methods:
        scans = scans_for(c, rig, method, params)
        scores = fig11.score_scans(scans, frame.truth.object_ids, want)
        metrics["scans"][method] = {k: v.__dict__ for k, v in scores.items()}
        rows += [[method, k, len(getattr(scans, k).obstacles), percent(v.precision, 1),
                  percent(v.recall, 1),
                  " ".join(map(str, v.detected)), " ".join(map(str, v.expected))]
                 for k, v in scores.items()]
        fig11.figure(out / "figures" / f"fig11_{file_stem(method)}.png", frame.left, scans, c.raw_points_p,
                     layout, rig.height,
                     f"rectified by {method}; camera {100 * cfg.camera_height_m:g} cm, pitch "
                     f"{cfg.pitch_deg:g} deg ({cfg.pose}), sea Hs {100 * cfg.hs_m:g} cm, t {cfg.time_s:g} s, "
                     f"{cfg.resolution[0]}x{cfg.resolution[1]} px, {cfg.spp} spp, {cfg.matcher}")
    write_table(out, "fig11_scans", ["Rectification", "Scan", "Clusters", "Precision %",
                                     "Recall %", "Detected ids", "Expected ids"], rows,
                "**Fig. 11 scans scored** (a cluster counts for the true obstacle most of its "
                "pixels belong to; the raw scan is expected to find the truly dangerous "
                "obstacles only, so every safe-but-shallow-looking cluster is a false alarm).")
    _depth_table(out, metrics["depth"], chain.methods)
    return metrics


def _riding(cfg, rig: StereoRig):
    """(the true rig on the simulated hull at cfg.time_s, which renders the frame; the rig the
    boat knows, nominal mount + IMU attitude, which the methods get; the hull's waves). Bow
    mount, height and pitch from the config; the hull starts with its bow over the origin."""

    from simbench.scenes import InitialPose
    from simbench.scenes.presets import get_preset
    from simbench.scenes.usv_g import Mount

    preset = get_preset(cfg.preset)
    mount = Mount(height_m=cfg.camera_height_m, pitch_rad=float(np.radians(cfg.pitch_deg)))
    run = simulate(replace(preset, mount=mount), cfg.time_s + 0.01, cfg.seed,
                   initial=InitialPose(x_m=-mount.x_m))
    return (rig.moved(*run.camera_pose(cfg.time_s)), run.boat_rig(cfg.time_s, tuple(cfg.resolution)),
            run.wave_field)



def _depth_table(out: Path, depth: dict, methods: tuple[str, ...]) -> None:
    rows = []
    keys = ("stereo_vs_apparent", *(f"{m}_vs_true" for m in methods))
    for cls, s in depth.items():
        row = [cls, s["truth_pixels"], round(100 * s["valid_fraction"], 1)]
        for key in keys:
            m = s[key]["median"]
            row.append("" if m is None else round(1000 * m, 1))
        rows.append(row)
    write_table(out, "fig11_depth", ["Class", "Truth pixels", "Valid %", "Stereo - apparent (mm)",
                                     *(f"{m} - true (mm)" for m in methods)],
                rows, "**Per-pixel depth errors by class** (median signed error, mm, depth in P).")
