"""RealSense recordings: a dataset written through pyrealsense2's recorder and read back, any
recording processed by ``simbench process``, the SDK's own playback of what we write, bad
recordings refused with one line."""

import json
import math
import sqlite3

import numpy as np
import pytest

from simbench.bench.datasets import realsense
from simbench.errors import ConfigError

try:
    realsense.load_pyrealsense2()  # libusb from its wheel first, so the import below can work
except ConfigError:
    pass
rs = pytest.importorskip("pyrealsense2")

from simbench.bench.datasets.reader import open_dataset  # noqa: E402
from simbench.bench.datasets.writer import GenerateConfig, generate, write_format  # noqa: E402

from ..render.conftest import need_mitsuba  # noqa: E402

CFG = GenerateConfig(preset="harbor", duration_s=0.5, fps=4.0, resolution=(212, 120), seed=2)
HEIGHT_M, PITCH = 0.085, math.radians(25.0)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    need_mitsuba()
    return generate(CFG, tmp_path_factory.mktemp("rs") / "harbor", progress=False)


@pytest.fixture(scope="module")
def recording(dataset):
    return write_format("realsense", dataset)


def test_the_recording_reads_back_as_the_dataset(dataset, recording):
    """IR pixels bit for bit, depth within half a z16 count, IMU within float32, stamps as
    the dataset's (frames exactly; IMU within a double's 2^-13 ms at 1.7e12 ms), the
    calibration as sensor.yaml's (float32)."""
    from simbench.bench.process import read_recording

    assert recording == dataset.with_name("harbor.db3") and recording.is_file()
    assert not list(recording.parent.glob(".*partial*"))
    ds = open_dataset(dataset)
    rec, euroc = read_recording(recording), read_recording(dataset)
    assert rec.source == "ir" and rec.size == euroc.size == (212, 120)
    np.testing.assert_array_equal(rec.frames, ds.frame_stamps)
    for k, ns in enumerate(ds.frame_stamps):
        frame = ds.frame(int(ns))
        np.testing.assert_array_equal(rec.left[k], frame.left)
        np.testing.assert_array_equal(rec.right[k], frame.right)
    assert rec.imu_t.shape == ds.imu_t.shape
    assert np.abs(rec.imu_t - ds.imu_t).max() <= 123  # ns: 2^-13 ms
    np.testing.assert_allclose(rec.imu, ds.imu, rtol=2**-24, atol=1e-30)
    np.testing.assert_allclose(rec.intrinsics, euroc.intrinsics, rtol=2**-24)
    assert rec.baseline == pytest.approx(euroc.baseline, rel=1e-7)
    deep = read_recording(recording, "depth")
    assert deep.source == "depth" and deep.depth_units == pytest.approx(1e-4, rel=1e-7)
    assert len(deep.left) == len(deep.frames)  # IR1 beside the depth (the same pixel grid)
    for k, ns in enumerate(ds.frame_stamps):
        apparent, got = ds.frame(int(ns)).apparent, deep.depth_m(k)
        np.testing.assert_array_equal(np.isnan(got), np.isnan(apparent))
        err = np.abs(got.astype(float) - apparent)[np.isfinite(apparent)]
        assert err.max() <= deep.depth_units / 2 + 2**-24 * np.nanmax(apparent)


