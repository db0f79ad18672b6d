"""Value-level checks of refraction, Fermat crossings and the depth methods: Eq. 10 against a
hand computation, broadcasting of h and beta, the zero-disparity (point at infinity) case, a
raised or tilted water surface, numerically hard crossings, and the NumPy fallback of the exact
inverse on flat water."""

import math

import numpy as np
import pytest

from simbench.algorithms import N_WATER, depth_methods, exact_flat, refraction
from simbench.algorithms.camera import StereoRig, from_paper_frame, to_paper_frame
from simbench.algorithms.fermat import flat_crossing_distance, surface_crossing
from simbench.algorithms.refraction import apparent_point, rectify_depth, rectify_exact
from simbench.algorithms.surface import FlatSurface, intersect_ray, normals, refract


def eq10_by_hand(x, y, z, h, beta, n=1.33):
    """Eq. 10 as the docstring reads it: Eq. 2-5 with r -> r - h sin(beta),
    H = h + z -> h cos(beta) + z, through the angles (tan(theta) = r / H, Snell)."""
    r = math.hypot(x, y) - h * math.sin(beta)
    H = h * math.cos(beta) + z
    theta = math.atan(r / H)
    phi = math.asin(math.sin(theta) / n)
    return z * math.tan(theta) / math.tan(phi)


# --- Eq. 10 -----------------------------------------------------------------------------------


def test_eq10_with_a_known_beta_against_the_hand_computed_value():
    # r = 0.5 m, z' = 5 cm, h = 10 cm, beta = 0.2 rad:
    # r' = 0.5 - 0.1 sin 0.2 = 0.480133, H' = 0.1 cos 0.2 + 0.05 = 0.148007,
    # z = z' sqrt(n^2 H'^2 + (n^2 - 1) r'^2) / H' = 0.1570066 m (Eq. 5 alone: 0.1605633 m)
    got = rectify_depth(0.3, 0.4, 0.05, 0.1, beta=0.2)
    assert got == pytest.approx(0.1570066, abs=1e-7)
    assert got == pytest.approx(eq10_by_hand(0.3, 0.4, 0.05, 0.1, 0.2), rel=1e-12)
    assert rectify_depth(0.3, 0.4, 0.05, 0.1) == pytest.approx(0.1605633, abs=1e-7)


@pytest.mark.parametrize("beta", [-0.3, -0.05, 0.05, 0.2, 1.0])
@pytest.mark.parametrize("x, y, z, h", [(0.3, 0.4, 0.05, 0.1), (1.2, -0.5, 0.2, 0.085),
                                        (0.05, 0.0, 0.4, 0.3)])
def test_eq10_matches_the_angle_form_for_any_beta(x, y, z, h, beta):
    want = eq10_by_hand(x, y, z, h, beta)
    assert rectify_depth(x, y, z, h, beta=beta) == pytest.approx(want, rel=1e-11)
    assert rectify_depth(x, y, z, h, beta=beta, n_water=1.5) == pytest.approx(
        eq10_by_hand(x, y, z, h, beta, 1.5), rel=1e-11)


def test_eq10_beta_and_h_broadcast_like_the_other_inputs():
    x = np.array([[0.3], [0.9]])                 # (2, 1)
    beta = np.array([0.0, 0.1, -0.2])            # (3,)
    h = np.array([0.08, 0.1, 0.2])               # (3,)
    got = rectify_depth(x, 0.1, 0.05, 0.1, beta=beta)
    assert got.shape == (2, 3)
    want = [[eq10_by_hand(xi, 0.1, 0.05, 0.1, b) for b in beta] for xi in x[:, 0]]
    np.testing.assert_allclose(got, want, rtol=1e-12)
    got_h = rectify_depth(x, 0.1, 0.05, h)       # h an array, beta 0: Eq. 5 per h
    assert got_h.shape == (2, 3)
    want_h = [[eq10_by_hand(xi, 0.1, 0.05, hi, 0.0) for hi in h] for xi in x[:, 0]]
    np.testing.assert_allclose(got_h, want_h, rtol=1e-12)
    both = rectify_depth(x, 0.1, 0.05, h, beta=beta)
    want_b = [[eq10_by_hand(xi, 0.1, 0.05, hi, b) for hi, b in zip(h, beta)] for xi in x[:, 0]]
    np.testing.assert_allclose(both, want_b, rtol=1e-12)


