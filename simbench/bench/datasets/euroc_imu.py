"""The EuRoC IMU and ground-truth CSVs, written as the run streams past: ``EurocImuWriter``.

mav0/imu0/data.csv (noisy) and mav0/imu0_clean/data.csv: one row per accelerometer sample
(its jittered stamp), the gyroscope linearly interpolated onto it; optionally the same rows
under Kalibr's header in imu0.csv at the root. mav0/state_groundtruth_estimate0/data.csv: the
IMU sensor frame's pose, velocity and biases in W at the accelerometer's sample instants.
Timestamps are int ns from BASE_NS. Rows are written once everything they interpolate from
has arrived, so the writer holds a few seconds of the run whatever its length, and the files
are the same whether the run comes whole or in pieces. Each file appears only when complete.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simbench.scenes.floating import quat_to_matrix
from simbench.scenes.imu import EUROC_IMU_HEADER, ImuStream, ImuStreams, interp_rows

from simbench.io import AtomicFile

BASE_NS = 1_700_000_000_000_000_000
GT_HEADER = ("#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
             "q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], "
             "b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], "
             "b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]")
KALIBR_IMU_HEADER = "timestamp,omega_x,omega_y,omega_z,alpha_x,alpha_y,alpha_z"
_TRAJ = ("t", "quaternion", "imu_position", "imu_velocity")
_STREAM = ("t_ns", "values", "bias", "clean")


def rows(t_ns: np.ndarray, *cols: np.ndarray) -> str:
    """CSV rows: the int stamp, then every column's values with 9 significant digits."""
    data = np.column_stack(cols)
    return "".join(f"{int(stamp)}," + ",".join(f"{v + 0.0:.9g}" for v in row) + "\n"
                   for stamp, row in zip(t_ns, data))


def quat_from_matrix(r: np.ndarray) -> np.ndarray:
    """(n, 4) unit quaternions (w, x, y, z), w >= 0, of (n, 3, 3) rotations."""
    from scipy.spatial.transform import Rotation

    xyzw = Rotation.from_matrix(r).as_quat()
    q = np.column_stack([xyzw[:, 3], xyzw[:, :3]])
    return q * np.where(q[:, :1] < 0, -1.0, 1.0)


