"""The USV-G MuJoCo model: usv_g.xml filled in from a Hull and a camera Mount (dm_control style).

One free-joint body `hull` (frame B: x forward, y left, z up, origin at the waterplane
centre at rest), a box geom of the hull, and two sites at the mount:
- `imu`: axes parallel to B's; MuJoCo's accelerometer there reads specific force, +g on
  its z axis at rest.
- `cam`: OpenCV camera axes (x right, y down, z along the optical axis), the optical axis
  pitched down by `Mount.pitch_rad`; its world-from-site rotation is the left camera's
  `PinholeCamera.rotation`.
Sensors (names in SENSORS): accelerometer, gyro, framepos, framequat, velocimeter and
framelinvel at `imu`; framepos and framequat at `cam`; pose and velocity of the body frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from simbench.scenes.hull import Hull

XML_PATH = Path(__file__).with_name("usv_g.xml")
BODY = "hull"
# sensor name -> width in sensordata
SENSORS = {
    "imu_accelerometer": 3, "imu_gyro": 3, "imu_pos": 3, "imu_quat": 4, "imu_velocimeter": 3,
    "imu_linvel": 3, "cam_pos": 3, "cam_quat": 4, "body_pos": 3, "body_quat": 4,
    "body_linvel": 3, "body_angvel": 3,
}


def mujoco_module():
    """The mujoco module, imported on first use; ImportError naming the extra if missing."""
    try:
        import mujoco
    except ImportError as err:  # pragma: no cover - depends on the environment
        raise ImportError("the hull simulation needs mujoco: pip install 'simbench[sim]'") from err
    return mujoco


@dataclass(frozen=True)
class Mount:
    """Where the stereo camera (and its IMU) sits on the hull, in B.

    x_m, y_m: position (m, B); default the USV-G bow (L / 2) on the centreline.
    height_m: height above the waterline at rest (m, > 0), the paper's h = 8.5 cm.
    pitch_rad: down-tilt of the optical axis below B's x-y plane (rad, in (-pi/2, pi/2)).
    """

    x_m: float = 0.41
    y_m: float = 0.0
    height_m: float = 0.085
    pitch_rad: float = math.radians(30.0)

    def __post_init__(self) -> None:
        for name in ("x_m", "y_m"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite (m), got {getattr(self, name)!r}")
        if not (math.isfinite(self.height_m) and self.height_m > 0):
            raise ValueError(f"height_m must be > 0 m (above the waterline), got {self.height_m!r}")
        if not abs(self.pitch_rad) < math.pi / 2:
            raise ValueError(f"pitch_rad must be in (-pi/2, pi/2) rad, got {self.pitch_rad!r}")

    @property
    def position(self) -> np.ndarray:
        """Mount point (m, B)."""
        return np.array([self.x_m, self.y_m, self.height_m])

    @property
    def camera_rotation(self) -> np.ndarray:
        """Body-from-camera rotation (3, 3): columns are the OpenCV camera axes in B."""
        cp, sp = math.cos(self.pitch_rad), math.sin(self.pitch_rad)
        z = np.array([cp, 0.0, -sp])
        x = np.array([0.0, -1.0, 0.0])
        return np.column_stack([x, np.cross(z, x), z])


def _quat(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix."""
    mujoco = mujoco_module()
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation, dtype=float).ravel())
    return quat


def build_spec(hull: Hull = Hull(), mount: Mount = Mount(), dt: float = 0.001):
    """The template as a mujoco.MjSpec: the hull's box and inertia, the mount's sites, time step dt (s)."""
    if not (math.isfinite(dt) and 0 < dt <= 0.01):
        raise ValueError(f"dt must be in (0, 0.01] s, got {dt!r}")
    mujoco = mujoco_module()
    spec = mujoco.MjSpec.from_file(str(XML_PATH))
    spec.option.timestep = dt
    spec.option.gravity = [0.0, 0.0, -hull.g]
    body = spec.body(BODY)
    body.mass, body.ipos, body.inertia = hull.mass, hull.center_of_gravity, hull.inertia
    geom = spec.geom(BODY)
    geom.size = [0.5 * hull.length_m, 0.5 * hull.width_m, 0.5 * hull.height_m]
    geom.pos = [0.0, 0.0, 0.5 * hull.height_m - hull.draft_m]
    spec.site("imu").pos = mount.position
    cam = spec.site("cam")
    cam.pos, cam.quat = mount.position, _quat(mount.camera_rotation)
    return spec


def build_model(hull: Hull = Hull(), mount: Mount = Mount(), dt: float = 0.001):
    """Compiled mujoco.MjModel of the hull (see build_spec)."""
    return build_spec(hull, mount, dt).compile()


def sensor_slices(model) -> dict[str, slice]:
    """sensor name -> slice of MjData.sensordata."""
    mujoco = mujoco_module()
    out = {}
    for name, width in SENSORS.items():
        i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)
        adr = int(model.sensor_adr[i])
        out[name] = slice(adr, adr + width)
    return out
