"""Heave estimators scored against the truth: each configured estimator (registry stage
``heave_estimators``; built-ins: Algorithm 1 as printed, debiased, online) gives R_h from
the simulated IMU over an analysis window ending every 0.1 s; the truth is the range of the
vertical displacement of the hull's centre of flotation (the body origin: the waterplane
centre at rest) over the same window, in full and band-passed to the sea's wave band
(``motion.truth``, docs/DESIGN.md, "Truths and scores"). Noisy and clean IMU streams,
windows of 1, 2 and 4 s. The estimator sees the accelerometer and the gyro (interpolated
onto the accelerometer's stamps) in the IMU frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from simbench.bench.motion.simulate import SimRun
from simbench.bench.motion.truth import band_pass, preset_wave_band_hz
from simbench.bench.registry import HEAVE_ESTIMATOR, resolve
from simbench.scenes.imu import interp_rows

WINDOWS_S = (1.0, 2.0, 4.0)
STEP_S = 0.1


@dataclass(frozen=True, eq=False)
class HeaveSeries:
    """Estimated and true R_h (m) at times t (s) for one setting: ``true`` the full range of
    the centre of flotation's heave over each window, ``true_band`` its wave-band part."""

    t: np.ndarray
    estimated: np.ndarray
    true: np.ndarray
    true_band: np.ndarray

    def stats(self) -> dict:
        """Against the full truth: bias, MAE (m), MAE relative to the mean true range, the
        median of |e| / truth per window, mean true range, count; ``band_*``: the same median
        and bias against the wave-band truth. All None (n = 0) when the run is shorter than
        the window.

        Skill against two naive references, 1 - median relative error / the reference's:
        ``skill_vs_zero`` (an estimator that always says 0: relative error 1) and
        ``skill_vs_mean_true`` (one that always says this run's mean true range, a constant
        no boat knows beforehand); ``beats_references``: both skills > 0. A constant
        estimator scores about 0 or below on the second."""
        e = self.estimated - self.true
        if not e.size:
            return {"bias_m": None, "mae_m": None, "relative_error": None, "median_relative_error": None,
                    "mean_true_m": None, "band_bias_m": None, "band_median_relative_error": None,
                    "skill_vs_zero": None, "skill_vs_mean_true": None, "beats_references": None, "n": 0}
        mean_true = float(np.mean(self.true))
        eb = self.estimated - self.true_band
        with np.errstate(divide="ignore", invalid="ignore"):
            rel, rel_band = np.abs(e) / self.true, np.abs(eb) / self.true_band
            ref_mean = np.abs(mean_true - self.true) / self.true
        med, med_ref = _median(rel), _median(ref_mean)
        skill_zero = None if med is None else 1.0 - med
        skill_mean = None if med is None or not med_ref else 1.0 - med / med_ref
        return {"bias_m": float(np.mean(e)), "mae_m": float(np.mean(np.abs(e))),
                "relative_error": float(np.mean(np.abs(e)) / mean_true) if mean_true > 0 else None,
                "median_relative_error": med, "mean_true_m": mean_true,
                "band_bias_m": float(np.nanmean(eb)) if np.isfinite(eb).any() else None,
                "band_median_relative_error": _median(rel_band),
                "skill_vs_zero": skill_zero, "skill_vs_mean_true": skill_mean,
                "beats_references": None if skill_mean is None else bool(skill_zero > 0 and skill_mean > 0),
                "n": int(e.size)}


def _median(x: np.ndarray) -> float | None:
    x = x[np.isfinite(x)]
    return float(np.median(x)) if x.size else None


@lru_cache(maxsize=8)  # per run (SimRun hashes by identity): many windows reuse it
def heave_truth_band(run: SimRun) -> tuple[np.ndarray, tuple[float, float]]:
    """The centre of flotation's z over the whole run band-passed to the sea's wave band
    (where the preset's spectrum exceeds 1 % of its peak), and that band (Hz)."""
    band = preset_wave_band_hz(run.preset)
    tr = run.trajectory
    fs = 1.0 / float(np.median(np.diff(tr.t)))
    return band_pass(tr.heave, fs, band), band


@lru_cache(maxsize=8)  # per run (SimRun hashes by identity): many windows reuse it
def imu_window_inputs(run: SimRun, clean: bool) -> tuple[np.ndarray, np.ndarray, float]:
    """(acc (N, 3) m/s^2, gyro (N, 3) rad/s on the accelerometer's stamps, fs Hz), IMU frame."""
    acc, gyr = run.streams.accel, run.streams.gyro
    a = acc.clean if clean else acc.values
    g = interp_rows(acc.t_ns, gyr.t_ns, gyr.clean if clean else gyr.values)
    return a, g, acc.rate_hz


