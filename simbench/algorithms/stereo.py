"""Stereo depth: Eq. 1, a semi-global matcher (OpenCV SGBM, imported only when used) and a
refraction-tolerant one that also follows the vertical disparity refraction gives."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np


def depth_from_disparity(disparity, baseline, focal_px):
    """Z = B f / (P_L - P_R) (Eq. 1).

    disparity: horizontal disparity u_L - u_R (px); baseline: B (m); focal_px: f (px).
    Returns z-depth along the left camera's optical axis (m); NaN where the disparity is
    NaN or not positive (no match, or a point at infinity).
    """
    if not baseline > 0:
        raise ValueError(f"baseline must be > 0 m, got {baseline}")
    if not focal_px > 0:
        raise ValueError(f"focal_px must be > 0 px, got {focal_px}")
    d = np.asarray(disparity, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(d > 0, baseline * focal_px / d, np.nan)
    return z[()] if z.ndim == 0 else z


def horizontal_texture(image, window: int = 5) -> np.ndarray:
    """Mean absolute horizontal intensity gradient (grey levels / px) over a window x window
    neighbourhood of each pixel of an (H, W) image: how much a horizontal (disparity) search
    has to lock onto. A textureless sky reflection and a horizontal edge (the aperture problem)
    both score near 0; a stereo camera masks such pixels (the D435's texture threshold).
    """
    from scipy import ndimage

    if window < 1 or window % 2 == 0:
        raise ValueError(f"window must be an odd number of px >= 1, got {window}")
    img = np.asarray(image, float)
    if img.ndim != 2:
        raise ValueError(f"image must be (H, W), got shape {img.shape}")
    gx = np.abs(ndimage.sobel(img, axis=1)) / 8.0  # Sobel sums 4 weighted 2-px differences
    return ndimage.uniform_filter(gx, window)


@dataclass(frozen=True)
class SgbmParams:
    """OpenCV StereoSGBM settings (px unless noted). Defaults tuned on through-water renders:
    3-way mode, 7 px blocks, smoothness P1 = 8 * 7^2, P2 = 32 * 7^2, uniqueness 5 %, 128
    disparities (near pixels reach ~110 px at 8.5 cm camera height)."""

    num_disparities: int = 128
    block_size: int = 7
    uniqueness_ratio: int = 5
    speckle_window: int = 100
    speckle_range: int = 2
    disp12_max_diff: int = 1
    pre_filter_cap: int = 31
    min_disparity: int = 0


def _cv2():
    try:
        import cv2
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError("stereo.match needs OpenCV: pip install 'simbench[vision]'") from exc
    return cv2


def _pair(left, right) -> tuple[np.ndarray, np.ndarray]:
    left, right = np.asarray(left), np.asarray(right)
    if left.shape != right.shape or left.ndim != 2 or left.dtype != np.uint8:
        raise ValueError("left and right must be 8-bit mono images of the same shape (H, W)")
    return left, right


def match(left, right, params: SgbmParams = SgbmParams()):
    """Disparity (px, float32, NaN = invalid) of a rectified 8-bit pair (H, W) by SGBM."""
    cv2 = _cv2()
    left, right = _pair(left, right)
    if params.num_disparities % 16 or params.block_size % 2 == 0:
        raise ValueError("num_disparities must be a multiple of 16 and block_size odd")
    b2 = params.block_size**2
    sgbm = cv2.StereoSGBM_create(
        minDisparity=params.min_disparity, numDisparities=params.num_disparities,
        blockSize=params.block_size, P1=8 * b2, P2=32 * b2,
        disp12MaxDiff=params.disp12_max_diff, preFilterCap=params.pre_filter_cap,
        uniquenessRatio=params.uniqueness_ratio, speckleWindowSize=params.speckle_window,
        speckleRange=params.speckle_range, mode=cv2.STEREO_SGBM_MODE_SGBM_3WAY,
    )
    raw = sgbm.compute(left, right).astype(np.float32) / 16.0
    raw[raw <= params.min_disparity - 1 + 1e-6] = np.nan
    return raw


# --- the refraction-tolerant matcher ---------------------------------------------------------

TILE_PX_AT_848 = 32
"""Side (px) of the tiles whose vertical disparity the field is fitted to, at the D435i's 848 px
width, scaled with the image width (MIN_TILE_PX at least)."""
MIN_TILE_PX = 20
"""Smallest tile side (px)."""
TILE_STEP = (2.0, 1.25)
"""Spacing of the tile grid (columns, rows) in tile sides: 168 tiles at 848x480, 99 at 424x240."""
MIN_TILE_STD = 2.0
"""A tile of less contrast (standard deviation, grey levels) gives no sample."""
MIN_TILE_ZNCC = 0.3
"""A tile's best 2-D match must correlate at least this well to give a sample."""
FIELD_OUTLIER_PX = 1.5
"""A tile sample further than this (px) from the median of its 8 nearest samples is dropped."""
FIELD_SMOOTHING = 1e-2
"""Smoothing of the thin-plate spline through the tile samples (coordinates in image sizes)."""
FIELD_NODES = (36, 21)
"""The spline is evaluated on this (columns, rows) grid of nodes and interpolated bilinearly."""
WARP_MIN_PX = 0.3
"""Pixels whose match has a field below this (px) keep plain SGBM only (and rows where it
stays below it everywhere get no second pass)."""
WARP_MARGIN_PX = 16
"""Rows of context above and below the warped band given to SGBM and not kept."""
ZNCC_MIN_VARIANCE = 1e-2
"""A correlation window of less variance (grey levels^2) is flat: it correlates with nothing
(float32 rounding alone reaches about 1e-3 there)."""
REFINE_PX = (-0.5, 0.0, 0.5)
"""Vertical offsets (px) around its vertical disparity (plain pass: 0; warped pass: the field)
at which each match is scored; its best score counts."""
SCORE_THREADS = 2
"""Threads scoring those offsets at once (OpenCV and NumPy release the GIL), at most as many
as OpenCV itself uses."""


def _box(img: np.ndarray, window: int) -> np.ndarray:
    """Mean over window x window px (float32; borders mirrored: d c b a | a b c d)."""
    cv2 = _cv2()
    return cv2.boxFilter(img, cv2.CV_32F, (window, window), borderType=cv2.BORDER_REFLECT)


def zncc_against(left: np.ndarray, window: int):
    """A scorer: warped image -> zero-mean normalised cross-correlation with ``left`` over
    window x window px; 0 where a window's variance is below ZNCC_MIN_VARIANCE. In float32,
    both images offset by the left's mean first (ZNCC ignores offsets)."""
    offset = np.float32(np.mean(left))
    lf = np.asarray(left, np.float32) - offset
    ml = _box(lf, window)
    vl = _box(lf * lf, window) - ml * ml
    left_textured = vl >= ZNCC_MIN_VARIANCE

    def score(warped: np.ndarray) -> np.ndarray:
        w = np.asarray(warped, np.float32) - offset
        mw = _box(w, window)
        cov = _box(lf * w, window) - ml * mw
        vw = _box(w * w, window) - mw * mw
        textured = left_textured & (vw >= ZNCC_MIN_VARIANCE)
        den = np.sqrt(vl * vw, where=textured, out=np.ones_like(cov))
        return np.divide(cov, den, where=textured, out=np.zeros_like(cov))

    return score


def _pixel_grid(shape) -> tuple[np.ndarray, np.ndarray]:
    h, w = shape
    return np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))


