"""Running an experiment file: ``run_experiment(path_or_config, out_dir)``.

Each kind has a runner that writes tables (CSV + Markdown), figures (PNG) and returns its
metrics; ``run_experiment`` adds ``metrics.json`` (with the render variant where there is
one) and a ``report.md``, both written atomically, metrics last.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simbench.bench.config import Fig11Scans, PaperReplication, Table2Sim, dump_toml, load_experiment
from simbench.io import write_json, write_report


def _replication(cfg: PaperReplication, out: Path) -> dict:
    from simbench.bench.experiments.paper_replication import run_replication

    return run_replication(cfg, out)


def _setup(cfg: Table2Sim):
    from simbench.bench.experiments.table2_sim import Table2Setup

    return Table2Setup(
        depths=tuple(d / 100 for d in cfg.depths_cm), ranges=tuple(r / 100 for r in cfg.ranges_cm),
        bearings=tuple(np.radians(cfg.bearings_deg)), height=cfg.camera_height_m,
        pitch=float(np.radians(cfg.pitch_deg)), hs=cfg.hs_m, tp=cfg.tp_s, times=cfg.times_s,
        seed=cfg.seed, resolution=cfg.resolution, spp=cfg.spp, top_size=cfg.top_size_m,
        seabed_depth=cfg.seabed_depth_m, matcher=cfg.matcher)


def _table2(cfg: Table2Sim, out: Path) -> dict:
    from simbench.bench.experiments.table2_sim import measure, write_table2_sim

    setup = _setup(cfg)
    samples = measure(setup)
    summary = write_table2_sim(out, samples, setup)
    return {**summary, "variant": samples.variant}


def _fig11(cfg: Fig11Scans, out: Path) -> dict:
    from simbench.bench.experiments.fig11_scans import run_fig11

    return run_fig11(cfg, out)


def _dataset(cfg, out: Path) -> dict:
    from dataclasses import asdict

    from simbench.bench.datasets.writer import GenerateConfig, GenerationTimes, generate

    gen = GenerateConfig(preset=cfg.preset, duration_s=cfg.duration_s, fps=cfg.fps, seed=cfg.seed,
                         layout=cfg.layout, resolution=tuple(cfg.resolution), spp=cfg.spp)
    times = GenerationTimes()
    path = generate(gen, out / "dataset", times=times)
    return {"dataset": str(path.relative_to(out)), "frames": len(gen.frame_times), **asdict(times)}


def _sweep(cfg, out: Path, workers=None, scheduler=None) -> dict:
    from simbench.bench.experiments.sweep_height_pitch import run_sweep

    return run_sweep(cfg, out, workers, scheduler)


def _table3(cfg, out: Path) -> dict:
    from simbench.scenes.presets import get_preset

    from simbench.bench.motion.simulate import run_simulation

    return {p: run_simulation(get_preset(p), cfg.duration_s, out / p, cfg.seed) for p in cfg.presets}


def _table4(cfg, out: Path) -> dict:
    from simbench.bench.experiments.table4_sim import measure, write_table4_sim

    setup = _setup(cfg)
    return write_table4_sim(out, measure(setup), setup)


RUNNERS = {"table3_sim": _table3, "table4_sim": _table4, "paper_replication": _replication, "table2_sim": _table2, "fig11_scans": _fig11,
           "dataset": _dataset, "sweep_height_pitch": _sweep, "regression": _sweep}
PARALLEL = {"sweep_height_pitch", "regression"}


def run_experiment(path_or_config, out_dir: Path | str, workers: int | None = None,
                   scheduler: str | None = None) -> dict:
    """Run one experiment (a TOML path or a parsed config) into ``out_dir``; its metrics.
    Sweeps run their cases on ``workers`` local processes or the Dask ``scheduler``."""
    cfg = load_experiment(path_or_config) if isinstance(path_or_config, (str, Path)) else path_or_config
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    runner = RUNNERS[cfg.kind]
    metrics = runner(cfg, out, workers, scheduler) if cfg.kind in PARALLEL else runner(cfg, out)
    if cfg.kind != "paper_replication":
        _report(out, cfg)
    write_json(out / "metrics.json", {"experiment": cfg.name, "kind": cfg.kind, "seed": cfg.seed,
                                      "metrics": metrics})
    return metrics


def _report(out: Path, cfg) -> None:
    parts = [f"# {cfg.name}\n", f"Config (resolved):\n\n```toml\n{dump_toml(cfg)}```\n",
             f"Seed: {cfg.seed}\n"]
    write_report(out, parts)
