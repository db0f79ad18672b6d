"""Value-level checks of the stereo module: Eq. 1's invalid inputs, the SGBM settings and its
invalid marker, ZNCC's normalisation, the warp the multi-row matcher scores with, and the
zero-shift row of that matcher (it must be plain SGBM); then the parts of the multi-row
matcher on small synthetic pairs of known (vertical) disparity: the tile grid and each tile's
2-D match, the outlier test, the spline field, the warped pass, ties and thresholds."""

import numpy as np
import pytest

from tests.tolerances import OPENCV_F32

from simbench.algorithms.stereo import (SgbmParams, depth_from_disparity, horizontal_texture, match,
                                        match_multirow, right_sampler, vertical_disparity_field,
                                        zncc_against)

# --- Eq. 1 -------------------------------------------------------------------------------


@pytest.mark.filterwarnings("error")  # no RuntimeWarning for a zero, negative or NaN disparity
def test_eq1_zero_negative_and_nan_disparity_are_nan_without_warnings():
    z = depth_from_disparity([0.0, -0.0, -2.0, np.nan, 0.5, 2.0], 0.05, 400.0)
    assert np.isnan(z[:4]).all()  # the docstring: NaN, not inf, for d <= 0
    np.testing.assert_array_equal(z[4:], [40.0, 10.0])  # 0 < d < 1 px is a valid (far) match
    # integer disparities are disparities too
    np.testing.assert_array_equal(depth_from_disparity([0, 4], 0.05, 400), [np.nan, 5.0])


def test_eq1_scalar_in_scalar_out_and_arrays_keep_their_shape():
    z = depth_from_disparity(8.0, 0.05, 400.0)
    assert isinstance(z, float) and z == 2.5
    assert np.isnan(depth_from_disparity(0.0, 0.05, 400.0))
    one = depth_from_disparity(np.array([8.0]), 0.05, 400.0)
    assert isinstance(one, np.ndarray) and one.shape == (1,) and one[0] == 2.5
    grid = depth_from_disparity(np.full((2, 3), 4.0), 0.05, 400.0)
    assert grid.shape == (2, 3) and np.all(grid == 5.0)


def test_eq1_a_focal_length_below_one_pixel_is_still_a_focal_length():
    assert depth_from_disparity(1.0, 0.5, 0.5) == 0.25
    with pytest.raises(ValueError, match=r"^focal_px must be > 0 px, got 0$"):
        depth_from_disparity(1.0, 0.5, 0)
    with pytest.raises(ValueError, match=r"^baseline must be > 0 m, got -0.1$"):
        depth_from_disparity(1.0, -0.1, 400)


# --- horizontal texture --------------------------------------------------------------------


def test_horizontal_texture_of_an_8_bit_image_is_computed_in_float():
    """A real left image is uint8: the Sobel must not wrap around at 0 / 255."""
    ramp = np.tile(np.arange(0, 240, 8, dtype=np.uint8), (20, 1))  # 8 grey levels / px
    got = horizontal_texture(ramp, 3)
    np.testing.assert_allclose(got[3:-3, 3:-3], 8.0, atol=1e-12)
    dark_edge = np.zeros((20, 30), np.uint8)
    dark_edge[:, 15:] = 200  # one step of 200 between columns 14 and 15
    t = horizontal_texture(dark_edge, 1)
    # Sobel / 8 over a unit step: half the step on the two columns beside it
    np.testing.assert_allclose(t[10, 13:17], [0.0, 100.0, 100.0, 0.0], atol=1e-12)


def test_horizontal_texture_window_is_an_average_over_window_px():
    img = np.zeros((15, 15))
    img[:, 8:] = 80.0  # step between columns 7 and 8: 40 on columns 7 and 8 (window 1)
    np.testing.assert_allclose(horizontal_texture(img, 1)[7, 6:10], [0, 40, 40, 0], atol=1e-12)
    # window 5: 5-px mean along x (and y, where it is constant): 2 * 40 / 5 = 16 at the edge
    np.testing.assert_allclose(horizontal_texture(img, 5)[7, 7], 16.0, atol=1e-12)
    np.testing.assert_allclose(horizontal_texture(img, 1), horizontal_texture(img, 1)[::-1])


def test_horizontal_texture_rejects_bad_windows_and_shapes():
    img = np.zeros((5, 5))
    assert horizontal_texture(img, 1).shape == (5, 5)  # window 1 is the smallest odd window
    for bad in (0, -1, 2):
        with pytest.raises(ValueError,
                           match=rf"^window must be an odd number of px >= 1, got {bad}$"):
            horizontal_texture(img, bad)
    with pytest.raises(ValueError, match=r"^image must be \(H, W\), got shape \(2, 5, 5\)$"):
        horizontal_texture(np.zeros((2, 5, 5)))


# --- SGBM ----------------------------------------------------------------------------------


