"""The BMI055 IMU model: frames, noise statistics, ADC, timestamps, vibration, seeds, inputs."""

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.signal import welch
from scipy.spatial.transform import Rotation

from simbench.scenes import imu
from simbench.scenes.imu import ImuModel, ImuNoise, Vibration

G = imu.STANDARD_GRAVITY
PHYSICS_HZ = 1000.0

# White noise alone: no biases, no ADC, no jitter.
WHITE_ONLY = ImuNoise(
    accel_random_walk=0.0, gyro_random_walk=0.0, accel_bias_std=0.0, gyro_bias_std=0.0,
    accel_bits=None, gyro_bits=None, jitter_std_s=0.0,
)  # fmt: skip
SILENT = replace(WHITE_ONLY, accel_noise_density=0.0, gyro_noise_density=0.0)
# Biases alone: no white noise, no ADC.
BIAS_ONLY = replace(
    ImuNoise(), accel_noise_density=0.0, gyro_noise_density=0.0, accel_bits=None, gyro_bits=None
)
DENSITIES = [("accel", "accel_noise_density"), ("gyro", "gyro_noise_density")]
WALKS = [("accel", "accel_random_walk"), ("gyro", "gyro_random_walk")]


def rest(seconds, t0=0.0):
    """A hull at rest for `seconds` at 1 kHz: t (s), specific force, rate (z-up site frame)."""
    n = round(seconds * PHYSICS_HZ)
    t = t0 + np.arange(n) / PHYSICS_HZ
    return t, np.tile([0.0, 0.0, G], (n, 1)), np.zeros((n, 3))


def allan_deviation(x, rate_hz, tau_s):
    """Overlapping Allan deviation of the samples x (taken at rate_hz) at cluster time tau_s."""
    m = round(tau_s * rate_hz)
    running = np.concatenate([[0.0], np.cumsum(x - x.mean())])
    means = (running[m:] - running[:-m]) / m  # every m-sample cluster mean
    return np.sqrt(0.5 * np.mean((means[m:] - means[:-m]) ** 2))


@pytest.fixture(scope="module")
def long_white():
    """20 minutes at rest, white noise only."""
    return ImuModel(WHITE_ONLY).sample(*rest(1200.0), seed=7)


# --- frames -----------------------------------------------------------------------------


def test_at_rest_clean_accel_z_reads_minus_g_in_the_paper_frame():
    streams = ImuModel().sample(*rest(2.0), seed=0)
    np.testing.assert_allclose(streams.accel.clean, np.tile([0.0, 0.0, -G], (500, 1)), atol=1e-12)
    np.testing.assert_allclose(streams.gyro.clean, 0.0, atol=1e-12)
    assert abs(np.mean(streams.accel.values[:, 2] - streams.accel.bias[:, 2]) + G) < 0.01


def test_at_rest_clean_accel_z_reads_plus_g_in_the_site_frame():
    streams = ImuModel(axes=imu.SITE_AXES).sample(*rest(2.0), seed=0)
    np.testing.assert_allclose(streams.accel.clean[:, 2], G, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.lists(st.floats(-20, 20), min_size=6, max_size=6))
def test_axes_rotate_both_sensors_from_the_site_frame(rot_seed, motion):
    axes = Rotation.random(random_state=rot_seed).as_matrix()
    t = np.arange(200) / PHYSICS_HZ
    f, w = np.tile(motion[:3], (200, 1)), np.tile(motion[3:], (200, 1))
    streams = ImuModel(SILENT, axes=axes).sample(t, f, w, seed=0)
    np.testing.assert_allclose(streams.accel.clean, np.tile(axes @ motion[:3], (50, 1)), atol=1e-9)
    np.testing.assert_allclose(streams.gyro.clean, np.tile(axes @ motion[3:], (80, 1)), atol=1e-9)


# --- white noise ------------------------------------------------------------------------


