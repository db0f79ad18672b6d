"""RealSense recordings through pyrealsense2 (the ``[camera]`` extra): a dataset written as
one (``write_realsense``), any recording read as a ``datasets.recording.Recording`` (``read_realsense``).

``write_realsense(dataset, out)`` replays a complete dataset (``datasets.generate``) into
``rs.software_device`` + ``rs.recorder``: a genuine recording, which this SDK writes as
rosbag2 sqlite (``.db3``; it refuses ``.bag``; ``simbench generate --format realsense`` puts
it beside the dataset as ``<dataset>.db3``). It holds, as a D435i's does:

| sensor | stream | format | what |
|---|---|---|---|
| Stereo Module | Infrared 1 | y8 | cam0 (left imager): the dataset's PNGs bit for bit |
| Stereo Module | Infrared 2 | y8 | cam1 (right); extrinsic from Infrared 1 (-baseline, 0, 0) m |
| Stereo Module | Depth | z16 | apparent0: the refraction-distorted z-depth a D435i reports |
| Motion Module | Accel | motion_xyz32f | imu0's specific force a xyz (m/s^2), its axes (z down) |
| Motion Module | Gyro | motion_xyz32f | imu0's angular rate w xyz (rad/s), its axes |

Depth is z16 in the sensor's read-only ``depth_units`` (DEPTH_UNITS_M: 0.1 mm when the
dataset's farthest apparent depth fits 65535 counts of it, else the D435i's default 1 mm);
NaN (no depth) and depths beyond the z16 range are 0, as the camera writes "no depth". The
Stereo Module also carries ``stereo_baseline`` (mm). Intrinsics are sensor.yaml's (pinhole,
no distortion: the pair is rectified); IR1 and Depth share cam0's.

IMU: imu0 holds one row per accelerometer sample (250 Hz, the BMI055's jittered stamps)
with the gyroscope already interpolated onto those stamps by the dataset writer; the 400 Hz
gyroscope samples themselves are not in the dataset. So both motion streams are written as
imu0 holds them, one frame per row at the row's stamp (Accel and Gyro profiles at the row
rate, 250 Hz), not resampled: resampling to 400 Hz would invent samples between rows.
Motion intrinsics: identity scale, no bias, noise variances from sensor.yaml's densities
(Kalibr's discrete form, density^2 * rate; the bias variances, random walk^2 / rate, are
dropped by this SDK's recorder). The recorder also writes extrinsics for video streams only,
so the IMU's pose (imu0 T_BS) is not in the recording; ``process`` levels the IMU on its
mean specific force and does not need it.

Timestamps: global-time domain, ms, the dataset's ns / 1e6 (its time base, as a D435i's
global time is ms since the epoch): a double holds them to 2^-13 ms (0.12 us) at 1.7e12 ms.
Frames are pushed in time order across all streams (non-real-time playback plays them in
that order) and in real time: the recorder stamps each message with its arrival, so pacing
the pushes at the data's clock makes the file replay at the data's pace in real-time
playback (the default of ``enable_device_from_file``, the RealSense Viewer), as a camera's
recording does; writing a dataset of D seconds takes D seconds. The file is written as
``.<name>.partial.db3`` beside ``out`` and renamed when complete.

``read_realsense(path, source)``: any ``.db3`` / ``.bag`` recording with an IR pair (y8)
and/or depth (z16) and the accelerometer and gyroscope, played back with
``set_real_time(False)``, per-sensor ``open`` / ``start(callback)``.
"""

from __future__ import annotations

import ctypes
import threading
import time
from pathlib import Path

import numpy as np

from simbench.errors import ConfigError

EXTENSIONS = (".db3", ".bag")
"""Files ``simbench process`` reads as RealSense recordings (rosbag2 sqlite; ROS1 bags of
older SDKs and the RealSense Viewer)."""
DEPTH_UNITS_M = (1e-4, 1e-3)
"""Depth units the writer chooses from, finest first: the first whose z16 range holds the
dataset's farthest apparent depth."""
Z16_MAX = 65535
STALL_S = 30.0
"""Playback that delivers no frame for this long (s) before its end is refused as broken."""
SETTLE_S = 0.2
"""After playback reports its end, wait until no frame has arrived for this long (s)."""
DEVICE_NAME = "Intel RealSense D435I"
WHEELS = {("Linux", "x86_64"), ("Windows", "AMD64")}
"""(system, machine) where PyPI has pyrealsense2 wheels (the [camera] extra's markers)."""


