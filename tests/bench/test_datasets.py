"""EuRoC-layout datasets: written, verified, read back by other people's readers, resumable."""

import csv
import json
import shutil

import numpy as np
import pytest

from simbench.bench.datasets import writer as datasets
from simbench.bench.datasets.reader import HEADERS, open_dataset, verify
from simbench.bench.datasets.writer import DatasetError, GenerateConfig, generate

from ..render.conftest import need_mitsuba

CFG = GenerateConfig(preset="harbor", duration_s=0.5, fps=4.0, resolution=(212, 120), seed=2)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    need_mitsuba()
    return generate(CFG, tmp_path_factory.mktemp("ds") / "harbor", progress=False)


def test_layout_and_verify(dataset):
    assert (dataset / "COMPLETE").is_file() and not dataset.with_name("harbor.partial").exists()
    assert verify(dataset) == []
    manifest = json.loads((dataset / "manifest.json").read_text())
    assert manifest["render_variant"]["name"] in ("llvm_ad_rgb", "cuda_ad_rgb", "scalar_rgb")
    # 2 frames x 5 files, 8 data.csv, 8 sensor.yaml, body.yaml, times.txt, imu0.csv, and the
    # truth: objects.json, motion0 and obstacles0 data.csv
    assert len(manifest["files"]) == 5 * 2 + 8 + 8 + 3 + 3


def test_every_dataset_file_has_the_umasks_mode(dataset):
    import stat

    from simbench.io import file_mode

    files = [p for p in dataset.rglob("*") if p.is_file()]
    assert len(files) > 10
    wrong = [p for p in files if stat.S_IMODE(p.stat().st_mode) != file_mode()]
    assert not wrong, [(str(p.relative_to(dataset)), oct(p.stat().st_mode)) for p in wrong[:5]]


def test_other_peoples_readers(dataset):
    import cv2
    import OpenEXR

    mav = dataset / "mav0"
    ns = (dataset / "times.txt").read_text().split()[0]
    left = cv2.imread(str(mav / "cam0/data" / f"{ns}.png"), cv2.IMREAD_UNCHANGED)
    ids = cv2.imread(str(mav / "objects0/data" / f"{ns}.png"), cv2.IMREAD_UNCHANGED)
    assert left.dtype == np.uint8 and left.shape == (120, 212)
    assert ids.dtype == np.uint16 and ids.max() >= 1
    exr = OpenEXR.File(str(mav / "depth0/data" / f"{ns}.exr"))
    z = exr.channels()["Z"].pixels
    assert z.dtype == np.float32 and np.nanmedian(z) > 0.1
    assert "true z-depth" in exr.header()["simbench_quantity"]
    for rel, header in HEADERS.items():  # a strict EuRoC parser: exact header, int64 ns, floats
        with open(dataset / rel) as f:
            rows = list(csv.reader(f))
        assert ",".join(rows[0]) == header
        width = len(rows[0])
        assert all(len(r) == width and int(r[0]) > 0 for r in rows[1:])


def test_reader_yields_synchronised_frames(dataset):
    ds = open_dataset(dataset)
    frames = list(ds)
    assert len(frames) == len(ds) == 2
    f1 = frames[1]
    assert f1.left.shape == f1.depth.shape == f1.objects.shape == (120, 212)
    assert np.all((f1.imu[:, 0] > frames[0].t_ns) & (f1.imu[:, 0] <= f1.t_ns))
    assert 55 <= len(f1.imu) <= 70  # 250 Hz x 0.25 s
    assert np.isfinite(f1.pose).all() and abs(np.linalg.norm(f1.pose[3:7]) - 1) < 1e-6


def test_partial_and_corrupt_datasets_are_refused(dataset, tmp_path):
    broken = tmp_path / "copy"
    shutil.copytree(dataset, broken)
    png = next((broken / "mav0/cam1/data").glob("*.png"))
    png.write_bytes(png.read_bytes()[:-10])
    assert any("corrupt" in p and "cam1" in p for p in verify(broken))
    (broken / "COMPLETE").unlink()
    with pytest.raises(DatasetError, match="partial"):
        open_dataset(broken)
    from simbench.cli import main

    assert main(["verify", str(broken)]) == 1


