"""Algorithm 1's heave estimate (Eq. 6-9): synthetic heave z(t) = A sin(2 pi f t + psi)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from simbench.algorithms import heave

FS, WINDOW_S, MA = 250.0, 4.0, 5
N = round(FS * WINDOW_S)
BIN_HZ = FS / (N - MA + 1)  # resolution of the filtered window's FFT
G = heave.STANDARD_GRAVITY


def heave_accel(amplitude, freq, phase, n=N, fs=FS):
    """z'' of z(t) = A sin(2 pi f t + psi), m/s^2 (z up)."""
    t = np.arange(n) / fs
    return -amplitude * (2 * np.pi * freq) ** 2 * np.sin(2 * np.pi * freq * t + phase)


def z_down_reading(amplitude, freq, phase, n=N):
    """What a z-down IMU axis such as the D435i's reads (about -9.8 at rest)."""
    return -G - heave_accel(amplitude, freq, phase, n)


amplitudes = st.floats(0.01, 0.05)
phases = st.floats(0.0, 2 * np.pi)
bin_freqs = st.integers(2, 12).map(lambda k: k / WINDOW_S)  # 0.5 ... 3 Hz on FFT bins


@settings(max_examples=60, deadline=None)
@given(amplitude=amplitudes, freq=bin_freqs, phase=phases)
def test_range_is_twice_the_amplitude_at_bin_frequencies(amplitude, freq, phase):
    est = heave.estimate(z_down_reading(amplitude, freq, phase), FS, WINDOW_S, MA)
    assert est.range_m == pytest.approx(2 * amplitude, rel=0.05)
    assert abs(est.dominant_hz - freq) <= BIN_HZ
    assert not est.period_truncated


@settings(max_examples=60, deadline=None)
@given(amplitude=amplitudes, freq=st.floats(0.5, 3.0), phase=phases)
def test_between_bins_the_error_follows_the_frequency_resolution(amplitude, freq, phase):
    # f is only known to one bin, so T = 1/f is off by up to half a bin: R_h error ~ bin / f.
    est = heave.estimate(z_down_reading(amplitude, freq, phase), FS, WINDOW_S, MA)
    assert abs(est.dominant_hz - freq) <= BIN_HZ
    assert abs(est.range_m / (2 * amplitude) - 1) <= 1.2 / (WINDOW_S * freq)


def test_result_fields_describe_the_integration_segment():
    est = heave.estimate(z_down_reading(0.03, 2.0, 0.4), FS, WINDOW_S, MA)
    assert est.displacement.size == round(FS / est.dominant_hz)
    assert est.period_s == pytest.approx(1 / est.dominant_hz, abs=0.5 / FS + 1e-12)
    assert est.displacement[0] == 0.0
    assert est.range_m == np.ptp(est.displacement)
    assert not est.displacement.flags.writeable


def test_only_the_last_window_is_used():
    recent = z_down_reading(0.02, 1.5, 0.0)
    history = np.concatenate([np.full(700, -3.0), recent])
    expected = heave.estimate(recent, FS, WINDOW_S, MA)
    assert heave.estimate(history, FS, WINDOW_S, MA).range_m == expected.range_m


def test_z_up_axis_with_positive_gravity():
    reading = G + heave_accel(0.03, 2.5, 1.0)  # z-up specific force reads +9.81 at rest
    est = heave.estimate(reading, FS, WINDOW_S, MA, gravity=G)
    assert est.range_m == pytest.approx(0.06, rel=0.05)
    wrong_sign = heave.estimate(reading, FS, WINDOW_S, MA)  # 2 g left over: DC dominates
    assert wrong_sign.dominant_hz == 0.0 and wrong_sign.range_m > 10.0


@settings(max_examples=40, deadline=None)
@given(amplitude=amplitudes, freq=bin_freqs, phase=phases)
def test_mean_removes_a_constant_bias(amplitude, freq, phase):
    biased = z_down_reading(amplitude, freq, phase) + 0.1
    est = heave.estimate(biased, FS, WINDOW_S, MA, gravity="mean")
    assert est.range_m == pytest.approx(2 * amplitude, rel=0.05)


def test_nominal_gravity_integrates_a_bias_twice():
    # 0.1 m/s^2 (Table III: Z reads about -9.7) outweighs a 1 cm, 0.5 Hz heave in the FFT,
    # so the nominal subtraction integrates it over the whole window.
    biased = z_down_reading(0.01, 0.5, 0.0) + 0.1
    nominal = heave.estimate(biased, FS, WINDOW_S, MA)
    debiased = heave.estimate(biased, FS, WINDOW_S, MA, gravity="mean")
    nominal_error, debiased_error = abs(nominal.range_m - 0.02), abs(debiased.range_m - 0.02)
    assert nominal.dominant_hz == 0.0 and debiased.dominant_hz == pytest.approx(0.5, abs=BIN_HZ)
    assert debiased_error < 0.05 * 0.02
    assert nominal_error > 100 * debiased_error


@pytest.mark.parametrize("gravity", [-G, "mean"])
def test_flat_signal_has_no_heave(gravity):
    est = heave.estimate(np.full(N, -G), FS, WINDOW_S, MA, gravity=gravity)
    assert est.range_m == 0.0 and est.dominant_hz == 0.0
    assert est.period_truncated and est.period_s == (N - MA + 1) / FS
    assert not est.displacement.any()