def load_pyrealsense2():
    """The pyrealsense2 module, with libusb-1.0 loaded first from the ``libusb-package`` wheel
    (pyrealsense2 needs it at import; no system package then). ConfigError naming the extra
    where either is missing or has no wheel for this platform."""
    try:
        import libusb_package

        lib = libusb_package.get_library_path()
        if lib is not None:
            ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
    except (ImportError, OSError):
        pass  # a system libusb-1.0 may still do
    try:
        import pyrealsense2 as rs
    except ImportError as err:
        import platform

        where = (platform.system(), platform.machine())
        if where in WHEELS:
            raise ConfigError(f"RealSense recordings need pyrealsense2 and libusb-package "
                              f"({err}): pip install 'simbench[camera]'") from None
        raise ConfigError(f"RealSense recordings need pyrealsense2, which has no wheel for "
                          f"{where[0]} {where[1]} (PyPI: x86_64 Linux, 64-bit Windows), so "
                          "'simbench[camera]' leaves it out: build librealsense with its Python "
                          "bindings") from None
    return rs


# ---------------------------------------------------------------------------- writing


def _column_major(rot: np.ndarray) -> list[float]:
    """rs2_extrinsics' rotation: the 3x3 matrix column by column."""
    return [float(v) for v in np.asarray(rot, float).T.ravel()]


def _extrinsics(rs, to_from: np.ndarray):
    """rs.extrinsics of the 4x4 transform taking points of the 'from' frame to the 'to' frame
    (m): p_to = R p_from + t, as ``get_extrinsics_to`` reads."""
    ext = rs.extrinsics()
    ext.rotation = _column_major(to_from[:3, :3])
    ext.translation = [float(v) for v in to_from[:3, 3]]
    return ext


def _intrinsics(rs, cam: dict):
    """rs.intrinsics of a rectified pinhole sensor.yaml (px; no distortion)."""
    k = rs.intrinsics()
    k.width, k.height = (int(v) for v in cam["resolution"])
    k.fx, k.fy, k.ppx, k.ppy = (float(v) for v in cam["intrinsics"])
    k.model, k.coeffs = rs.distortion.none, [0.0] * 5
    return k


def _video(rs, sensor, kind, index: int, uid: int, fmt, bpp: int, cam: dict, fps: int):
    s = rs.video_stream()
    s.type, s.index, s.uid, s.fmt, s.bpp, s.fps = kind, index, uid, fmt, bpp, fps
    s.width, s.height = (int(v) for v in cam["resolution"])
    s.intrinsics = _intrinsics(rs, cam)
    return sensor.add_video_stream(s).as_video_stream_profile()


def _motion(rs, sensor, kind, uid: int, fps: int, density: float, walk: float):
    """A motion_xyz32f stream; noise variance density^2 * fps, bias variance walk^2 / fps."""
    k = rs.motion_device_intrinsic()
    k.data = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
    k.noise_variances = [density**2 * fps] * 3
    k.bias_variances = [walk**2 / fps] * 3
    s = rs.motion_stream()
    s.type, s.index, s.uid, s.fmt, s.fps = kind, 0, uid, rs.format.motion_xyz32f, fps
    s.intrinsics = k
    return sensor.add_motion_stream(s).as_motion_stream_profile()


def depth_units_for(max_depth_m: float) -> float:
    """The finest of DEPTH_UNITS_M (m per z16 count) whose range holds ``max_depth_m``, as
    the float32 the recording's option stores (the counts are quantised in those units)."""
    units = next((u for u in DEPTH_UNITS_M if max_depth_m <= Z16_MAX * u), DEPTH_UNITS_M[-1])
    return float(np.float32(units))


def to_z16(depth_m: np.ndarray, units: float) -> np.ndarray:
    """(H, W) z-depth (m, NaN = none) -> uint16 counts of ``units`` m, 0 = no depth (NaN,
    <= 0 or beyond the z16 range)."""
    counts = np.rint(np.asarray(depth_m, float) / units)
    ok = np.isfinite(counts) & (counts > 0) & (counts <= Z16_MAX)
    return np.where(ok, counts, 0).astype(np.uint16)


