"""Motion truths, defined physically from the simulated hull (docs/DESIGN.md, "Truths and scores").

Never a formula of the paper applied to true inputs: these come from the hull geometry and
its true pose in W (z up, z = 0 the mean water level).

- heave truth: the range (max - min) of the vertical displacement of the hull's centre of
  flotation over the analysis window; for the box hull the centre of flotation is the
  waterplane centre, the body origin. Also band-passed to the wave band (``band_hz``);
- dynamic draft truth: the depth below the mean water level of the hull's deepest point
  (for a box, its lowest keel corner) at each instant; over a window, its maximum;
- draft-change truth: the rotation-only part of it, the drop of the lowest keel corner
  from roll and pitch alone (the hull's position held at rest), maximum over the window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simbench.scenes import Hull
from simbench.scenes.floating import quat_to_matrix


def keel_corners(hull: Hull) -> np.ndarray:
    """(4, 3) the box's bottom corners in B (m): x forward, y left, z up, origin at the
    waterplane centre at rest (so z = -draft)."""
    x, y = hull.length_m / 2, hull.width_m / 2
    return np.array([[sx * x, sy * y, -hull.draft_m] for sx in (1, -1) for sy in (1, -1)])


def deepest_depth(position: np.ndarray, quaternion: np.ndarray, hull: Hull) -> np.ndarray:
    """(n,) depth (m, positive down) below z = 0 of the hull's deepest point, from the body
    origin's position (n, 3) in W and the world-from-body quaternions (n, 4) (w, x, y, z)."""
    corners_w = np.einsum("nij,kj->nki", quat_to_matrix(quaternion), keel_corners(hull))
    return -(corners_w[..., 2] + np.asarray(position)[:, None, 2]).min(axis=1)


def rotation_drop(quaternion: np.ndarray, hull: Hull) -> np.ndarray:
    """(n,) how far (m) roll and pitch alone put the lowest keel corner below the rest
    draft (the body origin held at rest; yaw changes nothing)."""
    return deepest_depth(np.zeros((len(quaternion), 3)), quaternion, hull) - hull.draft_m


def wave_band_hz(frequencies_hz: np.ndarray, density: np.ndarray, share: float = 0.01) -> tuple[float, float]:
    """(low, high) Hz where a sea spectrum's density (same length as frequencies_hz) exceeds
    ``share`` of its peak: the band that carries the wave energy."""
    keep = np.flatnonzero(density >= share * np.max(density))
    return float(frequencies_hz[keep[0]]), float(frequencies_hz[keep[-1]])


def preset_wave_band_hz(preset) -> tuple[float, float]:
    """(low, high) Hz of a preset's sea: where its spectrum exceeds 1 % of its peak."""
    f = np.linspace(0.02, 10.0, 2000)
    return wave_band_hz(f, preset.spectrum.density(f))


def band_pass(x: np.ndarray, fs: float, band_hz: tuple[float, float]) -> np.ndarray:
    """``x`` sampled at fs (Hz) band-passed to band_hz (2nd-order Butterworth, zero phase)."""
    from scipy.signal import butter, sosfiltfilt

    low, high = band_hz
    high = min(high, 0.45 * fs)
    sos = butter(2, (low, high), btype="bandpass", fs=fs, output="sos")
    return sosfiltfilt(sos, x)


@dataclass(frozen=True)
class MotionTruth:
    """The truths over one analysis window (m).

    heave_range: max - min of the centre of flotation's z; heave_range_band: the same of its
    wave-band part (NaN without a band); dynamic_draft: the largest depth of the deepest
    point; draft_excursion: dynamic_draft - the rest draft; draft_change: the largest
    rotation-only drop of the lowest keel corner.
    """

    heave_range: float
    heave_range_band: float
    dynamic_draft: float
    draft_excursion: float
    draft_change: float


def window_truth(t: np.ndarray, position: np.ndarray, quaternion: np.ndarray, hull: Hull,
                 t_end: float, window_s: float, band_hz: tuple[float, float] | None = None,
                 band_heave: np.ndarray | None = None) -> MotionTruth:
    """The truths over (t_end - window_s, t_end] of a trajectory: times t (n,) s, body origin
    positions (n, 3) in W, world-from-body quaternions (n, 4). ``band_heave`` (n,) is the
    body origin's z already band-passed over the whole run (pass it to avoid filter edges at
    the window's ends); else it is filtered here over the window when band_hz is given."""
    sel = (t > t_end - window_s) & (t <= t_end)
    if not sel.any():
        raise ValueError(f"no trajectory sample in ({t_end - window_s}, {t_end}] s")
    z = position[sel, 2]
    if band_heave is not None:
        band = float(np.ptp(band_heave[sel]))
    elif band_hz is not None and sel.sum() > 12:
        band = float(np.ptp(band_pass(z, 1.0 / float(np.median(np.diff(t))), band_hz)))
    else:
        band = float("nan")
    deepest = float(deepest_depth(position[sel], quaternion[sel], hull).max())
    return MotionTruth(float(np.ptp(z)), band, deepest, deepest - hull.draft_m,
                       float(rotation_drop(quaternion[sel], hull).max()))
