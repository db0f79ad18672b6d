"""A heave estimator of simbench's plug-in type: high-pass filtered double integration.

    estimator(acc, gyro, fs) -> heave range (m)

acc (N, 3) specific force (m/s^2) and gyro (N, 3) (rad/s) in the IMU frame over the analysis
window, fs in Hz. The IMU z axis, its window mean removed, is high-passed (2nd-order
Butterworth, zero phase), integrated to velocity, high-passed, integrated to displacement,
high-passed again; the range is max - min of the displacement.
"""

import numpy as np
from scipy.signal import butter, sosfiltfilt

CUTOFF_HZ = 0.3
"""High-pass corner, Hz: below the wave band of the presets (about 0.5-2 Hz)."""


def _highpass(x: np.ndarray, fs: float) -> np.ndarray:
    sos = butter(2, CUTOFF_HZ, btype="highpass", fs=fs, output="sos")
    return sosfiltfilt(sos, x, padlen=min(x.size - 1, 3 * 6))


def _integrate(x: np.ndarray, fs: float) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(0.5 * (x[1:] + x[:-1]) / fs)])


def highpass_double_integration(acc, gyro, fs) -> float:
    """Heave range (m) over the window by high-passed double integration of the z axis."""
    z = np.asarray(acc, dtype=float)[:, 2]
    a = _highpass(z - z.mean(), fs)
    v = _highpass(_integrate(a, fs), fs)
    d = _highpass(_integrate(v, fs), fs)
    return float(d.max() - d.min())