class _Pusher:
    """Software frames into the recorder, numbered per stream, stamped in ms (global time)."""

    def __init__(self, rs):
        self.rs, self.numbers = rs, {}

    def _number(self, profile) -> int:
        n = self.numbers.get(profile.unique_id(), 0)
        self.numbers[profile.unique_id()] = n + 1
        return n

    def video(self, sensor, profile, img: np.ndarray, ms: float, units: float = 0.0) -> None:
        img = np.ascontiguousarray(img)
        f = self.rs.software_video_frame()
        f.pixels, f.bpp, f.stride = img, img.itemsize, img.strides[0]
        f.timestamp, f.domain = ms, self.rs.timestamp_domain.global_time
        f.frame_number, f.profile = self._number(profile), profile
        if units:
            f.depth_units = units
        sensor.on_video_frame(f)

    def motion(self, sensor, profile, xyz: np.ndarray, ms: float) -> None:
        v = self.rs.vector()  # a fresh vector assigned whole (fields set in place are lost)
        v.x, v.y, v.z = (float(c) for c in xyz)
        f = self.rs.software_motion_frame()
        f.data, f.timestamp, f.domain = v, ms, self.rs.timestamp_domain.global_time
        f.frame_number, f.profile = self._number(profile), profile
        sensor.on_motion_frame(f)


def _profile_rate(rate_hz) -> int:
    """A stream profile's whole-number rate (Hz) for a sensor.yaml rate_hz, rounded up as the
    SDK names the BMI055's 62.5 Hz (63)."""
    return max(1, int(np.ceil(float(rate_hz) - 1e-9)))


def _record(rs, ds, sensors: dict, units: float, path: Path) -> None:
    """Record the dataset ``ds`` into ``path`` (.db3); the recorder closes on return."""
    dev = rs.software_device()
    for info, value in ((rs.camera_info.name, DEVICE_NAME),
                        (rs.camera_info.serial_number, "simbench"),
                        (rs.camera_info.product_line, "D400"),
                        (rs.camera_info.physical_port, "simbench simulation (no hardware)")):
        (dev.update_info if dev.supports(info) else dev.register_info)(info, value)
    stereo, motion = dev.add_sensor("Stereo Module"), dev.add_sensor("Motion Module")
    stereo.add_read_only_option(rs.option.depth_units, units)
    c0, c1 = sensors["cam0"], sensors["cam1"]
    fps = _profile_rate(c0["rate_hz"])
    depth = _video(rs, stereo, rs.stream.depth, 0, 0, rs.format.z16, 2, sensors["apparent0"], fps)
    ir1 = _video(rs, stereo, rs.stream.infrared, 1, 1, rs.format.y8, 1, c0, fps)
    ir2 = _video(rs, stereo, rs.stream.infrared, 2, 2, rs.format.y8, 1, c1, fps)
    ir1_to_ir2 = np.linalg.inv(c1["T_BS"]) @ c0["T_BS"]
    stereo.add_read_only_option(rs.option.stereo_baseline, float(-1000.0 * ir1_to_ir2[0, 3]))
    ir1.register_extrinsics_to(ir2, _extrinsics(rs, ir1_to_ir2))
    depth_to_ir1 = np.linalg.inv(c0["T_BS"]) @ sensors["apparent0"]["T_BS"]
    depth.register_extrinsics_to(ir1, _extrinsics(rs, depth_to_ir1))
    imu = sensors["imu0"]
    rate = _profile_rate(imu["rate_hz"])
    accel = _motion(rs, motion, rs.stream.accel, 3, rate, float(imu["accelerometer_noise_density"]),
                    float(imu["accelerometer_random_walk"]))
    gyro = _motion(rs, motion, rs.stream.gyro, 4, rate, float(imu["gyroscope_noise_density"]),
                   float(imu["gyroscope_random_walk"]))
    recorder = rs.recorder(str(path), dev)
    stereo.open([depth, ir1, ir2])
    motion.open([accel, gyro])
    for s in (stereo, motion):
        s.start(lambda frame: None)  # the recorder takes every frame before this callback
    push = _Pusher(rs)
    events = sorted([(int(t), 0, i) for i, t in enumerate(ds.imu_t)]
                    + [(int(t), 1, i) for i, t in enumerate(ds.frame_stamps)])
    start = time.perf_counter()
    for ns, kind, i in events:
        ahead = (ns - events[0][0]) * 1e-9 - (time.perf_counter() - start)
        if ahead > 0:  # the recorder stamps arrival: pace it at the data's own clock
            time.sleep(ahead)
        ms = ns / 1_000_000  # int / int: correctly rounded (ns / 1e6 would round ns first)
        if kind == 0:
            push.motion(motion, accel, ds.imu[i, 3:6], ms)
            push.motion(motion, gyro, ds.imu[i, 0:3], ms)
        else:
            frame = ds.frame(ns)
            push.video(stereo, ir1, frame.left, ms)
            push.video(stereo, ir2, frame.right, ms)
            push.video(stereo, depth, to_z16(frame.apparent, units), ms, units)
    for s in (stereo, motion):
        s.stop()
        s.close()
    recorder.pause()
    del recorder


