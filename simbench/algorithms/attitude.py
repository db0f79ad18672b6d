"""Roll and pitch from the accelerometer: the boat's attitude as the paper gets it (the IMU).

Nothing but the specific force is used: over a short smoothing window the boat's own
acceleration averages out and the reading points along gravity.
"""

from __future__ import annotations

import numpy as np

SMOOTH_SAMPLES = 50
"""Moving-average length (samples) before taking the gravity direction (0.2 s at 250 Hz)."""


def tilt_from_accel(acc: np.ndarray, mount_tilt: tuple[float, float] = (0.0, 0.0),
                    smooth: int = SMOOTH_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """(roll, pitch) series (rad) of the body from the gravity direction of the specific force.

    acc: (N, 3) specific force (m/s^2) in a z-down sensor frame (x forward, y right: the
    paper's D435i axes; at rest it reads about (0, 0, -g) when level); mount_tilt: the
    sensor's (roll, pitch) on the body at rest (rad), subtracted; smooth: moving-average
    length, samples (the 'valid' part is returned: N - smooth + 1 values).
    """
    a = np.asarray(acc, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] < smooth:
        raise ValueError(f"acc must be (N >= {smooth}, 3) m/s^2, got shape {a.shape}")
    kernel = np.ones(smooth) / smooth
    m = np.column_stack([np.convolve(a[:, k], kernel, mode="valid") for k in range(3)])
    g = np.linalg.norm(m, axis=1)
    return np.arcsin(m[:, 1] / g) - mount_tilt[0], np.arcsin(m[:, 0] / g) - mount_tilt[1]
