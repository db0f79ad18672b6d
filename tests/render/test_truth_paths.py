"""The truth's Dr.Jit ray casts (JIT variants) give the NumPy steps' answers (scalar_rgb's):
the first opaque point behind the refracting water, and the right camera's occlusion test."""

import numpy as np
import pytest

from simbench.render import scene_parts
from simbench.render import truth as T
from simbench.render.mitsuba_scene import build_scene
from simbench.render.parts import TRUTH_GRID_M, truth_surface
from simbench.render.stereo_render import integrator_dict
from simbench.scenes.layout import harbor_layout
from simbench.wave import Spectrum, WaveField


@pytest.fixture(scope="module")
def wavy(mi, small_rig):
    if mi.variant().startswith("scalar"):
        pytest.skip("the Dr.Jit paths need a JIT variant")
    wave = WaveField.from_spectrum(Spectrum.jonswap(0.02, 1.5), 32, seed=3)
    layout = harbor_layout(0)
    parts = scene_parts(layout, wave, 0.4, texture_px=128)
    built = build_scene(mi, parts, small_rig, integrator_dict(parts), 1, 0)
    return wave, layout, built


def test_first_opaque_in_drjit_is_the_numpy_one(mi, small_rig, wavy):
    _, _, built = wavy
    p_np, shape_np, water_np, hint_np = T._first_opaque_numpy(mi, built, small_rig, 1.333)
    p_jit, shape_jit, water_jit, hint_jit = T._first_opaque_jit(mi, built, small_rig, 1.333)
    assert water_np.mean() > 0.5  # most rays meet the water first: the refraction is tested
    np.testing.assert_array_equal(water_jit, water_np)
    np.testing.assert_array_equal(shape_jit, shape_np)
    np.testing.assert_array_equal(np.isnan(p_jit), np.isnan(p_np))
    np.testing.assert_array_equal(np.isnan(hint_jit), np.isnan(hint_np))
    ok = np.isfinite(p_np).all(-1)
    # float32 ray directions built in Dr.Jit vs float64 ones rounded: <= 1 mm at grazing rays
    # tens of metres away, micrometres for nearly all
    err = np.linalg.norm(p_jit[ok] - p_np[ok], axis=-1)
    assert np.quantile(err, 0.99) < 1e-5 and err.max() < 1e-3
    hit = water_np
    assert np.quantile(np.abs(hint_jit[hit] - hint_np[hit]), 0.99) < 1e-5


def test_right_camera_occlusion_in_drjit_is_the_numpy_one(mi, small_rig, wavy):
    wave, layout, built = wavy
    p, _, under, hint = T._first_opaque_jit(mi, built, small_rig, 1.333)
    surface = truth_surface(wave, 0.4, layout.extent, TRUTH_GRID_M)
    app, _, q = T.apparent_point_and_crossing(p, small_rig, 1.333, surface, left_hint=hint)
    ok = np.isfinite(app).all(-1) & np.isfinite(q).all(-1)
    a = T._right_sees_numpy(mi, built, small_rig, p[ok], under[ok], q[ok])
    b = T._right_sees_jit(mi, built, small_rig, p[ok], under[ok], q[ok])
    assert 0 < (~a).sum() < 0.5 * len(a)  # some paths are blocked (the pillars, the hull)
    np.testing.assert_array_equal(b, a)


def test_no_point_to_test_is_no_point_seen(mi, small_rig, wavy):
    """A frame whose truth has no candidate pixel left (found by a 60 s dataset): the
    occlusion test answers an empty mask instead of failing."""
    _, _, built = wavy
    none = np.zeros((0, 3))
    out = T._right_sees(mi, built, small_rig, none, np.zeros(0, bool), none)
    assert out.shape == (0,) and out.dtype == bool