def _interp(x: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    return np.column_stack([np.interp(x, xp, fp[:, k]) for k in range(fp.shape[1])])


def ground_truth(t_s: np.ndarray, traj: dict, accel: dict, gyro: dict, axes: np.ndarray) -> dict:
    """Pose, velocity and biases of the IMU sensor frame S in W at times t_s (s).

    traj: arrays t (s), quaternion (world-from-body), imu_position, imu_velocity (m, m/s, W)
    spanning t_s; accel, gyro: arrays t_ns and bias (sensor frame) spanning t_s (ends held);
    axes: sensor-from-site rotation."""
    quat = _interp(t_s, traj["t"], traj["quaternion"])
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    r_ws = quat_to_matrix(quat) @ np.asarray(axes).T  # world-from-site @ site-from-sensor
    return {"p": _interp(t_s, traj["t"], traj["imu_position"]), "q": quat_from_matrix(r_ws),
            "v": _interp(t_s, traj["t"], traj["imu_velocity"]),
            "b_w": _interp(t_s, gyro["t_ns"] * 1e-9, gyro["bias"]),
            "b_a": _interp(t_s, accel["t_ns"] * 1e-9, accel["bias"])}


class EurocImuWriter:
    """Streams the IMU and ground-truth CSVs into ``root`` (see the module docstring).

    axes: the IMU's sensor-from-site rotation; kalibr: also write root/imu0.csv. Feed with
    ``add(trajectory_piece, imu_piece)`` in order, then ``close()``; leaving a ``with``
    block by an exception removes the unfinished files.
    """

    def __init__(self, root: Path | str, axes: np.ndarray, kalibr: bool = False) -> None:
        mav = Path(root) / "mav0"
        self._files = {"imu0": AtomicFile(mav / "imu0" / "data.csv"),
                       "imu0_clean": AtomicFile(mav / "imu0_clean" / "data.csv"),
                       "gt": AtomicFile(mav / "state_groundtruth_estimate0" / "data.csv")}
        if kalibr:
            self._files["kalibr"] = AtomicFile(Path(root) / "imu0.csv")
        headers = {"imu0": EUROC_IMU_HEADER, "imu0_clean": EUROC_IMU_HEADER, "gt": GT_HEADER,
                   "kalibr": KALIBR_IMU_HEADER}
        for name, f in self._files.items():
            f.write(headers[name] + "\n")
        self.axes = np.asarray(axes)
        self._traj = {k: None for k in _TRAJ}
        self._accel = {k: None for k in _STREAM}
        self._gyro = {k: None for k in _STREAM}
        self._t0: float | None = None
        self._rate = 0.0
        self._next = 0  # index of the next accelerometer row
        self._hold = 0  # accelerometer samples at the buffer's front already written

    def add(self, trajectory, streams: ImuStreams) -> None:
        """The next piece of the run: its trajectory samples and the IMU samples completed."""
        if self._t0 is None:
            self._t0, self._rate = float(trajectory.t[0]), streams.accel.rate_hz
        _extend(self._traj, {k: getattr(trajectory, k) for k in _TRAJ})
        _extend(self._accel, _stream(streams.accel))
        _extend(self._gyro, _stream(streams.gyro))
        self._emit(final=False)

    def close(self) -> list[Path]:
        """Write the remaining rows and put the files in place; their paths."""
        self._emit(final=True)
        return [f.commit() for f in self._files.values()]

    def abort(self) -> None:
        for f in self._files.values():
            f.abort()

    def __enter__(self) -> "EurocImuWriter":
        return self

    def __exit__(self, kind, *_) -> None:
        if kind is not None:
            self.abort()

    def _emit(self, final: bool) -> None:
        buf, gyr, traj, hold = self._accel, self._gyro, self._traj, self._hold
        if buf["t_ns"] is None or buf["t_ns"].size <= hold:
            return
        acc = {k: v[hold:] for k, v in buf.items()}  # the rows not yet written
        instants = self._t0 + (self._next + np.arange(acc["t_ns"].size)) / self._rate
        if final:
            n = acc["t_ns"].size
        else:  # rows whose stamp and instant the gyro, the accel and the trajectory bracket
            last_gyro = gyr["t_ns"][-1] if gyr["t_ns"].size else -1
            at = np.round(instants * 1e9)
            ok = ((acc["t_ns"] <= last_gyro) & (at <= last_gyro) & (at <= acc["t_ns"][-1])
                  & (instants <= traj["t"][-1]))
            n = ok.size if ok.all() else int(np.argmin(ok))
        if n == 0:
            return
        stamps, t_s = acc["t_ns"][:n], instants[:n]
        for name, key in (("imu0", "values"), ("imu0_clean", "clean")):
            text = rows(BASE_NS + stamps, interp_rows(stamps, gyr["t_ns"], gyr[key]), acc[key][:n])
            self._files[name].write(text)
            if name == "imu0" and "kalibr" in self._files:
                self._files["kalibr"].write(text)
        gt = ground_truth(t_s, traj, buf, gyr, self.axes)
        self._files["gt"].write(rows(BASE_NS + np.round(t_s * 1e9).astype(np.int64), gt["p"],
                                     gt["q"], gt["v"], gt["b_w"], gt["b_a"]))
        self._next += n
        self._trim(hold + n)

    def _trim(self, written: int) -> None:
        """Drop what no later row interpolates from: keep the samples of every stream from
        the last one at or before the next row's stamp and instant."""
        buf, gyr, traj = self._accel, self._gyro, self._traj
        t_next = self._t0 + self._next / self._rate
        # The next row's stamp, or (not yet sampled) the earliest its jitter allows.
        stamp = buf["t_ns"][written] if buf["t_ns"].size > written else np.round(
            (t_next - 0.5 / self._rate) * 1e9)
        first = min(stamp, np.round(t_next * 1e9))
        keep = {"accel": max(0, int(np.searchsorted(buf["t_ns"], first, side="right")) - 1),
                "gyro": max(0, int(np.searchsorted(gyr["t_ns"], first, side="right")) - 1),
                "traj": max(0, int(np.searchsorted(traj["t"], t_next, side="right")) - 1)}
        keep["accel"] = min(keep["accel"], written)
        for k in _STREAM:
            buf[k] = buf[k][keep["accel"]:]
            gyr[k] = gyr[k][keep["gyro"]:]
        for k in _TRAJ:
            traj[k] = traj[k][keep["traj"]:]
        self._hold = written - keep["accel"]


def _stream(s: ImuStream) -> dict:
    return {k: getattr(s, k) for k in _STREAM}


def _extend(buf: dict, new: dict) -> None:
    for k, v in new.items():
        buf[k] = v if buf[k] is None else np.concatenate([buf[k], v])