def write_realsense(dataset: Path | str, out: Path | str) -> Path:
    """Write the complete dataset at ``dataset`` as the RealSense recording ``out`` (.db3;
    module doc); returns ``out``."""
    from simbench.bench.datasets.reader import open_dataset, sensor_yaml
    from simbench.io import publish
    from simbench.render.exr import read_depth_exr

    rs = load_pyrealsense2()
    out = Path(out)
    if out.suffix != ".db3":
        raise ConfigError(f"RealSense recording: {out} must end in .db3 (this SDK writes "
                          "rosbag2 sqlite)")
    ds = open_dataset(dataset)
    mav = Path(dataset) / "mav0"
    sensors = {name: sensor_yaml(mav / name / "sensor.yaml")
               for name in ("cam0", "cam1", "apparent0", "imu0")}
    far = max(float(np.nanmax(read_depth_exr(mav / "apparent0" / "data" / f"{ns}.exr")[0],
                              initial=0.0)) for ns in ds.frame_stamps)
    partial = out.with_name(f".{out.stem}.partial.db3")
    partial.unlink(missing_ok=True)
    try:
        _record(rs, ds, sensors, depth_units_for(far), partial)
        publish(partial, out)
    except BaseException:
        partial.unlink(missing_ok=True)
        raise
    return out


# ---------------------------------------------------------------------------- reading


IR1, IR2, DEPTH, ACCEL, GYRO = (("infrared", 1), ("infrared", 2), ("depth", 0), ("accel", 0),
                                ("gyro", 0))
"""Streams by (type, index), as a D435i records them."""
NAMES = {IR1: "Infrared 1", IR2: "Infrared 2", DEPTH: "Depth", ACCEL: "Accel", GYRO: "Gyro"}


def _fail(msg: str):
    raise ConfigError(msg)


def _streams(rs, dev) -> dict:
    """{(stream name, index): profile} of every recorded stream."""
    out = {}
    for sensor in dev.query_sensors():
        for p in sensor.get_stream_profiles():
            out[(p.stream_type().name, p.stream_index())] = p
    return out


class _Collector:
    """The frames a playback delivers, per (stream name, index): (ms, copy of the data)."""

    def __init__(self, wanted: set):
        self.wanted = wanted
        self.frames = {key: [] for key in wanted}
        self.last = time.monotonic()
        self.error: str | None = None
        self.lock = threading.Lock()

    def __call__(self, frame) -> None:
        try:
            p = frame.get_profile()
            key = (p.stream_type().name, p.stream_index())
            if key in self.wanted:
                if frame.is_motion_frame():
                    d = frame.as_motion_frame().get_motion_data()
                    data = np.array([d.x, d.y, d.z], dtype=np.float32)
                else:
                    data = np.array(np.asanyarray(frame.get_data()), copy=True)
                with self.lock:
                    self.frames[key].append((frame.get_timestamp(), data))
        except Exception as err:  # noqa: BLE001 - a callback cannot raise into the SDK
            self.error = f"{type(err).__name__}: {err}"
        self.last = time.monotonic()