def _pair(seed=7, h=48, w=200):
    """A rectified 8-bit pair of known disparity: 0 px on the left part (far water), 10 px on
    the right part and a 20 px box; occluded right pixels are noise, plus 3 grey levels of
    sensor noise. Returns (left, right, disparity)."""
    rng = np.random.default_rng(seed)
    left = np.kron(rng.integers(0, 256, (h // 4, w // 4)), np.ones((4, 4))).astype(float)
    d = np.zeros((h, w), int)
    d[:, 110:] = 10
    d[16:36, 140:180] = 20
    right = rng.integers(0, 256, (h, w)).astype(float)
    nearest = np.full((h, w), -1)
    for v in range(h):
        for u in range(w):
            ur = u - d[v, u]
            if ur >= 0 and d[v, u] > nearest[v, ur]:
                right[v, ur], nearest[v, ur] = left[v, u], d[v, u]
    right += rng.normal(0, 3, right.shape)
    to8 = lambda a: np.ascontiguousarray(np.clip(a, 0, 255).astype(np.uint8))  # noqa: E731
    return to8(left), to8(right), d


def _opencv_reference(left, right, *, min_disparity, num_disparities, disp12_max_diff):
    """OpenCV's SGBM with the settings SgbmParams documents (3-way, 7 px blocks,
    P1 = 8 * 7^2 = 392, P2 = 32 * 7^2 = 1568, uniqueness 5 %, speckle window 100 / range 2,
    pre-filter cap 31), in px, invalid as NaN."""
    import cv2

    sgbm = cv2.StereoSGBM_create(
        minDisparity=min_disparity, numDisparities=num_disparities, blockSize=7, P1=392,
        P2=1568, disp12MaxDiff=disp12_max_diff, preFilterCap=31, uniquenessRatio=5,
        speckleWindowSize=100, speckleRange=2, mode=cv2.STEREO_SGBM_MODE_SGBM_3WAY)
    raw = sgbm.compute(left, right)
    out = raw.astype(np.float32) / 16.0
    out[raw == (min_disparity - 1) * 16] = np.nan
    return out


def test_sgbm_params_defaults_are_the_documented_ones():
    p = SgbmParams()
    assert (p.num_disparities, p.block_size, p.uniqueness_ratio) == (128, 7, 5)
    assert (p.speckle_window, p.speckle_range, p.disp12_max_diff) == (100, 2, 1)
    assert (p.pre_filter_cap, p.min_disparity) == (31, 0)


@pytest.mark.parametrize("min_disparity, disp12", [(0, 1), (4, 5)])
def test_sgbm_is_opencv_with_the_documented_settings(min_disparity, disp12):
    pytest.importorskip("cv2")
    left, right, _ = _pair()
    params = SgbmParams(num_disparities=32, min_disparity=min_disparity, disp12_max_diff=disp12)
    got = match(left, right, params)
    assert got.dtype == np.float32 and got.shape == left.shape
    want = _opencv_reference(left, right, min_disparity=min_disparity, num_disparities=32,
                             disp12_max_diff=disp12)
    np.testing.assert_array_equal(got, want)
    assert 0.5 < np.isfinite(got).mean() < 0.95  # both valid and invalid pixels were compared


def test_sgbm_invalid_pixels_are_nan_and_zero_disparity_is_a_match():
    """OpenCV marks a pixel without a match as (minDisparity - 1) * 16; match() must turn
    exactly those into NaN: a zero disparity (a point at infinity on the far water) is a
    valid match, not an invalid one, and no -1 is left."""
    pytest.importorskip("cv2")
    left, right, truth = _pair()
    d = match(left, right, SgbmParams(num_disparities=32))
    assert not np.any(d == -1.0) and np.nanmin(d) >= 0.0
    assert np.isnan(d[:, :32]).all()  # no full search range at the left border: invalid
    far = d[:, 40:100]
    assert (far == 0.0).mean() > 0.9  # zero-disparity region: matched at exactly 0 px
    assert np.nanmedian(d[:, 115:135]) == pytest.approx(10.0, abs=0.1)
    assert np.nanmedian(d[20:32, 150:175]) == pytest.approx(20.0, abs=0.1)
    # min_disparity 4: the 0 px region is out of the search range, so invalid (marked 3 * 16)
    d4 = match(left, right, SgbmParams(num_disparities=32, min_disparity=4))
    assert np.isnan(d4[:, 40:100]).mean() > 0.6 and np.nanmin(d4) >= 4.0
    assert np.nanmedian(d4[:, 115:135]) == pytest.approx(10.0, abs=0.1)


@pytest.mark.parametrize("left, right", [
    (np.zeros((8, 40), np.uint8), np.zeros((8, 41), np.uint8)),   # shapes differ (only)
    (np.zeros((2, 8, 40), np.uint8), np.zeros((2, 8, 40), np.uint8)),  # not 2-D (only)
    (np.zeros((8, 40)), np.zeros((8, 40))),                      # not 8-bit (only)
])
def test_sgbm_rejects_each_bad_input_alone(left, right):
    with pytest.raises(ValueError, match=r"^left and right must be 8-bit mono images of the "
                                         r"same shape \(H, W\)$"):
        match(left, right)


@pytest.mark.parametrize("params", [SgbmParams(num_disparities=100), SgbmParams(block_size=4),
                                    SgbmParams(block_size=6)])
def test_sgbm_rejects_each_bad_setting_alone(params):
    img = np.zeros((8, 40), np.uint8)
    with pytest.raises(ValueError, match="^num_disparities must be a multiple of 16 and "
                                         "block_size odd$"):
        match(img, img, params)


# --- ZNCC and the warp -----------------------------------------------------------------------


def _texture(shape=(30, 40), scale=1.0, seed=0):
    return np.random.default_rng(seed).uniform(0, 255, shape) * scale


@pytest.mark.parametrize("scale", [1.0, 1e-2])
def test_zncc_of_identical_inverted_and_affine_patches(scale):
    """ZNCC is +1 for identical or brightness/contrast-changed patches, -1 for an inverted one:
    also for a faint (low-contrast) texture, whose variances are far below 1 (float32
    arithmetic: to about 1e-6)."""
    pytest.importorskip("cv2")
    a = _texture(scale=scale)
    inner = (slice(5, -5), slice(5, -5))
    np.testing.assert_allclose(zncc_against(a, 9)(a)[inner], 1.0, atol=1e-5)
    np.testing.assert_allclose(zncc_against(a, 9)(3.0 * a + 17.0 * scale)[inner], 1.0, atol=1e-5)
    np.testing.assert_allclose(zncc_against(a, 9)(255.0 * scale - a)[inner], -1.0, atol=1e-5)
    np.testing.assert_allclose(zncc_against(a, 5)(-2.0 * a)[inner], -1.0, atol=1e-5)


def test_zncc_of_unrelated_and_flat_patches():
    pytest.importorskip("cv2")
    a, b = _texture(seed=1), _texture(seed=2)
    z = zncc_against(a, 9)(b)[5:-5, 5:-5]
    assert np.abs(z).max() < 0.6 and abs(z.mean()) < 0.1
    flat = np.full((30, 40), 128.0)
    np.testing.assert_array_equal(zncc_against(flat, 9)(a), 0.0)  # no variance: no correlation, not NaN
    np.testing.assert_array_equal(zncc_against(a, 9)(flat), 0.0)


def test_zncc_is_a_windowed_pearson_correlation():
    pytest.importorskip("cv2")
    a, b = _texture(seed=3), _texture(seed=4)
    b = 0.5 * a + b  # correlated
    win = 7
    got = zncc_against(a, win)(b)
    for v, u in [(10, 10), (15, 22), (20, 30)]:
        pa = a[v - 3:v + 4, u - 3:u + 4].ravel()
        pb = b[v - 3:v + 4, u - 3:u + 4].ravel()
        assert got[v, u] == pytest.approx(np.corrcoef(pa, pb)[0, 1], abs=1e-6)  # float32


def test_sample_right_reads_u_minus_d_and_v_minus_the_vertical_disparity():
    pytest.importorskip("cv2")
    v, u = np.mgrid[0:12, 0:20].astype(float)
    right = 10.0 * v + u * u  # curved along u: linear interpolation is visible
    d = np.full(right.shape, 3.0)
    w = right_sampler(right, d)(2)
    np.testing.assert_array_equal(w[2:, 3:], right[:-2, :-3])  # integer offsets: exact samples
    assert w.dtype == np.float32
    half = right_sampler(right, np.full(right.shape, 0.5))(0)
    # bilinear interpolation: the mean of the two neighbours, not (u - 0.5)^2
    np.testing.assert_allclose(half[:, 1:], 0.5 * (right[:, :-1] + right[:, 1:]), atol=1e-9)
    # left of the image and where the disparity is NaN: 0 ...
    assert np.all(w[:, :3] == 0.0)
    nan_d = d.copy()
    nan_d[5, 7] = np.nan
    assert right_sampler(right, nan_d)(0)[5, 7] == 0.0
    # ... above or below it: the edge row (a correlation window reaching past the edge)
    np.testing.assert_array_equal(w[:2, 3:], np.broadcast_to(right[0, :-3], (2, 17)))
    np.testing.assert_array_equal(right_sampler(right, d)(-3)[-3:, 3:],
                                  np.broadcast_to(right[-1, :-3], (3, 17)))
    # a vertical disparity per pixel, and 8-bit images in
    per_pixel = np.where(u < 10, 1.0, -1.0)
    got = right_sampler(right, d)(per_pixel)
    np.testing.assert_array_equal(got[1:-1, 3:10], right[:-2, :7])
    np.testing.assert_array_equal(got[1:-1, 10:], right[2:, 7:17])
    assert right_sampler(right.astype(np.uint8), d)(0)[5, 7] == right[5, 4]


# --- the multi-row matcher -------------------------------------------------------------------


def test_multirow_zero_shift_row_is_plain_sgbm_with_the_given_params():
    """With only the zero shift, the multi-row matcher is SGBM on the unshifted pair, kept
    where ZNCC >= min_zncc: same values, same (non-default) params."""
    pytest.importorskip("cv2")
    left, right, _ = _pair()
    params = SgbmParams(num_disparities=32, min_disparity=4)
    plain = match(left, right, params)
    multi = match_multirow(left, right, shifts=(0,), params=params)
    assert multi.dtype == np.float32
    kept = np.isfinite(multi)
    assert kept.mean() > 0.3
    np.testing.assert_array_equal(multi[kept], plain[kept])
    assert np.isnan(plain[~kept]).mean() < 1  # some valid SGBM pixels were dropped by ZNCC...
    assert np.all(np.isnan(multi[np.isnan(plain)]))  # ...and no invalid one was revived


def test_multirow_defaults_and_threshold():
    pytest.importorskip("cv2")
    left, right, _ = _pair(seed=8)
    p = SgbmParams(num_disparities=32)
    default = match_multirow(left, right, shifts=(0, 1), params=p)
    explicit = match_multirow(left, right, shifts=(0, 1), params=p, window=9, min_zncc=0.7)
    np.testing.assert_array_equal(default, explicit)
    loose = match_multirow(left, right, shifts=(0, 1), params=p, min_zncc=-1.0)
    strict = match_multirow(left, right, shifts=(0, 1), params=p, min_zncc=0.99)
    assert np.isfinite(loose).sum() > np.isfinite(default).sum() > np.isfinite(strict).sum()
    with pytest.raises(ValueError, match=r"^shifts must hold at least one vertical disparity"):
        match_multirow(left, right, shifts=(), params=p)


def test_multirow_finds_a_vertical_offset_in_either_direction():
    pytest.importorskip("cv2")
    rng = np.random.default_rng(4)
    tex = np.kron(rng.integers(0, 256, (30, 60)).astype(np.uint8), np.ones((4, 4), np.uint8))
    shift = 12
    for rows in (3, -3):
        left = np.ascontiguousarray(tex[10:110, :200])
        right = np.ascontiguousarray(tex[10 - rows:110 - rows, shift:shift + 200])
        p = SgbmParams(num_disparities=32)
        got = match_multirow(left, right, shifts=(-4, -3, 0, 3, 4), params=p)[15:-15, 50:-15]
        good = np.isfinite(got) & (np.abs(got - shift) < 0.5)
        assert good.mean() > 0.95, rows


def _smooth_pair(h, w, disparity, vertical, seed=5):
    """A rectified 8-bit pair on a smooth random texture T: left(u, v) = T(u, v), right(u_R, v_R)
    = T(u_R + disparity, v_R + vertical(u_R, v_R)): a known vertical disparity s = v_L - v_R
    (px) by right pixel, sampled sub-pixel (cubic)."""
    from scipy import ndimage

    rng = np.random.default_rng(seed)
    tex = ndimage.gaussian_filter(rng.uniform(0, 255, (h + 40, w + 80)), 1.5)
    tex = (tex - tex.min()) / np.ptp(tex) * 255
    v, u = np.mgrid[0:h, 0:w].astype(float)
    left = ndimage.map_coordinates(tex, [v + 20, u + 40], order=3)
    right = ndimage.map_coordinates(tex, [v + vertical(u, v) + 20, u + disparity + 40], order=3)
    to8 = lambda a: np.clip(np.round(a), 0, 255).astype(np.uint8)  # noqa: E731
    return to8(left), to8(right)


def test_vertical_disparity_field_recovers_a_smooth_one_and_none():
    """A vertical disparity growing linearly with the right column (-4 to +4 px, as refraction
    gives towards the image sides) is found to 0.15 px; a pair without one gives a field below
    the warp threshold everywhere."""
    pytest.importorskip("cv2")
    from simbench.algorithms.stereo import WARP_MIN_PX

    p = SgbmParams(num_disparities=32)
    slope = lambda u, v: 4.0 * (u - 180) / 180  # noqa: E731
    left, right = _smooth_pair(160, 360, 14.0, slope)
    field = vertical_disparity_field(left, right, -8, 8, p)
    assert field.shape == left.shape and field.dtype == np.float32
    want = slope(np.arange(360.0), 0)
    np.testing.assert_allclose(field[:, 40:-20], np.broadcast_to(want[40:-20], (160, 300)),
                               atol=0.15)
    flat_left, flat_right = _smooth_pair(160, 360, 14.0, lambda u, v: 0 * u)
    assert np.abs(vertical_disparity_field(flat_left, flat_right, -8, 8, p)).max() < WARP_MIN_PX
    plain = match(left, right, p)
    multi = match_multirow(left, right, shifts=range(-8, 9), params=p)
    good = lambda d: np.mean(np.isfinite(d) & (np.abs(d - 14) < 0.5))  # noqa: E731
    assert good(multi[20:-20, 50:-10]) > 0.98 > good(plain[20:-20, 50:-10]) + 0.2
    # where the match (u - 14) has |s| < 0.2 px, below WARP_MIN_PX: plain SGBM's values
    centre = (slice(20, -20), slice(185, 204))
    kept = np.isfinite(multi[centre])
    assert kept.mean() > 0.9
    np.testing.assert_array_equal(multi[centre][kept], plain[centre][kept])


def test_vertical_disparity_field_without_a_search_or_samples():
    pytest.importorskip("cv2")
    p = SgbmParams(num_disparities=32)
    left, right = _smooth_pair(100, 200, 10.0, lambda u, v: 0 * u + 3)
    three = vertical_disparity_field(left, right, 3, 3, p)  # one vertical disparity: that one
    assert three.dtype == np.float32 and np.all(three == 3.0)
    flat = np.full((100, 200), 90, np.uint8)  # no texture: no tile matches, no field
    np.testing.assert_array_equal(vertical_disparity_field(flat, flat, -4, 4, p), 0.0)
    small = left[:20]  # no room for a tile and its +-12 px search
    np.testing.assert_array_equal(vertical_disparity_field(small, right[:20], -12, 12, p), 0.0)
    with pytest.raises(ValueError, match="^left and right must be 8-bit mono images"):
        vertical_disparity_field(left.astype(float), right, -4, 4, p)


def test_multirow_finds_an_offset_band_and_leaves_the_other_rows_to_plain_sgbm():
    """Rows from 100 down are seen 4 px lower by the right camera: the matcher finds them (plain
    SGBM loses them); the rows without vertical disparity, well above the step, keep exactly
    plain SGBM, where ZNCC agrees."""
    pytest.importorskip("cv2")
    p = SgbmParams(num_disparities=32)
    left, right = _smooth_pair(200, 360, 14.0, lambda u, v: np.where(v >= 100, 4.0, 0.0))
    plain = match(left, right, p)
    multi = match_multirow(left, right, shifts=range(-8, 9), params=p)
    good = lambda d: np.mean(np.isfinite(d) & (np.abs(d - 14) < 0.5))  # noqa: E731
    assert good(plain[120:-15, 50:-10]) < 0.2
    assert good(multi[120:-15, 50:-10]) > 0.98
    top = multi[:60]
    kept = np.isfinite(top)
    assert kept.mean() > 0.8
    np.testing.assert_array_equal(top[kept], plain[:60][kept])
    assert np.all(np.isnan(top[np.isnan(plain[:60])]))


def test_sgbm_without_opencv_says_how_to_install_it(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "cv2", None)  # import cv2 now raises ImportError
    img = np.zeros((8, 40), np.uint8)
    with pytest.raises(ImportError, match=r"^stereo\.match needs OpenCV: "
                                          r"pip install 'simbench\[vision\]'$"):
        match(img, img)


# --- the tiles the vertical disparity field is fitted to -------------------------------------


def _shifted_pair(h, w, d, s, seed=0, smooth=1.0):
    """A rectified 8-bit pair of one integer disparity d and vertical disparity s = v_L - v_R
    (px): right(u, v) = left(u + d, v + s), both cut from one larger smooth random texture (so
    the right image holds real texture beyond the left's view as well)."""
    from scipy import ndimage

    rng = np.random.default_rng(seed)
    tex = ndimage.gaussian_filter(rng.uniform(0, 255, (h + 60, w + 120)), smooth)
    tex = np.round((tex - tex.min()) / np.ptp(tex) * 255).astype(np.uint8)
    left = tex[30:30 + h, 60:60 + w]
    right = tex[30 + s:30 + s + h, 60 + d:60 + d + w]
    return np.ascontiguousarray(left), np.ascontiguousarray(right)


def _tile(left, right, vc, uc, r, lo, hi, dmin, dmax, left2=None, right2=None):
    """_tile_sample with the half-resolution pair made as _tile_samples makes it (pyrDown)
    unless given."""
    import cv2

    from simbench.algorithms.stereo import _tile_sample

    left2 = cv2.pyrDown(left) if left2 is None else left2
    right2 = cv2.pyrDown(right) if right2 is None else right2
    return _tile_sample(left, right, left2, right2, vc, uc, r, lo, hi, dmin, dmax)


def test_tile_sample_finds_an_integer_offset_and_its_right_column():
    """The tile centred on left pixel (uc, vc) = (100, 48) of a pair of disparity d and vertical
    disparity s matches right column u_R = uc - d at s (to the sub-pixel refinement's 0.01 px)."""
    pytest.importorskip("cv2")
    for d, s in [(12, 3), (13, -5), (2, 0), (26, 2)]:
        u_r, got = _tile(*_shifted_pair(96, 200, d, s), 48, 100, 10, -8, 8, 0, 31)
        assert u_r == 100 - d and got == pytest.approx(s, abs=0.01), (d, s)
    # the coarse (half-resolution) search reaches the whole range: s = +-10 of +-12 px
    for s in (10, -10):
        u_r, got = _tile(*_shifted_pair(96, 200, 12, s), 48, 100, 10, -12, 12, 0, 31)
        assert u_r == 88 and got == pytest.approx(s, abs=0.01), s


def test_tile_sample_at_the_limits_of_its_search():
    """A match exactly at a limit of the vertical search (lo or hi) or of the disparities
    (dmin or dmax) is a sample: it is the limit of the range, not the edge of a cut window.
    At a vertical limit there is no neighbour for the parabola: s is the limit exactly."""
    pytest.importorskip("cv2")
    assert _tile(*_shifted_pair(96, 200, 12, 8), 48, 100, 10, -8, 8, 0, 31) == (88, 8.0)
    assert _tile(*_shifted_pair(96, 200, 12, -8), 48, 100, 10, -8, 8, 0, 31) == (88, -8.0)
    u_r, s = _tile(*_shifted_pair(96, 200, 31, 3), 48, 100, 10, -8, 8, 0, 31)  # d = dmax
    assert u_r == 69 and s == pytest.approx(3, abs=0.01)
    u_r, s = _tile(*_shifted_pair(96, 200, 0, 3), 48, 100, 10, -8, 8, 0, 31)  # d = dmin
    assert u_r == 100 and s == pytest.approx(3, abs=0.01)
    # the first tile column (uc = r + 1) holds disparities 0 and 1 only: d = 0 is found there
    u_r, s = _tile(*_shifted_pair(96, 200, 0, 3), 48, 11, 10, -8, 8, 0, 31)
    assert u_r == 11 and s == pytest.approx(3, abs=0.05)
    # ... but d = 1 is the edge of what the right image holds there (d = 2 would be beyond)
    assert _tile(*_shifted_pair(96, 200, 1, 3), 48, 11, 10, -8, 8, 0, 31) is None


@pytest.mark.parametrize("axis, roll", [(0, 1), (0, -1), (1, 1), (1, -1)])
def test_tile_sample_refines_within_2_px_of_the_coarse_match_only(axis, roll):
    """The full-resolution search spans 2 px either side of the half-resolution match: with the
    half-resolution right image moved by one (half-resolution) px, 2 full px, up, down, left or
    right, the true match sits on the edge of the window searched, and a best match on a window
    edge (not a limit of the range) may lie beyond it: no sample."""
    import cv2

    left, right = _shifted_pair(96, 200, 12, 4)
    left2, right2 = cv2.pyrDown(left), cv2.pyrDown(right)
    assert _tile(left, right, 48, 100, 10, -8, 8, 0, 31, left2, right2)[0] == 88
    moved = np.roll(right2, roll, axis=axis)
    assert _tile(left, right, 48, 100, 10, -8, 8, 0, 31, left2, moved) is None


def test_tile_sample_sub_pixel_step_on_a_fine_vertical_texture():
    """A texture of period 3 rows (a cosine of random phase and amplitude per column) at a
    vertical disparity of 1.45 px, searched over -1..3 px (one period): the match scores 0.59
    at s = 1, 0.41 at s = 2 and -0.99 at s = 0; the parabola through the three (curvature
    a - 2b + c < 0) puts the peak at 1.40 px."""
    pytest.importorskip("cv2")
    rng = np.random.default_rng(0)
    phase, amp = rng.uniform(0, 2 * np.pi, 240), rng.uniform(0.3, 1, 240)

    def image(dv, du):
        v, u = np.mgrid[0:96, 0:200].astype(float)
        uu = (u + du).astype(int)
        return np.round(128 + 100 * amp[uu] * np.cos(2 * np.pi * (v + dv) / 3 + phase[uu])
                        ).astype(np.uint8)

    u_r, s = _tile(image(0, 0), image(1.45, 12), 48, 100, 10, -1, 3, 0, 31)
    assert u_r == 88 and s == pytest.approx(1.45, abs=0.1)


def test_tile_sample_contrast_threshold_is_inclusive():
    """A tile of standard deviation exactly MIN_TILE_STD (2 grey levels: half its pixels 100,
    half 104) gives a sample; one of 1.5 (100 / 103) does not."""
    import cv2

    from simbench.algorithms.stereo import MIN_TILE_STD

    assert MIN_TILE_STD == 2.0
    rng = np.random.default_rng(1)
    h, w, r, vc, uc, d, s = 96, 200, 10, 48, 100, 12, 2
    big = np.where(rng.random((h + 40, w + 80)) < 0.5, 100, 104).astype(np.uint8)
    half = np.repeat(np.array([100, 104], np.uint8), 2 * r * r)
    rng.shuffle(half)
    big[20 + vc - r:20 + vc + r, 40 + uc - r:40 + uc + r] = half.reshape(2 * r, 2 * r)
    left = np.ascontiguousarray(big[20:20 + h, 40:40 + w])
    right = np.ascontiguousarray(big[20 + s:20 + s + h, 40 + d:40 + d + w])
    assert cv2.meanStdDev(left[vc - r:vc + r, uc - r:uc + r])[1][0, 0] == 2.0
    u_r, got = _tile(left, right, vc, uc, r, -8, 8, 0, 31)
    assert u_r == uc - d and got == pytest.approx(s, abs=0.05)
    faint = [np.where(a == 104, 103, 100).astype(np.uint8) for a in (left, right)]
    assert _tile(*faint, vc, uc, r, -8, 8, 0, 31) is None


def test_tile_sample_coarse_step_matches_the_whole_tile():
    """The half-resolution step matches the whole tile (half side r / 2 there): a 32 px tile
    whose texture is all in its outer 4 px (a flat 24 px centre) is still found."""
    pytest.importorskip("cv2")
    vc, uc, r, d, s = 48, 100, 16, 12, 2
    left, right = _shifted_pair(96, 200, d, s)
    left[vc - 12:vc + 12, uc - 12:uc + 12] = 128
    right[vc - s - 12:vc - s + 12, uc - d - 12:uc - d + 12] = 128
    u_r, got = _tile(left, right, vc, uc, r, -8, 8, 0, 31)
    assert u_r == uc - d and got == pytest.approx(s, abs=0.05)


def test_tile_sample_coarse_step_searches_only_the_disparities_given():
    """Disparities 16..47: the tile's true match (d = 14) lies below the range, a noisy copy of
    it at d = 36 inside it. The coarse search must look only within the range too and find the
    copy, not the better match outside that the full-resolution search may not use."""
    pytest.importorskip("cv2")
    vc, uc, r, s = 48, 100, 10, 2
    left, right = _shifted_pair(96, 200, 14, s)
    tmpl = left[vc - r:vc + r, uc - r:uc + r].astype(float)
    noisy = tmpl + np.random.default_rng(3).normal(0, 10, tmpl.shape)
    right[vc - s - r:vc - s + r, uc - 36 - r:uc - 36 + r] = np.clip(noisy, 0, 255)
    u_r, got = _tile(left, right, vc, uc, r, -8, 8, 16, 47)
    assert u_r == uc - 36 and got == pytest.approx(s, abs=0.2)


def _grid(samples, d):
    """The tile rows and left tile columns (u_R + d) of _tile_samples' samples."""
    return np.unique(samples[:, 1]).astype(int).tolist(), \
        np.unique(samples[:, 0] + d).astype(int).tolist()


@pytest.mark.parametrize("h, w, rows, cols", [
    # 32 px tiles at 848 px: rows 29..451 (12 px tile half side + 12 px search + 1 from the
    # edges), 40 px apart at most; columns 17..831, 64 px apart at most: 12 x 14 = 168 tiles
    (480, 848, np.linspace(29, 451, 12), np.linspace(17, 831, 14)),
    # 424 px: 16 px tiles, at least MIN_TILE_PX = 20: 9 x 11 = 99 tiles
    (240, 424, np.linspace(23, 217, 9), np.linspace(11, 413, 11)),
])
def test_tile_grid_of_the_documented_frames(h, w, rows, cols):
    """TILE_STEP's documented counts: 168 tiles at 848x480, 99 at 424x240 (default search and
    SGBM settings), every one a sample on a textured pair without disparity."""
    pytest.importorskip("cv2")
    from simbench.algorithms.stereo import _tile_samples

    left, right = _shifted_pair(h, w, 0, 0)
    got = _tile_samples(left, right, -12, 12, SgbmParams())
    assert got.shape == (len(rows) * len(cols), 3)
    assert _grid(got, 0) == (rows.astype(int).tolist(), cols.astype(int).tolist())
    np.testing.assert_allclose(got[:, 2], 0.0, atol=0.05)


@pytest.mark.parametrize("h, w, d, s, lo, hi, params, rows, cols", [
    # 663 px: 32 * 663 / 848 = 25.02 px -> 26 px tiles (the nearest even side), r = 13
    (120, 663, 0, 0, -4, 4, SgbmParams(num_disparities=32), [18, 46, 74, 102],
     np.linspace(14, 649, 13).astype(int).tolist()),
    # no search above (hi = 0): rows from r + 1; search only above (lo = 2): down to h - r - 1
    (80, 200, 0, 0, -4, 0, SgbmParams(num_disparities=32), [11, 38, 65], [11, 55, 100, 144, 189]),
    (80, 200, 0, 4, 2, 6, SgbmParams(num_disparities=32), [17, 43, 69], [11, 55, 100, 144, 189]),
    # disparities from 16: columns from r + 16 + 1 (the first holds d = 16 and 17 only)
    (80, 200, 16, 0, -4, 4, SgbmParams(num_disparities=32, min_disparity=16), [15, 40, 65],
     [27, 67, 108, 148, 189]),
    # disparities from -16: columns to w - r - 16 - 1
    (80, 200, -8, 0, -4, 4, SgbmParams(num_disparities=32, min_disparity=-16), [15, 40, 65],
     [11, 51, 92, 132, 173]),
])
def test_tile_grid_follows_the_search(h, w, d, s, lo, hi, params, rows, cols):
    """The tiles sit where the right image holds their whole search: rows r + max(hi, 0) + 1 to
    h - r + min(lo, 0) - 1, columns r + max(dmin, 0) + 1 to w - r + min(dmin, 0) - 1, spaced
    TILE_STEP tile sides at most; the tile side scales with the width."""
    pytest.importorskip("cv2")
    from simbench.algorithms.stereo import _tile_samples

    got = _tile_samples(*_shifted_pair(h, w, d, s), lo, hi, params)
    assert _grid(got, d) == (rows, cols)
    assert len(got) == len(rows) * len(cols)
    np.testing.assert_allclose(got[:, 2], s, atol=0.05)


def test_tile_grid_of_a_frame_that_holds_one_row_or_column_or_none():
    pytest.importorskip("cv2")
    from simbench.algorithms.stereo import _tile_samples

    p = SgbmParams(num_disparities=32)
    left, right = _shifted_pair(80, 200, 0, 0)
    # 20 px tiles, +-4 px search: 2 * 10 + 8 + 2 = 30 rows hold one row of tiles, at v = 15
    one_row = _tile_samples(left[:30], right[:30], -4, 4, p)
    assert _grid(one_row, 0) == ([15], [11, 55, 100, 144, 189])
    none = _tile_samples(left[:29], right[:29], -4, 4, p)  # 29 rows: none
    assert none.shape == (0, 3) and none.dtype == float
    # 22 columns hold one column, at u = 11; 21 none
    one_col = _tile_samples(left[:, :22].copy(), right[:, :22].copy(), -4, 4, p)
    assert _grid(one_col, 0) == ([15, 40, 65], [11])
    assert _tile_samples(left[:, :21].copy(), right[:, :21].copy(), -4, 4, p).shape == (0, 3)


def test_tile_samples_need_a_match_within_the_disparities_given():
    """Disparities 0..31 (16..47): a pair of disparity 31 (16) gives every tile that holds it;
    one of 32 (48), just past the range, none: on uncorrelated noise a match 1 px off scores
    about 0, below MIN_TILE_ZNCC."""
    pytest.importorskip("cv2")
    from simbench.algorithms.stereo import _tile_samples

    for dmin, d_in, d_out in [(0, 31, 32), (16, 47, 48)]:
        p = SgbmParams(num_disparities=32, min_disparity=dmin)
        inside = _tile_samples(*_shifted_pair(80, 200, d_in, 0, smooth=0), -4, 4, p)
        cols = _grid(inside, d_in)[1]
        assert len(inside) == 3 * len(cols) and cols[0] >= 10 + d_in + 1 and cols[-1] == 189
        np.testing.assert_allclose(inside[:, 2], 0.0, atol=0.05)
        assert _tile_samples(*_shifted_pair(80, 200, d_out, 0, smooth=0), -4, 4, p).shape == (0, 3)


# --- the outlier test of the tile samples -----------------------------------------------------


def test_consistent_keeps_all_of_fewer_than_four_samples():
    from simbench.algorithms.stereo import _consistent

    xy = np.array([[0.0, 0.0], [0.5, 0.0], [0.0, 0.5]])
    got = _consistent(xy, np.array([0.0, 5.0, -5.0]))
    assert got.dtype == bool and got.tolist() == [True, True, True]
    assert _consistent(np.zeros((0, 2)), np.zeros(0)).shape == (0,)


def test_consistent_drops_a_sample_far_from_the_median_of_the_others():
    """Four samples: each is held to the median of the other three (its 8 nearest, at most)."""
    from simbench.algorithms.stereo import _consistent

    xy = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.1], [0.1, 0.1]])
    assert _consistent(xy, np.array([0.0, 0.0, 0.0, 5.0])).tolist() == [True, True, True, False]
    assert _consistent(xy, np.array([0.0, 0.2, -0.3, 1.4])).tolist() == [True] * 4


