"""The ``table3_sim`` kind: Table III for each preset (hull + IMU) beside the paper's rows,
and every configured heave estimator scored against the true heave (``OUT/<preset>/``)."""

from __future__ import annotations

from pathlib import Path

from simbench.bench.experiments.simulation import run_simulation
from simbench.scenes.presets import get_preset


def run(cfg, out: Path, ctx) -> dict:
    """{preset: that run's metrics}."""
    return {p: run_simulation(get_preset(p), cfg.duration_s, out / p, cfg.seed,
                              estimators=cfg.heave_estimators) for p in cfg.presets}
