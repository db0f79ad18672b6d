"""The ``dataset`` kind: ``simbench generate`` as an experiment file, written to OUT/dataset."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

from simbench.bench.datasets.writer import GenerateConfig, GenerationTimes, generate


def run(cfg, out: Path, ctx) -> dict:
    """Generate the dataset; its path, frame count and the time split (s)."""
    gen = GenerateConfig(preset=cfg.preset, duration_s=cfg.duration_s, fps=cfg.fps, seed=cfg.seed,
                         layout=cfg.layout, resolution=tuple(cfg.resolution), spp=cfg.spp)
    times = GenerationTimes()
    path = generate(gen, out / "dataset", times=times)
    return {"dataset": str(path.relative_to(out)), "frames": len(gen.frame_times), **asdict(times)}
