"""Shared timing helpers: best-of-N wall time and a one-line machine description."""

from __future__ import annotations

import os
import platform
import time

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