def test_rectify_depth_scalar_in_python_float_out_and_integer_input():
    got = rectify_depth(0.3, 0.4, 0.05, 0.1)
    assert isinstance(got, float) and not isinstance(got, np.ndarray)
    assert isinstance(rectify_depth(0.3, 0.4, 0.05, 0.1, beta=0.2), float)
    assert rectify_depth(np.array([0.3]), 0.4, 0.05, 0.1).shape == (1,)
    # integer coordinates (m) are coordinates: 3-4-5 at 1 m under a 1 m high camera
    assert rectify_depth(3, 4, 1, 1) == pytest.approx(rectify_depth(3.0, 4.0, 1.0, 1.0), rel=1e-15)
    assert rectify_depth(3, 4, 1, 1) == pytest.approx(eq10_by_hand(3, 4, 1, 1, 0.0), rel=1e-12)


@pytest.mark.filterwarnings("error")
def test_rectify_depth_point_at_the_camera_height_is_returned_without_warnings():
    """z' = -h makes H = 0 (0/0 at r = 0): a dry point, returned as it is, with no warning."""
    got = rectify_depth(np.array([0.0, 0.5]), 0.0, -0.1, 0.1)
    np.testing.assert_array_equal(got, [-0.1, -0.1])
    got = rectify_depth(np.array([0.0, 0.5]), 0.0, -0.1 * math.cos(0.2), 0.1, beta=0.2)
    np.testing.assert_array_equal(got, -0.1 * math.cos(0.2))


# --- the forward model --------------------------------------------------------------------


@pytest.fixture(params=["kernel", "numpy"])
def forward_path(request, monkeypatch):
    """Both implementations of the forward model: the compiled pass (``grid_crossing``) and
    the NumPy one (what runs without numba)."""
    if request.param == "numpy":
        monkeypatch.setattr(exact_flat, "AVAILABLE", False)
    return request.param


@pytest.mark.filterwarnings("error")
@pytest.mark.usefixtures("forward_path")
def test_apparent_point_at_zero_disparity_is_nan_not_inf():
    """A dry point so far away that both cameras see it in the same column (disparity 0,
    a point at infinity): NaN as documented, not inf, and no division warning."""
    rig = StereoRig.d435i(0.085, 0.0)
    far = np.array([[1e18, 0.0, 0.085], [2.0, 0.0, 0.085], [40.0, 0.5, 0.085]])
    a, vdisp = apparent_point(far, rig)
    assert np.isnan(a[0]).all() and not np.isinf(a).any()
    np.testing.assert_allclose(a[1], far[1], atol=1e-12)
    # 40 m away: a disparity below 1 px (0.56 px) is still a disparity
    np.testing.assert_allclose(a[2], far[2], rtol=1e-9)
    np.testing.assert_array_equal(vdisp, [0.0, 0.0, 0.0])


class TiltedWater:
    """z = 0.1 x: deeper water ahead (x), and no slope along y."""

    def elevation(self, x, y):
        return 0.1 * np.asarray(x, float) + 0.0 * np.asarray(y, float)

    def slope(self, x, y):
        shape = np.broadcast(x, y).shape
        return np.full(shape, 0.1), np.zeros(shape)


class RisingAlongY:
    """z = 0.1 y."""

    def elevation(self, x, y):
        return 0.0 * np.asarray(x, float) + 0.1 * np.asarray(y, float)

    def slope(self, x, y):
        shape = np.broadcast(x, y).shape
        return np.zeros(shape), np.full(shape, 0.1)