def test_consistent_uses_the_8_nearest_and_a_strict_threshold():
    """A sample of 0 whose 8 nearest neighbours are, by distance, 3, 0, 0, 0, 0, 3, 3, 3 (a 9th
    and 10th, further, are 0): their median is 1.5, exactly FIELD_OUTLIER_PX from it, which is
    too far. Its 7 nearest but the first (median 0) or 9 nearest (median 0) would keep it."""
    from simbench.algorithms.stereo import FIELD_OUTLIER_PX, _consistent

    assert FIELD_OUTLIER_PX == 1.5
    dist = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 3.0, 3.1]
    ang = np.linspace(0, 2 * np.pi, len(dist), endpoint=False)
    ring = np.column_stack([np.cos(ang), np.sin(ang)]) * np.array(dist)[:, None]
    xy = np.vstack([[0.0, 0.0], ring])
    s = np.array([0.0, 3, 0, 0, 0, 0, 3, 3, 3, 0, 0])
    assert not _consistent(xy, s)[0]
    s_near = s.copy()
    s_near[6] = 0.0  # neighbours 3, 0, 0, 0, 0, 0, 3, 3: median 0
    assert _consistent(xy, s_near)[0]


# --- the vertical disparity field from a few known tiles --------------------------------------


def _patch_pair(h, w, tiles, d, r=10, seed=0):
    """A flat grey (128) pair with a textured 2r x 2r patch centred on each given left pixel
    (vc, uc), seen in the right image at (uc - d, vc - s): on the tile grid of a 120x300 frame
    searched +-4 px (rows 15, 37, 60, 82, 105; columns 11, 50, 90, 130, 169, 209, 249, 289)
    exactly those tiles give a sample, (uc - d, vc, s). The patches are symmetric (left-right,
    up-down): the correlation is symmetric about the match, the sub-pixel step adds nothing."""
    rng = np.random.default_rng(seed)
    left = np.full((h, w), 128, np.uint8)
    right = left.copy()
    for vc, uc, s in tiles:
        q = rng.uniform(0, 1, (r, r))
        q = np.block([[q, q[:, ::-1]], [q[::-1], q[::-1, ::-1]]])
        patch = np.round(20 + 215 * q).astype(np.uint8)
        left[vc - r:vc + r, uc - r:uc + r] = patch
        right[vc - s - r:vc - s + r, uc - d - r:uc - d + r] = patch
    return left, right