def series(run: SimRun, estimator: str, window_s: float, clean: bool,
           step_s: float = STEP_S) -> HeaveSeries:
    """R_h of ``estimator`` (a registered name or "module:function") over the last
    ``window_s`` every ``step_s``, and the true range of the centre of flotation's heave over
    the same window."""
    fn = resolve(HEAVE_ESTIMATOR, estimator)
    acc, gyro, fs = imu_window_inputs(run, clean)
    t = run.trajectory.t[0] + np.arange(acc.shape[0]) / fs
    n, step = int(round(window_s * fs)), max(1, int(round(step_s * fs)))
    tr = run.trajectory
    band, _ = heave_truth_band(run)
    ts, est, true, true_band = [], [], [], []
    for i in range(n, acc.shape[0] + 1, step):
        t_end = t[i - 1]
        seg = (tr.t > t_end - window_s) & (tr.t <= t_end)
        ts.append(t_end)
        est.append(float(fn(acc[i - n:i], gyro[i - n:i], fs)))
        true.append(float(np.ptp(tr.heave[seg])) if seg.any() else 0.0)
        true_band.append(float(np.ptp(band[seg])) if seg.any() else 0.0)
    return HeaveSeries(np.array(ts), np.array(est), np.array(true), np.array(true_band))


def tracker_online(run: SimRun, window_s: float, clean: bool = False) -> HeaveSeries:
    """The causal ``HeaveTracker`` (Algorithm 1 online, window mean removed) scored sample by
    sample after its warm-up: at every accelerometer sample once ``window_s`` has filled, its
    R_h against the truths over the tracker's own last ``window_s``."""
    from scipy.ndimage import maximum_filter1d, minimum_filter1d

    from simbench.algorithms.heave import MA_SAMPLES, HeaveTracker

    acc, _, fs = imu_window_inputs(run, clean)
    tracker = HeaveTracker(fs, window_s, MA_SAMPLES, gravity="mean")
    est = np.array([e.range_m if (e := tracker.update(a)) is not None else np.nan for a in acc[:, 2]])
    tr = run.trajectory
    band, _ = heave_truth_band(run)
    n = max(1, int(round(window_s / float(np.median(np.diff(tr.t))))))

    def trailing_range(x: np.ndarray) -> np.ndarray:
        origin = (n - 1) // 2   # the filter window [i - n + 1, i]
        return maximum_filter1d(x, n, origin=origin) - minimum_filter1d(x, n, origin=origin)

    t = tr.t[0] + np.arange(acc.shape[0]) / fs
    idx = np.clip(np.searchsorted(tr.t, t, side="right") - 1, 0, tr.t.size - 1)
    ok = np.isfinite(est) & (t - tr.t[0] >= window_s)
    return HeaveSeries(t[ok], est[ok], trailing_range(tr.heave)[idx][ok],
                       trailing_range(band)[idx][ok])


def score(run: SimRun, estimators: tuple[str, ...]) -> list[dict]:
    """One row per (estimator, noise, window): bias, MAE and relative error of R_h."""
    rows = []
    for name in estimators:
        for clean in (False, True):
            for w in WINDOWS_S:
                s = series(run, name, w, clean).stats()
                rows.append({"preset": run.preset.name, "estimator": name,
                             "imu": "clean" if clean else "noisy", "window_s": w, **s})
    return rows


def figure(path, runs: list[SimRun], estimators: tuple[str, ...], window_s: float = 2.0) -> None:
    """Each estimator's R_h against the truth over time, noisy IMU, one panel per run."""
    import matplotlib.pyplot as plt

    from simbench.io import save_figure

    fig, axes = plt.subplots(len(runs), 1, figsize=(9, 3 * len(runs)), squeeze=False)
    for ax, run in zip(axes[:, 0], runs):
        got = {name: series(run, name, window_s, clean=False) for name in estimators}
        first = next(iter(got.values()))
        ax.plot(first.t, 100 * first.true, "k-", label="true range, centre of flotation")
        for name, s in got.items():
            ax.plot(s.t, 100 * s.estimated, alpha=0.8, label=name)
        ax.set(title=f"{run.preset.name}: R_h over {window_s:g} s windows (noisy IMU)",
               xlabel="time (s)", ylabel="R_h (cm)")
        top = max(np.percentile(100 * s.estimated, 99) for s in (first, *got.values()))
        top = max(top, np.percentile(100 * first.true, 99))
        ax.set_ylim(0, 2.0 * top)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    save_figure(fig, path)
