"""Sea spectra: JONSWAP / Pierson-Moskowitz frequency spectra with cos-2s spreading.

Frequencies are in Hz, densities in m^2/Hz (one-sided), angles in radians in the
x-y plane of the world frame W (docs/DESIGN.md, "Frames and units"), measured from +x towards
+y; a direction is where the waves travel towards.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import integrate, special

SIGMA_BELOW_PEAK = 0.07
SIGMA_ABOVE_PEAK = 0.09


def _shape(u: np.ndarray, gamma: float) -> np.ndarray:
    """Unnormalised JONSWAP shape at u = f / f_peak (dimensionless; 0 for u <= 0)."""
    u = np.asarray(u, dtype=float)
    safe = np.where(u > 0, u, 1.0)
    pm = safe**-5 * np.exp(-1.25 * safe**-4)
    sigma = np.where(safe <= 1.0, SIGMA_BELOW_PEAK, SIGMA_ABOVE_PEAK)
    peak = gamma ** np.exp(-((safe - 1.0) ** 2) / (2.0 * sigma**2))
    return np.where(u > 0, pm * peak, 0.0)


def _integrate_shape(power: float, gamma: float, u_lo: float, u_hi: float) -> float:
    """Integral of u^power * shape(u) over [u_lo, u_hi] (u_hi may be inf), split at the peak."""
    def integrand(u: float) -> float:
        return float(u**power * _shape(u, gamma))

    total = 0.0
    for lo, hi in ((u_lo, min(u_hi, 1.0)), (max(u_lo, 1.0), u_hi)):
        if hi > lo:
            total += integrate.quad(integrand, lo, hi, epsabs=0.0, epsrel=1e-13, limit=200)[0]
    return total


def _check(name: str, value: float, ok: bool, allowed: str) -> float:
    if not ok:
        raise ValueError(f"{name} must be {allowed}, got {float(value)!r}")
    return float(value)


@dataclass(frozen=True)
class Spectrum:
    """A directional sea spectrum S(f) D(theta).

    hs: significant wave height (m), 4 sqrt(m0).
    tp: peak period (s); the density peaks at f = 1 / tp.
    gamma: JONSWAP peak enhancement (>= 1; 1 is Pierson-Moskowitz).
    spreading_s: cos-2s spreading exponent s (>= 0); None or inf is long-crested.
    mean_direction: mean direction the waves travel towards (rad, in W's x-y plane).
    """

    hs: float
    tp: float
    gamma: float = 3.3
    spreading_s: float | None = 10.0
    mean_direction: float = 0.0
    _shape_integral: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        hs, tp, gamma = self.hs, self.tp, self.gamma
        _check("hs", hs, math.isfinite(hs) and hs > 0, "> 0 m")
        _check("tp", tp, math.isfinite(tp) and tp > 0, "> 0 s")
        _check("gamma", gamma, math.isfinite(gamma) and gamma >= 1, ">= 1")
        s = math.inf if self.spreading_s is None else self.spreading_s
        _check("spreading_s", s, s >= 0, ">= 0 (None or inf for long-crested)")
        md = self.mean_direction
        _check("mean_direction", md, math.isfinite(md), "a finite angle in rad")
        for name, value in (("hs", hs), ("tp", tp), ("gamma", gamma), ("spreading_s", s)):
            object.__setattr__(self, name, float(value))
        object.__setattr__(self, "mean_direction", float(md))
        object.__setattr__(self, "_shape_integral", _integrate_shape(0.0, self.gamma, 0.0, math.inf))

    @classmethod
    def jonswap(cls, hs: float, tp: float, gamma: float = 3.3, spreading_s: float | None = 10.0,
                mean_direction: float = 0.0) -> Spectrum:
        """JONSWAP spectrum (sigma 0.07 below and 0.09 above the peak), normalised to hs."""
        return cls(hs, tp, gamma, spreading_s, mean_direction)

    @classmethod
    def pierson_moskowitz(cls, hs: float, tp: float, spreading_s: float | None = 10.0,
                          mean_direction: float = 0.0) -> Spectrum:
        """Pierson-Moskowitz (Bretschneider) spectrum: JONSWAP with gamma = 1."""
        return cls(hs, tp, 1.0, spreading_s, mean_direction)

    @property
    def peak_frequency(self) -> float:
        """Peak frequency 1 / tp (Hz)."""
        return 1.0 / self.tp

    @property
    def long_crested(self) -> bool:
        """True when every component travels along mean_direction (s = inf)."""
        return math.isinf(self.spreading_s)

    @property
    def m0(self) -> float:
        """Zeroth moment hs^2 / 16 (m^2), the variance of the elevation."""
        return self.hs**2 / 16.0

    def density(self, f_hz: np.ndarray) -> np.ndarray:
        """One-sided frequency spectrum S(f) (m^2/Hz) at frequencies f_hz (Hz); 0 for f <= 0."""
        u = np.asarray(f_hz, dtype=float) * self.tp
        return self.m0 * self.tp / self._shape_integral * _shape(u, self.gamma)

    def moment(self, k: float, f_min: float = 0.0, f_max: float = math.inf) -> float:
        """Spectral moment m_k = integral of f^k S(f) df over [f_min, f_max] (m^2 Hz^k).

        The f^-5 tail makes m_k diverge for k >= 4 on an open band: give a finite f_max.
        """
        _check("f_min", f_min, 0 <= f_min < f_max, ">= 0 and < f_max")
        if k >= 4 and math.isinf(f_max):
            raise ValueError(f"f_max must be finite for k >= 4 (m_k diverges), got {f_max!r}")
        fp = self.peak_frequency
        scaled = _integrate_shape(k, self.gamma, f_min / fp, f_max / fp)
        return self.m0 * fp**k * scaled / self._shape_integral

    def band_energy(self, edges_hz: np.ndarray) -> np.ndarray:
        """Variance (m^2) in each band [edges[i], edges[i+1]] (Hz, increasing).

        Composite Gauss-Legendre, with a panel break at the peak where the JONSWAP shape kinks.
        """
        edges = np.asarray(edges_hz, dtype=float)
        if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0) or edges[0] < 0:
            raise ValueError("edges_hz must be an increasing 1-D array of >= 2 frequencies >= 0 Hz")
        fp = self.peak_frequency
        cuts = np.union1d(edges, [fp] if edges[0] < fp < edges[-1] else [])
        nodes, weights = np.polynomial.legendre.leggauss(16)
        fine = np.linspace(cuts[:-1], cuts[1:], 9, axis=-1)  # 8 panels per interval
        lo, hi = fine[:, :-1, None], fine[:, 1:, None]
        f = 0.5 * (lo + hi) + 0.5 * (hi - lo) * nodes
        energy = np.sum(0.5 * (hi - lo) * weights * self.density(f), axis=(1, 2))
        return np.add.reduceat(energy, np.searchsorted(cuts, edges[:-1]))

    def spreading(self, theta: np.ndarray) -> np.ndarray:
        """Directional spreading D(theta) (1/rad), C(s) cos^2s((theta - mean) / 2), unit integral.

        Raises ValueError for a long-crested sea, whose D is a Dirac delta.
        """
        if self.long_crested:
            raise ValueError("spreading_s must be finite to evaluate D(theta); long-crested D is a delta")
        s = self.spreading_s
        log_c = special.gammaln(s + 1.0) - special.gammaln(s + 0.5) - math.log(2.0 * math.sqrt(math.pi))
        half = 0.5 * (np.asarray(theta, dtype=float) - self.mean_direction)
        return np.exp(log_c) * np.abs(np.cos(half)) ** (2.0 * s)

    def sample_directions(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """n directions (rad, in (-pi, pi] about mean_direction) drawn exactly from D(theta).

        With v = sin((theta - mean) / 2), (v + 1) / 2 is Beta(s + 1/2, s + 1/2).
        """
        if self.long_crested:
            return np.full(n, self.mean_direction)
        b = rng.beta(self.spreading_s + 0.5, self.spreading_s + 0.5, size=n)
        return self.mean_direction + 2.0 * np.arcsin(2.0 * b - 1.0)