_P16 = SgbmParams(num_disparities=16)


def test_field_through_three_tiles_is_their_plane_held_above_and_below_and_clipped():
    """Three tiles (right column, row, s): (82, 37, -2), (201, 37, 2), (82, 82, 0). A thin-plate
    spline reproduces a plane (smoothing bends nothing), so the field is that plane between the
    node rows inside the tile rows, the plane at row 37 above them and at row 82 below them
    (constant), and is clipped to the search [-4, 4] where the plane leaves it."""
    pytest.importorskip("cv2")
    from simbench.algorithms.stereo import _tile_samples

    left, right = _patch_pair(120, 300, [(37, 90, -2), (37, 209, 2), (82, 90, 0)], 8)
    # the sub-pixel peak comes from OpenCV's float32 matchTemplate (IPP's CPU dispatch)
    np.testing.assert_allclose(_tile_samples(left, right, -4, 4, _P16),
                               [[82, 37, -2], [201, 37, 2], [82, 82, 0]], **OPENCV_F32)
    field = vertical_disparity_field(left, right, -4, 4, _P16)
    assert field.dtype == np.float32 and field.shape == (120, 300)
    v, u = np.mgrid[0:120, 0:300].astype(float)
    plane = -2 + 4 * (u - 82) / 119 + 2 * (np.clip(v, 37, 82) - 37) / 45
    want = np.clip(plane, -4, 4)
    # nodes 4.2 px apart (300 / 36 px, the outer ones 3.7 px in) and 5.7 px (120 / 21)
    np.testing.assert_allclose(field[43:77, 4:296], want[43:77, 4:296], atol=1e-5)
    np.testing.assert_allclose(field[:37, 4:296], want[:37, 4:296], atol=1e-5)
    np.testing.assert_allclose(field[83:, 4:296], want[83:, 4:296], atol=1e-5)
    assert field.max() == 4.0 and field.min() == -4.0
    assert (field == 4.0).mean() > 0.2 and (field == -4.0).mean() > 0.02