@pytest.mark.parametrize("sensor, density", DENSITIES)
def test_white_noise_std_is_density_times_sqrt_rate(long_white, sensor, density):
    stream = getattr(long_white, sensor)
    expected = getattr(WHITE_ONLY, density) * np.sqrt(stream.rate_hz)
    std = np.std(stream.values - stream.clean, axis=0)
    np.testing.assert_allclose(std, expected, rtol=0.05)


@pytest.mark.parametrize("sensor, density", DENSITIES)
def test_allan_deviation_at_one_second_is_the_density(long_white, sensor, density):
    # White noise of density N: sigma_A(tau) = N / sqrt(tau).
    stream = getattr(long_white, sensor)
    for axis in range(3):
        adev = allan_deviation(stream.values[:, axis], stream.rate_hz, 1.0)
        assert adev == pytest.approx(getattr(WHITE_ONLY, density), rel=0.10)


def test_quantized_noise_matches_the_sensor_yaml_density():
    noise = replace(WHITE_ONLY, accel_bits=12, gyro_bits=16)
    streams = ImuModel(noise).sample(*rest(300.0), seed=3)
    for sensor, key in (("accel", "accelerometer"), ("gyro", "gyroscope")):
        stream = getattr(streams, sensor)
        density = noise.sensor_yaml_fields(stream.rate_hz)[f"{key}_noise_density"]
        std = np.std(stream.values - stream.clean, axis=0)
        np.testing.assert_allclose(std, density * np.sqrt(stream.rate_hz), rtol=0.05)


# --- biases -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def bias_ensemble():
    """Bias of 600 independent 8 s runs (random walk and turn-on only), keyed by sensor."""
    noise = BIAS_ONLY
    model = ImuModel(noise)
    runs = [model.sample(*rest(8.0), seed=s) for s in range(600)]
    return noise, {s: np.stack([getattr(r, s).bias for r in runs]) for s in ("accel", "gyro")}


@pytest.mark.parametrize("sensor, walk", WALKS)
@pytest.mark.parametrize("after_s", [2.0, 8.0])
def test_bias_random_walk_variance_grows_as_k_squared_t(bias_ensemble, sensor, walk, after_s):
    noise, bias = bias_ensemble
    rate = 250.0 if sensor == "accel" else 400.0
    k = min(round(after_s * rate), bias[sensor].shape[1] - 1)
    drift = bias[sensor][:, k] - bias[sensor][:, 0]
    assert np.mean(drift**2) == pytest.approx(getattr(noise, walk) ** 2 * k / rate, rel=0.15)


@pytest.mark.parametrize("sensor, std", [("accel", "accel_bias_std"), ("gyro", "gyro_bias_std")])
def test_turn_on_bias_std_is_the_datasheet_offset(bias_ensemble, sensor, std):
    noise, bias = bias_ensemble
    assert np.std(bias[sensor][:, 0]) == pytest.approx(getattr(noise, std), rel=0.1)


def test_noisy_is_clean_plus_bias_without_white_noise_or_adc():
    streams = ImuModel(BIAS_ONLY).sample(*rest(5.0), seed=11)
    for stream in (streams.accel, streams.gyro):
        np.testing.assert_allclose(stream.values, stream.clean + stream.bias, atol=1e-12)
        assert np.ptp(stream.bias, axis=0).min() > 0  # the walk moves


# --- ADC --------------------------------------------------------------------------------


@pytest.mark.parametrize("range_g", imu.ACCEL_RANGES_G)
def test_accel_quantization_step_is_range_over_2_to_the_bits(range_g):
    noise = replace(ImuNoise(), accel_range_g=range_g)
    assert noise.accel_step == pytest.approx(2 * range_g * G / 2**12)  # 4 g: 1.95 mg/LSB
    values = ImuModel(noise).sample(*rest(2.0), seed=1).accel.values
    codes = values / noise.accel_step
    np.testing.assert_allclose(codes, np.rint(codes), atol=1e-6)
    assert np.min(np.diff(np.unique(values[:, 0]))) == pytest.approx(noise.accel_step)


