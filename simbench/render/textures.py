"""Albedo textures and the D435i's IR dot pattern (numpy only).

Stereo needs texture at the right scale (FINDINGS.md, rendering): features of 3-10 image px
at working range; 1 px features alias. A texture pixel maps to `scale` metres on a surface
(metres per texture pixel); at range R (m) the camera sees fx / R image px per metre, so a
physical feature of s metres spans s fx / R image px. Features of 3-10 image px at
0.4-1.5 m therefore need physical features of about 3-30 mm (`feature_size_for_range`).
`albedo_texture` puts its features on 3-10 texture px, so `texture_scale_m(
feature_size_for_range(R))` = R / fx makes one texture pixel about one image pixel at range
R. Grazing views foreshorten one direction by the sine of the grazing angle and refraction
makes underwater surfaces look closer (by about 1 / n vertically), so prefer the nearer end.

`DEFAULT_TEXTURE_SCALE_M` is that rule at `WORKING_RANGE_M` (0.8 m, Table II's ranges
41.8-82.9 cm): 1.79 mm per texture pixel, a 1024 px tile covers 1.83 m.
"""

from __future__ import annotations

import math

import numpy as np

FX_PX = 446.8
"""D435i focal length at 848x480 (px)."""

FEATURE_PX = (3.0, 10.0)
"""Feature sizes stereo matches well (px), FINDINGS.md."""

WORKING_RANGE_M = 0.8
"""Range (m) the default texture scale is tuned for."""

TEXTURE_PX = 1024
"""Default texture side (px)."""


def _geomean(value) -> float:
    """A scalar, or the geometric mean of a (lo, hi) pair."""
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.size not in (1, 2) or np.any(arr <= 0) or not np.all(np.isfinite(arr)):
        raise ValueError(f"feature sizes must be a value or (lo, hi) pair > 0, got {value!r}")
    return float(np.exp(np.mean(np.log(arr))))


def feature_size_for_range(range_m, fx: float = FX_PX, px=FEATURE_PX) -> tuple:
    """(smallest, largest) physical feature (m) that spans px = (lo, hi) image px at range_m.

    range_m: camera-to-surface distance (m), scalar or array; fx: focal length (px).
    """
    r = np.asarray(range_m, dtype=float)
    lo, hi = px
    return lo * r / fx, hi * r / fx


def texture_scale_m(feature_m, feature_px=FEATURE_PX) -> float:
    """Metres per texture pixel that make texture features of feature_px (px) measure
    feature_m (m) on the surface. Each may be a value or a (lo, hi) pair (geometric mean)."""
    return _geomean(feature_m) / _geomean(feature_px)


DEFAULT_TEXTURE_SCALE_M = texture_scale_m(feature_size_for_range(WORKING_RANGE_M))
"""Metres per texture pixel used by render.meshes' UVs by default (WORKING_RANGE_M / FX_PX)."""


def _rng(seed) -> np.random.Generator:
    ok = isinstance(seed, np.random.SeedSequence) or (
        isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0)
    if not ok:
        raise ValueError(f"seed must be an int >= 0 or a numpy.random.SeedSequence, got {seed!r}")
    return np.random.default_rng(seed)


def _band_filter(size_px: int, feature_px: tuple[float, float]) -> np.ndarray:
    """Radial amplitude filter (size, size//2+1): 1/f inside the band, 0 outside.

    A feature of s px is half a period: frequency 1 / (2 s) cycles/px. Amplitude 1/f gives
    equal power per octave, so every feature size in the band is equally present.
    """
    lo_px, hi_px = feature_px
    if not (1.0 < lo_px <= hi_px <= size_px / 4):
        raise ValueError(f"feature_px must be (lo, hi) px with 1 < lo <= hi <= size_px / 4, "
                         f"got {feature_px!r}")
    fy = np.fft.fftfreq(size_px)[:, None]
    fx = np.fft.rfftfreq(size_px)[None, :]
    f = np.hypot(fx, fy)
    band = (f >= 1.0 / (2.0 * hi_px)) & (f <= 1.0 / (2.0 * lo_px))
    return np.where(band, 1.0 / np.maximum(f, 1e-12), 0.0)


