"""Benchmark: WaveField.elevation on a 256 x 256 grid with 128 components.

Reported as a ratio to a baseline measured in the same run: one np.cos over an array
holding the same number of point-component pairs (the same phase values), i.e. the cost
of the trigonometry alone. Ratios, not seconds, are comparable across machines.
"""

from __future__ import annotations

import numpy as np

from _common import best, machine
from simbench.wave import Spectrum, WaveField

N_GRID = 256
N_COMPONENTS = 128
REPEATS = 7


def _setup() -> tuple[WaveField, np.ndarray, np.ndarray, np.ndarray]:
    field = WaveField.from_spectrum(Spectrum.jonswap(0.5, 3.0), N_COMPONENTS, seed=0)
    coords = np.linspace(0.0, 50.0, N_GRID)
    x, y = np.meshgrid(coords, coords)
    kx = field.wavenumber * np.cos(field.direction)
    ky = field.wavenumber * np.sin(field.direction)
    t = 3.0
    phases = np.outer(x.ravel(), kx) + np.outer(y.ravel(), ky) - field.omega * t + field.phase
    return field, x, y, phases


def run() -> dict:
    """Time elevation on the grid and the np.cos baseline; {'name', 'seconds', 'baseline_s', 'ratio'}."""
    field, x, y, phases = _setup()
    out = np.empty_like(phases)
    seconds = best(lambda: field.elevation(x, y, 3.0), REPEATS)
    baseline = best(lambda: np.cos(phases, out=out), REPEATS)
    return {"name": f"wave.elevation {N_GRID}x{N_GRID} x {N_COMPONENTS} components",
            "seconds": seconds, "baseline_s": baseline, "ratio": seconds / baseline}


if __name__ == "__main__":
    print(machine())
    result = run()
    print(result)
    print(f"{result['name']}: {result['seconds'] * 1e3:.1f} ms, baseline np.cos "
          f"{result['baseline_s'] * 1e3:.1f} ms, ratio {result['ratio']:.2f}")