def test_process_on_the_recording_equals_the_direct_pipeline(dataset, recording, tmp_path):
    """The IR source: process's corrected depth per method equals the direct pipeline's on the
    dataset's images and calibration within float32 (measured: <= 1 um, from the recording's
    float32 intrinsics and baseline); the depth source (the z16 apparent depth): within the
    quantisation (measured with 0.1 mm units: raw <= 45 um, eq5 <= 77 um, exact <= 90 um)."""
    from simbench.bench.chain.pipeline import Chain, process
    from simbench.bench.process import from_depth, read_recording, rig_of, run_process
    from simbench.render.exr import read_depth_exr

    chain = Chain("sgbm", ("raw", "eq5", "exact"))
    rig = rig_of(read_recording(dataset), HEIGHT_M, PITCH)
    ir = run_process(recording, tmp_path / "ir", HEIGHT_M, PITCH, chain)
    deep = run_process(recording, tmp_path / "depth", HEIGHT_M, PITCH, chain, source="depth")
    assert ir["source"] == "ir" and deep["source"] == "depth" and deep["matcher"] is None
    units = read_recording(recording, "depth").depth_units
    ds = open_dataset(dataset)
    for ns in ds.frame_stamps:
        frame = ds.frame(int(ns))
        direct = process(frame.left, frame.right, rig, chain)
        direct_depth = from_depth(frame.apparent, frame.left, rig, chain)
        for meth in chain.methods:
            got = read_depth_exr(tmp_path / "ir" / "depth" / meth / f"{ns}.exr")[0]
            want = direct.depth[meth].astype(np.float32)
            np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
            np.testing.assert_allclose(got, want, rtol=0, atol=2e-6)
            got = read_depth_exr(tmp_path / "depth" / "depth" / meth / f"{ns}.exr")[0]
            want = direct_depth.depth[meth].astype(np.float32)
            np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
            assert np.nanmax(np.abs(got.astype(float) - want)) <= (0.6 if meth == "raw" else 2.0) * units
            assert (tmp_path / "depth" / "figures" / "scans" / meth / f"{ns}.png").is_file()
    assert np.isfinite(read_depth_exr(tmp_path / "depth" / "depth" / "exact" /
                                      f"{ds.frame_stamps[0]}.exr")[0]).mean() > 0.8


def _counts(path, streams) -> dict:
    """{stream name: distinct frame numbers} from a pipeline on ``path`` as SDK users open a
    file: enable_device_from_file, non-real-time playback set before the pipeline starts."""
    cfg = rs.config()
    cfg.enable_device_from_file(str(path), repeat_playback=False)
    for stream, index in streams:
        cfg.enable_stream(stream, index)
    pipe = rs.pipeline()
    cfg.resolve(pipe).get_device().as_playback().set_real_time(False)
    pipe.start(cfg)
    seen, stamps = set(), {}
    while True:
        ok, frames = pipe.try_wait_for_frames(1000)
        if not ok:
            break
        for f in frames:
            seen.add((f.get_profile().stream_name(), f.get_frame_number()))
            stamps.setdefault(f.get_profile().stream_name(), {})[f.get_frame_number()] = f.get_timestamp()
    pipe.stop()
    names = {name for name, _ in seen}
    return {n: sum(1 for m, _ in seen if m == n) for n in names}, stamps


def test_the_sdks_own_playback_gets_every_frame(dataset, recording):
    """rs.config.enable_device_from_file(path, repeat_playback=False): one pipeline for the
    video streams, one for the motion streams (the SDK's syncer pairs motion frames with
    video framesets in one pipeline); every frame, at the dataset's stamps (ms)."""
    ds = open_dataset(dataset)
    video, stamps = _counts(recording, [(rs.stream.infrared, 1), (rs.stream.infrared, 2),
                                        (rs.stream.depth, 0)])
    assert video == {"Infrared 1": len(ds), "Infrared 2": len(ds), "Depth": len(ds)}
    np.testing.assert_array_equal(sorted(stamps["Infrared 1"].values()),
                                  [int(ns) / 1_000_000 for ns in ds.frame_stamps])
    motion, _ = _counts(recording, [(rs.stream.accel, 0), (rs.stream.gyro, 0)])
    assert motion == {"Accel": len(ds.imu_t), "Gyro": len(ds.imu_t)}
    dev = rs.context().load_device(str(recording))
    assert [s.get_info(rs.camera_info.name) for s in dev.query_sensors()] == ["Stereo Module", "Motion Module"]
    assert dev.query_sensors()[0].get_option(rs.option.stereo_baseline) == pytest.approx(50.0)


W, H, SHIFT_PX = 212, 120, 8