def _play(rs, dev, wanted: set, path: Path) -> dict:
    """Play the whole recording as fast as it reads (non-real-time); {key: [(ms, data)]}."""
    playback = dev.as_playback()
    playback.set_real_time(False)
    ended = threading.Event()
    playback.set_status_changed_callback(
        lambda status: ended.set() if status == rs.playback_status.stopped else None)
    got = _Collector(wanted)
    sensors = dev.query_sensors()
    playback.pause()  # no frame is read before every sensor listens
    for s in sensors:
        s.open(s.get_stream_profiles())
    for s in sensors:
        s.start(got)
    ended.clear()
    playback.resume()
    while not ended.wait(0.05):
        if time.monotonic() - got.last > STALL_S:
            _fail(f"recording: {path}: playback delivered nothing for {STALL_S:g} s (a damaged "
                  "file?)")
    while time.monotonic() - got.last < SETTLE_S:
        time.sleep(SETTLE_S / 4)
    for s in sensors:
        s.stop()
        s.close()
    if got.error:
        _fail(f"recording: {path}: a frame could not be read ({got.error})")
    return got.frames


def _pinhole(rs, profile, key) -> tuple[tuple[float, float, float, float], tuple[int, int]]:
    """((fx, fy, cx, cy) px, (w, h) px) of a video stream without lens distortion."""
    k = profile.as_video_stream_profile().get_intrinsics()
    if any(abs(c) > 1e-12 for c in k.coeffs) and k.model != rs.distortion.none:
        _fail(f"recording: {NAMES[key]} has lens distortion ({k.model.name}); process takes "
              "rectified streams only")
    return (float(k.fx), float(k.fy), float(k.ppx), float(k.ppy)), (int(k.width), int(k.height))


def _baseline(rs, dev, streams: dict) -> float:
    """The stereo baseline (m): from the IR1 -> IR2 extrinsic (a rectified pair: identity
    rotation, translation (-b, 0, 0)), else the depth sensor's stereo_baseline option (mm)."""
    ir1, ir2 = streams.get(IR1), streams.get(IR2)
    if ir1 is not None and ir2 is not None:
        try:
            e = ir1.get_extrinsics_to(ir2)
        except RuntimeError:
            _fail("recording: no extrinsics from Infrared 1 to Infrared 2 (the baseline)")
        rot, t = np.array(e.rotation).reshape(3, 3).T, np.array(e.translation)
        if not (np.allclose(rot, np.eye(3), atol=1e-6) and t[0] < 0
                and np.allclose(t[1:], 0, atol=1e-6)):
            _fail("recording: Infrared 2 must be Infrared 1 moved along its own +x (a rectified "
                  f"pair); extrinsic translation {t.tolist()} m")
        return float(-t[0])
    for s in dev.query_sensors():
        if s.supports(rs.option.stereo_baseline):
            return float(s.get_option(rs.option.stereo_baseline)) / 1000.0
    _fail("recording: states no stereo baseline (no Infrared 1 / 2 extrinsic, no "
          "stereo_baseline option)")


def _check_format(streams: dict, key, fmt) -> None:
    p = streams.get(key)
    if p is not None and p.format() != fmt:
        _fail(f"recording: {NAMES[key]} is {p.format().name}, process reads {fmt.name} only")


def ms_to_ns(ms) -> np.ndarray:
    """int64 ns of RealSense timestamps (ms, float64), exact to the double's own resolution:
    whole ms and the fraction converted apart (ms * 1e6 in float64 would round to 256 ns at
    the epoch's 1.7e18 ns)."""
    ms = np.asarray(ms, dtype=np.float64)
    whole = np.floor(ms)
    return whole.astype(np.int64) * 1_000_000 + np.rint((ms - whole) * 1e6).astype(np.int64)


def _by_stamp(frames: list) -> dict:
    return {ms: data for ms, data in frames}