def test_same_command_twice_gives_identical_hashes(dataset, tmp_path):
    again = generate(CFG, tmp_path / "again", progress=False)
    a = json.loads((dataset / "manifest.json").read_text())["files"]
    b = json.loads((again / "manifest.json").read_text())["files"]
    assert a == b


def test_killed_run_resumes_and_never_looks_complete(dataset, tmp_path, monkeypatch):
    real = datasets._write_frame
    calls = []

    def dying(mav, name, frame):
        if calls:
            raise KeyboardInterrupt("killed")
        calls.append(name)
        real(mav, name, frame)

    out = tmp_path / "killed"
    monkeypatch.setattr(datasets, "_write_frame", dying)
    with pytest.raises(KeyboardInterrupt):
        generate(CFG, out, progress=False)
    partial = out.with_name("killed.partial")
    assert not out.exists() and partial.exists()
    assert not list(partial.rglob("data.csv"))  # the streamed CSVs appear only when complete
    (partial / "mav0" / "imu0" / ".data.csv.x1.tmp").write_text("what a SIGKILL leaves\n")
    monkeypatch.setattr(datasets, "_write_frame", real)
    generate(CFG, out, progress=False)
    assert verify(out) == []
    a = json.loads((dataset / "manifest.json").read_text())["files"]
    assert json.loads((out / "manifest.json").read_text())["files"] == a


def test_a_partial_build_of_another_config_is_not_resumed(tmp_path):
    from dataclasses import replace

    partial = tmp_path / "ds.partial"
    datasets._claim(partial, CFG)
    with pytest.raises(DatasetError, match="another config"):
        datasets._claim(partial, replace(CFG, seed=CFG.seed + 1))
    datasets._claim(partial, CFG)  # the same config resumes


def test_streamed_imu_files_equal_the_whole_run_written_at_once(dataset, tmp_path, monkeypatch):
    """Pieces of 0.15 s (four of them, and IMU blocks shorter than a piece) give the same
    CSV bytes as one simulated run written whole, and the same frames' poses."""
    from simbench.bench.motion.simulate import simulate, write_euroc_imu
    from simbench.scenes import InitialPose
    from simbench.scenes.imu import ImuSampler
    from simbench.scenes.presets import get_preset

    monkeypatch.setattr(datasets, "CHUNK_S", 0.15)
    monkeypatch.setattr(ImuSampler, "BLOCK_S", 0.1)
    streamed = generate(CFG, tmp_path / "streamed", progress=False)
    preset = get_preset(CFG.preset)
    run = simulate(preset, CFG.duration_s, CFG.seed, initial=InitialPose(x_m=-preset.mount.x_m))
    write_euroc_imu(tmp_path / "whole", run)
    for rel in ("imu0/data.csv", "imu0_clean/data.csv", "state_groundtruth_estimate0/data.csv"):
        assert (streamed / "mav0" / rel).read_bytes() == (tmp_path / "whole" / "mav0" / rel).read_bytes(), rel
    # Frame images depend on the pose only, so they match the one-piece dataset's.
    a = json.loads((dataset / "manifest.json").read_text())["files"]
    b = json.loads((streamed / "manifest.json").read_text())["files"]
    assert {k: v for k, v in a.items() if "cam0/data/" in k} == {k: v for k, v in b.items() if "cam0/data/" in k}


def test_generation_memory_does_not_grow_with_the_duration():
    """Peak traced allocations of the simulation and CSV streaming (no rendering) for 20 s
    and 60 s of data: flat (the 10 s pieces are the working set), unlike holding the run."""
    import tracemalloc

    from simbench.bench.datasets.euroc_imu import EurocImuWriter
    from simbench.bench.motion.simulate import SimStream
    from simbench.scenes.presets import get_preset

    def peak(duration_s, root):
        tracemalloc.start()
        sim = SimStream(get_preset("harbor"), duration_s, 0, chunk_s=5.0)
        with EurocImuWriter(root, sim.axes) as writer:
            for piece in sim:
                writer.add(piece.trajectory, piece.streams)
            writer.close()
        _, top = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        return top

    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        short, long = peak(20.0, f"{tmp}/a"), peak(60.0, f"{tmp}/b")
    assert long < 1.15 * short, (short, long)


