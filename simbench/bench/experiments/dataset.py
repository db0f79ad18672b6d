"""The ``dataset`` kind: ``simbench generate`` as an experiment file, written to OUT/dataset
(and, with ``format = "rosbag2"`` / ``"realsense"``, its ROS 2 bag to OUT/dataset.rosbag2 /
its RealSense recording to OUT/dataset.db3: ``writer.FORMATS``)."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

from simbench.bench.datasets.writer import (GenerateConfig, GenerationTimes, check_format, generate,
                                            write_format)


def run(cfg, out: Path, ctx) -> dict:
    """Generate the dataset; its path, frame count and the time split (s)."""
    gen = GenerateConfig.of(cfg)
    check_format(cfg.format)
    times = GenerationTimes()
    path = generate(gen, out / "dataset", times=times)
    metrics = {"dataset": str(path.relative_to(out)), "frames": len(gen.frame_times), **asdict(times)}
    written = write_format(cfg.format, path)
    if written is not None:
        metrics[cfg.format] = str(written.relative_to(out))
    return metrics
