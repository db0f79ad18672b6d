"""A EuRoC-layout dataset as a ROS 2 bag (MCAP storage), written with ``rosbags``.

``write_rosbag2(dataset, out)`` converts a complete dataset (``datasets.generate``) into the
bag folder ``out`` (metadata.yaml + one .mcap), topics named as realsense-ros 4.x publishes
them for a D435i with camera namespace and name ``camera``:

| topic | type | what |
|---|---|---|
| /camera/camera/infra1/image_rect_raw | sensor_msgs/Image (mono8) | left imager (cam0) |
| /camera/camera/infra2/image_rect_raw | sensor_msgs/Image (mono8) | right imager (cam1) |
| /camera/camera/infra{1,2}/camera_info | sensor_msgs/CameraInfo | pinhole K, P (P of infra2 carries -fx b) |
| /camera/camera/imu | sensor_msgs/Imu | imu0 (united accel + gyro, no orientation) |
| /tf_static | tf2_msgs/TFMessage | base_link -> the optical frames and the IMU (T_BS) |
| /simbench/ground_truth/odom | nav_msgs/Odometry | the true pose and velocity of imu0's frame in world |

Frames: base_link is the hull's body frame B (docs/DESIGN.md, "Frames and units"); the camera
optical frames are the OpenCV axes of the rectified imagers; camera_imu_optical_frame is the
IMU's sensor axes (the paper's, z down); world is W (z up). Stamps are the dataset's ns, both in
the headers and as the bag's log times. The bag is written beside its final name and renamed when
complete (nothing half-written under ``out``).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from simbench.bench.datasets.euroc_imu import quat_from_matrix
from simbench.bench.datasets.reader import open_dataset, sensor_yaml

PREFIX = "/camera/camera"
TOPICS = {
    "infra1": f"{PREFIX}/infra1/image_rect_raw", "infra2": f"{PREFIX}/infra2/image_rect_raw",
    "info1": f"{PREFIX}/infra1/camera_info", "info2": f"{PREFIX}/infra2/camera_info",
    "imu": f"{PREFIX}/imu", "tf_static": "/tf_static", "odom": "/simbench/ground_truth/odom",
}
FRAMES = {"cam0": "camera_infra1_optical_frame", "cam1": "camera_infra2_optical_frame",
          "imu0": "camera_imu_optical_frame"}
TYPES = {"infra1": "sensor_msgs/msg/Image", "infra2": "sensor_msgs/msg/Image",
         "info1": "sensor_msgs/msg/CameraInfo", "info2": "sensor_msgs/msg/CameraInfo",
         "imu": "sensor_msgs/msg/Imu", "tf_static": "tf2_msgs/msg/TFMessage",
         "odom": "nav_msgs/msg/Odometry"}


def _rosbags():
    """(Writer, StoragePlugin, typestore) of rosbags, or an ImportError naming the extra."""
    try:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError as err:  # pragma: no cover - depends on the environment
        raise ImportError("ROS 2 bags need rosbags: pip install 'simbench[camera]'") from err
    return Writer, StoragePlugin, get_typestore(Stores.ROS2_HUMBLE)


def _stamp(ts, ns: int):
    return ts.types["builtin_interfaces/msg/Time"](sec=int(ns // 1_000_000_000),
                                                   nanosec=int(ns % 1_000_000_000))


def _header(ts, ns: int, frame: str):
    return ts.types["std_msgs/msg/Header"](stamp=_stamp(ts, ns), frame_id=frame)


def _quat_xyzw(rot: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix (euroc_imu.quat_from_matrix, reordered)."""
    w, x, y, z = quat_from_matrix(np.asarray(rot, dtype=float)[None])[0]
    return float(x), float(y), float(z), float(w)


