"""Spectrum: normalisation, peak, shape, moments, spreading and validation."""

import math

import numpy as np
import pytest
from scipy import integrate

from simbench.wave import Spectrum

SPECTRA = [
    Spectrum.pierson_moskowitz(1.0, 4.0),
    Spectrum.jonswap(0.3, 2.5),
    Spectrum.jonswap(2.0, 9.0, gamma=7.0),
    Spectrum.jonswap(0.05, 1.2, gamma=1.5, spreading_s=None),
]


def pm_closed_form(f, hs, tp):
    fp = 1.0 / tp
    return 5.0 / 16.0 * hs**2 * fp**4 * f**-5.0 * np.exp(-1.25 * (fp / f) ** 4)


@pytest.mark.parametrize("spectrum", SPECTRA, ids=repr)
def test_zeroth_moment_is_hs_squared_over_16(spectrum):
    assert spectrum.moment(0) == pytest.approx(spectrum.hs**2 / 16.0, rel=1e-6)


@pytest.mark.parametrize("spectrum", SPECTRA, ids=repr)
def test_density_peaks_at_one_over_tp(spectrum):
    fp = 1.0 / spectrum.tp
    f = fp * np.linspace(0.5, 2.0, 30001)
    assert f[np.argmax(spectrum.density(f))] == pytest.approx(fp, rel=1e-4)
    assert spectrum.density(fp) > spectrum.density(fp * np.array([1 - 1e-3, 1 + 1e-3])).max()


def test_jonswap_with_gamma_one_is_the_pierson_moskowitz_closed_form():
    f = np.linspace(0.05, 3.0, 500)
    jonswap = Spectrum.jonswap(1.7, 5.0, gamma=1.0).density(f)
    np.testing.assert_allclose(jonswap, Spectrum.pierson_moskowitz(1.7, 5.0).density(f), rtol=1e-14)
    np.testing.assert_allclose(jonswap, pm_closed_form(f, 1.7, 5.0), rtol=1e-9)


@pytest.mark.parametrize("side, sigma", [(-1.0, 0.07), (1.0, 0.09)])
def test_jonswap_peak_enhancement_uses_sigma_either_side(side, sigma):
    gamma, fp = 3.3, 1.0 / 6.0
    js, pm = Spectrum.jonswap(1.0, 6.0, gamma), Spectrum.pierson_moskowitz(1.0, 6.0)
    f = fp * (1.0 + side * sigma)  # one sigma away: enhancement gamma^exp(-1/2)
    ratio = (js.density(f) / pm.density(f)) / (js.density(fp) / pm.density(fp))
    assert ratio == pytest.approx(gamma ** (math.exp(-0.5) - 1.0), rel=1e-12)


def test_density_is_vectorized_and_zero_at_non_positive_frequency():
    spectrum = Spectrum.jonswap(1.0, 4.0)
    f = np.array([[-1.0, 0.0], [0.25, 1.0]])
    s = spectrum.density(f)
    assert s.shape == (2, 2) and s[0, 0] == 0.0 and s[0, 1] == 0.0 and np.all(s[1] > 0)


@pytest.mark.parametrize("k, band", [(1, (0.0, math.inf)), (2, (0.0, math.inf)), (4, (0.1, 1.2))])
def test_moment_matches_direct_quadrature(k, band):
    spectrum, fp = Spectrum.jonswap(1.0, 4.0), 0.25
    def integrand(f):
        return f**k * spectrum.density(f)
    pieces = [(band[0], fp), (fp, band[1])]  # split at the peak, where the shape kinks
    expected = sum(integrate.quad(integrand, lo, hi, epsrel=1e-12, limit=500)[0] for lo, hi in pieces)
    assert spectrum.moment(k, *band) == pytest.approx(expected, rel=1e-9)


def test_moment_of_order_four_needs_a_finite_band():
    with pytest.raises(ValueError, match="f_max"):
        Spectrum.jonswap(1.0, 4.0).moment(4)


def test_band_energy_partitions_the_band_moment():
    spectrum = Spectrum.jonswap(1.0, 4.0)
    edges = np.linspace(0.1, 1.0, 66)
    energy = spectrum.band_energy(edges)
    assert energy.shape == (65,) and np.all(energy > 0)
    assert energy.sum() == pytest.approx(spectrum.moment(0, 0.1, 1.0), rel=1e-12)
    peak_bin = np.searchsorted(edges, 0.25) - 1  # the bin holding the peak, where the shape kinks
    assert energy[peak_bin] == pytest.approx(spectrum.moment(0, *edges[peak_bin:peak_bin + 2]), rel=1e-12)


@pytest.mark.parametrize("s", [0.0, 1.0, 10.0, 75.0, 400.0])
def test_spreading_integrates_to_one_and_peaks_at_the_mean_direction(s):
    spectrum = Spectrum.jonswap(1.0, 4.0, spreading_s=s, mean_direction=0.7)
    total = integrate.quad(spectrum.spreading, 0.7 - math.pi, 0.7 + math.pi, points=[0.7],
                           epsrel=1e-12)[0]
    assert total == pytest.approx(1.0, rel=1e-9)
    assert spectrum.spreading(0.7) >= spectrum.spreading(np.linspace(-3, 3, 101)).max()


@pytest.mark.parametrize("s", [0.0, 2.0, 15.0])
def test_sampled_directions_follow_the_spreading(s):
    spectrum = Spectrum.jonswap(1.0, 4.0, spreading_s=s, mean_direction=-0.4)
    theta = spectrum.sample_directions(np.random.default_rng(0), 200_000)
    # For cos-2s spreading E[cos(theta - theta0)] = s / (s + 1).
    assert np.mean(np.cos(theta + 0.4)) == pytest.approx(s / (s + 1.0), abs=0.01)
    assert np.mean(np.sin(theta + 0.4)) == pytest.approx(0.0, abs=0.01)


@pytest.mark.parametrize("s", [None, math.inf])
def test_long_crested_sea_has_one_direction(s):
    spectrum = Spectrum.jonswap(1.0, 4.0, spreading_s=s, mean_direction=1.1)
    assert spectrum.long_crested
    np.testing.assert_array_equal(spectrum.sample_directions(np.random.default_rng(1), 5), 1.1)
    with pytest.raises(ValueError, match="spreading_s"):
        spectrum.spreading(1.1)


@pytest.mark.parametrize("kwargs, message", [
    (dict(hs=-1.0, tp=4.0), "hs must be > 0 m, got -1.0"),
    (dict(hs=0.0, tp=4.0), "hs must be > 0 m"),
    (dict(hs=float("nan"), tp=4.0), "hs must be > 0 m"),
    (dict(hs=1.0, tp=0.0), "tp must be > 0 s, got 0.0"),
    (dict(hs=1.0, tp=4.0, gamma=0.9), "gamma must be >= 1, got 0.9"),
    (dict(hs=1.0, tp=4.0, spreading_s=-2.0), "spreading_s must be >= 0"),
    (dict(hs=1.0, tp=4.0, mean_direction=math.inf), "mean_direction must be"),
])
def test_bad_parameters_raise_naming_the_field(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Spectrum.jonswap(**kwargs)


def test_spectrum_is_frozen():
    spectrum = Spectrum.jonswap(1.0, 4.0)
    with pytest.raises(AttributeError):
        spectrum.hs = 2.0