def right_sampler(right: np.ndarray, disparity: np.ndarray):
    """vertical -> right sampled at (u - d, v - vertical), bilinear (float32): what each left
    pixel matched at that vertical disparity (px, scalar or (H, W)). 0 where d is NaN or
    u - d leaves the image; a row above or below the image reads the edge row (a correlation
    window reaching past the top or bottom edge)."""
    cv2 = _cv2()
    h = right.shape[0]
    pad = 16
    padded = cv2.copyMakeBorder(np.asarray(right, np.float32), pad, pad, 0, 0, cv2.BORDER_REPLICATE)
    u, v = _pixel_grid(right.shape)
    d = np.asarray(disparity, np.float32)
    mx = np.where(np.isfinite(d), u - d, np.float32(-1e6)).astype(np.float32)

    def sample(vertical) -> np.ndarray:
        my = np.clip(v - np.asarray(vertical, np.float32), -pad, h - 1 + pad) + pad
        return cv2.remap(padded, mx, my.astype(np.float32), cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_CONSTANT, borderValue=0)

    return sample


def _peak(res: np.ndarray) -> tuple[int, int, float]:
    """(row, column, value) of a correlation map's maximum."""
    _, top, _, (j, i) = _cv2().minMaxLoc(res)
    return i, j, top


