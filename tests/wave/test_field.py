"""WaveField: realized statistics, Airy kinematics, grid, determinism, superposition."""

import math
import tracemalloc

import numpy as np
import pytest

import simbench.wave.field as field_module
from simbench.wave import G, Spectrum, WaveField, wavenumber

DEPTHS = [None, 4.0]


def one_component(depth, amplitude=0.3, omega=1.7, direction=0.6, phase=0.4):
    return WaveField([amplitude], [omega], [direction], [phase], depth=depth)


def random_field(depth, seed=3, n=24):
    return WaveField.from_spectrum(Spectrum.jonswap(0.8, 3.0, spreading_s=4.0), n, seed, depth=depth)


def random_points(n=50, seed=0, z_min=-2.0):
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-30.0, 30.0, (2, n))
    z, t = rng.uniform(z_min, 0.0, n), rng.uniform(0.0, 100.0, n)
    return x, y, z, t


@pytest.mark.parametrize("spectrum", [Spectrum.jonswap(1.2, 5.0), Spectrum.pierson_moskowitz(0.5, 3.0)],
                         ids=["jonswap", "pierson_moskowitz"])
def test_long_record_realizes_the_requested_significant_height(spectrum):
    field = WaveField.from_spectrum(spectrum, 256, 7)
    eta = field.elevation(0.0, 0.0, np.arange(0.0, 3600.0, 0.1))  # 1 h at 10 Hz
    assert 4.0 * eta.std() == pytest.approx(spectrum.hs, rel=0.03)


@pytest.mark.parametrize("f_range", [None, (0.1, 0.6)])
def test_component_variance_equals_the_band_moment(f_range):
    spectrum = Spectrum.jonswap(1.0, 4.0)
    field = WaveField.from_spectrum(spectrum, 64, 1, f_range=f_range)
    lo, hi = f_range or (0.5 / 4.0, 4.0 / 4.0)
    assert np.sum(field.amplitude**2) / 2.0 == pytest.approx(spectrum.moment(0, lo, hi), rel=1e-9)
    f = field.omega / (2 * math.pi)
    assert f.min() >= lo and f.max() <= hi
    if f_range is None:
        assert field.significant_height == pytest.approx(1.0, rel=0.005)


def test_shortest_wavelength_and_significant_height_of_one_component():
    field = one_component(None)
    assert field.shortest_wavelength == pytest.approx(2 * math.pi * G / 1.7**2, rel=1e-14)
    assert field.significant_height == pytest.approx(4 * math.sqrt(0.3**2 / 2), rel=1e-14)


