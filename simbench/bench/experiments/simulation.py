"""The ``simulate`` command and the ``table3_sim`` kind's runner: one preset's hull + IMU run
(``motion.simulate``) written as EuRoC IMU / ground-truth files, Table III beside the paper's
row, and every heave estimator scored against the physical truth (``motion.heave_score``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simbench.bench.motion.simulate import simulate, write_euroc_imu
from simbench.io import write_report
from simbench.scenes.presets import Preset


def run_simulation(preset: Preset, duration_s: float, out_dir: Path | str, seed: int = 0,
                   estimators: tuple[str, ...] | None = None) -> dict:
    """Simulate, write the EuRoC IMU/ground-truth files, Table III beside the paper's row,
    each heave estimator's scores (table + figure; default: the built-ins), metrics.json and
    report.md; the metrics (with the estimators' code identities)."""
    from simbench.bench.config import DEFAULT_HEAVE_ESTIMATORS
    from simbench.bench.registry import HEAVE_ESTIMATOR, identities

    from simbench.bench.motion import heave_score, table3
    from simbench.io import write_json, write_table

    out = Path(out_dir)
    run = simulate(preset, duration_s, seed)
    write_euroc_imu(out, run)
    acc = run.streams.accel
    angles = np.column_stack([run.trajectory.roll, run.trajectory.pitch, run.trajectory.yaw])
    t3 = table3.table3(acc.values, acc.rate_hz, angles)
    table3.write_table3(out, t3, preset.paper_row,
                        f"**Table III ({preset.name}, {duration_s:g} s, seed {seed}) beside the "
                        f"paper's {preset.paper_row} row** (acc in m/s^2, sensor frame; offset = "
                        "Algorithm 1's R over 1 s windows, cm; angles in deg, roll/pitch/yaw).")
    tr = run.trajectory
    disp = table3.write_displacements(out, table3.window_displacements(tr.t, tr.position, tr.yaw),
                                      preset.paper_row, preset.name)
    estimators = tuple(estimators or DEFAULT_HEAVE_ESTIMATORS)
    rows = heave_score.score(run, estimators)
    keys = ["estimator", "imu", "window_s", "bias_m", "mae_m", "relative_error",
            "median_relative_error", "band_median_relative_error", "mean_true_m",
            "skill_vs_zero", "skill_vs_mean_true"]
    mark = lambda r: "" if r["beats_references"] is None else ("yes" if r["beats_references"] else "NO")  # noqa: E731
    write_table(out, f"heave_{preset.name}", keys + ["beats references"],
                [[r[k] if not isinstance(r[k], float) else round(r[k], 5) for k in keys] + [mark(r)]
                 for r in rows],
                f"**Heave estimators against the true heave range, {preset.name}** (m; the true "
                "range is the centre of flotation's vertical displacement over the same analysis "
                "window, in full and band-passed to the sea's wave band; relative errors are "
                "|estimate - truth| / truth). Skill = 1 - median relative error / a naive "
                "reference's: always 0, and always this run's mean true range; NO marks an "
                "estimator that does not beat both.")
    heave_score.figure(out / "figures" / f"heave_{preset.name}.png", [run], estimators)
    metrics = {"preset": preset.name, "duration_s": duration_s, "seed": seed,
               "table3": t3.rows, "table3_displacement": disp, "heave": rows,
               "code": {"heave_estimators": identities(HEAVE_ESTIMATOR, estimators)}}
    _report(out, preset, duration_s, seed)
    write_json(out / "metrics.json", metrics)
    return metrics


def _report(out: Path, preset: Preset, duration_s: float, seed: int) -> None:
    parts = [f"# Simulation: {preset.name}, {duration_s:g} s, seed {seed}\n",
             f"Preset: `{preset}`\n",
             "EuRoC files: `mav0/imu0/data.csv` (noisy), `mav0/imu0_clean/data.csv`, "
             "`mav0/state_groundtruth_estimate0/data.csv`.\n"]
    write_report(out, parts)