def _imu(frames: dict, path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(t ns, (m, 6) w xyz rad/s, a xyz m/s^2) at the accelerometer's stamps, the gyroscope
    linearly interpolated onto them (ends held), as EuRoC rows are."""
    for key in (ACCEL, GYRO):
        if len(frames[key]) < 2:
            _fail(f"recording: {path}: its {NAMES[key]} stream holds {len(frames[key])} frames; "
                  "process needs the IMU")
    acc, gyr = (sorted(frames[key], key=lambda f: f[0]) for key in (ACCEL, GYRO))
    ta, tg = np.array([f[0] for f in acc]), np.array([f[0] for f in gyr])
    a = np.array([f[1] for f in acc], dtype=float)
    g = np.array([f[1] for f in gyr], dtype=float)
    w = np.column_stack([np.interp(ta, tg, g[:, k]) for k in range(3)])
    return ms_to_ns(ta), np.column_stack([w, a])


def read_realsense(path: Path | str, source: str | None = None):
    """The RealSense recording at ``path`` as a ``Recording`` (datasets.recording); ConfigError (one
    line) for what cannot be processed. source: "ir" (the IR pair, y8), "depth" (the
    camera's z16 depth), or None: ir where the pair is recorded, else depth. Frames are the
    stamps every stream of the source has (IR1 and IR2, paired by timestamp; or Depth, with
    IR1's image beside it where IR1 shares its pixel grid and stamps); intrinsics are the
    source's left stream's (IR1, or Depth); the baseline as ``_baseline`` finds it; the IMU
    at the accelerometer's stamps (``_imu``)."""
    from simbench.bench.datasets.recording import Recording

    if source not in (None, "ir", "depth"):
        _fail(f"--source: must be ir or depth, got {source!r}")
    rs = load_pyrealsense2()
    path = Path(path)
    if not path.is_file():
        _fail(f"recording: {path} not found")
    try:
        dev = rs.context().load_device(str(path))
    except RuntimeError as err:
        _fail(f"recording: {path} is not a readable RealSense recording "
              f"({(str(err).splitlines() or [''])[0]})")
    streams = _streams(rs, dev)
    for key, fmt in ((IR1, rs.format.y8), (IR2, rs.format.y8), (DEPTH, rs.format.z16),
                     (ACCEL, rs.format.motion_xyz32f), (GYRO, rs.format.motion_xyz32f)):
        _check_format(streams, key, fmt)
    has_ir, has_depth = IR1 in streams and IR2 in streams, DEPTH in streams
    source = source or ("ir" if has_ir else "depth")
    if source == "ir" and not has_ir:
        _fail(f"recording: {path} has no Infrared 1 + 2 pair (y8)" +
              ("; use --source depth" if has_depth else " and no Depth (z16)"))
    if source == "depth" and not has_depth:
        _fail(f"recording: {path} has no Depth stream (z16)")
    for key in (ACCEL, GYRO):
        if key not in streams:
            _fail(f"recording: {path} has no {NAMES[key]} stream; process needs the IMU")
    wanted = {ACCEL, GYRO, IR1, IR2 if source == "ir" else DEPTH} & set(streams)
    frames = _play(rs, dev, wanted, path)
    imu_t, imu = _imu(frames, path)
    baseline = _baseline(rs, dev, streams)
    if source == "ir":
        (k1, size), (k2, size2) = _pinhole(rs, streams[IR1], IR1), _pinhole(rs, streams[IR2], IR2)
        if not (np.allclose(k1, k2) and size == size2):
            _fail("recording: Infrared 1 and 2 intrinsics differ; process takes rectified "
                  "pairs only")
        left, right = _by_stamp(frames[IR1]), _by_stamp(frames[IR2])
        stamps = sorted(set(left) & set(right))
        intrinsics, depth, units = k1, (), 0.0
        right = tuple(right[ms] for ms in stamps)
    else:
        intrinsics, size = _pinhole(rs, streams[DEPTH], DEPTH)
        by_stamp = _by_stamp(frames[DEPTH])
        stamps = sorted(by_stamp)
        depth, units, right = tuple(by_stamp[ms] for ms in stamps), _depth_units(rs, dev), ()
        left = _aligned_ir(rs, streams, frames, intrinsics, size)
    if not stamps:
        _fail(f"recording: {path} holds no complete {source} frame")
    images = tuple(left[ms] for ms in stamps) if all(ms in left for ms in stamps) else ()
    return Recording(ms_to_ns(stamps), images, right,
                     intrinsics, size, baseline, imu_t, imu, depth=depth, depth_units=units,
                     source=source)


def _depth_units(rs, dev) -> float:
    """m per z16 count: the depth sensor's depth_units option."""
    for s in dev.query_sensors():
        if s.supports(rs.option.depth_units):
            return float(s.get_option(rs.option.depth_units))
    _fail("recording: its depth sensor states no depth_units")


def _aligned_ir(rs, streams: dict, frames: dict, intrinsics, size) -> dict:
    """IR1 images by stamp where IR1 shares the depth's pixel grid (a D435i's depth is in
    IR1's frame), for the scans' texture rule and the figures; else none."""
    if IR1 not in streams or not frames.get(IR1):
        return {}
    k, s = _pinhole(rs, streams[IR1], IR1)
    return _by_stamp(frames[IR1]) if np.allclose(k, intrinsics) and s == size else {}