def _tile_sample(left, right, left2, right2, vc, uc, r, lo, hi, dmin, dmax):
    """(u_R, s) of the tile of half side r centred on left pixel (uc, vc), or None: its best
    2-D match over vertical disparities s in [lo, hi] and disparities [dmin, dmax] (those
    the right image holds), first on the half-resolution pair, then at full resolution
    within 2 px of that."""
    cv2 = _cv2()
    template = left[vc - r:vc + r, uc - r:uc + r]
    db = min(dmax, uc - r)
    if cv2.meanStdDev(template)[1][0, 0] < MIN_TILE_STD or db < dmin:
        return None
    c, v2, u2 = r // 2, vc // 2, uc // 2
    s1, s0, d1, d0 = hi // 2, -(-lo // 2), db // 2, -(-dmin // 2)
    if d0 > d1:
        return None
    i, j, _ = _peak(cv2.matchTemplate(right2[v2 - c - s1:v2 + c - s0, u2 - c - d1:u2 + c - d0],
                                      left2[v2 - c:v2 + c, u2 - c:u2 + c], cv2.TM_CCOEFF_NORMED))
    s_c, d_c = 2 * (s1 - i), 2 * (d1 - j)
    sa, sb, da, db = max(s_c - 2, lo), min(s_c + 2, hi), max(d_c - 2, dmin), min(d_c + 2, db)
    if da > db:
        return None
    res = cv2.matchTemplate(right[vc - r - sb:vc + r - sa, uc - r - db:uc + r - da], template,
                            cv2.TM_CCOEFF_NORMED)
    i, j, top = _peak(res)
    n_s, n_d = res.shape
    edge = (i == 0 and sb < hi) or (i == n_s - 1 and sa > lo) or (j == 0 and db < dmax) or \
        (j == n_d - 1 and da > dmin)  # the best match may lie beyond the window searched
    if edge or not top >= MIN_TILE_ZNCC:
        return None
    frac = 0.0
    if 0 < i < n_s - 1:  # parabola through the peak and its vertical neighbours
        a, b, c_ = res[i - 1, j], res[i, j], res[i + 1, j]
        frac = 0.5 * (a - c_) / (a - 2 * b + c_) if a - 2 * b + c_ < 0 else 0.0
    return uc - (db - j), sb - (i + frac)


def _tile_samples(left, right, lo: int, hi: int, params: SgbmParams) -> np.ndarray:
    """(N, 3) samples of the vertical disparity: right column u_R (px), left row v (px),
    s = v_L - v_R (px), one per textured tile of a grid over the left image. Tiles sit where
    the right image holds their whole vertical search (rows v - hi to v - lo): near the top
    and bottom edges a cut search could only find a false match."""
    h, w = left.shape
    tile = max(MIN_TILE_PX, 2 * round(TILE_PX_AT_848 * w / 848 / 2))
    r = tile // 2
    v0, v1 = r + max(hi, 0) + 1, h - r + min(lo, 0) - 1  # 1 px for the half-resolution step
    u0, u1 = r + max(params.min_disparity, 0) + 1, w - r + min(params.min_disparity, 0) - 1
    if v0 > v1 or u0 > u1:
        return np.zeros((0, 3))
    dmin, dmax = params.min_disparity, params.min_disparity + params.num_disparities - 1
    left2, right2 = _cv2().pyrDown(left), _cv2().pyrDown(right)
    rows = np.linspace(v0, v1, round((v1 - v0) / (TILE_STEP[1] * tile)) + 1).astype(int)
    cols = np.linspace(u0, u1, round((u1 - u0) / (TILE_STEP[0] * tile)) + 1).astype(int)
    out = []
    for vc in rows:
        for uc in cols:
            got = _tile_sample(left, right, left2, right2, vc, uc, r, lo, hi, dmin, dmax)
            if got is not None:
                out.append((got[0], vc, got[1]))
    return np.array(out, float).reshape(-1, 3)