def test_gyro_quantization_step_is_range_over_2_to_the_bits():
    noise = ImuNoise()
    assert noise.gyro_step == pytest.approx(np.radians(4000.0) / 2**16)  # 61.0 mdeg/s/LSB
    values = ImuModel(noise).sample(*rest(2.0), seed=1).gyro.values
    codes = values / noise.gyro_step
    np.testing.assert_allclose(codes, np.rint(codes), atol=1e-6)


def test_readings_clip_at_the_range():
    t, f, w = rest(1.0)
    f[:, 0], f[:, 1], w[:, 0], w[:, 1] = 100.0, -100.0, 50.0, -50.0
    noise = ImuNoise()
    streams = ImuModel(noise, axes=imu.SITE_AXES).sample(t, f, w, seed=0)
    np.testing.assert_allclose(streams.accel.values[:, 0], noise.accel_range - noise.accel_step)
    np.testing.assert_allclose(streams.accel.values[:, 1], -noise.accel_range)
    np.testing.assert_allclose(streams.gyro.values[:, 0], noise.gyro_range - noise.gyro_step)
    np.testing.assert_allclose(streams.gyro.values[:, 1], -noise.gyro_range)
    no_adc = ImuModel(replace(noise, accel_bits=None), axes=imu.SITE_AXES)
    unquantized = no_adc.sample(t, f, w, seed=0)
    np.testing.assert_allclose(unquantized.accel.values[:, 0], noise.accel_range)
    np.testing.assert_allclose(unquantized.accel.values[:, 1], -noise.accel_range)


# --- timestamps and rates ---------------------------------------------------------------


@pytest.mark.parametrize("accel_hz", imu.ACCEL_RATES_HZ)
@pytest.mark.parametrize("gyro_hz", imu.GYRO_RATES_HZ)
def test_timestamps_are_increasing_int64_ns_at_the_selected_rate(accel_hz, gyro_hz):
    streams = ImuModel(accel_hz=accel_hz, gyro_hz=gyro_hz).sample(*rest(10.0, t0=1000.0), seed=2)
    for stream, rate in ((streams.accel, accel_hz), (streams.gyro, gyro_hz)):
        assert stream.t_ns.dtype == np.int64 and stream.rate_hz == rate
        assert np.all(np.diff(stream.t_ns) > 0)
        assert stream.t_ns.size == np.floor(9.999 * rate) + 1
        mean_period = (stream.t_ns[-1] - stream.t_ns[0]) / (stream.t_ns.size - 1)
        assert mean_period == pytest.approx(1e9 / rate, rel=1e-4)
        assert abs(stream.t_ns[0] - 1000 * 10**9) <= 0.25e9 / rate
        shape = (stream.t_ns.size, 3)
        assert stream.values.shape == stream.bias.shape == stream.clean.shape == shape


@settings(max_examples=25, deadline=None)
@given(st.floats(0.0, 1.0), st.integers(0, 2**31))
def test_jitter_never_reorders_samples(jitter_std_s, seed):
    noise = replace(ImuNoise(), jitter_std_s=jitter_std_s)
    streams = ImuModel(noise).sample(*rest(1.0), seed=seed)
    for stream in (streams.accel, streams.gyro):
        assert np.all(np.diff(stream.t_ns) > 0)
        nominal = np.arange(stream.t_ns.size) * 1e9 / stream.rate_hz
        assert np.max(np.abs(stream.t_ns - nominal)) <= 0.25e9 / stream.rate_hz + 1


def test_default_jitter_has_its_std():
    t_ns = ImuModel().sample(*rest(60.0), seed=4).gyro.t_ns
    error_s = (t_ns - np.rint(np.arange(t_ns.size) * 2.5e6)) * 1e-9
    assert np.std(error_s) == pytest.approx(20e-6, rel=0.05)


