"""Eq. 1 and the SGBM matcher on a pair of known disparity."""

import numpy as np
import pytest

from simbench.algorithms.stereo import depth_from_disparity, match


def test_eq1_d435i_numbers():
    # f = 446.8 px, B = 50 mm: a 40 px disparity is 0.5585 m away
    assert depth_from_disparity(40.0, 0.05, 446.8) == pytest.approx(0.5585)


def test_eq1_invalid_disparities_are_nan():
    z = depth_from_disparity(np.array([np.nan, 0.0, -3.0, 10.0]), 0.05, 446.8)
    assert np.isnan(z[:3]).all() and z[3] == pytest.approx(2.234)


@pytest.mark.parametrize("kwargs, name", [({"baseline": 0.0, "focal_px": 400}, "baseline"),
                                          ({"baseline": 0.05, "focal_px": -1}, "focal_px")])
def test_eq1_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        depth_from_disparity(10.0, **kwargs)


def test_sgbm_recovers_a_known_shift():
    pytest.importorskip("cv2")
    rng = np.random.default_rng(3)
    coarse = rng.integers(0, 256, (60, 110)).astype(np.uint8)
    tex = np.kron(coarse, np.ones((4, 4), np.uint8))  # features of 4 px
    shift = 23
    left = tex[:, :320]
    right = tex[:, shift:shift + 320]
    disp = match(np.ascontiguousarray(left), np.ascontiguousarray(right))
    inner = disp[20:-20, 150:-20]
    assert np.isfinite(inner).mean() > 0.95
    assert np.nanmedian(np.abs(inner - shift)) < 0.25


def test_multirow_matcher_survives_vertical_disparity():
    """A 5-row vertical offset (as refraction gives near range) defeats row-based SGBM;
    the vertical-disparity search recovers the horizontal disparity."""
    pytest.importorskip("cv2")
    from simbench.algorithms.stereo import match_multirow

    rng = np.random.default_rng(4)
    tex = np.kron(rng.integers(0, 256, (40, 110)).astype(np.uint8), np.ones((4, 4), np.uint8))
    shift, rows = 23, 5
    left = np.ascontiguousarray(tex[10:130, :320])
    right = np.ascontiguousarray(tex[10 - rows:130 - rows, shift:shift + 320])
    plain = match(left, right)[20:-20, 150:-20]
    multi = match_multirow(left, right, shifts=tuple(range(-8, 9)))[20:-20, 150:-20]
    good = lambda d: np.isfinite(d) & (np.abs(d - shift) < 0.5)  # noqa: E731
    assert good(plain).mean() < 0.5
    assert good(multi).mean() > 0.95


def test_horizontal_texture_is_the_horizontal_gradient_and_blind_to_horizontal_edges():
    from simbench.algorithms.stereo import horizontal_texture

    x = np.arange(40, dtype=float)
    ramp = np.tile(3.0 * x, (30, 1))  # 3 grey levels per px along x
    got = horizontal_texture(ramp, 5)
    np.testing.assert_allclose(got[5:-5, 5:-5], 3.0, atol=1e-12)
    rows = np.tile(np.where(np.arange(30) % 6 < 3, 0.0, 255.0)[:, None], (1, 40))  # horizontal bands
    assert np.max(horizontal_texture(rows, 5)) == pytest.approx(0.0, abs=1e-9)
    assert np.max(horizontal_texture(np.full((30, 40), 128.0))) == pytest.approx(0.0, abs=1e-9)
    cols = rows.T.copy()  # vertical bands: all texture is horizontal
    assert np.max(horizontal_texture(cols, 5)) > 50
    with pytest.raises(ValueError, match="window"):
        horizontal_texture(ramp, 4)
