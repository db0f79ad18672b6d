"""Benchmark: simulated seconds per wall second of the default hull in a 64-component sea.

JONSWAP Hs 4.3 cm, Tp 1.8 s (the pool calibration of FINDINGS.md), dt = 1 ms, recorded at
1 kHz, with the default HydroConfig (pressure integrated every step) and, as a second line,
with wave_update_s = 5 ms (still-water hydrostatics every step, wave part refreshed every
5 steps). Reported as a ratio to a baseline measured in the same run: bare mujoco.mj_step on
the same compiled model, without the hydrodynamic callback (nstep in one call). Ratios, not
seconds, compare across machines. Run ``python benchmarks/bench_hull.py``; ``run()`` returns
the numbers for run_all.py.
"""

from __future__ import annotations

import os
import platform
import time

import numpy as np

from simbench.scenes import FloatingHull, HydroConfig
from simbench.wave import Spectrum

HS_M, TP_S, N_COMPONENTS, SEED = 0.043, 1.8, 64, 0
SIM_S, BASELINE_STEPS, REPEATS = 5.0, 20000, 3
WAVE_UPDATE_S = 0.005


def _hull(wave_update_s: float = 0.0) -> FloatingHull:
    return FloatingHull(wave_field=Spectrum.jonswap(HS_M, TP_S), seed=SEED, n_components=N_COMPONENTS,
                        hydro=HydroConfig(wave_update_s=wave_update_s))


def _sim_rate(hull: FloatingHull) -> float:
    """Simulated seconds per wall second of FloatingHull.run, best of REPEATS."""
    best = float("inf")
    for _ in range(REPEATS):
        start = time.perf_counter()
        hull.run(SIM_S)
        best = min(best, time.perf_counter() - start)
    return SIM_S / best


def _baseline_rate(hull: FloatingHull) -> float:
    """Simulated seconds per wall second of bare mj_step on the same model, best of REPEATS."""
    import mujoco

    data = mujoco.MjData(hull.model)
    best = float("inf")
    for _ in range(REPEATS):
        mujoco.mj_resetData(hull.model, data)
        start = time.perf_counter()
        mujoco.mj_step(hull.model, data, nstep=BASELINE_STEPS)
        best = min(best, time.perf_counter() - start)
    return BASELINE_STEPS * hull.dt / best


def run() -> dict:
    """{'name', 'sim_s_per_wall_s', 'baseline_s_per_wall_s', 'ratio', 'us_per_step',
    'baseline_us_per_step', and the same 'held_*' with wave_update_s = 5 ms}."""
    hull = _hull()
    rate, baseline = _sim_rate(hull), _baseline_rate(hull)
    held = _sim_rate(_hull(WAVE_UPDATE_S))
    return {"name": f"hull in JONSWAP Hs {HS_M} m Tp {TP_S} s x {N_COMPONENTS} components, dt 1 ms",
            "sim_s_per_wall_s": rate, "baseline_s_per_wall_s": baseline, "ratio": rate / baseline,
            "us_per_step": hull.dt / rate * 1e6, "baseline_us_per_step": hull.dt / baseline * 1e6,
            "held_sim_s_per_wall_s": held, "held_ratio": held / baseline,
            "held_us_per_step": hull.dt / held * 1e6}


def machine() -> str:
    """The machine the numbers came from: architecture, CPU count, numpy and mujoco versions."""
    import mujoco

    return (f"machine={platform.machine()} cpus={os.cpu_count()} numpy={np.__version__} "
            f"mujoco={mujoco.__version__}")


if __name__ == "__main__":
    print(machine())
    result = run()
    print(result)
    print(f"{result['name']}: {result['sim_s_per_wall_s']:.2f} simulated s per wall s "
          f"({result['us_per_step']:.1f} us/step); bare mj_step {result['baseline_s_per_wall_s']:.0f} "
          f"({result['baseline_us_per_step']:.2f} us/step); ratio {result['ratio']:.4f}")
    print(f"with wave_update_s = {WAVE_UPDATE_S} s: {result['held_sim_s_per_wall_s']:.2f} simulated s per "
          f"wall s ({result['held_us_per_step']:.1f} us/step); ratio {result['held_ratio']:.4f}")