@pytest.mark.parametrize(
    "field, value", [("accel_hz", 100.0), ("accel_hz", 200.0), ("gyro_hz", 250.0), ("gyro_hz", 1e3)]
)
def test_other_rates_are_rejected(field, value):
    with pytest.raises(ValueError, match=rf"{field} must be one of \("):
        ImuModel(**{field: value})


# --- anti-aliasing ----------------------------------------------------------------------


def test_clean_stream_tracks_slow_motion_without_delay():
    t = np.arange(10000) / PHYSICS_HZ
    f = np.zeros((t.size, 3))
    f[:, 2] = np.sin(2 * np.pi * 1.0 * t)
    clean = ImuModel(SILENT, axes=imu.SITE_AXES).sample(t, f, np.zeros_like(f), seed=0).accel.clean
    t_k = np.arange(clean.shape[0]) / 250.0
    np.testing.assert_allclose(clean[1:-1, 2], np.sin(2 * np.pi * t_k[1:-1]), atol=1e-4)


def test_anti_aliasing_removes_a_tone_at_the_sample_rate():
    t = np.arange(10000) / 10000.0  # 10 kHz truth: a 250 Hz tone is well resolved
    f = np.zeros((t.size, 3))
    f[:, 0] = np.cos(2 * np.pi * 250.0 * t)
    w = np.zeros_like(f)
    averaged = ImuModel(SILENT).sample(t, f, w, seed=0).accel.clean[1:-1, 0]
    aliased = ImuModel(SILENT, anti_alias=False).sample(t, f, w, seed=0).accel.clean[1:-1, 0]
    assert np.max(np.abs(averaged)) < 1e-3
    np.testing.assert_allclose(aliased, 1.0, atol=1e-6)  # the tone aliases to DC


# --- vibration --------------------------------------------------------------------------

VIB = Vibration(rms=0.05, centre_hz=2.5, bandwidth_hz=0.4, axes=(2,))


def test_vibration_adds_power_at_its_centre_frequency():
    base = ImuModel(WHITE_ONLY).sample(*rest(120.0), seed=5).accel
    shaken = ImuModel(replace(WHITE_ONLY, vibration=VIB)).sample(*rest(120.0), seed=5).accel
    freqs, power = welch(shaken.values[:, 2], fs=250.0, nperseg=500)  # 0.5 Hz bins
    bin_hz = freqs[1]
    assert abs(freqs[np.argmax(power)] - VIB.centre_hz) <= bin_hz
    _, quiet = welch(base.values[:, 2], fs=250.0, nperseg=500)
    centre = np.argmin(np.abs(freqs - VIB.centre_hz))
    assert power[centre] > 50 * quiet[centre]
    added = shaken.values - base.values
    # A random-phase sum of 64 sinusoids: its RMS over 2 minutes is the set one within a few %.
    assert np.sqrt(np.mean(added[:, 2] ** 2)) == pytest.approx(VIB.rms, rel=0.05)
    np.testing.assert_array_equal(added[:, :2], 0.0)  # only the selected axis


def test_vibration_off_adds_nothing():
    off = ImuModel().sample(*rest(5.0), seed=6)
    zero = ImuModel(replace(ImuNoise(), vibration=replace(VIB, rms=0.0))).sample(*rest(5.0), seed=6)
    np.testing.assert_array_equal(off.accel.values, zero.accel.values)


def test_toggling_vibration_leaves_the_other_draws_alone():
    base = ImuModel(WHITE_ONLY).sample(*rest(60.0), seed=8)
    shaken = ImuModel(replace(WHITE_ONLY, vibration=VIB)).sample(*rest(60.0), seed=8)
    np.testing.assert_array_equal(shaken.gyro.values, base.gyro.values)
    np.testing.assert_array_equal(shaken.accel.t_ns, base.accel.t_ns)
    # The difference is the vibration alone: no power outside its band (beyond the Hann
    # window's leakage, a few bins), so no new white noise.
    diff = shaken.accel.values[:, 2] - base.accel.values[:, 2]
    spectrum = np.abs(np.fft.rfft(diff * np.hanning(diff.size))) ** 2
    freqs = np.fft.rfftfreq(base.accel.t_ns.size, 1 / 250.0)
    outside = np.abs(freqs - VIB.centre_hz) > VIB.bandwidth_hz / 2 + 0.1
    assert spectrum[outside].sum() < 1e-6 * spectrum.sum()