def test_field_of_tiles_in_one_column_is_their_median():
    """Samples that do not span both axes (one tile column) give no spline: their median."""
    pytest.importorskip("cv2")
    left, right = _patch_pair(120, 300, [(15, 90, 1), (60, 90, 2), (105, 90, 4)], 8)
    field = vertical_disparity_field(left, right, -4, 4, _P16)
    assert field.dtype == np.float32 and field.shape == (120, 300)
    # one value everywhere (the median: exactly one of the samples), which is OpenCV's
    # float32 sub-pixel peak (IPP's CPU dispatch: 2.0 or 1.9999998)
    assert np.all(field == field[0, 0])
    np.testing.assert_allclose(field, 2.0, **OPENCV_F32)
    row = _patch_pair(120, 300, [(60, 50, -1), (60, 130, 3), (60, 249, -3)], 8)
    np.testing.assert_allclose(vertical_disparity_field(*row, -4, 4, _P16), -1.0, **OPENCV_F32)


def test_field_without_consistent_samples_is_zero():
    """Four tiles of s = -2, -2, 2, 2 (rows 37, 37, 82, 82): each is 4 px from the median of the
    other three, an outlier: no sample is left, the field is 0 (not NaN)."""
    pytest.importorskip("cv2")
    tiles = [(37, 90, -2), (37, 209, -2), (82, 90, 2), (82, 209, 2)]
    field = vertical_disparity_field(*_patch_pair(120, 300, tiles, 8), -4, 4, _P16)
    assert field.dtype == np.float32
    np.testing.assert_array_equal(field, 0.0)
    # two tiles: fewer than 3 samples, no field either (float32 as well)
    two = vertical_disparity_field(*_patch_pair(120, 300, tiles[:2], 8), -4, 4, _P16)
    assert two.dtype == np.float32 and np.all(two == 0.0)