def test_mean_flattens_any_constant_reading():
    est = heave.estimate(np.full(N, -9.7), FS, WINDOW_S, MA, gravity="mean")
    assert est.range_m == 0.0 and est.dominant_hz == 0.0


def test_dc_integrates_over_the_whole_window():
    # Surge/sway in the paper: f ~ 0, "the displacement with the integration time".
    # A constant residual c gives v = c t, and d = c t (t - T) / 2 after Eq. 7: range c T^2 / 8.
    est = heave.estimate(np.full(N, -G + 0.2), FS, WINDOW_S, MA)
    span_s = (N - MA) / FS
    assert est.dominant_hz == 0.0 and est.period_truncated
    assert est.range_m == pytest.approx(0.2 * span_s**2 / 8, rel=1e-3)


@pytest.mark.parametrize("phase", [0.0, 1.0, 2.0, 3.0])
def test_period_longer_than_window(phase):
    # A 1 s window resolves 1 Hz: a 0.5 Hz heave lands on DC (clipped) or on bin 1 (one window).
    reading = z_down_reading(0.03, 0.5, phase, n=250)
    est = heave.estimate(reading, FS, 1.0, MA)
    m = 250 - MA + 1
    assert est.dominant_hz in (0.0, FS / m)
    assert est.period_truncated == (est.dominant_hz == 0.0)
    assert est.displacement.size == m


def _signal(n, seed=0):
    rng = np.random.default_rng(seed)
    return z_down_reading(0.02, 2.0, 0.3, n) + rng.normal(0.0, 0.05, n)


@pytest.mark.parametrize("gravity", [-G, "mean"])
def test_tracker_agrees_with_estimate(gravity):
    samples = _signal(3 * N)
    tracker = heave.HeaveTracker(FS, WINDOW_S, MA, gravity=gravity)
    for i, sample in enumerate(samples):
        online = tracker.update(sample)
        if i < N - 1:
            assert online is None
            continue
        if i % 97 and i != N - 1:
            continue
        batch = heave.estimate(samples[: i + 1], FS, WINDOW_S, MA, gravity=gravity)
        _assert_same(online, batch)


def test_tracker_reset_forgets_samples():
    tracker = heave.HeaveTracker(FS, 1.0, MA)
    samples = _signal(400, seed=1)
    for sample in samples:
        tracker.update(sample)
    tracker.reset()
    assert all(tracker.update(s) is None for s in samples[: tracker.window_samples - 1])
    online = tracker.update(samples[tracker.window_samples - 1])
    _assert_same(online, heave.estimate(samples[: tracker.window_samples], FS, 1.0, MA))


def _assert_same(online, batch):
    np.testing.assert_allclose(online.displacement, batch.displacement, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        [online.range_m, online.dominant_hz, online.period_s],
        [batch.range_m, batch.dominant_hz, batch.period_s],
        rtol=0,
        atol=1e-12,
    )
    assert online.period_truncated == batch.period_truncated


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"fs": 0.0}, "fs"),
        ({"fs": -1.0}, "fs"),
        ({"fs": float("nan")}, "fs"),
        ({"window_s": 0.0}, "window_s"),
        ({"window_s": -4.0}, "window_s"),
        ({"window_s": 0.001}, "window_s"),
        ({"ma_samples": 0}, "ma_samples"),
        ({"ma_samples": N + 1}, "ma_samples"),
        ({"ma_samples": 2.5}, "ma_samples"),
        ({"gravity": "median"}, "gravity"),
        ({"gravity": float("inf")}, "gravity"),
        ({"acc_z": np.full(N - 1, -G)}, "acc_z"),
        ({"acc_z": np.full((2, N), -G)}, "acc_z"),
        ({"acc_z": np.r_[np.full(N - 1, -G), np.nan]}, "acc_z"),
        ({"acc_z": np.r_[np.inf, np.full(N, -G)]}, "acc_z"),
    ],
)
def test_bad_input_names_the_argument(kwargs, name):
    args = {"acc_z": np.full(N, -G), "fs": FS, "window_s": WINDOW_S, "ma_samples": MA}
    with pytest.raises(ValueError, match=f"^{name} must"):
        heave.estimate(**(args | kwargs))
    if name in ("fs", "window_s", "ma_samples", "gravity"):
        with pytest.raises(ValueError, match=f"^{name} must"):
            heave.HeaveTracker(**({k: v for k, v in args.items() if k != "acc_z"} | kwargs))


def test_bad_range_message_gives_the_allowed_range():
    with pytest.raises(ValueError, match=r"fs must be > 0 Hz, got -1"):
        heave.estimate(np.zeros(10), -1, 1.0, 1)
    with pytest.raises(ValueError, match=r"ma_samples must be an integer in \[1, 1000\], got 0"):
        heave.estimate(np.zeros(N), FS, WINDOW_S, 0)


@pytest.mark.parametrize("sample", [float("nan"), float("inf"), "1.0", None])
def test_tracker_rejects_non_finite_samples(sample):
    tracker = heave.HeaveTracker(FS, WINDOW_S, MA)
    with pytest.raises(ValueError, match="^sample must"):
        tracker.update(sample)