def test_vibration_is_continuous_and_a_longer_stream_extends_a_shorter_one():
    model = ImuModel(replace(WHITE_ONLY, vibration=VIB))
    short, long = (model.sample(*rest(s), seed=3).accel.values for s in (20.0, 45.0))
    # Beyond the last sample (whose anti-aliasing window shrinks at the end) they agree.
    np.testing.assert_array_equal(short[:-1], long[: short.shape[0] - 1])


def test_vibration_above_the_accel_nyquist_is_rejected():
    with pytest.raises(ValueError, match="vibration"):
        ImuModel(replace(ImuNoise(), vibration=Vibration(0.1, 30.0, 4.0)), accel_hz=62.5)


# --- seeds ------------------------------------------------------------------------------


def test_same_seed_gives_identical_streams_and_different_seeds_differ():
    model = ImuModel(replace(ImuNoise(), vibration=VIB))
    truth = rest(3.0)
    a, b, c = (model.sample(*truth, seed=s) for s in (9, 9, 10))
    for sensor in ("accel", "gyro"):
        first, again = getattr(a, sensor), getattr(b, sensor)
        for name in ("t_ns", "values", "bias", "clean"):
            np.testing.assert_array_equal(getattr(first, name), getattr(again, name))
        assert not np.array_equal(getattr(a, sensor).values, getattr(c, sensor).values)
        assert not np.array_equal(getattr(a, sensor).bias, getattr(c, sensor).bias)


def test_a_seed_sequence_is_not_consumed():
    model, truth = ImuModel(), rest(2.0)
    ss = np.random.SeedSequence(1234)
    first, again = model.sample(*truth, seed=ss), model.sample(*truth, seed=ss)
    np.testing.assert_array_equal(first.accel.values, again.accel.values)
    from_int = model.sample(*truth, seed=1234)
    np.testing.assert_array_equal(first.gyro.values, from_int.gyro.values)


def test_outputs_are_read_only():
    stream = ImuModel().sample(*rest(1.0), seed=0).accel
    for name in ("t_ns", "values", "bias", "clean"):
        assert not getattr(stream, name).flags.writeable


# --- EuRoC ------------------------------------------------------------------------------


def test_sensor_yaml_fields_are_the_euroc_names_in_continuous_units():
    noise = ImuNoise()
    assert noise.accel_noise_density == pytest.approx(150e-6 * G)  # 1.471e-3 m/s^2/sqrt(Hz)
    assert noise.gyro_noise_density == pytest.approx(np.radians(0.014))  # 2.443e-4 rad/s/sqrt(Hz)
    fields = replace(noise, accel_bits=None, gyro_bits=None).sensor_yaml_fields(250.0)
    assert fields == {
        "gyroscope_noise_density": noise.gyro_noise_density,
        "gyroscope_random_walk": noise.gyro_random_walk,
        "accelerometer_noise_density": noise.accel_noise_density,
        "accelerometer_random_walk": noise.accel_random_walk,
    }
    with_adc = noise.sensor_yaml_fields(250.0)["accelerometer_noise_density"]
    quantization = noise.accel_step / np.sqrt(12 * 250.0)  # step^2 / 12 per sample
    assert with_adc == pytest.approx(np.hypot(noise.accel_noise_density, quantization))


