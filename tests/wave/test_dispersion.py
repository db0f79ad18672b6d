"""Dispersion relation omega^2 = g k tanh(k d) and the speeds derived from it."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from simbench.wave import G, group_speed, phase_speed, wavenumber

omegas = st.floats(1e-3, 40.0)
depths = st.floats(1e-2, 1e4)


@settings(max_examples=300, deadline=None)
@given(omega=omegas, depth=depths)
def test_wavenumber_satisfies_the_dispersion_relation(omega, depth):
    k = wavenumber(omega, depth)
    assert G * k * math.tanh(k * depth) == pytest.approx(omega**2, rel=1e-12)


@settings(max_examples=50, deadline=None)
@given(omega=st.lists(omegas, min_size=1, max_size=40), depth=depths)
def test_wavenumber_is_vectorized(omega, depth):
    w = np.array(omega)
    k = wavenumber(w, depth)
    assert k.shape == w.shape
    np.testing.assert_allclose(G * k * np.tanh(k * depth), w**2, rtol=1e-12)


def test_wavenumber_broadcasts_omega_against_depth():
    k = wavenumber(np.array([0.5, 1.0, 2.0])[:, None], np.array([1.0, 10.0, np.inf]))
    assert k.shape == (3, 3)
    np.testing.assert_allclose(k[:, 2], np.array([0.5, 1.0, 2.0]) ** 2 / G, rtol=0)


def test_deep_water_limit_is_omega_squared_over_g():
    w = np.linspace(0.1, 10.0, 50)
    np.testing.assert_array_equal(wavenumber(w), w**2 / G)
    np.testing.assert_array_equal(wavenumber(w, math.inf), w**2 / G)
    np.testing.assert_allclose(wavenumber(w[10:], 200.0), w[10:] ** 2 / G, rtol=1e-12)
    np.testing.assert_allclose(group_speed(w), 0.5 * G / w, rtol=1e-14)


@pytest.mark.parametrize("depth", [0.05, 0.5, 3.0])
def test_shallow_water_limit_is_sqrt_g_d(depth):
    w = 1e-3 * math.sqrt(G / depth)  # k d ~ 1e-3
    for speed in (phase_speed(w, depth), group_speed(w, depth)):
        assert speed == pytest.approx(math.sqrt(G * depth), rel=1e-6)


@pytest.mark.parametrize("depth", [None, 0.8, 5.0])
def test_group_speed_is_d_omega_d_k(depth):
    w = np.linspace(0.5, 6.0, 12)
    h = 1e-6
    dk = wavenumber(w + h, depth) - wavenumber(w - h, depth)
    np.testing.assert_allclose(group_speed(w, depth), 2 * h / dk, rtol=1e-7)


def test_zero_frequency_has_zero_wavenumber():
    assert wavenumber(0.0, 2.0) == 0.0
    assert phase_speed(0.0, 2.0) == pytest.approx(math.sqrt(G * 2.0))


@pytest.mark.parametrize("omega, depth, name", [
    (-1.0, None, "omega"), (float("nan"), 1.0, "omega"),
    (1.0, 0.0, "depth"), (1.0, -3.0, "depth"), (1.0, np.array([1.0, -1.0]), "depth"),
])
def test_bad_inputs_raise_naming_the_field(omega, depth, name):
    with pytest.raises(ValueError, match=f"{name} must be"):
        wavenumber(omega, depth)