def _consistent(xy: np.ndarray, s: np.ndarray) -> np.ndarray:
    """True for the samples within FIELD_OUTLIER_PX of the median of their 8 nearest."""
    from scipy.spatial import cKDTree

    if len(s) < 4:
        return np.ones(len(s), bool)
    _, near = cKDTree(xy).query(xy, k=min(9, len(s)))
    return np.abs(s - np.median(s[near[:, 1:]], axis=1)) < FIELD_OUTLIER_PX


def vertical_disparity_field(left, right, lo: int = -12, hi: int = 12,
                             params: SgbmParams = SgbmParams()) -> np.ndarray:
    """The vertical disparity s = v_L - v_R (px, float32, (H, W)) of a rectified 8-bit pair,
    smooth, by right column u_R and left row v: the right pixel (u_R, v - s) matches a left
    pixel of row v. Refraction at the water gives it (it grows with bearing and nearness);
    in air it is 0. From the best 2-D match of a grid of tiles (vertical disparities lo to
    hi px, the disparities of ``params``): a smoothing thin-plate spline through the tiles
    that agree with their neighbours, held constant above and below the tile rows, clipped
    to [lo, hi]; 0 without samples, their median if they do not span both axes."""
    from scipy.interpolate import RBFInterpolator

    left, right = _pair(left, right)
    h, w = left.shape
    if lo >= hi:
        return np.full((h, w), float(lo) if lo == hi else 0.0, np.float32)
    samples = _tile_samples(left, right, lo, hi, params)
    if len(samples) < 3:
        return np.zeros((h, w), np.float32)
    xy, s = samples[:, :2] / (w, h), samples[:, 2]
    keep = _consistent(xy, s)
    xy, s = xy[keep], s[keep]
    if len(s) < 3 or len(np.unique(xy[:, 0])) < 2 or len(np.unique(xy[:, 1])) < 2:
        return np.full((h, w), np.median(s) if len(s) else 0.0, np.float32)
    spline = RBFInterpolator(xy, s, kernel="thin_plate_spline", smoothing=FIELD_SMOOTHING)
    nx, ny = FIELD_NODES  # node k where cv2.resize puts source pixel k
    gx, gy = ((np.arange(nx) + 0.5) * w / nx - 0.5) / w, ((np.arange(ny) + 0.5) * h / ny - 0.5) / h
    gy = np.clip(gy, xy[:, 1].min(), xy[:, 1].max())  # constant above and below the tiles
    nodes = spline(np.stack(np.meshgrid(gx, gy), -1).reshape(-1, 2)).reshape(ny, nx)
    field = _cv2().resize(nodes.astype(np.float32), (w, h), interpolation=_cv2().INTER_LINEAR)
    return np.clip(field, lo, hi)


def _match_warped(left, right, field, params: SgbmParams):
    """SGBM disparity (px, NaN outside) of the band of rows where |field| >= WARP_MIN_PX, on the
    right image resampled at (u, v - field): rows brought back onto the left's; None if no
    row needs it."""
    cv2 = _cv2()
    h = left.shape[0]
    rows = np.nonzero(np.abs(field).max(axis=1) >= WARP_MIN_PX)[0]
    if rows.size == 0:
        return None
    a, b = max(rows[0] - WARP_MARGIN_PX, 0), min(rows[-1] + 1 + WARP_MARGIN_PX, h)
    u, v = _pixel_grid(left.shape)
    warped = cv2.remap(right, u[a:b], v[a:b] - field[a:b], cv2.INTER_CUBIC,
                       borderMode=cv2.BORDER_REPLICATE)
    out = np.full(left.shape, np.nan, np.float32)
    out[a:b] = match(np.ascontiguousarray(left[a:b]), warped, params)
    out[a:a + WARP_MARGIN_PX if a > 0 else a] = np.nan
    out[b - WARP_MARGIN_PX if b < h else b:b] = np.nan
    return out