def test_field_is_a_smoothing_spline():
    """Four tiles of s = 0 around one of s = 1 (all consistent): the smoothing spline does not
    pass through the lone bump (an interpolating one would, to the node grid's 1 %): it keeps
    about 94 % of it."""
    pytest.importorskip("cv2")
    tiles = [(37, 50, 0), (37, 249, 0), (82, 50, 0), (82, 249, 0), (60, 130, 1)]
    field = vertical_disparity_field(*_patch_pair(120, 300, tiles, 8), -4, 4, _P16)
    assert 0.90 < field[60, 122] < 0.96
    assert 0.005 < field[37, 42] < 0.05  # and lifts the zeros near it a little


def test_field_defaults_and_an_empty_search():
    pytest.importorskip("cv2")
    # by default vertical disparities -12..12 px are searched: 12 is found, 13 is not (on
    # uncorrelated noise a match 1 px off is no match), and the field is clipped to 12
    p = SgbmParams(num_disparities=32)
    at_12 = vertical_disparity_field(*_shifted_pair(80, 200, 8, 12, smooth=0), params=p)
    assert at_12.dtype == np.float32 and np.all(at_12 == 12.0)
    np.testing.assert_array_equal(
        vertical_disparity_field(*_shifted_pair(80, 200, 8, 13, smooth=0), params=p), 0.0)
    np.testing.assert_array_equal(
        vertical_disparity_field(*_shifted_pair(80, 200, 8, -13, smooth=0), params=p), 0.0)
    left, right = _patch_pair(120, 300, [(37, 90, -2), (37, 209, 2), (82, 90, 0)], 8)
    for lo, hi in [(3, 1), (0, -1)]:  # lo > hi: nothing searched, no vertical disparity
        got = vertical_disparity_field(left, right, lo, hi, _P16)
        assert got.dtype == np.float32 and got.shape == (120, 300) and np.all(got == 0.0)
    assert np.all(vertical_disparity_field(left, right, -2, -2, _P16) == -2.0)


