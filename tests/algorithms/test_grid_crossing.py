"""The compiled height-field crossing gives the NumPy path's answers: random seas, points in
and beyond the grid (edge values held), points it must leave NaN; and it is a Fermat path."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from simbench.algorithms import exact_flat, fermat
from simbench.algorithms.surface import GridSurface

pytestmark = pytest.mark.skipif(not exact_flat.AVAILABLE, reason="numba not installed")


def _sea(seed, amp, spacing=0.02):
    """A GridSurface of a few sines over x in [-0.5, 3], y in [-2, 2] (m)."""
    rng = np.random.default_rng(seed)
    xs, ys = np.arange(-0.5, 3.0, spacing), np.arange(-2.0, 2.0, spacing)
    x, y = np.meshgrid(xs, ys)
    z, sx, sy = np.zeros_like(x), np.zeros_like(x), np.zeros_like(x)
    for _ in range(4):
        kx, ky, ph = rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(0, 2 * np.pi)
        a = amp * rng.uniform(0.3, 1.0)
        z += a * np.sin(kx * x + ky * y + ph)
        sx += a * kx * np.cos(kx * x + ky * y + ph)
        sy += a * ky * np.cos(kx * x + ky * y + ph)
    return GridSurface(xs[0], ys[0], spacing, spacing, z, sx, sy)


def _both(monkeypatch, c, s, surface):
    fast = fermat.surface_crossing(c, s, 1.333, surface)
    monkeypatch.setattr(exact_flat, "AVAILABLE", False)
    slow = fermat.surface_crossing(c, s, 1.333, surface)
    monkeypatch.setattr(exact_flat, "AVAILABLE", True)
    return fast, slow


@example(seed=75, amp=0.01953125, h=0.25)  # 10 % of the points lost: CI once failed on 0.9
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), amp=st.floats(0.0, 0.02), h=st.floats(0.04, 0.5))
def test_the_kernel_gives_the_numpy_crossings(seed, amp, h):
    import _pytest.monkeypatch

    rng = np.random.default_rng(seed)
    s = np.column_stack([rng.uniform(-1.0, 4.0, 400), rng.uniform(-3, 3, 400),
                         rng.uniform(-0.6, -0.03, 400)])  # some beyond the grid's edges
    mp = _pytest.monkeypatch.MonkeyPatch()
    try:
        fast, slow = _both(mp, np.array([0.1, 0.2, h]), s, _sea(seed, amp))
    finally:
        mp.undo()
    ok = np.isfinite(slow).all(-1)
    assert np.isfinite(fast[ok]).all()  # the kernel never loses a crossing NumPy finds
    # most points have a crossing (the rest lie beyond the grid, above the water or behind a
    # crest): the comparison is over enough of them to mean something
    assert ok.mean() > 0.6
    np.testing.assert_allclose(fast[ok], slow[ok], atol=1e-12, rtol=0)


def test_the_crossing_is_a_stationary_path_and_odd_points_stay_nan(monkeypatch):
    surface = _sea(3, 0.01, spacing=0.004)
    c = np.array([0.0, 0.0, 0.085])
    s = np.array([[1.0, 0.3, -0.2], [0.5, -0.4, -0.05], [np.nan, 0.0, -0.1], [0.0, 0.0, -0.3]])
    fast, slow = _both(monkeypatch, c, s, surface)
    np.testing.assert_array_equal(np.isnan(fast), np.isnan(slow))

    assert np.isnan(fast[2]).all() and np.isfinite(fast[[0, 1, 3]]).all()
    for q, p in zip(fast[[0, 1, 3]], s[[0, 1, 3]]):
        assert q[2] == pytest.approx(float(surface.elevation(q[0], q[1])), abs=1e-12)
        # Fermat: the path length does not change to first order when Q moves on the surface
        # (to the bilinear grid's accuracy: its slopes are the analytic ones at the nodes, not
        # the differences of its elevations); 2 cm away it does
        def length(dx, dy):
            x, y = q[0] + dx, q[1] + dy
            z = float(surface.elevation(x, y))
            return np.linalg.norm([x - c[0], y - c[1], z - c[2]]) + 1.333 * np.linalg.norm(
                [p[0] - x, p[1] - y, p[2] - z])
        e = 1e-6
        assert abs(length(e, 0) - length(-e, 0)) / (2 * e) < 2e-3
        assert abs(length(0, e) - length(0, -e)) / (2 * e) < 2e-3
        off = 0.02
        assert abs(length(off + e, 0) - length(off - e, 0)) / (2 * e) > 1e-2


@pytest.mark.parametrize("seed, amp, h, index", [
    (1615371034, 0.014400222384094339, 0.10113676481157832, 36),
    (1226465272, 0.01641649072644851, 0.14898465684695625, 77)])
def test_points_where_the_kernel_wandered_off_get_the_numpy_crossing(monkeypatch, seed, amp, h, index):
    """Two cases found by hypothesis (and mutmut's reruns): the compiled Newton alone gave NaN
    where NumPy's converges; the fallback gives NumPy's answer."""
    rng = np.random.default_rng(seed)
    s = np.column_stack([rng.uniform(-1.0, 4.0, 400), rng.uniform(-3, 3, 400),
                         rng.uniform(-0.6, -0.03, 400)])
    fast, slow = _both(monkeypatch, np.array([0.1, 0.2, h]), s, _sea(seed, amp))
    assert np.isfinite(slow[index]).all()
    np.testing.assert_allclose(fast[index], slow[index], atol=1e-12, rtol=0)


def _rig(h):
    from simbench.algorithms.camera import StereoRig

    return StereoRig.d435i(h, np.radians(25), resolution=(212, 120))


def _points(seed, n=400):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(0.05, 3.0, n), rng.uniform(-1.5, 1.5, n),
                            rng.uniform(-0.6, 0.05, n)])  # some above the water


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), amp=st.floats(0.0, 0.02), h=st.floats(0.06, 0.5))
def test_the_fused_forward_model_gives_the_numpy_one(seed, amp, h):
    """``grid_crossing.apparent_and_crossing`` (warm starts, quadratic stop) against
    ``refraction.apparent_point_and_crossing``'s NumPy path (flat starts, Newton to 1e-10):
    the same apparent points, vertical disparities and right crossings to 1e-9 where both
    find them; a different stationary path (both legal) on at most 1 % of the points."""
    import _pytest.monkeypatch

    from simbench.algorithms import grid_crossing, refraction

    rig, surface, s = _rig(h), _sea(seed, amp), _points(seed)
    fast = grid_crossing.apparent_and_crossing(s, rig, 1.333, surface)
    mp = _pytest.monkeypatch.MonkeyPatch()
    try:
        mp.setattr(exact_flat, "AVAILABLE", False)
        slow = refraction.apparent_point_and_crossing(s, rig, 1.333, surface)
    finally:
        mp.undo()
    both = np.isfinite(fast[0]).all(-1) & np.isfinite(slow[0]).all(-1)
    assert both.sum() >= 0.98 * np.isfinite(slow[0]).all(-1).sum()
    assert both.mean() > 0.5
    same = (np.abs(fast[0] - slow[0]).max(-1) < 1e-9) & (np.abs(fast[1] - slow[1]) < 1e-6) & (
        np.abs(fast[2] - slow[2]).max(-1) < 1e-9)
    assert same[both].mean() >= 0.99
    above = s[:, 2] >= surface.elevation(s[:, 0], s[:, 1])
    np.testing.assert_array_equal(fast[2][above], s[above])  # above water: the point itself
    np.testing.assert_array_equal(fast[1][above & both], 0.0)


def test_the_left_hint_is_where_newton_starts():
    """A hint near one crossing gives that crossing (to 1e-12); a hint far off (NaN, or one
    Newton cannot converge from) falls back to the flat-water start."""
    from simbench.algorithms import grid_crossing

    rig, surface = _rig(0.085), _sea(5, 0.01)
    s = _points(5)
    s[:, 2] = np.minimum(s[:, 2], -0.05)
    cold = grid_crossing.apparent_and_crossing(s, rig, 1.333, surface)
    ql = grid_crossing.grid_crossings(rig.left.center, s, 1.333, surface)
    ok = np.isfinite(ql).all(-1) & np.isfinite(cold[0]).all(-1)
    rng = np.random.default_rng(0)
    hint = ql[:, :2] + rng.normal(0, 1e-3, (len(s), 2))
    warm = grid_crossing.apparent_and_crossing(s, rig, 1.333, surface, hint)
    np.testing.assert_allclose(warm[0][ok], cold[0][ok], atol=1e-9, rtol=0)
    junk = np.full((len(s), 2), np.nan)
    junk[::2] = 1e6  # far outside the grid
    odd = grid_crossing.apparent_and_crossing(s, rig, 1.333, surface, junk)
    np.testing.assert_allclose(odd[0][ok], cold[0][ok], atol=1e-9, rtol=0)


def test_the_moved_start_is_first_order_in_the_camera_shift():
    """``_moved_start``: the crossing for a camera moved by e is predicted with an error of
    order e^2 (halving e quarters it), far closer than not moving it at all."""
    from simbench.algorithms import grid_crossing as G

    surface, c = _sea(2, 0.008, spacing=0.005), np.array([0.1, 0.2, 0.12])
    grid, (z, gx, gy) = G._grid(surface), G._fields(surface)
    s = (1.2, 0.4, -0.3)
    fx, fy = G._start(c, *s, 1.333)
    q = G._newton(fx, fy, c, *s, 1.333, grid, z, gx, gy, 0.0)
    errors = []
    for e in (0.02, 0.01):
        c2 = c + e * np.array([0.6, -0.8, 0.0])
        true = G.grid_crossings(c2, np.array(s), 1.333, surface)
        guess = G._moved_start(q, c, c2, grid, gx, gy)
        errors.append(np.hypot(guess[0] - true[0], guess[1] - true[1]))
        assert errors[-1] < 0.1 * np.hypot(q[0] - true[0], q[1] - true[1])
    assert 2.5 < errors[0] / errors[1] < 6.0
