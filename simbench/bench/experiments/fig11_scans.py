"""The ``fig11_scans`` experiment: render the pool scene, run the chain, scan, score, draw."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simbench.algorithms.camera import StereoRig
from simbench.algorithms.detection import ScanParams
from simbench.render import render_stereo, scene_parts
from simbench.render.parts import TRUTH_GRID_M, truth_surface
from simbench.scenes.layout import fig11_layout
from simbench.wave import Spectrum, WaveField

from simbench.bench.chain import scans as fig11
from simbench.io import write_table
from simbench.bench.chain.pipeline import process, scans_for
from simbench.bench.chain.scoring import score_frame
from simbench.bench.motion.simulate import simulate


def _params(cfg) -> ScanParams:
    return ScanParams(heave_range=cfg.heave_range_m, draft_change=cfg.draft_change_m,
                      draft=cfg.draft_m, safety_coefficient=cfg.safety_coefficient,
                      min_points=fig11.PAPER_SCAN.min_points, max_range=fig11.PAPER_SCAN.max_range)


def run_fig11(cfg, out: Path) -> dict:
    """Tables ``fig11_scans`` and ``fig11_depth``, figures per correction method; metrics."""
    layout = fig11_layout(cfg.seed)
    rig = StereoRig.d435i(cfg.camera_height_m, np.radians(cfg.pitch_deg), resolution=cfg.resolution)
    wave = WaveField.from_spectrum(Spectrum.jonswap(cfg.hs_m, cfg.tp_s), 64, seed=cfg.seed) \
        if cfg.hs_m > 0 else None
    if cfg.pose == "hull":
        rig, wave = _riding(cfg, rig)
    surface = (truth_surface(wave, cfg.time_s, layout.extent, TRUTH_GRID_M)
               if wave is not None else None)
    frame = render_stereo(scene_parts(layout, wave, cfg.time_s), rig, cfg.spp, seed=cfg.seed,
                          surface=surface)
    c = process(frame.left, frame.right, rig, 1.333, matcher=cfg.matcher)
    params = _params(cfg)
    want = fig11.expected(layout, params)
    metrics = {"variant": frame.variant, "scans": {}, "depth": score_frame(frame.truth, c, rig, layout)}
    rows = []
    for method in ("eq5", "exact"):
        scans = scans_for(c, rig, method, params)
        scores = fig11.score_scans(scans, frame.truth.object_ids, want)
        metrics["scans"][method] = {k: v.__dict__ for k, v in scores.items()}
        rows += [[method, k, len(getattr(scans, k).obstacles), _pct(v.precision), _pct(v.recall),
                  " ".join(map(str, v.detected)), " ".join(map(str, v.expected))]
                 for k, v in scores.items()]
        fig11.figure(out / "figures" / f"fig11_{method}.png", frame.left, scans, c.raw_points_p,
                     layout, rig.height)
    write_table(out, "fig11_scans", ["Rectification", "Scan", "Clusters", "Precision %",
                                     "Recall %", "Detected ids", "Expected ids"], rows,
                "**Fig. 11 scans scored** (a cluster counts for the true obstacle most of its "
                "pixels belong to; the raw scan is expected to find the truly dangerous "
                "obstacles only, so every safe-but-shallow-looking cluster is a false alarm).")
    _depth_table(out, metrics["depth"])
    return metrics


def _riding(cfg, rig: StereoRig):
    """The rig on the simulated hull at cfg.time_s (bow mount, height and pitch from the
    config; the hull starts with its bow over the scene's origin), and the hull's waves."""
    from dataclasses import replace

    from simbench.scenes import InitialPose
    from simbench.scenes.presets import get_preset
    from simbench.scenes.usv_g import Mount

    preset = get_preset(cfg.preset)
    mount = Mount(height_m=cfg.camera_height_m, pitch_rad=float(np.radians(cfg.pitch_deg)))
    run = simulate(replace(preset, mount=mount), cfg.time_s + 0.01, cfg.seed,
                   initial=InitialPose(x_m=-mount.x_m))
    return rig.moved(*run.camera_pose(cfg.time_s)), run.wave_field


def _pct(x) -> float | str:
    return "" if x != x else round(100 * x, 1)


def _depth_table(out: Path, depth: dict) -> None:
    rows = []
    for cls, s in depth.items():
        row = [cls, s["truth_pixels"], round(100 * s["valid_fraction"], 1)]
        for key in ("stereo_vs_apparent", "raw_vs_true", "eq5_vs_true", "exact_vs_true"):
            m = s[key]["median"]
            row.append("" if m is None else round(1000 * m, 1))
        rows.append(row)
    write_table(out, "fig11_depth", ["Class", "Truth pixels", "Valid %", "Stereo - apparent (mm)",
                                     "Raw - true (mm)", "Eq. 5 - true (mm)", "Exact - true (mm)"],
                rows, "**Per-pixel depth errors by class** (median signed error, mm, depth in P).")