def _field_at_left(field, disparity):
    """The field (by right column) at each left pixel's match u - d (px; at u where d is NaN)."""
    u, v = _pixel_grid(field.shape)
    cv2 = _cv2()
    mx = np.where(np.isfinite(disparity), u - disparity, u).astype(np.float32)
    return cv2.remap(field, mx, v, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def match_multirow(left, right, shifts=tuple(range(-12, 13)), params: SgbmParams = SgbmParams(),
                   window: int = 9, min_zncc: float = 0.7):
    """SGBM that tolerates vertical disparity (px, float32, NaN = invalid).

    left, right: rectified 8-bit mono pair (H, W); shifts: vertical disparities v_L - v_R
    (px) to search, as their range min..max (any step between is found); params: SGBM
    settings of both passes; window: ZNCC window (px); min_zncc: lowest ZNCC kept.
    Returns the horizontal disparity u_L - u_R (px, (H, W)), as Eq. 1 expects.

    Refraction at the water breaks the epipolar constraint of a rectified pair: near,
    wide-bearing underwater points reach several pixels of vertical disparity (about
    +-10 px in the bottom corners at 8.5 cm and 848x480), and a row-based matcher loses
    them. That vertical disparity is smooth over the image (it grows with bearing and
    nearness and is 0 in air, near the centre column and towards the horizon), so this
    1. runs plain SGBM (``match``);
    2. fits its field (``vertical_disparity_field``: a 2-D match of a grid of tiles);
    3. runs SGBM once more on the band of rows where the field reaches WARP_MIN_PX, with
       the right image resampled at (u, v - field) so that those rows line up again;
    4. scores each pixel's match of each pass by ZNCC over ``window`` px, the best over
       REFINE_PX around its vertical disparity (plain pass: 0; warped pass: the field, a
       candidate only where that reaches WARP_MIN_PX), and keeps the horizontal disparity
       that scores best, where that score is >= ``min_zncc``.
    A pixel whose match has (almost) no vertical disparity keeps plain SGBM exactly, where
    ZNCC agrees; the second pass runs only on the rows that need it. On the fig. 11 pool
    render (h 8.5 cm, pitch 25 deg, waves of Hs 2 cm, 848x480) it matches 78.3 % of the
    underwater truth pixels (plain SGBM: 49.6 %), 1.0 % of them more than 1 px off the true
    disparity (plain: 40 %), median |depth error| against the apparent depth 1.4 mm (plain:
    13 mm), in 3.5x the wall time of plain SGBM on 2 cores (3.1x the CPU time; 3.5-4.6x
    over harbor, calm and 424x240 frames). The method it replaced, a full SGBM pass for
    each row shift -12..12 px and the best ZNCC per pixel, gave 77.8 %, 1.6 %, 1.7 mm in
    36-60x; this one matched more pixels, with fewer outliers, on every frame of issue 13.
    """
    shifts = tuple(shifts)
    if not shifts:
        raise ValueError("shifts must hold at least one vertical disparity (px)")
    left, right = _pair(left, right)
    plain = match(left, right, params)
    field = vertical_disparity_field(left, right, int(min(shifts)), int(max(shifts)), params)
    candidates = [(plain, np.zeros(left.shape, np.float32))]
    warped = _match_warped(left, right, field, params)
    if warped is not None:
        vertical = _field_at_left(field, warped)
        candidates.append((np.where(np.abs(vertical) >= WARP_MIN_PX, warped, np.nan), vertical))
    score = zncc_against(left, window)
    best = np.full(left.shape, -np.inf, np.float32)
    out = np.full(left.shape, np.nan, np.float32)
    threads = max(1, min(len(REFINE_PX), _cv2().getNumThreads(), SCORE_THREADS))
    with ThreadPoolExecutor(threads) as pool:
        for d, vertical in candidates:
            sample = right_sampler(right, d)
            z = np.max(list(pool.map(score, [sample(vertical + dv) for dv in REFINE_PX])), axis=0)
            take = np.isfinite(d) & (z > best)  # ties keep the earlier pass (plain first)
            best, out = np.where(take, z, best), np.where(take, d, out)
    return np.where(best >= min_zncc, out, np.float32(np.nan))
