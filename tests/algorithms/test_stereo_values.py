"""Value-level checks of the stereo module: Eq. 1's invalid inputs, the SGBM settings and its
invalid marker, ZNCC's normalisation, the warp the multi-row matcher scores with, and the
zero-shift row of that matcher (it must be plain SGBM)."""

import numpy as np
import pytest

from simbench.algorithms.stereo import (SgbmParams, _sample_right, _zncc, depth_from_disparity,
                                        horizontal_texture, match, match_multirow,
                                        vertical_disparity_field)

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
    np.testing.assert_allclose(_zncc(a, a, 9)[inner], 1.0, atol=1e-5)
    np.testing.assert_allclose(_zncc(a, 3.0 * a + 17.0 * scale, 9)[inner], 1.0, atol=1e-5)
    np.testing.assert_allclose(_zncc(a, 255.0 * scale - a, 9)[inner], -1.0, atol=1e-5)
    np.testing.assert_allclose(_zncc(a, -2.0 * a, 5)[inner], -1.0, atol=1e-5)


def test_zncc_of_unrelated_and_flat_patches():
    pytest.importorskip("cv2")
    a, b = _texture(seed=1), _texture(seed=2)
    z = _zncc(a, b, 9)[5:-5, 5:-5]
    assert np.abs(z).max() < 0.6 and abs(z.mean()) < 0.1
    flat = np.full((30, 40), 128.0)
    np.testing.assert_array_equal(_zncc(flat, a, 9), 0.0)  # no variance: no correlation, not NaN
    np.testing.assert_array_equal(_zncc(a, flat, 9), 0.0)


def test_zncc_is_a_windowed_pearson_correlation():
    pytest.importorskip("cv2")
    a, b = _texture(seed=3), _texture(seed=4)
    b = 0.5 * a + b  # correlated
    win = 7
    got = _zncc(a, b, win)
    for v, u in [(10, 10), (15, 22), (20, 30)]:
        pa = a[v - 3:v + 4, u - 3:u + 4].ravel()
        pb = b[v - 3:v + 4, u - 3:u + 4].ravel()
        assert got[v, u] == pytest.approx(np.corrcoef(pa, pb)[0, 1], abs=1e-6)  # float32


def test_sample_right_reads_u_minus_d_and_v_minus_the_vertical_disparity():
    pytest.importorskip("cv2")
    v, u = np.mgrid[0:12, 0:20].astype(float)
    right = 10.0 * v + u * u  # curved along u: linear interpolation is visible
    d = np.full(right.shape, 3.0)
    w = _sample_right(right, d, 2)
    np.testing.assert_array_equal(w[2:, 3:], right[:-2, :-3])  # integer offsets: exact samples
    assert w.dtype == np.float32
    half = _sample_right(right, np.full(right.shape, 0.5), 0)
    # bilinear interpolation: the mean of the two neighbours, not (u - 0.5)^2
    np.testing.assert_allclose(half[:, 1:], 0.5 * (right[:, :-1] + right[:, 1:]), atol=1e-9)
    # left of the image and where the disparity is NaN: 0 ...
    assert np.all(w[:, :3] == 0.0)
    nan_d = d.copy()
    nan_d[5, 7] = np.nan
    assert _sample_right(right, nan_d, 0)[5, 7] == 0.0
    # ... above or below it: the edge row (a correlation window reaching past the edge)
    np.testing.assert_array_equal(w[:2, 3:], np.broadcast_to(right[0, :-3], (2, 17)))
    np.testing.assert_array_equal(_sample_right(right, d, -3)[-3:, 3:],
                                  np.broadcast_to(right[-1, :-3], (3, 17)))
    # a vertical disparity per pixel, and 8-bit images in
    per_pixel = np.where(u < 10, 1.0, -1.0)
    got = _sample_right(right, d, per_pixel)
    np.testing.assert_array_equal(got[1:-1, 3:10], right[:-2, :7])
    np.testing.assert_array_equal(got[1:-1, 10:], right[2:, 7:17])
    assert _sample_right(right.astype(np.uint8), d, 0)[5, 7] == right[5, 4]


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