def _software_recording(path, imu: bool = True, seconds: float = 2.4):
    """A recording built with pyrealsense2's own recorder from a software_device, as a D435i
    streams: IR pair (y8, 5 fps, the right image the left one shifted by SHIFT_PX), accel at
    250 Hz and gyro at 400 Hz on their own clocks; the accelerometer (y down, a D435i's axes)
    reads a 1 Hz vertical oscillation of 1 cm amplitude. Returns (left images, fx, baseline)."""
    fx, baseline = 110.0, 0.05
    dev = rs.software_device()
    stereo = dev.add_sensor("Stereo Module")
    k = rs.intrinsics()
    k.width, k.height, k.fx, k.fy, k.ppx, k.ppy = W, H, fx, fx, (W - 1) / 2, (H - 1) / 2
    k.model, k.coeffs = rs.distortion.brown_conrady, [0.0] * 5
    profiles = []
    for index in (1, 2):
        s = rs.video_stream()
        s.type, s.index, s.uid, s.width, s.height, s.fps = rs.stream.infrared, index, index, W, H, 5
        s.bpp, s.fmt, s.intrinsics = 1, rs.format.y8, k
        profiles.append(stereo.add_video_stream(s).as_video_stream_profile())
    ext = rs.extrinsics()
    ext.rotation, ext.translation = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0], [-baseline, 0.0, 0.0]
    profiles[0].register_extrinsics_to(profiles[1], ext)
    motion_profiles = []
    if imu:
        motion = dev.add_sensor("Motion Module")
        for kind, uid, fps in ((rs.stream.accel, 3, 250), (rs.stream.gyro, 4, 400)):
            s = rs.motion_stream()
            s.type, s.index, s.uid, s.fps, s.fmt = kind, 0, uid, fps, rs.format.motion_xyz32f
            s.intrinsics = rs.motion_device_intrinsic()
            motion_profiles.append(motion.add_motion_stream(s).as_motion_stream_profile())
    recorder = rs.recorder(str(path), dev)
    stereo.open(profiles)
    stereo.start(lambda f: None)
    if imu:
        motion.open(motion_profiles)
        motion.start(lambda f: None)
    rng = np.random.default_rng(5)
    t0 = 1_000_000.0  # ms, a hardware clock
    events = [(t, "video", n) for n, t in enumerate(np.arange(1.0, seconds + 1e-9, 0.2))]
    if imu:
        events += [(t, "accel", n) for n, t in enumerate(np.arange(0.0, seconds, 1 / 250))]
        events += [(t, "gyro", n) for n, t in enumerate(np.arange(0.0013, seconds, 1 / 400))]
    lefts = []
    for t, kind, n in sorted(events):
        if kind == "video":
            texture = rng.integers(0, 256, (H // 2, W // 2 + SHIFT_PX), dtype=np.uint8)
            wide = np.kron(texture, np.ones((2, 2), dtype=np.uint8))
            pair = (wide[:, :W], wide[:, SHIFT_PX:SHIFT_PX + W])  # a disparity of SHIFT_PX
            lefts.append(np.ascontiguousarray(pair[0]))
            for img, prof in zip(pair, profiles):
                f = rs.software_video_frame()
                f.pixels, f.bpp, f.stride = np.ascontiguousarray(img), 1, W
                f.timestamp, f.domain, f.frame_number = t0 + 1e3 * t, rs.timestamp_domain.hardware_clock, n
                f.profile = prof
                stereo.on_video_frame(f)
            continue
        a_up = 0.01 * (2 * np.pi) ** 2 * np.cos(2 * np.pi * t)
        v = rs.vector()
        v.x, v.y, v.z = (0.0, -(9.81 + a_up), 0.0) if kind == "accel" else (0.0, 0.0, 0.0)
        f = rs.software_motion_frame()
        f.data, f.timestamp, f.domain, f.frame_number = v, t0 + 1e3 * t, rs.timestamp_domain.hardware_clock, n
        f.profile = motion_profiles[0 if kind == "accel" else 1]
        motion.on_motion_frame(f)
    for s in [stereo] + ([motion] if imu else []):
        s.stop()
        s.close()
    del recorder
    return lefts, fx, baseline


def test_a_recording_made_by_the_sdk_is_processed_end_to_end(tmp_path):
    """simbench process on a recording pyrealsense2 wrote from a software_device: exit 0,
    every output there; the raw depth equals the direct pipeline's on the same pair and rig;
    Algorithm 1 reads the 2 cm heave range from the accelerometer (gyro at 400 Hz beside)."""
    from simbench.bench.chain.pipeline import Chain, process
    from simbench.bench.process import read_recording, rig_of
    from simbench.cli import main
    from simbench.render.exr import read_depth_exr

    path = tmp_path / "sdk.db3"
    lefts, fx, baseline = _software_recording(path)
    out = tmp_path / "out"
    assert main(["process", str(path), "--height-m", str(HEIGHT_M), "--pitch-deg", "25",
                 "--matcher", "sgbm", "--out", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    rec = read_recording(path)
    assert len(metrics["frames"]) == len(rec.frames) == len(lefts) == 8
    assert rec.baseline == pytest.approx(baseline, rel=1e-7) and rec.intrinsics[0] == pytest.approx(fx)
    for k, ns in enumerate(rec.frames):
        np.testing.assert_array_equal(rec.left[k], lefts[k])
        for meth in ("raw", "eq5", "exact"):
            assert (out / "depth" / meth / f"{ns}.exr").is_file()
            assert (out / "figures" / "scans" / meth / f"{ns}.png").is_file()
    assert (out / "figures" / "heave.png").is_file() and "No truth" in (out / "report.md").read_text()
    ns = rec.frames[-1]
    direct = process(rec.left[-1], rec.right[-1], rig_of(rec, HEIGHT_M, PITCH), Chain("sgbm", ("raw",)))
    np.testing.assert_array_equal(read_depth_exr(out / "depth" / "raw" / f"{ns}.exr")[0],
                                  direct.depth["raw"].astype(np.float32))
    assert np.nanmedian(direct.disparity) == pytest.approx(SHIFT_PX, abs=0.25)
    last = metrics["frames"][-1]
    assert last["imu_samples"] == pytest.approx(500, abs=2)  # 2 s at 250 Hz
    assert last["heave_range_m"] == pytest.approx(0.02, rel=0.1)
    assert last["draft_change_m"] < 1e-4


def _one_line_exit_2(capsys, argv, *words):
    from simbench.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and all(w in err[0] for w in words), err


def test_bad_recordings_are_one_line_errors(recording, tmp_path, capsys):
    """A truncated recording, a .db3 that is no RealSense recording, one without IMU, and a
    source it does not hold: exit 2 with one line each."""
    args = ["--height-m", "0.085", "--pitch-deg", "25", "--out", str(tmp_path / "out")]
    truncated = tmp_path / "truncated.db3"
    truncated.write_bytes(recording.read_bytes()[: recording.stat().st_size // 2])
    _one_line_exit_2(capsys, ["process", str(truncated), *args], "not a readable RealSense recording")
    other = tmp_path / "other.db3"
    with sqlite3.connect(other) as db:
        db.execute("create table notes (text)")
    _one_line_exit_2(capsys, ["process", str(other), *args], "not a readable RealSense recording")
    no_imu = tmp_path / "no_imu.db3"
    _software_recording(no_imu, imu=False, seconds=1.4)
    _one_line_exit_2(capsys, ["process", str(no_imu), *args], "Accel", "IMU")
    _one_line_exit_2(capsys, ["process", str(no_imu), "--source", "depth", *args], "no Depth")
    _one_line_exit_2(capsys, ["process", str(tmp_path / "missing.db3"), *args], "not found")


def test_a_missing_pyrealsense2_is_refused_before_any_work(monkeypatch, tmp_path, capsys):
    """Without pyrealsense2, --format realsense exits 2 naming the extra, before generating."""
    monkeypatch.setitem(__import__("sys").modules, "pyrealsense2", None)
    with pytest.raises(ConfigError, match=r"simbench\[camera\]"):
        realsense.load_pyrealsense2()
    out = tmp_path / "ds"
    _one_line_exit_2(capsys, ["generate", "--preset", "harbor", "--format", "realsense",
                              "--out", str(out)], "simbench[camera]")
    assert not out.exists() and not out.with_name("ds.partial").exists()


def test_the_dataset_experiment_names_the_format():
    from simbench.bench.config import parse_experiment

    assert parse_experiment({"kind": "dataset", "format": "realsense"}).format == "realsense"


def test_depth_units_and_z16():
    assert realsense.depth_units_for(5.0) == pytest.approx(1e-4, rel=1e-7)
    assert realsense.depth_units_for(7.0) == pytest.approx(1e-3, rel=1e-7)
    z = realsense.to_z16(np.array([np.nan, -1.0, 0.0, 0.00004, 0.00006, 1.23456, 7.0]), 1e-4)
    np.testing.assert_array_equal(z, [0, 0, 0, 0, 1, 12346, 0])
    np.testing.assert_array_equal(realsense.ms_to_ns([1_700_000_000_000.0, 1_700_000_000_250.0]),
                                  [1_700_000_000_000_000_000, 1_700_000_000_250_000_000])
