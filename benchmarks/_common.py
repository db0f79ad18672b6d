"""Shared timing helpers: best-of-N wall time, a one-line machine description and ``--quick``."""

from __future__ import annotations

import argparse
import os
import platform
import time

import simbench  # noqa: F401  (first: its OpenBLAS thread default must precede NumPy's load)
import numpy as np


def best(work, repeats: int = 5) -> float:
    """Shortest wall time (s) of ``repeats`` calls of ``work()``."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return min(times)


def machine() -> str:
    """Processor, core count and numpy version of this run."""
    cpu = platform.processor() or platform.machine()
    return f"{cpu}, {os.cpu_count()} cores, numpy {np.__version__}"


def quick_flag(doc: str | None) -> bool:
    """Parse a benchmark script's command line (only ``--quick``); True when it was given."""
    ap = argparse.ArgumentParser(description=(doc or "").strip().split("\n")[0] or None)
    ap.add_argument("--quick", action="store_true",
                    help="shrink the work (smaller inputs, fewer repeats): a smoke run, same code paths")
    return ap.parse_args().quick
