"""Radiation coefficients: the shipped file, sanity bounds, interpolation, disk cache, capytaine agreement."""

import json
import math

import numpy as np
import pytest

from simbench.scenes import Hull, HydroCoefficients, hydro_coefficients
from simbench.scenes import bem

RHO = 1000.0


@pytest.fixture(scope="module")
def shipped():
    return bem.default_coefficients()


def heave_added_mass(coefficients, f_hz):
    return coefficients.at(2 * np.pi * f_hz)[0][0]


def test_shipped_file_covers_the_default_frequencies(shipped):
    assert np.allclose(shipped.omegas, bem.DEFAULT_OMEGAS)
    assert shipped.added_mass.shape == shipped.damping.shape == (3, bem.DEFAULT_OMEGAS.size)
    assert shipped.mesh_resolution == bem.mesh_resolution(Hull()) == (40, 26, 5)
    assert shipped.water_depth is None


def test_default_hull_needs_no_bem_solve(shipped, monkeypatch):
    monkeypatch.setattr(bem, "solve", lambda *a: pytest.fail("solved instead of reading the shipped file"))
    assert hydro_coefficients() is shipped


@pytest.mark.parametrize("f_hz, findings_kg", [(0.5, 108.0), (1.0, 67.0), (1.4, 60.0), (2.0, 63.0),
                                               (3.0, 72.0)])
def test_heave_added_mass_matches_the_prototype(shipped, f_hz, findings_kg):
    """FINDINGS: 108 / 67 / 60 / 63 / 72 kg at 0.5 / 1 / 1.4 / 2 / 3 Hz (24x16x6 panels, no lid)."""
    assert heave_added_mass(shipped, f_hz) == pytest.approx(findings_kg, rel=0.05)
    assert 55.0 < heave_added_mass(shipped, f_hz) < 115.0


def test_high_frequency_heave_added_mass_is_near_the_flat_plate_limit(shipped):
    """omega -> inf: half the infinite-fluid added mass of the waterplane as a flat plate.
    A disc of the same area: (1/2)(8/3) rho a^3 = 66.7 kg; the 0.82 x 0.52 plate (C_A ~ 0.71 on
    rho pi/4 W^2 L, DNV-RP-C205): 61.8 kg. The draft adds a few percent."""
    a = math.sqrt(Hull().waterplane_area / math.pi)
    disc = 0.5 * 8.0 / 3.0 * RHO * a**3
    plate = 0.5 * 0.71 * RHO * math.pi / 4 * 0.52**2 * 0.82
    assert 0.9 * plate < heave_added_mass(shipped, 3.0) < 1.2 * disc


def test_damping_is_positive_and_heave_damping_peaks_near_1_hz(shipped):
    assert np.all(shipped.damping >= -1e-9) and np.all(shipped.added_mass > 0)
    f_peak = shipped.omegas[np.argmax(shipped.damping[0])] / (2 * np.pi)
    assert 0.8 <= f_peak <= 1.2


def test_at_interpolates_linearly_and_holds_the_ends(shipped):
    w = shipped.omegas
    added, damping = shipped.at(w[3])
    assert np.allclose(added, shipped.added_mass[:, 3]) and np.allclose(damping, shipped.damping[:, 3])
    mid, _ = shipped.at(0.5 * (w[3] + w[4]))
    assert np.allclose(mid, 0.5 * (shipped.added_mass[:, 3] + shipped.added_mass[:, 4]))
    low, _ = shipped.at(0.1 * w[0])
    assert np.allclose(low, shipped.added_mass[:, 0])
    per_dof, _ = shipped.at([w[1], w[2], w[3]])
    assert np.allclose(per_dof, shipped.added_mass[[0, 1, 2], [1, 2, 3]])


def test_cache_key_changes_with_what_the_coefficients_depend_on():
    hull, w, res = Hull(), bem.DEFAULT_OMEGAS, (40, 26, 5)
    key = bem.cache_key(hull, w, res)
    assert key == bem.cache_key(Hull(height_m=0.3), w, res)  # the dry hull does not matter
    others = [bem.cache_key(Hull(draft_m=0.07), w, res), bem.cache_key(hull, w[:-1], res),
              bem.cache_key(hull, w, (20, 13, 3)), bem.cache_key(hull, w, res, water_depth=0.4)]
    assert len({key, *others}) == 5


def test_solved_coefficients_are_cached_atomically(tmp_path, monkeypatch):
    monkeypatch.setenv("SIMBENCH_CACHE", str(tmp_path))
    calls = []

    def fake_solve(hull, omegas, depth, resolution):
        calls.append(resolution)
        ones = np.ones((3, omegas.size))
        return HydroCoefficients(omegas, ones, 0 * ones, depth, resolution)

    monkeypatch.setattr(bem, "solve", fake_solve)
    hull, omegas = Hull(length_m=1.0), [2.0, 4.0]
    first = hydro_coefficients(hull, omegas)
    second = hydro_coefficients(hull, omegas)
    assert len(calls) == 1 and np.array_equal(first.added_mass, second.added_mass)
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == [f"bem_{bem.cache_key(hull, np.array(omegas), bem.mesh_resolution(hull))}.json"]
    assert json.loads((tmp_path / files[0]).read_text())["omegas"] == omegas


@pytest.mark.parametrize("kwargs, field", [({"omegas": [2.0, 1.0]}, "omegas"), ({"omegas": [0.0]}, "omegas"),
                                           ({"water_depth": 0.01}, "water_depth")])
def test_invalid_requests_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        hydro_coefficients(Hull(), **kwargs)


def test_capytaine_recomputes_the_shipped_values(shipped):
    pytest.importorskip("capytaine")
    idx = [3, 8, 18]  # 0.5, 1.0, 2.0 Hz
    fresh = bem.solve(Hull(), shipped.omegas[idx], None, shipped.mesh_resolution)
    assert np.allclose(fresh.added_mass, shipped.added_mass[:, idx], rtol=1e-6)
    assert np.allclose(fresh.damping, shipped.damping[:, idx], rtol=1e-6, atol=1e-9)