# --- ZNCC's box filter, its float32 offsets and flat windows -------------------------------------


def test_box_mirrors_the_border_including_the_edge_pixel():
    """borders mirrored d c b a | a b c d (OpenCV's BORDER_REFLECT, SciPy's 'reflect'), not
    d c b | a b c d: the 3 x 3 mean at a corner counts the corner pixel 4 times."""
    pytest.importorskip("cv2")
    from scipy import ndimage

    from simbench.algorithms.stereo import _box

    img = np.random.default_rng(2).uniform(0, 255, (7, 9)).astype(np.float32)
    got = _box(img, 3)
    assert got.dtype == np.float32
    np.testing.assert_allclose(got, ndimage.uniform_filter(img.astype(float), 3, mode="reflect"),
                               rtol=1e-6, atol=1e-4)
    corner = (4 * img[0, 0] + 2 * img[0, 1] + 2 * img[1, 0] + img[1, 1]) / 9
    assert got[0, 0] == pytest.approx(corner, rel=1e-6)


def test_zncc_of_a_faint_texture_on_a_bright_background():
    """An 8-bit left image of grey levels 200 and 201 (variance 0.25): float32 keeps its
    correlation with itself at 1 only after both images are offset by the left's mean
    (x^2 - mean^2 of values near 400 would lose 0.04 of 0.25 to rounding)."""
    pytest.importorskip("cv2")
    rng = np.random.default_rng(0)
    left = (200 + (rng.random((30, 40)) < 0.5)).astype(np.uint8)
    inner = (slice(5, -5), slice(5, -5))
    np.testing.assert_allclose(zncc_against(left, 9)(left.astype(np.float32))[inner], 1.0, atol=1e-5)
    other = (200 + (rng.random((30, 40)) < 0.5)).astype(np.float32)
    win = lambda a, v, u: a[v - 4:v + 5, u - 4:u + 5].ravel()  # noqa: E731
    want = [np.corrcoef(win(left, v, u), win(other, v, u))[0, 1]
            for v, u in [(10, 10), (15, 25), (20, 30)]]
    got = zncc_against(left, 9)(other)
    np.testing.assert_allclose([got[10, 10], got[15, 25], got[20, 30]], want, atol=1e-5)


def test_zncc_of_float64_images_is_computed_in_float32():
    """In float32: float64 images score exactly as their float32 copies (here images of
    eighths of a grey level, which float32 holds exactly, of a mean float32 holds exactly)."""
    pytest.importorskip("cv2")
    rng = np.random.default_rng(0)
    a = rng.integers(0, 2040, (32, 32)) / 8.0
    b = (4 * a + rng.integers(0, 1000, a.shape)) / 8.0
    want = zncc_against(a.astype(np.float32), 9)(b.astype(np.float32))
    assert want.dtype == np.float32
    np.testing.assert_array_equal(zncc_against(a, 9)(b), want)
    np.testing.assert_array_equal(zncc_against(a, 9)(b.astype(np.float32)), want)
    np.testing.assert_array_equal(zncc_against(a.astype(np.float32), 9)(b), want)


@pytest.mark.filterwarnings("error")
def test_zncc_of_a_window_whose_float32_variance_rounds_below_zero():
    """A warped window of almost no variance (78.4 plus 2^-10 on half its pixels): float32
    rounding makes its variance slightly negative. It scores 0, without a RuntimeWarning (no
    square root of a negative product is taken)."""
    pytest.importorskip("cv2")
    rng = np.random.default_rng(5)
    left = rng.integers(0, 256, (30, 40)).astype(np.uint8)
    warped = rng.integers(0, 256, (30, 40)).astype(np.float32)
    warped[:, :20] = np.float32(78.4) + (rng.random((30, 20)) < 0.5) * np.float32(2 ** -10)
    z = zncc_against(left, 9)(warped)
    assert np.all(z[:, :15] == 0.0)
    assert np.abs(z[:, 25:]).max() > 0.2  # the textured part is scored


# --- the right image's sampler -------------------------------------------------------------


def test_sample_right_far_above_or_below_the_image_reads_the_edge_row():
    """A vertical disparity beyond the 16 rows of padding still reads the edge row (the sample
    row is clipped), on a frame wider than it is high as well."""
    pytest.importorskip("cv2")
    v, u = np.mgrid[0:12, 0:40].astype(float)
    right = 10.0 * v + u
    d = np.zeros(right.shape)
    for vertical in (17, 40, 1e4):
        np.testing.assert_array_equal(right_sampler(right, d)(vertical),
                                      np.broadcast_to(right[0], right.shape))
        np.testing.assert_array_equal(right_sampler(right, d)(-vertical),
                                      np.broadcast_to(right[-1], right.shape))


def test_sample_right_is_bilinear_with_0_past_the_side_edges():
    """Half a pixel past the last column (d = -0.5 there) reads half of it: 0 beyond the sides."""
    pytest.importorskip("cv2")
    right = np.tile(np.arange(1.0, 21.0), (6, 1))
    got = right_sampler(right, np.full(right.shape, -0.5))(0)
    np.testing.assert_allclose(got[:, :-1], 0.5 * (right[:, :-1] + right[:, 1:]), atol=1e-5)
    np.testing.assert_allclose(got[:, -1], 0.5 * right[:, -1], atol=1e-5)
    left_edge = right_sampler(right, np.full(right.shape, 0.5))(0)[:, 0]
    np.testing.assert_allclose(left_edge, 0.5 * right[:, 0], atol=1e-5)