@pytest.fixture
def copy(dataset, tmp_path):
    out = tmp_path / "copy"
    shutil.copytree(dataset, out)
    assert verify(out) == []
    return out


def _flip(path, offset):
    data = bytearray(path.read_bytes())
    data[offset % len(data)] ^= 0x80  # one high bit: a text file stops being UTF-8 there
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("rel", ["mav0/imu0/data.csv", "mav0/cam0/sensor.yaml", "times.txt"])
def test_verify_catches_one_flipped_byte_in_a_text_file(copy, rel):
    _flip(copy / rel, 40)
    problems = verify(copy)
    assert any(p.startswith(f"{rel}: corrupt") for p in problems), problems
    if rel.endswith(".csv"):  # and names the file for the bytes too, without crashing
        assert any(p.startswith(f"{rel}: not UTF-8") for p in problems), problems


@pytest.mark.parametrize("folder, ext", [("cam1", "png"), ("depth0", "exr"), ("objects0", "png")])
def test_verify_catches_one_flipped_byte_in_a_binary_file(copy, folder, ext):
    path = next((copy / "mav0" / folder / "data").glob(f"*.{ext}"))
    _flip(path, path.stat().st_size // 2)
    rel = path.relative_to(copy).as_posix()
    assert verify(copy) == [f"{rel}: corrupt (sha256 differs from the manifest's)"]


def test_verify_catches_extra_and_missing_files(copy):
    (copy / "mav0" / "cam0" / "data" / "notes.txt").write_text("mine")
    next((copy / "mav0/cam0/data").glob("*.png")).unlink()
    problems = verify(copy)
    assert "mav0/cam0/data/notes.txt: extra file, not in the manifest" in problems
    assert any("missing (listed in the manifest)" in p for p in problems)


def test_verify_catches_a_removed_entry_and_edited_metadata(copy):
    original = (copy / "manifest.json").read_text()
    m = json.loads(original)
    rel = sorted(m["files"])[0]
    del m["files"][rel]
    (copy / "manifest.json").write_text(json.dumps(m))
    problems = verify(copy)
    assert any(p.startswith("manifest.json: edited") for p in problems)
    assert f"{rel}: extra file, not in the manifest" in problems
    for field, value in (("seed", 7), ("config", {}), ("versions", {}),
                         ("render_variant", {"name": "scalar_rgb", "libllvm": ""})):
        m = json.loads(original)
        m[field] = value
        (copy / "manifest.json").write_text(json.dumps(m))
        assert verify(copy) == ["manifest.json: edited (its config, seed, versions, render "
                                "variant or file list no longer match manifest_sha256)"], field


@pytest.mark.parametrize("text", ["[1, 2]", '{"files": [1]}', '{"files": {"a": 1}}',
                                  '{"files": {"../x": "' + "0" * 64 + '"}}', "{not json", "\xff"])
def test_a_malformed_manifest_is_a_finding_not_a_crash(copy, text):
    (copy / "manifest.json").write_bytes(text.encode("latin-1"))
    problems = verify(copy)
    assert any(p.startswith("manifest.json: ") for p in problems), problems
    from simbench.cli import main

    assert main(["verify", str(copy)]) == 1


def test_a_zero_frame_dataset_is_refused_at_generation():
    from simbench.errors import ConfigError

    with pytest.raises(ConfigError, match="gives no frame"):
        GenerateConfig(duration_s=0.1, fps=4.0)
    for bad, field in (({"seed": 2**32}, "seed"), ({"resolution": (16, 120)}, "resolution"),
                       ({"spp": 10**6}, "spp")):
        with pytest.raises(ConfigError, match=field):
            GenerateConfig(**bad)


def test_a_resume_after_the_last_frame_records_the_render_variant(dataset, tmp_path, monkeypatch):
    real = datasets._write_indexes
    monkeypatch.setattr(datasets, "_write_indexes", lambda *a: (_ for _ in ()).throw(KeyboardInterrupt()))
    out = tmp_path / "late"
    with pytest.raises(KeyboardInterrupt):
        generate(CFG, out, progress=False)
    monkeypatch.setattr(datasets, "_write_indexes", real)
    rendered = []
    monkeypatch.setattr(datasets, "_render_frame", lambda *a: rendered.append(a))
    generate(CFG, out, progress=False)
    assert rendered == []  # every frame was on disk: nothing rendered in this run
    m = json.loads((out / "manifest.json").read_text())
    assert m["render_variant"] == json.loads((dataset / "manifest.json").read_text())["render_variant"]
    assert m["render_variant"]["name"] and verify(out) == []


def test_the_shipped_truth_matches_the_scoring_codes_truth(dataset):
    """objects.json and the per-frame truth against the bench's own truth for the same run:
    the hull simulated whole (not streamed), ``window_truth`` and ``true_obstacle_levels``."""
    from dataclasses import replace

    from simbench.bench.chain.scans import MIN_HIT_PIXELS, PAPER_SCAN
    from simbench.bench.chain.scoring import true_obstacle_levels
    from simbench.bench.datasets.truth import WINDOW_S, MotionWindow
    from simbench.bench.datasets.writer import _layout
    from simbench.bench.motion.simulate import simulate
    from simbench.bench.motion.truth import window_truth
    from simbench.scenes import Hull, InitialPose
    from simbench.scenes.presets import get_preset

    ds = open_dataset(dataset)
    layout = _layout(CFG)
    assert [o["id"] for o in ds.objects] == [o.obj_id for o in layout.obstacles]
    assert [o["top_depth_m"] for o in ds.objects] == [-o.top_z for o in layout.obstacles]
    preset = get_preset(CFG.preset)
    run = simulate(preset, CFG.duration_s, CFG.seed, initial=InitialPose(x_m=-preset.mount.x_m))
    tr, band = run.trajectory, MotionWindow(preset, Hull()).band_hz
    n_rows = 0
    for frame, t in zip(ds, CFG.frame_times):
        m = window_truth(tr.t, tr.position, tr.quaternion, Hull(), float(t), WINDOW_S, band_hz=band)
        got = frame.motion
        assert got["heave_range_m"] == pytest.approx(m.heave_range, abs=1e-9)
        assert got["dynamic_draft_m"] == pytest.approx(m.dynamic_draft, abs=1e-9)
        assert got["draft_change_m"] == pytest.approx(m.draft_change, abs=1e-9)
        levels = true_obstacle_levels(layout, replace(PAPER_SCAN, heave_range=0.0,
                                                      draft_change=m.draft_excursion))
        counts = np.bincount(frame.objects.ravel().astype(int), minlength=64)
        seen = {o.obj_id for o in layout.obstacles if counts[o.obj_id] >= MIN_HIT_PIXELS}
        assert {r["obstacle_id"] for r in frame.obstacles} == seen
        for r in frame.obstacles:
            ob = next(o for o in layout.obstacles if o.obj_id == r["obstacle_id"])
            assert r["pixels"] == counts[ob.obj_id]
            assert r["clearance_m"] == pytest.approx(-ob.top_z - m.dynamic_draft, abs=1e-9)
            if ob.obj_id in levels:
                assert r["true_level"] == levels[ob.obj_id].name
            n_rows += 1
    assert n_rows >= 1  # the harbor layout has obstacles in view


def test_verify_catches_truth_naming_an_unknown_obstacle(copy):
    table = copy / "mav0" / "obstacles0" / "data.csv"
    lines = table.read_text().splitlines()
    stamp = lines[1].split(",")[0]
    table.write_text("\n".join([*lines, f"{stamp},99,50,0.1,0.02,SAFE"]) + "\n")
    assert any("obstacle 99" in p for p in verify(copy))


def test_the_dataset_as_a_ros2_bag_opens_with_rosbags_and_mcap(dataset, tmp_path):
    """--format rosbag2: realsense-ros topic names, one image + camera_info per frame and
    camera, one Imu per IMU row, one Odometry per ground-truth row, one tf_static; stamps
    and values as in the dataset; the same counts from the mcap reader."""
    pytest.importorskip("rosbags")
    mcap_reader = pytest.importorskip("mcap.reader")
    from rosbags.highlevel import AnyReader

    from simbench.bench.datasets.formats import output_path
    from simbench.bench.datasets.rosbag2 import TOPICS, write_rosbag2

    ds = open_dataset(dataset)
    bag = write_rosbag2(dataset, output_path("rosbag2", tmp_path / "harbor"))
    assert bag.name == "harbor.rosbag2" and not list(tmp_path.glob(".*partial*"))
    expected = {TOPICS["infra1"]: len(ds), TOPICS["infra2"]: len(ds), TOPICS["info1"]: len(ds),
                TOPICS["info2"]: len(ds), TOPICS["imu"]: len(ds.imu_t), TOPICS["odom"]: len(ds.gt_t),
                TOPICS["tf_static"]: 1}
    with AnyReader([bag]) as reader:
        counts, stamps = {}, {}
        for conn, t, raw in reader.messages():
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            stamps.setdefault(conn.topic, []).append(t)
            if conn.topic == TOPICS["infra2"] and counts[conn.topic] == 1:
                image = reader.deserialize(raw, conn.msgtype)
                frame = ds.frame(int(ds.frame_stamps[0]))
                assert image.encoding == "mono8" and (image.height, image.width) == frame.right.shape
                np.testing.assert_array_equal(image.data.reshape(frame.right.shape), frame.right)
                assert image.header.stamp.sec * 10**9 + image.header.stamp.nanosec == ds.frame_stamps[0]
            if conn.topic == TOPICS["imu"] and counts[conn.topic] == 1:
                imu = reader.deserialize(raw, conn.msgtype)
                np.testing.assert_allclose([imu.angular_velocity.x, imu.linear_acceleration.z],
                                           [ds.imu[0, 0], ds.imu[0, 5]], rtol=1e-12)
            if conn.topic == TOPICS["info2"] and counts[conn.topic] == 1:
                info = reader.deserialize(raw, conn.msgtype)
                assert info.p[3] == pytest.approx(-info.p[0] * 0.05, rel=1e-9)  # D435i 50 mm baseline
    assert counts == expected
    np.testing.assert_array_equal(stamps[TOPICS["infra1"]], ds.frame_stamps)
    np.testing.assert_array_equal(stamps[TOPICS["imu"]], ds.imu_t)
    with open(next(bag.glob("*.mcap")), "rb") as f:
        summary = mcap_reader.make_reader(f).get_summary()
    by_topic = {ch.topic: summary.statistics.channel_message_counts[cid] for cid, ch in summary.channels.items()}
    assert by_topic == expected


def test_process_runs_the_chain_on_a_dataset_and_says_there_is_no_truth(dataset, tmp_path):
    """simbench process on our own EuRoC folder: the corrected depth it writes per frame and
    method is the direct pipeline's on the same images and rig, bit for bit; the report says
    nothing is scored; bad folders are one-line errors (exit 2)."""
    import math

    import cv2

    from simbench.bench.chain.pipeline import Chain, process
    from simbench.bench.process import read_recording, rig_of, run_process
    from simbench.cli import main
    from simbench.render.exr import read_depth_exr

    chain = Chain("sgbm", ("raw", "exact"))
    metrics = run_process(dataset, tmp_path / "p", 0.085, math.radians(25.0), chain)
    rec = read_recording(dataset)
    assert len(metrics["frames"]) == len(rec.frames) == len(open_dataset(dataset)) and metrics["truth"] is None
    rig = rig_of(rec, 0.085, math.radians(25.0))
    ns = rec.frames[-1]
    left, right = (cv2.imread(str(p), cv2.IMREAD_GRAYSCALE) for p in (rec.left[-1], rec.right[-1]))
    direct = process(left, right, rig, chain).depth["exact"]
    written, header = read_depth_exr(tmp_path / "p" / "depth" / "exact" / f"{ns}.exr")
    np.testing.assert_array_equal(written, direct.astype(np.float32))
    assert rec.baseline == pytest.approx(0.05) and rig.left.fx == pytest.approx(rec.intrinsics[0])
    last = metrics["frames"][-1]
    assert last["heave_range_m"] is not None and last["heave_range_m"] >= 0
    assert "No truth" in (tmp_path / "p" / "report.md").read_text()
    assert (tmp_path / "p" / "figures" / "heave.png").is_file()
    bad = tmp_path / "bad"
    shutil.copytree(dataset, bad)
    yaml = bad / "mav0" / "cam1" / "sensor.yaml"
    yaml.write_text(yaml.read_text().replace("distortion_coefficients: [0.0, 0.0, 0.0, 0.0]",
                                             "distortion_coefficients: [0.1, 0.0, 0.0, 0.0]"))
    args = ["process", str(bad), "--height-m", "0.085", "--pitch-deg", "25", "--out", str(tmp_path / "q")]
    assert main(args) == 2
    assert main(["process", str(tmp_path / "none"), *args[2:]]) == 2


def test_the_imu_level_frame_and_a_known_heave():
    """level_rotation takes the mean reading to (0, 0, -g) whatever the IMU's axes; a
    vertical 1 Hz oscillation of 1 cm amplitude read by an IMU lying on its side gives
    Algorithm 1's 2 cm range and no draft change."""
    from simbench.bench.process import Recording, imu_motion, level_rotation

    for mean in ([0.0, 0.0, -9.81], [9.81, 0.0, 0.0], [0.3, -0.2, 9.7], [0.0, 0.0, 9.81]):
        r = level_rotation(np.array(mean))
        np.testing.assert_allclose(r @ mean, [0.0, 0.0, -np.linalg.norm(mean)], atol=1e-9)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    fs, n = 250.0, 1000
    t = np.arange(n) / fs
    a_up = 0.01 * (2 * np.pi) ** 2 * np.cos(2 * np.pi * t)  # d = -0.01 cos: acceleration up
    imu = np.zeros((n, 6))
    imu[:, 3] = 9.81 + a_up  # x axis up: reads +g
    rec = Recording(np.array([0]), (), (), (1.0, 1.0, 0.0, 0.0), (2, 2), 0.05,
                    (t * 1e9).astype(np.int64), imu)
    m = imu_motion(rec, int(t[-1] * 1e9), window_s=2.0)
    assert m["heave_range_m"] == pytest.approx(0.02, rel=0.1)
    assert m["draft_change_m"] < 1e-6


def test_the_motion_window_keeps_what_every_frame_of_a_long_piece_needs():
    """A piece much longer than the window (the 10 s pieces of a real run): the truth for a
    frame early in the piece equals ``window_truth`` over the whole trajectory (it used to drop
    all but the piece's last 4 s, and a dataset longer than 4 s failed at its first frame)."""
    from types import SimpleNamespace

    from simbench.bench.datasets.truth import WINDOW_S, MotionWindow
    from simbench.bench.motion.truth import window_truth
    from simbench.scenes import Hull
    from simbench.scenes.presets import get_preset

    t = np.arange(0, 24.0, 0.001)
    pos = np.column_stack([np.zeros_like(t), np.zeros_like(t), 0.01 * np.sin(2 * np.pi * 0.8 * t)])
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (t.size, 1))
    window = MotionWindow(get_preset("harbor"), Hull())
    for lo in (0, 12000):  # two 12 s pieces
        piece = slice(lo, lo + 12000)
        window.add(SimpleNamespace(t=t[piece], position=pos[piece], quaternion=quat[piece]))
        for t_end in (t[lo], t[lo] + 0.5, t[lo] + 1.0 + WINDOW_S, t[lo] + 11.9):
            want = window_truth(t, pos, quat, Hull(), t_end, WINDOW_S, band_hz=window.band_hz)
            got = window.truth(t_end)
            assert got.heave_range == pytest.approx(want.heave_range, abs=1e-12)
            assert got.dynamic_draft == pytest.approx(want.dynamic_draft, abs=1e-12)
    assert window.truth(t[12000] + 0.5).heave_range == pytest.approx(0.02, rel=0.01)


def test_a_camera_outside_the_layout_is_warned_about_once():
    """A boat under way leaves any layout (the harbor's at ~42 s): generate says when, once."""
    import warnings

    from simbench.bench.datasets.writer import _warn_outside
    from simbench.scenes.layout import harbor_layout

    layout = harbor_layout(0)
    assert not _warn_outside(layout, np.array([1.0, 0.0, 0.085]), 3.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert _warn_outside(layout, np.array([layout.extent[1] + 0.1, 0.0, 0.085]), 42.0)
    assert len(caught) == 1 and "t = 42.0 s" in str(caught[0].message)