def _vector(ts, v):
    return ts.types["geometry_msgs/msg/Vector3"](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _quaternion(ts, xyzw):
    return ts.types["geometry_msgs/msg/Quaternion"](x=xyzw[0], y=xyzw[1], z=xyzw[2], w=xyzw[3])


def _image(ts, ns: int, frame: str, img: np.ndarray):
    img = np.ascontiguousarray(img, dtype=np.uint8)
    return ts.types["sensor_msgs/msg/Image"](
        header=_header(ts, ns, frame), height=img.shape[0], width=img.shape[1], encoding="mono8",
        is_bigendian=0, step=img.shape[1], data=img.reshape(-1))


def _camera_info(ts, ns: int, frame: str, cam: dict, tx: float):
    """CameraInfo of a rectified pinhole imager; tx = -fx * baseline (m) for the right one."""
    fu, fv, cu, cv = cam["intrinsics"]
    w, h = (int(v) for v in cam["resolution"])
    roi = ts.types["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0,
                                                        do_rectify=False)
    return ts.types["sensor_msgs/msg/CameraInfo"](
        header=_header(ts, ns, frame), height=h, width=w, distortion_model="plumb_bob",
        d=np.zeros(5), k=np.array([fu, 0, cu, 0, fv, cv, 0, 0, 1], float),
        r=np.eye(3).reshape(-1), p=np.array([fu, 0, cu, tx, 0, fv, cv, 0, 0, 0, 1, 0], float),
        binning_x=0, binning_y=0, roi=roi)


def _tf_static(ts, ns: int, sensors: dict):
    transforms = []
    for name, frame in FRAMES.items():
        t_bs = sensors[name]["T_BS"]
        tf = ts.types["geometry_msgs/msg/Transform"](translation=_vector(ts, t_bs[:3, 3]),
                                                    rotation=_quaternion(ts, _quat_xyzw(t_bs[:3, :3])))
        transforms.append(ts.types["geometry_msgs/msg/TransformStamped"](
            header=_header(ts, ns, "base_link"), child_frame_id=frame, transform=tf))
    return ts.types["tf2_msgs/msg/TFMessage"](transforms=transforms)


def _imu(ts, ns: int, row: np.ndarray):
    """Imu of one EuRoC row (w xyz rad/s, a xyz m/s^2); orientation unknown (covariance -1)."""
    unknown = np.zeros(9)
    unknown[0] = -1.0
    return ts.types["sensor_msgs/msg/Imu"](
        header=_header(ts, ns, FRAMES["imu0"]), orientation=_quaternion(ts, (0.0, 0.0, 0.0, 1.0)),
        orientation_covariance=unknown, angular_velocity=_vector(ts, row[0:3]),
        angular_velocity_covariance=np.zeros(9), linear_acceleration=_vector(ts, row[3:6]),
        linear_acceleration_covariance=np.zeros(9))


def _odometry(ts, ns: int, row: np.ndarray):
    """Odometry of one ground-truth row (p xyz, q wxyz, v xyz in W; imu0's frame)."""
    types = ts.types
    pose = types["geometry_msgs/msg/Pose"](
        position=types["geometry_msgs/msg/Point"](x=float(row[0]), y=float(row[1]), z=float(row[2])),
        orientation=_quaternion(ts, (float(row[4]), float(row[5]), float(row[6]), float(row[3]))))
    twist = types["geometry_msgs/msg/Twist"](linear=_vector(ts, row[7:10]), angular=_vector(ts, (0, 0, 0)))
    return types["nav_msgs/msg/Odometry"](
        header=_header(ts, ns, "world"), child_frame_id=FRAMES["imu0"],
        pose=types["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
        twist=types["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=np.zeros(36)))


def write_rosbag2(dataset: Path | str, out: Path | str) -> Path:
    """Write the complete dataset at ``dataset`` as the ROS 2 bag folder ``out`` (MCAP)."""
    writer_cls, storage, ts = _rosbags()
    ds = open_dataset(dataset)
    out = Path(out)
    mav = Path(dataset) / "mav0"
    sensors = {name: sensor_yaml(mav / name / "sensor.yaml") for name in FRAMES}
    baseline = float(np.linalg.norm(sensors["cam1"]["T_BS"][:3, 3] - sensors["cam0"]["T_BS"][:3, 3]))
    staging = out.with_name(f".{out.name}.partial")  # the bag's files take its folder's name
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    partial = staging / out.name
    with writer_cls(partial, version=9, storage_plugin=storage.MCAP) as bag:
        conn = {key: bag.add_connection(TOPICS[key], TYPES[key], typestore=ts) for key in TOPICS}

        def put(key: str, ns: int, msg) -> None:
            bag.write(conn[key], int(ns), ts.serialize_cdr(msg, TYPES[key]))

        first = int(min(ds.frame_stamps[0], ds.imu_t[0], ds.gt_t[0]))
        put("tf_static", first, _tf_static(ts, first, sensors))
        events = sorted([(int(t), 0, i) for i, t in enumerate(ds.imu_t)]
                        + [(int(t), 1, i) for i, t in enumerate(ds.gt_t)]
                        + [(int(t), 2, i) for i, t in enumerate(ds.frame_stamps)])
        fu = sensors["cam0"]["intrinsics"][0]
        for ns, kind, i in events:
            if kind == 0:
                put("imu", ns, _imu(ts, ns, ds.imu[i]))
            elif kind == 1:
                put("odom", ns, _odometry(ts, ns, ds.gt[i]))
            else:
                frame = ds.frame(ns)
                put("infra1", ns, _image(ts, ns, FRAMES["cam0"], frame.left))
                put("info1", ns, _camera_info(ts, ns, FRAMES["cam0"], sensors["cam0"], 0.0))
                put("infra2", ns, _image(ts, ns, FRAMES["cam1"], frame.right))
                put("info2", ns, _camera_info(ts, ns, FRAMES["cam1"], sensors["cam1"], -fu * baseline))
    shutil.rmtree(out, ignore_errors=True)
    partial.rename(out)
    staging.rmdir()
    return out
