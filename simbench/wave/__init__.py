"""wave layer (docs/DESIGN.md, "Layers"): sea spectra and the linear sum-of-sines wave field.

`Spectrum` (JONSWAP / Pierson-Moskowitz with cos-2s spreading) -> `WaveField.from_spectrum`
-> elevation, slope, velocity, acceleration and dynamic pressure at points of the world
frame W (z up, z = 0 mean water level), and `WaveField.grid` for the renderer's mesh.
Several wave systems (swell + chop) superpose with `WaveField.sum` or `+`.
Depends on numpy and scipy only.
"""

from simbench.wave.dispersion import G, group_speed, phase_speed, wavenumber
from simbench.wave.field import RHO_WATER, WaveField, WaveGrid
from simbench.wave.spectra import Spectrum

__all__ = [
    "G",
    "RHO_WATER",
    "Spectrum",
    "WaveField",
    "WaveGrid",
    "group_speed",
    "phase_speed",
    "wavenumber",
]
