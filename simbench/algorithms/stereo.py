"""Stereo depth: Eq. 1 and a semi-global matcher (OpenCV SGBM, imported only when used)."""

from __future__ import annotations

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


def match(left, right, params: SgbmParams = SgbmParams()):
    """Disparity (px, float32, NaN = invalid) of a rectified 8-bit pair (H, W) by SGBM."""
    try:
        import cv2
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError("stereo.match needs OpenCV: pip install 'simbench[vision]'") from exc
    left, right = np.asarray(left), np.asarray(right)
    if left.shape != right.shape or left.ndim != 2 or left.dtype != np.uint8:
        raise ValueError("left and right must be 8-bit mono images of the same shape (H, W)")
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