def _equalize(values: np.ndarray) -> np.ndarray:
    """Map values monotonically onto a uniform histogram in [0, 1] (std 0.289): each value's
    rank (ties in input order). Distinct values have one sorted order, so NumPy's fast
    (introsort, SIMD where the CPU has it) argsort gives the same ranks as a stable sort on
    every CPU; only where two values tie does the stable sort decide (measured: the stable
    sort of a 1024 x 1024 texture took 0.16 s, the fast one 0.04 s, 17 textures a scene)."""
    flat = values.reshape(-1)
    order = np.argsort(flat)
    ordered = flat[order]
    if np.any(ordered[1:] == ordered[:-1]):
        order = np.argsort(flat, kind="stable")
    ranks = np.empty(flat.size)
    ranks[order] = np.arange(flat.size)
    return (ranks / (flat.size - 1)).reshape(values.shape)


def albedo_texture(seed, size_px: int = TEXTURE_PX, feature_px=FEATURE_PX) -> np.ndarray:
    """A seeded, tileable, band-limited texture: float32 (size_px, size_px) in [0, 1].

    White noise filtered to features (half periods) of feature_px = (lo, hi) texture px,
    made periodic by construction (FFT), then histogram-equalized for high contrast
    (uniform in [0, 1]). Multiply by an obstacle's albedo for its reflectance. seed: int
    >= 0 or SeedSequence (not consumed).
    """
    size_px = int(size_px)
    lo_px, hi_px = (float(v) for v in feature_px)
    noise = _rng(seed).standard_normal((size_px, size_px))
    spectrum = np.fft.rfft2(noise) * _band_filter(size_px, (lo_px, hi_px))
    field = np.fft.irfft2(spectrum, s=(size_px, size_px))
    return _equalize(field).astype(np.float32)


def _dot_centres(rng, width: int, height: int, n_dots: int, margin: float) -> np.ndarray:
    """(n_dots, 2) sub-pixel (x, y) centres (px): one per cell of a jittered grid, cells
    picked at random, each kept `margin` px from its cell's border so dots stay apart."""
    nx = max(1, round(math.sqrt(n_dots * width / height)))
    ny = max(1, math.ceil(n_dots / nx))
    cw, ch = width / nx, height / ny
    cells = rng.choice(nx * ny, size=n_dots, replace=False)
    mx, my = min(margin, cw / 4), min(margin, ch / 4)
    jitter = rng.random((n_dots, 2))
    x = (cells % nx) * cw + mx + jitter[:, 0] * (cw - 2 * mx)
    y = (cells // nx) * ch + my + jitter[:, 1] * (ch - 2 * my)
    return np.stack([x, y], axis=1) - 0.5  # pixel centres at integer coordinates


def dot_pattern(seed, width: int = 848, height: int = 480, n_dots: int = 5000,
                radius_px: float = 1.0) -> np.ndarray:
    """A pseudo-random IR dot pattern image for the D435i projector: float32 (height, width).

    Smooth Gaussian dots (sigma = radius_px px) of peak brightness 0.6-1.0 on black, at
    jittered-grid positions, combined by maximum so each dot stays its own local maximum.
    Values in [0, 1]. seed: int >= 0 or SeedSequence.
    """
    if n_dots < 1 or n_dots > width * height // 16 or radius_px <= 0:
        raise ValueError(f"n_dots must be in [1, width*height/16] and radius_px > 0, "
                         f"got {n_dots!r}, {radius_px!r}")
    rng = _rng(seed)
    centres = _dot_centres(rng, width, height, n_dots, margin=2.0 * radius_px)
    peak = rng.uniform(0.6, 1.0, n_dots)
    reach = int(math.ceil(3.0 * radius_px))
    offsets = np.arange(-reach, reach + 1)
    px = np.rint(centres[:, 0])[:, None, None] + offsets[None, None, :]
    py = np.rint(centres[:, 1])[:, None, None] + offsets[None, :, None]
    d2 = (px - centres[:, 0, None, None]) ** 2 + (py - centres[:, 1, None, None]) ** 2
    value = peak[:, None, None] * np.exp(-d2 / (2.0 * radius_px**2))
    px, py, value = np.broadcast_arrays(px, py, value)
    inside = (px >= 0) & (px < width) & (py >= 0) & (py < height)
    image = np.zeros(height * width)
    flat = (py[inside] * width + px[inside]).astype(np.int64)
    np.maximum.at(image, flat, value[inside])
    return image.reshape(height, width).astype(np.float32)