@pytest.mark.parametrize("rate_hz", [250.0, 400.0])
def test_combined_puts_both_sensors_on_one_sensors_stamps(rate_hz):
    t = np.arange(5000) / PHYSICS_HZ
    f, w = np.tile([0.0, 0.0, G], (t.size, 1)), np.zeros((t.size, 3))
    w[:, 0], f[:, 0] = 0.1 * t, 0.2 * t  # ramps: linear interpolation is exact on them
    streams = ImuModel(SILENT, axes=imu.SITE_AXES).sample(t, f, w, seed=0)
    table = streams.combined(rate_hz, clean=True)
    own = streams.accel if rate_hz == 250.0 else streams.gyro
    np.testing.assert_array_equal(table.t_ns, own.t_ns)
    assert table.rate_hz == rate_hz and table.t_ns.dtype == np.int64
    inner = slice(1, -1)
    t_s = table.t_ns[inner] * 1e-9
    np.testing.assert_allclose(table.angular_rate[inner, 0], 0.1 * t_s, atol=1e-9)
    np.testing.assert_allclose(table.specific_force[inner, 0], 0.2 * t_s, atol=1e-9)
    assert table.angular_rate.shape == table.specific_force.shape == (own.t_ns.size, 3)


def test_combined_defaults_to_the_noisy_values_and_rejects_other_rates():
    streams = ImuModel().sample(*rest(2.0), seed=0)
    np.testing.assert_array_equal(streams.combined(250.0).specific_force, streams.accel.values)
    np.testing.assert_array_equal(streams.combined(400.0).angular_rate, streams.gyro.values)
    with pytest.raises(ValueError, match="rate_hz"):
        streams.combined(200.0)


def test_euroc_header_is_the_designs():
    assert imu.EUROC_IMU_HEADER.split(",")[0] == "#timestamp [ns]"
    assert imu.EUROC_IMU_HEADER.split(",")[1:4] == [f"w_RS_S_{a} [rad s^-1]" for a in "xyz"]
    assert imu.EUROC_IMU_HEADER.split(",")[4:] == [f"a_RS_S_{a} [m s^-2]" for a in "xyz"]


# --- bad inputs -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "field",
    ["accel_noise_density", "gyro_noise_density", "accel_random_walk", "gyro_random_walk",
     "accel_bias_std", "gyro_bias_std", "jitter_std_s"],
)  # fmt: skip
@pytest.mark.parametrize("value", [-1e-3, float("nan"), float("inf")])
def test_negative_or_non_finite_noise_is_rejected(field, value):
    with pytest.raises(ValueError, match=field):
        ImuNoise(**{field: value})


@pytest.mark.parametrize(
    "kwargs, field",
    [({"accel_range_g": 3.0}, "accel_range_g"), ({"gyro_range_dps": 300.0}, "gyro_range_dps"),
     ({"accel_bits": 1}, "accel_bits"), ({"gyro_bits": 12.5}, "gyro_bits")],
)  # fmt: skip
def test_bad_ranges_and_bits_are_rejected(kwargs, field):
    with pytest.raises(ValueError, match=field):
        ImuNoise(**kwargs)


@pytest.mark.parametrize(
    "kwargs, field",
    [({"rms": -0.1}, "rms"), ({"centre_hz": 0.0}, "centre_hz"),
     ({"bandwidth_hz": 0.0}, "bandwidth_hz"), ({"axes": (3,)}, "axes"), ({"axes": (2, 2)}, "axes"),
     ({"axes": ()}, "axes")],
)  # fmt: skip
def test_bad_vibration_is_rejected(kwargs, field):
    with pytest.raises(ValueError, match=field):
        Vibration(**{"rms": 0.05, **kwargs})


@pytest.mark.parametrize("axes", [np.eye(3) * 2, np.diag([1.0, 1.0, -1.0]), np.eye(2)])
def test_axes_that_are_not_a_rotation_are_rejected(axes):
    with pytest.raises(ValueError, match="axes"):
        ImuModel(axes=axes)


