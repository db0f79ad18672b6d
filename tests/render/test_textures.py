"""Albedo textures (scale, contrast, tiling) and the IR dot pattern."""

import numpy as np
from hypothesis import given, settings, strategies as st
import pytest

from simbench.render.textures import (DEFAULT_TEXTURE_SCALE_M, FX_PX, albedo_texture, dot_pattern,
                                      feature_size_for_range, texture_scale_m)

SIZE = 512


@pytest.fixture(scope="module")
def tex():
    return albedo_texture(3, size_px=SIZE)


def spectral_feature_px(t: np.ndarray) -> float:
    """Feature size (px) = half the period at the power spectrum's radial centroid."""
    power = np.abs(np.fft.fft2(t - t.mean())) ** 2
    f = np.hypot(*np.meshgrid(np.fft.fftfreq(t.shape[1]), np.fft.fftfreq(t.shape[0])))
    return 1.0 / (2.0 * float((f * power).sum() / power.sum()))


def autocorrelation_zero_px(t: np.ndarray) -> int:
    """First lag (px, along rows and columns, averaged) where the autocorrelation turns < 0."""
    spec = np.abs(np.fft.fft2(t - t.mean())) ** 2
    ac = np.fft.ifft2(spec).real
    return (int(np.argmax(ac[0] < 0)) + int(np.argmax(ac[:, 0] < 0))) / 2


def test_texture_deterministic_float32_in_unit_range(tex):
    assert tex.dtype == np.float32 and tex.shape == (SIZE, SIZE)
    assert np.array_equal(tex, albedo_texture(3, size_px=SIZE))
    assert not np.array_equal(tex, albedo_texture(4, size_px=SIZE))
    assert tex.min() >= 0.0 and tex.max() <= 1.0
    assert tex.std() > 0.15


def test_texture_feature_size_within_3_to_10_px(tex):
    assert 3.0 <= spectral_feature_px(tex) <= 10.0
    assert 3.0 <= autocorrelation_zero_px(tex) <= 10.0


def test_texture_feature_size_follows_the_band():
    coarse = albedo_texture(0, size_px=SIZE, feature_px=(8, 20))
    assert spectral_feature_px(coarse) > 2.0 * spectral_feature_px(albedo_texture(0, SIZE))


def test_texture_has_little_power_at_1_px_features(tex):
    power = np.abs(np.fft.fft2(tex - tex.mean())) ** 2
    f = np.hypot(*np.meshgrid(np.fft.fftfreq(SIZE), np.fft.fftfreq(SIZE)))
    assert power[f > 1.0 / 4.0].sum() / power.sum() < 0.02  # features under 2 px


def test_texture_is_tileable(tex):
    inner_x = np.abs(np.diff(tex, axis=1)).mean()
    inner_y = np.abs(np.diff(tex, axis=0)).mean()
    assert np.abs(tex[:, 0] - tex[:, -1]).mean() < 1.3 * inner_x
    assert np.abs(tex[0] - tex[-1]).mean() < 1.3 * inner_y
    far = np.abs(tex[:, 0] - tex[:, SIZE // 2]).mean()
    assert inner_x < 0.6 * far  # neighbours are much closer than unrelated columns


def test_texture_refuses_aliasing_features():
    with pytest.raises(ValueError, match="feature_px"):
        albedo_texture(0, size_px=64, feature_px=(1, 4))


def test_scale_rule_maps_texture_px_to_image_px():
    lo, hi = feature_size_for_range(1.5)
    assert (lo, hi) == pytest.approx((3 * 1.5 / FX_PX, 10 * 1.5 / FX_PX))
    assert feature_size_for_range(0.4)[0] == pytest.approx(0.0027, abs=1e-4)  # ~3 mm
    assert hi == pytest.approx(0.0336, abs=1e-4)  # ~30 mm
    assert texture_scale_m(feature_size_for_range(0.9)) == pytest.approx(0.9 / FX_PX)
    assert texture_scale_m(0.01, 5.0) == pytest.approx(0.002)
    assert DEFAULT_TEXTURE_SCALE_M == pytest.approx(0.8 / FX_PX)


def _local_maxima(img: np.ndarray, floor: float = 0.05) -> int:
    c = img[1:-1, 1:-1]
    m = c > floor
    h, w = img.shape
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dx or dy:
                m &= c > img[1 + dy:h - 1 + dy, 1 + dx:w - 1 + dx]
    return int(m.sum())


@pytest.mark.parametrize("n_dots", [500, 5000])
def test_dot_pattern_has_about_n_dots_maxima(n_dots):
    dots = dot_pattern(1, n_dots=n_dots)
    assert dots.shape == (480, 848) and dots.dtype == np.float32
    assert dots.min() >= 0.0 and dots.max() <= 1.0
    assert 0.97 * n_dots <= _local_maxima(dots) <= n_dots


def test_dot_pattern_deterministic_and_smooth():
    a = dot_pattern(2, n_dots=2000, radius_px=1.5)
    assert np.array_equal(a, dot_pattern(2, n_dots=2000, radius_px=1.5))
    assert not np.array_equal(a, dot_pattern(3, n_dots=2000, radius_px=1.5))
    assert (a > 0.5 * a.max()).sum() > 2000  # dots cover several pixels each, not single ones


@settings(max_examples=30, deadline=None)
@given(st.lists(st.sampled_from([-1.0, 0.0, 0.5, 2.0, 7.0]), min_size=2, max_size=40),
       st.integers(0, 2**16))
def test_equalize_is_the_stable_rank_whatever_the_ties(values, seed):
    """Histogram equalization ranks values, ties in input order, exactly as a stable sort
    does: the fast path is taken only where no two values tie."""
    from simbench.render.textures import _equalize

    rng = np.random.default_rng(seed)
    for x in (np.array(values), rng.standard_normal(len(values))):
        ranks = np.empty(x.size)
        ranks[np.argsort(x, kind="stable")] = np.arange(x.size)
        np.testing.assert_array_equal(_equalize(x), ranks / (x.size - 1))