@pytest.mark.usefixtures("forward_path")
def test_apparent_point_reads_the_surface_height_at_the_point():
    """A point is under water where it is below the surface at its own (x, y): 2 cm above
    z = 0 but 8 cm below a raised level (flat 0.1 m), or below z = 0.1 x at x = 1 m."""
    rig = StereoRig.d435i(0.3, np.radians(30))
    s = np.array([[1.0, 0.0, 0.02]])
    dry, vd = apparent_point(s, rig)
    np.testing.assert_allclose(dry, s, atol=1e-12)
    for surface in (FlatSurface(0.1), TiltedWater()):
        a, _ = apparent_point(s, rig, surface=surface)
        assert np.isfinite(a).all()
        assert a[0, 2] > s[0, 2] + 0.01  # seen through the water: looks shallower (higher)
    # y matters only through the surface: a point at y = 1 m is still judged at x = 1 m
    a, _ = apparent_point(np.array([[1.0, 1.0, 0.02]]), rig, surface=TiltedWater())
    assert a[0, 2] > 0.03
    # and a surface rising along y is read at the point's y (not at its height)
    a, _ = apparent_point(np.array([[0.3, 0.5, 0.02]]), rig, surface=RisingAlongY())
    assert a[0, 2] > 0.03


# --- the exact inverse -----------------------------------------------------------------------


def _seen_points(rig, depth, step=40.0, level=0.0):
    u, v = np.meshgrid(np.arange(0, 848, step), np.arange(250, 480, step / 2))
    ray = rig.left.ray_directions(u, v).reshape(-1, 3)
    surf = FlatSurface(level)
    c = np.broadcast_to(rig.left.center, ray.shape)
    q = c + intersect_ray(c, ray, surf)[:, None] * ray
    t = refract(ray, normals(surf, q[:, 0], q[:, 1]), 1 / N_WATER)
    return q + (depth / -t[:, 2])[:, None] * t


@pytest.mark.parametrize("level", [0.0, 0.02])
def test_rectify_exact_numpy_path_inverts_the_forward_model(monkeypatch, level):
    """The NumPy search (the fallback without numba, and the height-field path) on flat water."""
    monkeypatch.setattr(exact_flat, "AVAILABLE", False)
    rig = StereoRig.d435i(0.085 + level, np.radians(25))
    s = _seen_points(rig, 0.25, level=level)
    surface = None if level == 0.0 else FlatSurface(level)
    a, _ = apparent_point(s, rig, surface=surface)
    ok = np.isfinite(a).all(-1)
    assert ok.mean() > 0.9
    back = rectify_exact(a[ok], rig, surface=surface)
    np.testing.assert_allclose(back, s[ok], atol=1e-9, rtol=0)
    # (H, W, 3) in, (H, W, 3) out
    grid = rectify_exact(a[ok][:6].reshape(2, 3, 3), rig, surface=surface)
    np.testing.assert_allclose(grid.reshape(-1, 3), s[ok][:6], atol=1e-9)


@pytest.mark.usefixtures("forward_path")
def test_rectify_exact_leaves_dry_points_that_the_ray_passes_before_the_water():
    """Points above the water whose pixel ray meets the water beyond them are returned as
    they are, also in a batch with underwater points (each point's own distance counts)."""
    rig = StereoRig.d435i(0.085, np.radians(25))
    under = _seen_points(rig, 0.2, step=120.0)
    a_under, _ = apparent_point(under, rig)
    a_under = a_under[np.isfinite(a_under).all(-1)]
    dry = np.array([[0.3, 0.0, 0.02], [0.5, 0.1, 0.01]])
    got = rectify_exact(np.vstack([dry, a_under]), rig)
    np.testing.assert_array_equal(got[:2], dry)
    assert np.all(got[2:, 2] < a_under[:, 2] - 1e-3)  # corrected deeper


# --- Fermat on flat water ------------------------------------------------------------------


def _snell_residual(q_dist, D, hc, d, n):
    """sin(theta) - n sin(phi) for the crossing q (m from the camera's foot)."""
    sin_air = q_dist / math.hypot(q_dist, hc)
    sin_water = (D - q_dist) / math.hypot(D - q_dist, d)
    return sin_air - n * sin_water, sin_air


@pytest.mark.parametrize("D, hc, d", [(1.0, 1e-6, 1e6), (1.0, 0.085, 0.3),
                                      (30.0, 0.085, 0.02), (1e-3, 0.5, 0.5)])