def test_mismatched_shapes_are_rejected():
    t, f, w = rest(1.0)
    with pytest.raises(ValueError, match="specific_force"):
        ImuModel().sample(t, f[:-1], w, seed=0)
    with pytest.raises(ValueError, match="angular_rate"):
        ImuModel().sample(t, f, w[:, :2], seed=0)
    with pytest.raises(ValueError, match="specific_force must be finite"):
        ImuModel().sample(t, np.where(t[:, None] > 0.5, np.nan, f), w, seed=0)


@pytest.mark.parametrize(
    "t, message",
    [(np.arange(1000) ** 1.1 / 1000, "uniformly"), (np.arange(1000)[::-1] / 1000.0, "increasing"),
     (np.zeros((10, 2)), "1-D"), (np.array([0.0]), "1-D"), (np.array([0.0, np.nan]), "finite")],
)  # fmt: skip
def test_bad_time_bases_are_rejected(t, message):
    n = t.shape[0]
    with pytest.raises(ValueError, match=rf"t must .*{message}"):
        ImuModel().sample(t, np.zeros((n, 3)), np.zeros((n, 3)), seed=0)


def test_bad_seeds_and_yaml_rates_are_rejected():
    with pytest.raises(ValueError, match="seed"):
        ImuModel().sample(*rest(1.0), seed=-1)
    with pytest.raises(TypeError, match="seed"):
        ImuModel().sample(*rest(1.0), seed=1.5)
    with pytest.raises(ValueError, match="rate_hz"):
        ImuNoise().sensor_yaml_fields(0.0)


# --- streaming --------------------------------------------------------------------------


def _moving(seconds):
    """A rocking, heaving truth at 1 kHz (site frame)."""
    t = np.arange(round(seconds * PHYSICS_HZ) + 1) / PHYSICS_HZ
    f = np.column_stack([0.3 * np.sin(2.1 * t), 0.2 * np.cos(1.3 * t), G + np.sin(3.7 * t)])
    w = np.column_stack([0.1 * np.sin(1.7 * t), 0.05 * np.sin(0.9 * t), 0.01 * np.cos(t)])
    return t, f, w


@settings(max_examples=15, deadline=None)
@given(st.lists(st.integers(1, 9000), min_size=1, max_size=6), st.booleans())
def test_streaming_in_any_pieces_is_the_whole_stream_bit_for_bit(cuts, anti_alias):
    t, f, w = _moving(21.0)
    model = ImuModel(replace(ImuNoise(), vibration=VIB), anti_alias=anti_alias)
    whole = model.sample(t, f, w, seed=11)
    sampler, pieces = model.sampler(11), []
    edges = sorted({min(c * 3, t.size - 1) for c in cuts} | {0, t.size})
    for lo, hi in zip(edges[:-1], edges[1:]):
        pieces.append(sampler.feed(t[lo:hi], f[lo:hi], w[lo:hi], final=hi == t.size))
    joined = imu.ImuStreams.join(pieces)
    for sensor in ("accel", "gyro"):
        for name in ("t_ns", "values", "bias", "clean"):
            np.testing.assert_array_equal(getattr(getattr(joined, sensor), name),
                                          getattr(getattr(whole, sensor), name))


def test_streaming_yields_blocks_as_the_truth_covers_them_and_holds_little():
    t, f, w = _moving(30.0)
    sampler = ImuModel().sampler(0)
    first = sampler.feed(t[:8500], f[:8500], w[:8500])  # 8.5 s: one 8 s block per sensor
    assert first.accel.t_ns.size == 2000 and first.gyro.t_ns.size == 3200
    assert sampler._tau.size < 1000  # the truth before the next block's window is dropped
    with pytest.raises(ValueError, match="uniformly"):
        sampler.feed(t[8600:9000], f[8600:9000], w[8600:9000])  # a gap


def test_feeding_after_the_final_piece_is_refused():
    t, f, w = rest(1.0)
    sampler = ImuModel().sampler(0)
    sampler.feed(t, f, w, final=True)
    with pytest.raises(ValueError, match="final"):
        sampler.feed(t, f, w)
