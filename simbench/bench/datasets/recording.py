"""A recording as ``simbench process`` reads it, whatever its format (EuRoC folders through
``process.read_recording``, RealSense bags through ``datasets.realsense.read_realsense``): a
leaf module both import, so neither imports the other."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Recording:
    """A recording. frames: (n,) ns; left, right: per frame an image path (EuRoC) or the
    (H, W) uint8 image (RealSense), empty where the source has none (depth: left may hold
    the aligned IR1 image, right is empty); intrinsics (fx, fy, cx, cy) px and size (w, h) px
    of the source's left stream; baseline m; imu_t (m,) ns; imu (m, 6) w xyz (rad/s), a xyz
    (m/s^2), in the IMU's frame; depth: per frame the camera's (H, W) uint16 z16 z-depth of
    the left camera, depth_units m per count (0 = no depth), empty without depth; source:
    "ir" or "depth", what the chain starts from."""

    frames: np.ndarray
    left: tuple
    right: tuple
    intrinsics: tuple[float, float, float, float]
    size: tuple[int, int]
    baseline: float
    imu_t: np.ndarray
    imu: np.ndarray
    depth: tuple = ()
    depth_units: float = 0.0
    source: str = "ir"

    def depth_m(self, k: int) -> np.ndarray:
        """(H, W) float32 z-depth (m, left camera) of frame k, NaN where the camera gave none."""
        z = self.depth[k].astype(np.float32) * np.float32(self.depth_units)
        return np.where(self.depth[k] > 0, z, np.float32(np.nan))
