"""Hull: USV-G mass properties, hydrostatics, natural periods, surface patches, validation."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from simbench.scenes import Hull
from simbench.wave import G

RHO = 1000.0


def test_default_hull_is_usv_g_from_table_i():
    hull = Hull()
    assert (hull.length_m, hull.width_m, hull.height_m, hull.draft_m) == (0.82, 0.52, 0.23, 0.065)
    assert hull.mass == pytest.approx(27.716, abs=1e-9)  # rho L W T, box hull
    assert hull.displaced_volume * RHO == pytest.approx(hull.mass, rel=1e-15)


def test_inertia_is_a_uniform_box_about_its_centre_of_gravity():
    hull = Hull()
    m, (lx, ly, lz) = hull.mass, (0.82, 0.52, 0.23)
    assert np.allclose(hull.inertia, m / 12 * np.array([ly**2 + lz**2, lx**2 + lz**2, lx**2 + ly**2]))
    assert np.allclose(hull.center_of_gravity, [0.0, 0.0, 0.23 / 2 - 0.065])
    assert np.allclose(hull.center_of_buoyancy, [0.0, 0.0, -0.065 / 2])


def test_waterplane_metacentric_heights_and_stiffness():
    hull = Hull()
    i_roll, i_pitch = hull.waterplane_moments
    assert hull.waterplane_area == pytest.approx(0.82 * 0.52)
    assert i_roll == pytest.approx(0.82 * 0.52**3 / 12) and i_pitch == pytest.approx(0.52 * 0.82**3 / 12)
    gm_roll, gm_pitch = hull.metacentric_heights
    # KB + BM - KG, wall-sided: BM = W^2 / (12 T), L^2 / (12 T); KG = H / 2
    assert gm_roll == pytest.approx(0.065 / 2 + 0.52**2 / (12 * 0.065) - 0.23 / 2)
    assert gm_pitch == pytest.approx(0.065 / 2 + 0.82**2 / (12 * 0.065) - 0.23 / 2)
    c33, c44, c55 = hull.stiffness
    assert c33 == pytest.approx(RHO * G * 0.82 * 0.52)
    assert c44 == pytest.approx(hull.mass * G * gm_roll) and c55 == pytest.approx(hull.mass * G * gm_pitch)


def test_natural_periods_follow_the_hydrostatic_formula():
    hull = Hull()
    added = np.array([60.0, 0.7, 2.3])
    expected = 2 * np.pi * np.sqrt((hull.rigid_inertia + added) / hull.stiffness)
    assert np.allclose(hull.natural_periods(added), expected, rtol=1e-15)
    assert hull.natural_periods()[0] == pytest.approx(2 * np.pi * math.sqrt(0.065 / G))  # 2 pi sqrt(T / g)


def test_lower_centre_of_gravity_raises_gm():
    low, default = Hull(cog_height_m=0.05), Hull()
    assert all(a > b for a, b in zip(low.metacentric_heights, default.metacentric_heights))
    assert low.mass == default.mass


@pytest.mark.parametrize("kwargs, field", [
    ({"length_m": 0.0}, "length_m"), ({"width_m": -1.0}, "width_m"), ({"rho": math.nan}, "rho"),
    ({"draft_m": 0.3}, "draft_m"), ({"cog_height_m": 0.5}, "cog_height_m"), ({"g": math.inf}, "g"),
])
def test_invalid_hull_names_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        Hull(**kwargs)


def test_natural_periods_rejects_negative_added_mass():
    with pytest.raises(ValueError, match="added"):
        Hull().natural_periods([-1.0, 0.0, 0.0])


@settings(max_examples=25, deadline=None)
@given(nx=st.integers(1, 20), ny=st.integers(1, 20))
def test_patches_tile_the_wetted_box(nx, ny):
    hull = Hull()
    bottom, strips, patches = hull.bottom_patches(nx, ny), hull.side_strips(nx, ny), hull.patches(nx, ny)
    assert bottom.areas.sum() == pytest.approx(hull.waterplane_area)
    assert strips.widths.sum() == pytest.approx(2 * (hull.length_m + hull.width_m))
    assert len(strips.widths) == 2 * (nx + ny) and strips.length == hull.height_m
    assert patches.areas.sum() == pytest.approx(hull.waterplane_area + 2 * (0.82 + 0.52) * 0.065)
    assert np.allclose(np.linalg.norm(patches.normals, axis=1), 1.0)
    centre = np.array([0.0, 0.0, -hull.draft_m / 2])  # centroid of the wetted box
    assert np.all(np.sum((patches.centroids - centre) * patches.normals, axis=1) > 0)  # outward
    assert np.allclose(bottom.centroids[:, 2], -hull.draft_m)
    assert np.allclose(bottom.centroids[:, :2].mean(axis=0), 0.0)


def test_grid_rejects_bad_counts():
    with pytest.raises(ValueError, match="nx"):
        Hull().grid(0, 4)


def test_still_water_wrench_at_rest_is_the_weight_upward():
    hull = Hull()
    assert hull.still_water_wrench(0.0, (0.0, 0.0, 1.0)) == pytest.approx(
        [0.0, 0.0, hull.mass * hull.g, 0.0, 0.0, 0.0], abs=1e-9)


def test_still_water_wrench_is_buoyancy_through_the_wedge_centroid():
    """Heeled by phi about x, sunk by dz: V = L W (T - dz / cos phi) ... checked against a fine column sum."""
    hull, phi, dz = Hull(), 0.08, -0.005
    rz = (0.0, -math.sin(phi), math.cos(phi))  # world z of the body axes after a roll phi
    wrench = hull.still_water_wrench(dz, rz)
    v = (np.arange(4000) + 0.5) / 4000 * hull.width_m - hull.width_m / 2
    height = (rz[2] * hull.draft_m - dz - rz[1] * v) / rz[2]  # wet column above the keel
    volume = hull.length_m * np.sum(height) * (hull.width_m / 4000)
    assert wrench[2] / rz[2] == pytest.approx(RHO * G * volume, rel=1e-9)
    centroid_v = np.sum(v * height) / np.sum(height)
    centroid_w = np.sum(0.5 * height**2 - hull.draft_m * height) / np.sum(height)
    moment_x = RHO * G * volume * (centroid_v * rz[2] - centroid_w * rz[1])
    assert wrench[3] == pytest.approx(moment_x, rel=1e-6)


def test_still_water_wrench_declines_when_the_keel_leaves_the_water():
    assert Hull().still_water_wrench(0.0, (0.0, -math.sin(0.3), math.cos(0.3))) is None
    assert Hull().still_water_wrench(0.2, (0.0, 0.0, 1.0)) is None
