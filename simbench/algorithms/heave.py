"""Wave-induced heave from the IMU's vertical axis: the time-frequency analysis of Algorithm 1.

Paper Section IV-A and Algorithm 1, lines 2-11: over the last N samples, a moving average
removes high-frequency noise; the FFT's largest-amplitude bin gives the dominant (typical)
wave frequency f; over one period T = 1/f the acceleration is integrated to velocity
(Eq. 6), the velocity's mean is removed (zero-mean normalization, Eq. 7), the result is
integrated to displacement (Eq. 8) and the heave range is R_h = max(d) - min(d) (Eq. 9).

Resolution: the FFT of an M-sample window resolves frequency only to fs / M (about
1 / window_s), so a 4 s window at 250 Hz resolves 0.25 Hz and a 1 s window resolves 1 Hz;
T = 1/f inherits that error. With f taken from a bin k > 0 of the same window, T * fs = M / k
always fits the window; only f = 0 (DC dominates) has to be clipped to the whole window,
which is what the paper does for surge and sway ("the displacement with the integration
time"), and ``period_truncated`` says so.

Bias: over one whole period, Eq. 7 removes most of a constant accelerometer bias (its
parabola is equal at the sine's two extremes), so the nominal gravity subtraction errs by a
few percent; once the bias outweighs the wave's line in the FFT, DC wins, the whole window is
integrated and the bias dominates R_h. ``gravity="mean"`` avoids both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

STANDARD_GRAVITY = 9.80665
"""Standard gravity, m/s^2."""

Gravity = float | Literal["mean"]
"""The rest reading of the z axis in m/s^2, or "mean" to subtract the window mean."""


@dataclass(frozen=True, eq=False)
class HeaveEstimate:
    """One heave estimate over the last analysis window (Algorithm 1, lines 2-11).

    range_m: heave range R_h = max(d) - min(d) over the integration segment, m (Eq. 9).
    dominant_hz: frequency of the largest-amplitude FFT bin, Hz; 0 when DC dominates.
    period_s: integration time actually used, n / fs for the n samples integrated, s.
    displacement: displacement d along the IMU z axis over the segment, m, d[0] = 0 (Eq. 8);
        read-only.
    period_truncated: True when T = 1/f exceeded the filtered window and was clipped to it
        (in practice: f = 0).
    """

    range_m: float
    dominant_hz: float
    period_s: float
    displacement: np.ndarray = field(repr=False)
    period_truncated: bool


def estimate(
    acc_z: np.ndarray,
    fs: float,
    window_s: float,
    ma_samples: int,
    gravity: Gravity = -STANDARD_GRAVITY,
) -> HeaveEstimate:
    """Heave range and dominant frequency over the last window of IMU z samples (Alg. 1).

    acc_z: IMU z-axis specific force, m/s^2, IMU frame, oldest first; 1-D, finite, at least
        N = round(window_s * fs) samples; only the last N are used.
    fs: sample rate, Hz, > 0.
    window_s: analysis window, s, > 0 (N >= 2).
    ma_samples: trailing moving-average length, samples, integer in [1, N]; 1 = no filter.
        It is applied 'valid' (no padding), so the filtered window has M = N - ma + 1 samples.
    gravity: what the z axis reads at rest, m/s^2, subtracted from every sample; the default
        -9.80665 suits a z-down axis such as the paper's D435i (Table III: about -9.7 on Z),
        +9.80665 a z-up one. "mean" subtracts the window mean instead, which also removes a
        constant accelerometer bias that the nominal value would integrate twice.
    returns: HeaveEstimate. f is the largest |rfft| bin of the filtered window, DC included
        (ties go to the lower frequency); T = 1/f; the last round(T * fs) filtered samples are
        integrated by cumulative trapezoid with v[0] = 0 (Eq. 6), v minus its mean (Eq. 7),
        again with d[0] = 0 (Eq. 8); R_h = max(d) - min(d) (Eq. 9). f = 0 integrates the whole
        filtered window and sets period_truncated. An all-zero residual (every sample equal
        to the rest reading) gives range 0 and dominant_hz 0; a constant non-zero residual is
        a DC signal and is integrated twice like any other.
    """
    n = _window_samples(fs, window_s)
    _check_ma(ma_samples, n)
    _check_gravity(gravity)
    return _estimate_window(_last_window(acc_z, n), float(fs), int(ma_samples), gravity)


class HeaveTracker:
    """Algorithm 1's heave estimate online, one IMU z sample at a time.

    fs: sample rate, Hz, > 0.
    window_s: analysis window, s, > 0; N = round(window_s * fs) samples are kept.
    ma_samples: trailing moving-average length, samples, integer in [1, N].
    gravity: rest reading of the z axis, m/s^2, or "mean" (see ``estimate``).

    Once N samples have arrived, ``update`` returns what ``estimate`` returns on the last N.
    """

    def __init__(
        self, fs: float, window_s: float, ma_samples: int, gravity: Gravity = -STANDARD_GRAVITY
    ) -> None:
        self._n = _window_samples(fs, window_s)
        _check_ma(ma_samples, self._n)
        _check_gravity(gravity)
        self._fs, self._ma, self._gravity = float(fs), int(ma_samples), gravity
        # Every sample is written twice, N apart, so the last N are always one contiguous view.
        self._buf = np.zeros(2 * self._n)
        self.reset()

    @property
    def window_samples(self) -> int:
        """N, the number of samples in the analysis window."""
        return self._n

    def reset(self) -> None:
        """Forget every sample; ``update`` returns None again until the window refills."""
        self._buf.fill(0.0)
        self._head = 0
        self._count = 0

    def update(self, sample: float) -> HeaveEstimate | None:
        """Add one sample and estimate over the last N.

        sample: IMU z-axis specific force, m/s^2, IMU frame; finite.
        returns: HeaveEstimate over the last N samples, or None until N have arrived.
        """
        self.push(sample)
        return self.current()

    def push(self, sample: float) -> None:
        """Add one sample (m/s^2, IMU z axis) without estimating."""
        value = _finite_sample(sample)
        self._buf[self._head] = self._buf[self._head + self._n] = value
        self._head = (self._head + 1) % self._n
        self._count = min(self._count + 1, self._n)

    def current(self) -> HeaveEstimate | None:
        """The estimate over the last N samples pushed, or None until N have arrived."""
        if self._count < self._n:
            return None
        window = self._buf[self._head : self._head + self._n]
        return _estimate_window(window, self._fs, self._ma, self._gravity)


def _estimate_window(window: np.ndarray, fs: float, ma: int, gravity: Gravity) -> HeaveEstimate:
    """Algorithm 1, lines 3-11, on exactly the N samples of one validated window."""
    filtered = _moving_average(window - _rest_reading(window, gravity), ma)
    k = _dominant_bin(filtered)
    n_seg, truncated = _segment_length(filtered.size, k)
    d = _displacement(filtered[-n_seg:], fs)
    d.flags.writeable = False
    return HeaveEstimate(
        range_m=float(d.max() - d.min()),
        dominant_hz=k * fs / filtered.size,
        period_s=n_seg / fs,
        displacement=d,
        period_truncated=truncated,
    )


def _rest_reading(window: np.ndarray, gravity: Gravity) -> float:
    """The value subtracted from every sample, m/s^2 (the mean is taken about window[0])."""
    if not isinstance(gravity, str):
        return float(gravity)
    return float(window[0] + np.mean(window - window[0]))


def _moving_average(acc: np.ndarray, ma: int) -> np.ndarray:
    """Trailing moving average over ma samples, 'valid': len(acc) - ma + 1 samples out."""
    if ma == 1:
        return acc
    return np.convolve(acc, np.full(ma, 1.0 / ma), mode="valid")


def _dominant_bin(filtered: np.ndarray) -> int:
    """Index of the largest rfft amplitude, DC included; ties go to the lower bin."""
    return int(np.argmax(np.abs(np.fft.rfft(filtered))))


def _segment_length(m: int, k: int) -> tuple[int, bool]:
    """Samples in one period T = 1/f for bin k of an m-sample window, clipped to m."""
    wanted = math.inf if k == 0 else round(m / k)
    return (m, True) if wanted > m else (int(wanted), False)


def _displacement(acc: np.ndarray, fs: float) -> np.ndarray:
    """Eq. 6-8: velocity from 0, minus its mean, integrated to displacement from 0, m."""
    v = _cumulative_trapezoid(acc, fs)
    return _cumulative_trapezoid(v - v.mean(), fs)


def _cumulative_trapezoid(y: np.ndarray, fs: float) -> np.ndarray:
    """Running trapezoid integral of y sampled at fs, starting at 0; same length as y."""
    # sum_{j<=i} (y[j] + y[j-1]) / 2 = cumsum(y)[i] - (y[0] + y[i]) / 2
    return (np.cumsum(y) - 0.5 * (y + y[0])) / fs


def _window_samples(fs: float, window_s: float) -> int:
    """N = round(window_s * fs), after checking both are positive and N >= 2."""
    _require(_is_real(fs) and fs > 0, f"fs must be > 0 Hz, got {fs}")
    _require(_is_real(window_s) and window_s > 0, f"window_s must be > 0 s, got {window_s}")
    n = round(window_s * fs)
    _require(n >= 2, f"window_s must span >= 2 samples at fs={fs} Hz, got {window_s} s ({n})")
    return n


def _check_ma(ma_samples: int, n: int) -> None:
    """ma_samples must be an integer in [1, N]."""
    ok = isinstance(ma_samples, int | np.integer) and not isinstance(ma_samples, bool)
    message = f"ma_samples must be an integer in [1, {n}], got {ma_samples}"
    _require(ok and 1 <= ma_samples <= n, message)


def _check_gravity(gravity: Gravity) -> None:
    """gravity must be a finite number or the string "mean"."""
    ok = gravity == "mean" if isinstance(gravity, str) else _is_real(gravity)
    _require(ok, f'gravity must be a finite number in m/s^2 or "mean", got {gravity!r}')


def _last_window(acc_z: np.ndarray, n: int) -> np.ndarray:
    """The last n samples of a 1-D finite acc_z as float64."""
    acc = np.asarray(acc_z, dtype=float)
    _require(acc.ndim == 1, f"acc_z must be 1-D, got shape {acc.shape}")
    _require(acc.size >= n, f"acc_z must have >= {n} samples (window_s * fs), got {acc.size}")
    _require(bool(np.isfinite(acc).all()), "acc_z must be finite, got NaN or inf")
    return acc[-n:]


def _finite_sample(sample: float) -> float:
    """One finite sample as a float."""
    _require(_is_real(sample), f"sample must be a finite number in m/s^2, got {sample!r}")
    return float(sample)


def _is_real(x: object) -> bool:
    """True for a finite real scalar (bool excluded)."""
    ok = isinstance(x, int | float | np.integer | np.floating) and not isinstance(x, bool)
    return ok and math.isfinite(x)


def _require(ok: bool, message: str) -> None:
    if not ok:
        raise ValueError(message)


# --- built-in heave estimators (docs/DESIGN.md, "Plug-in contracts") -----------------------
# estimator(acc, gyro, fs) -> heave range (m): acc (N, 3) specific force (m/s^2) and gyro
# (N, 3) (rad/s) in the IMU frame, oldest first, over the analysis window; fs in Hz.
# Registered in simbench's pyproject under the entry-point group simbench.heave_estimators.

MA_SAMPLES = 5
"""Moving-average length of the built-in estimators, samples (the paper gives none)."""
ONLINE_WINDOW_S = 1.0
"""Window of the online estimator, s (the paper's integration time, Section V-C)."""


def _z_axis(acc) -> np.ndarray:
    a = np.asarray(acc, dtype=float)
    _require(a.ndim == 2 and a.shape[1] == 3, f"acc must be (N, 3) m/s^2, got shape {a.shape}")
    return a[:, 2]


def algorithm1(acc, gyro, fs) -> float:
    """Algorithm 1 as printed over the whole window: the IMU z axis, nominal gravity subtracted
    (its sign taken from the window's mean reading), MA_SAMPLES moving average."""
    z = _z_axis(acc)
    g = math.copysign(STANDARD_GRAVITY, float(np.mean(z)))
    return estimate(z, fs, z.size / fs, MA_SAMPLES, gravity=g).range_m


def algorithm1_debiased(acc, gyro, fs) -> float:
    """Algorithm 1 with the window mean subtracted instead of nominal gravity (removes a
    constant accelerometer bias that the nominal value integrates twice)."""
    z = _z_axis(acc)
    return estimate(z, fs, z.size / fs, MA_SAMPLES, gravity="mean").range_m


ONLINE_STEP_S = 0.1
"""How often the online estimator reads its tracker, s."""


def algorithm1_online(acc, gyro, fs) -> float:
    """Causal, online Algorithm 1: a ``HeaveTracker`` over the last ONLINE_WINDOW_S (or the
    whole window if shorter), window mean removed, fed one sample at a time and read every
    ONLINE_STEP_S and at the last sample; returns the largest R_h it reported over the
    analysis window (the envelope a boat would act on)."""
    z = _z_axis(acc)
    tracker = HeaveTracker(fs, min(ONLINE_WINDOW_S, z.size / fs), MA_SAMPLES, gravity="mean")
    step = max(1, round(ONLINE_STEP_S * fs))
    best = 0.0
    for i, sample in enumerate(z):
        tracker.push(sample)
        if (z.size - 1 - i) % step == 0 and (e := tracker.current()) is not None:
            best = max(best, e.range_m)
    return best