def test_flat_crossing_is_accurate_where_one_leg_is_ill_conditioned(D, hc, d):
    """Camera 1 um above 1 km deep water: the crossing is 1.3e-12 m from the camera's foot and
    the water leg's D - d tan(phi) would cancel to nothing; the air leg must be used. The
    crossing obeys Snell to 1e-9 relative there as in ordinary geometry."""
    q = float(flat_crossing_distance(D, hc, d, N_WATER))
    assert 0.0 < q < D
    res, sin_air = _snell_residual(q, D, hc, d, N_WATER)
    assert abs(res) <= 1e-9 * sin_air


@pytest.mark.filterwarnings("error")
def test_flat_crossing_straight_below_the_camera_and_on_a_raised_level():
    cam = np.array([0.2, -0.1, 0.5])
    below = np.array([[0.2, -0.1, -0.3]])  # straight below: D = 0
    np.testing.assert_array_equal(surface_crossing(cam, below, N_WATER), [[0.2, -0.1, 0.0]])
    np.testing.assert_array_equal(flat_crossing_distance(0.0, 0.5, 0.3, N_WATER), 0.0)
    level = 0.1
    s = np.array([[1.2, 0.4, -0.2], [0.2, -0.1, -0.2]])
    q = surface_crossing(cam, s, N_WATER, FlatSurface(level))
    assert np.all(q[:, 2] == level)
    np.testing.assert_array_equal(q[1], [0.2, -0.1, level])
    D = np.hypot(*(s[0, :2] - cam[:2]))
    dist = np.hypot(*(q[0, :2] - cam[:2]))
    res, sin_air = _snell_residual(dist, D, cam[2] - level, level - s[0, 2], N_WATER)
    assert abs(res) <= 1e-12


@pytest.mark.filterwarnings("error")
def test_flat_crossing_degenerate_geometry_without_warnings():
    """A point on the surface is its own crossing: below the camera (0/0 in the start guess)
    and seen from a camera on the water (hc = 0: D / 0 and 0 / 0 in the legs)."""
    assert flat_crossing_distance(0.0, 0.5, 0.0, N_WATER) == 0.0
    assert flat_crossing_distance(1.0, 0.0, 0.0, N_WATER) == 1.0
    np.testing.assert_array_equal(flat_crossing_distance([0.0, 2.0], 0.0, 0.0, N_WATER), [0.0, 2.0])


# --- Fermat on a height field (the NumPy 2-D Newton) --------------------------------------


from .test_refraction import Ripple  # noqa: E402  (the same frozen long-crested wave)


def _check_crossing(cam, s, q, surf):
    np.testing.assert_allclose(q[..., 2], surf.elevation(q[..., 0], q[..., 1]), atol=1e-12)
    d_in = (q - cam) / np.linalg.norm(q - cam, axis=-1, keepdims=True)
    d_out = (s - q) / np.linalg.norm(s - q, axis=-1, keepdims=True)
    np.testing.assert_allclose(refract(d_in, normals(surf, q[..., 0], q[..., 1]), 1 / N_WATER),
                               d_out, atol=1e-9)


def test_height_field_crossing_of_one_point_and_of_an_image():
    cam = np.array([0.0, 0.0, 0.085])
    surf = Ripple()
    one = np.array([[0.6, 0.1, -0.2]])
    q = surface_crossing(cam, one, N_WATER, surf)
    assert q.shape == (1, 3) and np.isfinite(q).all()
    _check_crossing(cam, one, q, surf)
    img = np.stack(np.meshgrid(np.linspace(0.3, 1.0, 4), np.linspace(-0.3, 0.3, 3)), -1)
    img = np.concatenate([img, np.full(img.shape[:2] + (1,), -0.15)], -1)  # (3, 4, 3)
    q = surface_crossing(cam, img, N_WATER, surf)
    assert q.shape == (3, 4, 3) and np.isfinite(q).all()
    _check_crossing(cam, img, q, surf)


def test_height_field_crossing_on_steep_cross_slopes():
    """Slopes along x and y at once (0.6 and 0.5): the Jacobian's cross terms matter."""
    cam = np.array([0.0, 0.0, 0.3])
    surf = Ripple(a=0.01, k=60.0, c=50.0)
    rng = np.random.default_rng(5)
    s = np.column_stack([rng.uniform(0.2, 0.8, 40), rng.uniform(-0.5, 0.5, 40),
                         np.full(40, -0.1)])
    q = surface_crossing(cam, s, N_WATER, surf)
    ok = np.isfinite(q).all(-1)
    assert ok.mean() > 0.8
    _check_crossing(cam, s[ok], q[ok], surf)


