"""Pinhole cameras, the stereo rig, and the paper's frame P.

Frames (docs/DESIGN.md, "Frames and units"): world W is z up with z = 0 the mean water level,
x forward, y left. Camera C follows OpenCV: x right, y down, z along the optical axis. The
paper frame P has its origin on the water surface straight below the left camera centre, x
forward (the optical axis projected on the horizontal), y to the right, z = depth below the
water, positive down; ``h`` is the camera height above the water.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

D435I_RESOLUTION = (848, 480)
D435I_HFOV_RAD = np.radians(87.0)
D435I_BASELINE_M = 0.050


def _frozen(a, shape: tuple[int, ...], name: str) -> np.ndarray:
    arr = np.array(a, dtype=float)
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite array of shape {shape}, got {arr.shape}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class PinholeCamera:
    """An ideal (undistorted) pinhole camera.

    center: camera centre in W (m), shape (3,).
    rotation: world-from-camera rotation (3, 3); its columns are the camera x, y, z axes in W.
    fx, fy: focal lengths (px); cx, cy: principal point (px, pixel centres at integers).
    width, height: image size (px).
    """

    center: np.ndarray
    rotation: np.ndarray
    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _frozen(self.center, (3,), "center"))
        rot = _frozen(self.rotation, (3, 3), "rotation")
        if not np.allclose(rot.T @ rot, np.eye(3), atol=1e-9) or np.linalg.det(rot) < 0:
            raise ValueError("rotation must be a proper rotation matrix (orthonormal, det +1)")
        object.__setattr__(self, "rotation", rot)
        for name in ("fx", "fy"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 px, got {getattr(self, name)}")
        for name in ("width", "height"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1 px, got {getattr(self, name)}")

    def to_camera(self, points_w: np.ndarray) -> np.ndarray:
        """World points (..., 3) in m -> camera-frame points (..., 3) in m."""
        return (np.asarray(points_w, float) - self.center) @ self.rotation

    def to_world(self, points_c: np.ndarray) -> np.ndarray:
        """Camera-frame points (..., 3) in m -> world points (..., 3) in m."""
        return np.asarray(points_c, float) @ self.rotation.T + self.center

    def project(self, points_w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World points (..., 3) -> (u, v) in px and z-depth in the camera frame (m).

        Points at or behind the camera (z <= 0) give NaN pixels.
        """
        pc = self.to_camera(points_w)
        z = pc[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = np.where(z > 0, 1.0 / z, np.nan)
        return self.fx * pc[..., 0] * inv + self.cx, self.fy * pc[..., 1] * inv + self.cy, z

    def ray_directions(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Pixels (u, v) in px -> unit ray directions in W, shape (..., 3)."""
        u, v = np.broadcast_arrays(np.asarray(u, float), np.asarray(v, float))
        dc = np.stack([(u - self.cx) / self.fx, (v - self.cy) / self.fy, np.ones_like(u)], -1)
        dw = dc @ self.rotation.T
        return dw / np.linalg.norm(dw, axis=-1, keepdims=True)

    def back_project(self, u: np.ndarray, v: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Pixels (u, v) in px and camera z-depth (m) -> world points (..., 3) in m."""
        u, v, z = np.broadcast_arrays(*(np.asarray(a, float) for a in (u, v, z)))
        pc = np.stack([(u - self.cx) / self.fx * z, (v - self.cy) / self.fy * z, z], -1)
        return self.to_world(pc)

    def in_image(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """True where (u, v) lies inside the image (pixel centres 0..width-1, 0..height-1)."""
        return (u >= -0.5) & (u <= self.width - 0.5) & (v >= -0.5) & (v <= self.height - 0.5)

    def moved(self, center: np.ndarray | None = None, rotation: np.ndarray | None = None):
        """A copy with a new centre (W, m) and/or rotation (world-from-camera)."""
        return PinholeCamera(
            self.center if center is None else center,
            self.rotation if rotation is None else rotation,
            self.fx, self.fy, self.cx, self.cy, self.width, self.height,
        )


def look_rotation(pitch: float, yaw: float = 0.0, roll: float = 0.0) -> np.ndarray:
    """World-from-camera rotation for a camera looking along heading ``yaw`` (rad, about W z,
    0 = +x) pitched down by ``pitch`` (rad) and rolled by ``roll`` (rad, about the optical
    axis, positive = image rotates clockwise as seen by the camera)."""
    cp, sp, cy, sy = np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    z = np.array([cp * cy, cp * sy, -sp])
    x0 = np.array([sy, -cy, 0.0])
    y0 = np.cross(z, x0)
    cr, sr = np.cos(roll), np.sin(roll)
    x, y = cr * x0 + sr * y0, -sr * x0 + cr * y0
    return np.column_stack([x, y, z])


@dataclass(frozen=True, eq=False)
class StereoRig:
    """A rectified stereo pair: the right camera is the left moved by ``baseline`` (m) along
    the left camera's own x axis, with the same rotation and intrinsics."""

    left: PinholeCamera
    baseline: float
    right: PinholeCamera = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.baseline > 0:
            raise ValueError(f"baseline must be > 0 m, got {self.baseline}")
        offset = self.left.rotation[:, 0] * self.baseline
        object.__setattr__(self, "right", self.left.moved(center=self.left.center + offset))

    @property
    def height(self) -> float:
        """Height of the left camera centre above the mean water level z = 0 (m)."""
        return float(self.left.center[2])

    @property
    def focal_baseline(self) -> float:
        """f * B in px * m: Z = f B / disparity (Eq. 1)."""
        return self.left.fx * self.baseline

    def moved(self, center: np.ndarray, rotation: np.ndarray) -> "StereoRig":
        """The same rig with the left camera at ``center`` (W, m) and ``rotation``."""
        return StereoRig(self.left.moved(center, rotation), self.baseline)

    @classmethod
    def d435i(
        cls,
        height: float = 0.085,
        pitch: float = 0.0,
        *,
        resolution: tuple[int, int] = D435I_RESOLUTION,
        hfov: float = D435I_HFOV_RAD,
        baseline: float = D435I_BASELINE_M,
        position_xy: tuple[float, float] = (0.0, 0.0),
        yaw: float = 0.0,
        roll: float = 0.0,
    ) -> "StereoRig":
        """The RealSense D435i depth pair: 848x480, 87 deg horizontal FOV, 50 mm baseline.

        height: left camera centre above z = 0 (m); pitch: down-tilt of the optical axis (rad);
        yaw: heading in W (rad, 0 = +x); roll (rad). Square pixels, principal point central.
        """
        if not 0 < hfov < np.pi:
            raise ValueError(f"hfov must be in (0, pi) rad, got {hfov}")
        width, rows = resolution
        fx = (width / 2.0) / np.tan(hfov / 2.0)
        cam = PinholeCamera(
            center=[position_xy[0], position_xy[1], height],
            rotation=look_rotation(pitch, yaw, roll),
            fx=fx, fy=fx, cx=(width - 1) / 2.0, cy=(rows - 1) / 2.0, width=width, height=rows,
        )
        return cls(cam, baseline)


@dataclass(frozen=True, eq=False)
class PaperFrame:
    """The paper's frame P for one rig pose.

    origin: point on z = 0 straight below the left camera centre (W, m).
    axes: world-from-P rotation (3, 3); columns are P's x (forward), y (right), z (down) in W.
    h: camera height above the water (m).
    """

    origin: np.ndarray
    axes: np.ndarray
    h: float


def paper_frame(rig: StereoRig) -> PaperFrame:
    """The paper frame P below the rig's left camera (forward = optical axis on the horizontal;
    the image's up direction is used when the camera looks straight down)."""
    rot = rig.left.rotation
    fwd = rot[:2, 2].copy()
    if np.hypot(*fwd) < 1e-9:
        fwd = -rot[:2, 1]
    fwd /= np.hypot(*fwd)
    x = np.array([fwd[0], fwd[1], 0.0])
    z = np.array([0.0, 0.0, -1.0])
    axes = np.column_stack([x, np.cross(z, x), z])
    c = rig.left.center
    return PaperFrame(np.array([c[0], c[1], 0.0]), axes, float(c[2]))


def to_paper_frame(points_w: np.ndarray, rig: StereoRig) -> np.ndarray:
    """World points (..., 3) in m -> points in the paper frame P (..., 3) in m (z = depth)."""
    frame = paper_frame(rig)
    return (np.asarray(points_w, float) - frame.origin) @ frame.axes


def from_paper_frame(points_p: np.ndarray, rig: StereoRig) -> np.ndarray:
    """Points in the paper frame P (..., 3) in m -> world points (..., 3) in m."""
    frame = paper_frame(rig)
    return np.asarray(points_p, float) @ frame.axes.T + frame.origin


def body_rotation(roll: float, pitch: float, yaw: float = 0.0) -> np.ndarray:
    """World-from-body rotation of ZYX angles (rad): roll positive lifts the left side (y),
    pitch positive puts the bow (x) down, yaw about W z."""
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


def mounted_rig(mount_position_b, mount_pitch: float, roll: float = 0.0, pitch: float = 0.0,
                *, resolution: tuple[int, int] = D435I_RESOLUTION) -> StereoRig:
    """The D435i rig as the boat can know it: mounted at ``mount_position_b`` (m, body frame B:
    x forward, y left, z up from the waterplane centre) pitched down by ``mount_pitch`` (rad),
    on a hull at the IMU's ``roll`` / ``pitch`` (rad) with its waterplane centre at z = 0
    (heave unknown) and heading +x."""
    r = body_rotation(roll, pitch)
    rig = StereoRig.d435i(0.085, 0.0, resolution=resolution)
    return rig.moved(r @ np.asarray(mount_position_b, float), r @ look_rotation(mount_pitch))
