"""Band-limited Gaussian-like noise that can be evaluated at any time: a random-phase sum of
sinusoids, the same construction as the wave field's Airy sum.

    x(t) = sum_j A cos(2 pi f_j t + phi_j),   A = rms sqrt(2 / M)

M components, one per equal sub-band of [low, high] (f_j drawn uniformly inside its
sub-band, so the sum has no period), phases phi_j uniform. Its mean square over a long
stretch is rms^2; it is continuous and the same at a given t however the time line is cut
into pieces, which is what lets the hull and the IMU stream a run of any length in pieces
without holding it whole (an FFT over the whole run, the alternative, needs the run's
length up front, is periodic over it, and its memory grows with it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_COMPONENTS = 64


@dataclass(frozen=True, eq=False)
class BandNoise:
    """One or more independent channels of band-limited noise.

    frequency_hz: (M, C) component frequencies, Hz; phase: (M, C) phases, rad;
    amplitude: (C,) per-component amplitude of each channel (rms sqrt(2 / M)).
    """

    frequency_hz: np.ndarray
    phase: np.ndarray
    amplitude: np.ndarray

    @classmethod
    def draw(cls, rms, low_hz: float, high_hz: float, rng: np.random.Generator,
             n_components: int = DEFAULT_COMPONENTS) -> "BandNoise":
        """Channels with RMS ``rms`` (sequence, one per channel, >= 0) over [low_hz, high_hz]
        (0 <= low < high, Hz); frequencies and phases drawn from ``rng`` (for all channels,
        so a zero-RMS channel draws the same as any other)."""
        rms = np.atleast_1d(np.asarray(rms, dtype=float))
        if not (0 <= low_hz < high_hz):
            raise ValueError(f"band must satisfy 0 <= low < high Hz, got ({low_hz}, {high_hz})")
        if np.any(rms < 0) or not np.all(np.isfinite(rms)):
            raise ValueError(f"rms must be finite and >= 0, got {rms}")
        if n_components < 1:
            raise ValueError(f"n_components must be >= 1, got {n_components}")
        m, c = int(n_components), rms.size
        width = (high_hz - low_hz) / m
        freq = low_hz + (np.arange(m)[:, None] + rng.uniform(size=(m, c))) * width
        phase = rng.uniform(0.0, 2 * np.pi, size=(m, c))
        return cls(freq, phase, rms * np.sqrt(2.0 / m))

    def at(self, t_s: np.ndarray) -> np.ndarray:
        """(n, C) values at times t_s (s, shape (n,)), evaluated in blocks to bound memory."""
        t_s = np.asarray(t_s, dtype=float)
        out = np.empty((t_s.size, self.amplitude.size))
        omega = 2 * np.pi * self.frequency_hz
        for lo in range(0, t_s.size, 4096):
            tt = t_s[lo:lo + 4096, None, None]
            out[lo:lo + 4096] = np.cos(omega * tt + self.phase).sum(axis=1) * self.amplitude
        return out