# --- the depth methods ----------------------------------------------------------------------


def test_raw_is_a_float_copy():
    pts = np.array([[1, 2, 3]])
    got = depth_methods.raw(pts, None, n_water=1.333)
    assert got.dtype == float and np.array_equal(got, pts) and got is not pts
    got[0, 0] = 9.0
    assert pts[0, 0] == 1


def test_eq5_method_keeps_the_horizontal_position_in_p_and_replaces_the_depth():
    rig = StereoRig.d435i(0.1, np.radians(20), yaw=0.7, position_xy=(0.5, -0.3))
    p = np.array([[0.6, 0.2, 0.05], [1.1, -0.4, 0.2], [0.0, 0.0, 0.1]])  # in P: z = depth
    w = from_paper_frame(p, rig)
    got = to_paper_frame(depth_methods.eq5(w, rig, n_water=1.5), rig)
    np.testing.assert_allclose(got[:, :2], p[:, :2], atol=1e-12)
    want = [eq10_by_hand(x, y, z, 0.1, 0.0, 1.5) if (x or y) else 1.5 * z for x, y, z in p]
    np.testing.assert_allclose(got[:, 2], want, rtol=1e-12)


@pytest.mark.usefixtures("forward_path")
def test_exact_method_is_rectify_exact_with_its_surface():
    rig = StereoRig.d435i(0.12, np.radians(25))
    s = _seen_points(rig, 0.2, step=120.0, level=0.02)
    a, _ = apparent_point(s, rig, n_water=1.4, surface=FlatSurface(0.02))
    a = a[np.isfinite(a).all(-1)]
    got = depth_methods.exact(a, rig, n_water=1.4, surface=FlatSurface(0.02))
    np.testing.assert_array_equal(got, rectify_exact(a, rig, 1.4, FlatSurface(0.02)))
    assert not np.allclose(got, rectify_exact(a, rig, 1.4))  # the surface was used
    assert not np.allclose(got, rectify_exact(a, rig, 1.333, FlatSurface(0.02)))  # and n


def test_the_forward_model_takes_the_compiled_pass_and_its_hint():
    """With numba, ``apparent_point_and_crossing`` on flat water, on no surface and on a
    GridSurface is ``grid_crossing.apparent_and_crossing``, bit for bit, hint included (the
    NumPy path gives the same numbers only to rounding)."""
    from simbench.algorithms import grid_crossing
    from simbench.algorithms.refraction import apparent_point_and_crossing
    from simbench.algorithms.surface import GridSurface

    if not exact_flat.AVAILABLE:
        pytest.skip("numba not installed")
    rig = StereoRig.d435i(0.085, np.radians(25))
    rng = np.random.default_rng(1)
    s = np.column_stack([rng.uniform(0.2, 3, 300), rng.uniform(-1, 1, 300), rng.uniform(-0.5, 0.05, 300)])
    xs, ys = np.arange(-0.5, 3.5, 0.02), np.arange(-2, 2, 0.02)
    x, y = np.meshgrid(xs, ys)
    grid = GridSurface(xs[0], ys[0], 0.02, 0.02, 0.01 * np.sin(3 * x + y), 0.03 * np.cos(3 * x + y),
                       0.01 * np.cos(3 * x + y))
    hint = s[:, :2] * 0.3 + rng.normal(0, 1e-3, (300, 2))
    for surface, h in ((None, None), (FlatSurface(0.01), None), (grid, None), (grid, hint)):
        got = apparent_point_and_crossing(s, rig, 1.333, surface, left_hint=h)
        want = grid_crossing.apparent_and_crossing(s, rig, 1.333, surface, h)
        for a, b in zip(got, want):
            np.testing.assert_array_equal(a, b)
    cold = apparent_point_and_crossing(s, rig, 1.333, grid)
    warm = apparent_point_and_crossing(s, rig, 1.333, grid, left_hint=hint)
    assert not np.array_equal(cold[0], warm[0], equal_nan=True)  # the hint changes the path taken