# --- the warped pass and the field at each match ---------------------------------------------


def _warp_reference(left, right, field, a, b, params):
    """SGBM of rows a:b on the right image resampled (bicubic, edge rows replicated) at
    (u, v - field)."""
    import cv2

    v, u = np.mgrid[a:b, 0:left.shape[1]].astype(np.float32)
    warped = cv2.remap(right, u, v - field[a:b], cv2.INTER_CUBIC, borderMode=cv2.BORDER_REPLICATE)
    return match(np.ascontiguousarray(left[a:b]), warped, params)


def test_match_warped_band_in_the_middle_keeps_exactly_the_band():
    """Field 2 px on rows 30..39 of 64 (the pair's own vertical disparity): SGBM runs on rows 14..55
    (16 rows of context either side) and only rows 30..39 are kept; there it is SGBM of the
    right image resampled at (u, v - 2), which lines the rows up again."""
    pytest.importorskip("cv2")
    from simbench.algorithms.stereo import _match_warped

    p = SgbmParams(num_disparities=16)
    left, right = _shifted_pair(64, 160, 10, 2)
    field = np.zeros((64, 160), np.float32)
    field[30:40] = 2.0
    out = _match_warped(left, right, field, p)
    assert out.dtype == np.float32 and out.shape == (64, 160)
    assert np.isnan(out[:30]).all() and np.isnan(out[40:]).all()
    np.testing.assert_array_equal(out[30:40], _warp_reference(left, right, field, 14, 56, p)[16:26])
    for row in (30, 39):
        assert np.mean(np.abs(out[row, 20:150] - 10) < 0.5) > 0.9, row


def test_match_warped_band_at_the_top_and_at_the_bottom():
    """A band from row 0 (a sub-pixel field, 2.5 px: bicubic; rows 0..2 read above the image:
    the edge row) has no context rows above; one that ends in the last row none below."""
    pytest.importorskip("cv2")
    from simbench.algorithms.stereo import _match_warped

    p = SgbmParams(num_disparities=16)
    left, right = _shifted_pair(64, 160, 10, 2)
    field = np.zeros((64, 160), np.float32)
    field[:21] = 2.5
    out = _match_warped(left, right, field, p)
    np.testing.assert_array_equal(out[:21], _warp_reference(left, right, field, 0, 37, p)[:21])
    assert np.isnan(out[21:]).all()
    field = np.zeros((64, 160), np.float32)
    field[50:] = 2.0
    out = _match_warped(left, right, field, p)
    np.testing.assert_array_equal(out[50:], _warp_reference(left, right, field, 34, 64, p)[16:])
    assert np.isnan(out[:50]).all()
    # a band from row 17: rows 1..64 go to SGBM, rows 1..16 are context (and row 0 was not)
    field = np.zeros((64, 160), np.float32)
    field[17:30] = 2.0
    out = _match_warped(left, right, field, p)
    assert np.isnan(out[:17]).all() and np.isnan(out[30:]).all()
    np.testing.assert_array_equal(out[17:30], _warp_reference(left, right, field, 1, 46, p)[16:29])


def test_match_warped_threshold_is_inclusive():
    """Rows where |field| reaches WARP_MIN_PX (0.3 px, as float32) are warped; below it none."""
    pytest.importorskip("cv2")
    from simbench.algorithms.stereo import WARP_MIN_PX, _match_warped

    p = SgbmParams(num_disparities=16)
    left, right = _shifted_pair(64, 160, 10, 0)
    field = np.zeros((64, 160), np.float32)
    field[30:40, 50] = -np.float32(WARP_MIN_PX)  # one pixel a row is enough, either sign
    out = _match_warped(left, right, field, p)
    assert out is not None and np.isfinite(out[30:40]).mean() > 0.5
    assert np.isnan(out[:30]).all() and np.isnan(out[40:]).all()
    field[30:40, 50] = np.nextafter(-np.float32(WARP_MIN_PX), np.float32(0))
    assert _match_warped(left, right, field, p) is None


def test_field_at_left_reads_the_field_at_the_match_linearly():
    pytest.importorskip("cv2")
    from simbench.algorithms.stereo import _field_at_left

    v, u = np.mgrid[0:8, 0:30].astype(np.float32)
    field = (0.25 * u + 0.5 * v).astype(np.float32)
    got = _field_at_left(field, np.full(field.shape, 2.5, np.float32))
    np.testing.assert_allclose(got[:, 3:], field[:, 3:] - 0.25 * 2.5, atol=1e-5)  # at u - 2.5
    nan_d = np.full(field.shape, np.nan, np.float32)
    np.testing.assert_allclose(_field_at_left(field, nan_d), field, atol=1e-5)  # NaN: at u
    flat = np.full((8, 30), 2.0, np.float32)  # past the sides: the edge column's field
    for d in (-0.5, 0.5, -3.0, 40.0):
        np.testing.assert_array_equal(_field_at_left(flat, np.full(flat.shape, d, np.float32)), 2.0)


# --- the multi-row matcher: its settings reach every pass, ties, its threshold --------------


def test_multirow_with_negative_disparities_fits_the_field_with_the_given_params():
    """A pair of disparity -4 px (min_disparity -8) and vertical disparity 3 px: the tiles must
    search the given disparities too (the default ones, from 0, find nothing), then the warped
    pass recovers the disparity that plain SGBM loses; float32 out."""
    pytest.importorskip("cv2")
    p = SgbmParams(num_disparities=16, min_disparity=-8)
    left, right = _shifted_pair(96, 200, -4, 3)
    plain = match(left, right, p)
    multi = match_multirow(left, right, shifts=range(-8, 9), params=p)
    assert multi.dtype == np.float32
    good = lambda d: np.mean(np.isfinite(d) & (np.abs(d + 4) < 0.5))  # noqa: E731
    assert good(plain[16:-16, 16:-16]) < 0.3
    assert good(multi[16:-16, 16:-16]) > 0.98


def test_multirow_flat_windows_score_0_and_ties_keep_the_plain_pass():
    """A flat 30 x 40 px square in a pair whose lower half has 3 px of vertical disparity: a
    window inside it has no variance and scores 0 for every candidate. min_zncc = 0 keeps those
    pixels (>= min_zncc), with plain SGBM's disparity where it has one (ties keep the earlier
    pass); any positive threshold drops them all."""
    pytest.importorskip("cv2")
    p = SgbmParams(num_disparities=16)
    left, right = _smooth_pair(96, 240, 10.0, lambda u, v: np.where(v >= 48, 3.0, 0.0))
    left[56:86, 100:140] = 128
    right[53:83, 90:130] = 128
    inner = (slice(60, 82), slice(104, 136))  # 9 px windows wholly inside the square
    plain = match(left, right, p)[inner]
    at_0 = match_multirow(left, right, shifts=range(-4, 5), params=p, min_zncc=0.0)[inner]
    assert np.isfinite(at_0).mean() > 0.5
    has = np.isfinite(plain)
    assert has.sum() > 100
    np.testing.assert_array_equal(at_0[has], plain[has])
    above_0 = match_multirow(left, right, shifts=range(-4, 5), params=p, min_zncc=1e-6)[inner]
    assert np.isnan(above_0).all()
