"""Algorithm 1 scored against the truth: R_h from the simulated IMU against the true heave
range of the IMU site over the same segment (the last T = 1/f seconds the estimate
integrated), every 0.1 s, for noisy and clean streams, the paper's nominal gravity
subtraction and the debiased variant (window mean), and windows of 1, 2 and 4 s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simbench.algorithms.heave import estimate

from simbench.bench.motion.simulate import SimRun

WINDOWS_S = (1.0, 2.0, 4.0)
GRAVITY = {"nominal": -9.80665, "mean": "mean"}
MA_SAMPLES = 5


@dataclass(frozen=True, eq=False)
class HeaveSeries:
    """Estimated and true R_h (m) at times t (s) for one setting."""

    t: np.ndarray
    estimated: np.ndarray
    true: np.ndarray

    def stats(self) -> dict:
        """bias, MAE (m), MAE relative to the mean true range, mean true range, count; all
        None (n = 0) when the run is shorter than the window."""
        e = self.estimated - self.true
        if not e.size:
            return {"bias_m": None, "mae_m": None, "relative_error": None, "mean_true_m": None, "n": 0}
        mean_true = float(np.mean(self.true))
        return {"bias_m": float(np.mean(e)), "mae_m": float(np.mean(np.abs(e))),
                "relative_error": float(np.mean(np.abs(e)) / mean_true) if mean_true > 0 else None,
                "mean_true_m": mean_true, "n": int(e.size)}


def series(run: SimRun, window_s: float, gravity, clean: bool, step_s: float = 0.1) -> HeaveSeries:
    """R_h every ``step_s`` from the accelerometer's Z axis (sensor frame, ~ -g at rest)."""
    acc = run.streams.accel
    z = (acc.clean if clean else acc.values)[:, 2]
    fs = acc.rate_hz
    t = run.trajectory.t[0] + np.arange(z.size) / fs
    n, step = int(round(window_s * fs)), max(1, int(round(step_s * fs)))
    heave = run.trajectory.imu_heave
    ts, est, true = [], [], []
    for i in range(n, z.size + 1, step):
        h = estimate(z[i - n:i], fs, window_s, MA_SAMPLES, gravity=gravity)
        t_end = t[i - 1]
        seg = (run.trajectory.t >= t_end - h.period_s) & (run.trajectory.t <= t_end)
        ts.append(t_end)
        est.append(h.range_m)
        true.append(float(np.ptp(heave[seg])) if seg.any() else 0.0)
    return HeaveSeries(np.array(ts), np.array(est), np.array(true))


def score(run: SimRun) -> list[dict]:
    """One row per (noise, gravity, window): bias, MAE and relative error of R_h."""
    rows = []
    for clean in (False, True):
        for gname, gravity in GRAVITY.items():
            for w in WINDOWS_S:
                s = series(run, w, gravity, clean).stats()
                rows.append({"preset": run.preset.name, "imu": "clean" if clean else "noisy",
                             "gravity": gname, "window_s": w, **s})
    return rows


def figure(path, runs: list[SimRun], window_s: float = 2.0) -> None:
    """Estimated vs true R_h over time, debiased and nominal, noisy IMU, one panel per run."""
    import matplotlib.pyplot as plt

    from simbench.io import save_figure

    fig, axes = plt.subplots(len(runs), 1, figsize=(9, 3 * len(runs)), squeeze=False)
    for ax, run in zip(axes[:, 0], runs):
        mean = series(run, window_s, "mean", clean=False)
        nominal = series(run, window_s, -9.80665, clean=False)
        ax.plot(mean.t, 100 * mean.true, "k-", label="true range of the IMU site")
        ax.plot(mean.t, 100 * mean.estimated, label="Algorithm 1, window mean removed")
        ax.plot(nominal.t, 100 * nominal.estimated, alpha=0.6, label="Algorithm 1, nominal g")
        ax.set(title=f"{run.preset.name}: R_h over {window_s:g} s windows (noisy IMU)",
               xlabel="time (s)", ylabel="R_h (cm)")
        top = max(np.percentile(100 * mean.true, 99), np.percentile(100 * mean.estimated, 99))
        ax.set_ylim(0, 2.0 * top)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    save_figure(fig, path)