@pytest.mark.parametrize("depth", DEPTHS)
def test_vertical_velocity_at_the_surface_is_d_eta_dt(depth):
    field, h = random_field(depth), 1e-5
    x, y, _, t = random_points()
    deta_dt = (field.elevation(x, y, t + h) - field.elevation(x, y, t - h)) / (2 * h)
    np.testing.assert_allclose(field.velocity(x, y, 0.0, t)[2], deta_dt, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("depth", DEPTHS)
def test_horizontal_velocity_amplitude_is_a_omega_along_the_direction(depth):
    field = one_component(depth)
    k = float(wavenumber(1.7, depth))
    t = np.linspace(0.0, 2 * math.pi / 1.7, 2001)
    u, v, _ = field.velocity(1.0, 2.0, 0.0, t)
    shallow = 1.0 if depth is None else 1.0 / math.tanh(k * depth)
    assert np.hypot(u, v).max() == pytest.approx(0.3 * 1.7 * shallow, rel=1e-6)
    np.testing.assert_allclose(np.arctan2(v, u)[u > 0], 0.6, atol=1e-12)


@pytest.mark.parametrize("depth", DEPTHS)
def test_orbital_motion_decays_with_depth(depth):
    field, z = one_component(depth), -1.3
    k = float(wavenumber(1.7, depth))
    t = np.linspace(0.0, 2 * math.pi / 1.7, 2001)
    w_at = [np.abs(field.velocity(0.0, 0.0, level, t)[2]).max() for level in (z, 0.0)]
    w_ratio = w_at[0] / w_at[1]
    expected = math.exp(k * z) if depth is None else math.sinh(k * (z + depth)) / math.sinh(k * depth)
    assert w_ratio == pytest.approx(expected, rel=1e-6)


def test_vertical_velocity_vanishes_at_the_seabed():
    field = random_field(4.0)
    x, y, _, t = random_points()
    np.testing.assert_allclose(field.velocity(x, y, -4.0, t)[2], 0.0, atol=1e-12)


@pytest.mark.parametrize("depth", DEPTHS)
def test_velocity_is_divergence_free(depth):
    field, h = random_field(depth), 1e-4
    x, y, z, t = random_points(z_min=-1.5)
    du = field.velocity(x + h, y, z, t)[0] - field.velocity(x - h, y, z, t)[0]
    dv = field.velocity(x, y + h, z, t)[1] - field.velocity(x, y - h, z, t)[1]
    dw = field.velocity(x, y, z + h, t)[2] - field.velocity(x, y, z - h, t)[2]
    np.testing.assert_allclose((du + dv + dw) / (2 * h), 0.0, atol=1e-7)


@pytest.mark.parametrize("depth", DEPTHS)
def test_acceleration_is_the_time_derivative_of_velocity(depth):
    field, h = random_field(depth), 1e-5
    x, y, z, t = random_points()
    ahead, behind = field.velocity(x, y, z, t + h), field.velocity(x, y, z, t - h)
    for a, plus, minus in zip(field.acceleration(x, y, z, t), ahead, behind):
        np.testing.assert_allclose(a, (plus - minus) / (2 * h), rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("depth", DEPTHS)
def test_slope_is_the_gradient_of_elevation(depth):
    field, h = random_field(depth), 1e-5
    x, y, _, t = random_points()
    sx, sy = field.slope(x, y, t)
    np.testing.assert_allclose(sx, (field.elevation(x + h, y, t) - field.elevation(x - h, y, t)) / (2 * h),
                               rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(sy, (field.elevation(x, y + h, t) - field.elevation(x, y - h, t)) / (2 * h),
                               rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("depth", DEPTHS)
def test_dynamic_pressure_is_rho_g_eta_at_the_surface_and_decays(depth):
    field = random_field(depth)
    x, y, _, t = random_points()
    np.testing.assert_allclose(field.dynamic_pressure(x, y, 0.0, t), 1000.0 * G * field.elevation(x, y, t),
                               rtol=1e-12, atol=1e-9)
    one = one_component(depth)
    k = float(wavenumber(1.7, depth))
    ratio = one.dynamic_pressure(0.0, 0.0, -1.0, 0.0) / one.dynamic_pressure(0.0, 0.0, 0.0, 0.0)
    expected = math.exp(-k) if depth is None else math.cosh(k * (depth - 1)) / math.cosh(k * depth)
    assert ratio == pytest.approx(expected, rel=1e-12)


def test_kinematics_above_the_mean_level_are_clamped_to_z_zero():
    field = random_field(None)
    x, y, _, t = random_points()
    for above, at in zip(field.velocity(x, y, 0.4, t), field.velocity(x, y, 0.0, t)):
        np.testing.assert_array_equal(above, at)


@pytest.mark.parametrize("depth", DEPTHS)
def test_grid_matches_elevation_and_normals_are_unit_and_follow_the_slope(depth):
    field = random_field(depth)
    xs, ys = np.linspace(-5.0, 5.0, 33), np.linspace(0.0, 8.0, 21)
    grid = field.grid(xs, ys, 12.5)
    assert grid.z.shape == (21, 33) and grid.normals.shape == (21, 33, 3)
    np.testing.assert_array_equal(grid.x[0], xs)
    np.testing.assert_array_equal(grid.y[:, 0], ys)
    np.testing.assert_allclose(grid.z, field.elevation(grid.x, grid.y, 12.5), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(grid.normals, axis=-1), 1.0, rtol=1e-14)
    sx, sy = field.slope(grid.x, grid.y, 12.5)
    np.testing.assert_allclose(-grid.normals[..., 0] / grid.normals[..., 2], sx, atol=1e-12)
    np.testing.assert_allclose(-grid.normals[..., 1] / grid.normals[..., 2], sy, atol=1e-12)


def test_evaluation_broadcasts_and_does_not_depend_on_chunking(monkeypatch):
    field = random_field(None, n=40)
    x, y, t = np.linspace(0, 9, 7)[:, None, None], np.linspace(0, 3, 5)[None, :, None], np.arange(3.0)
    eta = field.elevation(x, y, t)
    assert eta.shape == (7, 5, 3)
    monkeypatch.setattr(field_module, "_CHUNK_PAIRS", 1)
    np.testing.assert_allclose(field.elevation(x, y, t), eta, rtol=0, atol=1e-13)
    assert field.velocity(x, y, -0.5, t)[0].shape == (7, 5, 3)


def test_evaluation_memory_is_bounded_by_chunking():
    field = WaveField.from_spectrum(Spectrum.jonswap(1.0, 4.0), 128, 0)
    x = np.linspace(0.0, 100.0, 200_000)  # 2.6e7 pairs: 200 MB if held at once
    tracemalloc.start()
    field.elevation(x, 0.0, 0.0)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 20e6


@pytest.mark.parametrize("seed", [11, np.random.SeedSequence(11), np.random.SeedSequence(5).spawn(2)[1]])
def test_same_seed_gives_identical_components(seed):
    spectrum = Spectrum.jonswap(1.0, 4.0)
    a, b = WaveField.from_spectrum(spectrum, 32, seed), WaveField.from_spectrum(spectrum, 32, seed)
    for name in ("amplitude", "omega", "wavenumber", "direction", "phase"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    x, y, _, t = random_points()
    np.testing.assert_array_equal(a.elevation(x, y, t), b.elevation(x, y, t))


def test_different_seeds_give_different_fields():
    spectrum = Spectrum.jonswap(1.0, 4.0)
    children = np.random.SeedSequence(5).spawn(2)
    fields = [WaveField.from_spectrum(spectrum, 32, s) for s in (1, 2, *children)]
    x, y, _, t = random_points()
    etas = [f.elevation(x, y, t) for f in fields]
    for i in range(len(etas)):
        for j in range(i):
            assert not np.allclose(etas[i], etas[j])


def test_long_crested_field_is_uniform_across_the_mean_direction():
    field = WaveField.from_spectrum(Spectrum.jonswap(1.0, 4.0, spreading_s=None), 16, 0)
    np.testing.assert_array_equal(field.direction, 0.0)
    np.testing.assert_allclose(field.elevation(3.0, np.linspace(-50, 50, 9), 2.0),
                               field.elevation(3.0, 0.0, 2.0), atol=1e-12)


@pytest.mark.parametrize("depth", DEPTHS)
def test_superposition_adds_elevations_and_kinematics(depth):
    swell = WaveField.from_spectrum(Spectrum.jonswap(1.0, 9.0, spreading_s=30.0), 16, 1, depth=depth)
    chop = WaveField.from_spectrum(Spectrum.pierson_moskowitz(0.3, 2.5, mean_direction=1.0), 16, 2,
                                   depth=depth)
    both = swell + chop
    assert both.n_components == 32
    x, y, z, t = random_points()
    np.testing.assert_allclose(both.elevation(x, y, t), swell.elevation(x, y, t) + chop.elevation(x, y, t),
                               atol=1e-12)
    np.testing.assert_allclose(both.velocity(x, y, z, t)[0],
                               swell.velocity(x, y, z, t)[0] + chop.velocity(x, y, z, t)[0], atol=1e-12)
    three = WaveField.sum(swell, chop, chop)
    np.testing.assert_allclose(three.elevation(x, y, t), both.elevation(x, y, t) + chop.elevation(x, y, t),
                               atol=1e-12)


def test_superposing_fields_of_different_depths_raises():
    with pytest.raises(ValueError, match="depth"):
        one_component(None) + one_component(3.0)


def test_field_arrays_are_read_only():
    field = one_component(None)
    with pytest.raises(ValueError):
        field.amplitude[0] = 1.0


SPEC = Spectrum.jonswap(1.0, 4.0)


@pytest.mark.parametrize("call, name", [
    (lambda: WaveField.from_spectrum(SPEC, 0, 1), "n_components"),
    (lambda: WaveField.from_spectrum(SPEC, 8.5, 1), "n_components"),
    (lambda: WaveField.from_spectrum(SPEC, 8, -1), "seed"),
    (lambda: WaveField.from_spectrum(SPEC, 8, None), "seed"),
    (lambda: WaveField.from_spectrum(SPEC, 8, "abc"), "seed"),
    (lambda: WaveField.from_spectrum(SPEC, 8, 1, f_range=(0.5, 0.2)), "f_range"),
    (lambda: WaveField.from_spectrum(SPEC, 8, 1, depth=0.0), "depth"),
    (lambda: WaveField([1.0, 2.0], [1.0], [0.0], [0.0]), "same length"),
    (lambda: WaveField([-1.0], [1.0], [0.0], [0.0]), "amplitude must be >= 0"),
    (lambda: WaveField([1.0], [0.0], [0.0], [0.0]), "omega must be > 0"),
    (lambda: WaveField(np.ones((2, 2)), np.ones(4), np.zeros(4), np.zeros(4)), "amplitude must be"),
    (lambda: WaveField([1.0], [1.0], [np.nan], [0.0]), "direction"),
    (lambda: WaveField([1.0], [1.0], [0.0], [0.0], rho=0.0), "rho"),
    (lambda: one_component(2.0).velocity(0.0, 0.0, -2.5, 0.0), "z must be"),
    (lambda: one_component(2.0).grid(np.zeros((2, 2)), np.zeros(2), 0.0), "x_coords"),
])
def test_bad_inputs_raise_naming_the_field(call, name):
    with pytest.raises(ValueError, match=name):
        call()
