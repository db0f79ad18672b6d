"""``simbench process RECORDING --out DIR``: the chain on a recording, with no truth.

RECORDING is any EuRoC-layout folder (ours from ``simbench generate``, or another): a
rectified stereo pair in mav0/cam0 and mav0/cam1 (8-bit PNG, pinhole, zero distortion, the
right imager displaced along the left's x axis) and mav0/imu0 (EuRoC IMU CSV, 6 columns, one
of its axes along gravity); or a RealSense recording (``.db3`` / ``.bag``, read by
``datasets.realsense.read_realsense``) with the IR pair (y8) and / or the camera's depth
(z16), the accelerometer and the gyroscope. ``source`` picks what the chain starts from: the
IR pair (matcher -> disparity -> stereo points), or the camera's own z-depth (back-projected
through the left intrinsics into the same stereo points: what the depth methods correct, as
the paper did with the D435i's depth). The recording cannot know where the water is, so the
left camera's height above the mean water level and its down-tilt come from the caller (the
nominal mount); the IMU gives the heave range (Algorithm 1 on the gravity axis, window mean
removed) and the draft change (Eq. 11 on the roll / pitch the IMU reads, relative to its
mean over the recording: a boat level on average).

Per frame it runs the configured matcher (IR source) and depth methods (plug-ins included)
and the three scans with that frame's R_h and D_change, and writes
DIR/depth/<method>/<ns>.exr (z-depth below the water in the paper frame P, m),
figures/scans/<method>/<ns>.png (the scans over the left image and from above, Fig. 11's
form, no truth drawn), figures/heave.png (R_h and D_change over time), metrics.json (every
estimate: the IMU's, each method's median depth and each scan's obstacles with range,
bearing, top depth and risk level; NaN as null) and report.md, which says that there is no
truth to score against. A frame whose IMU window holds under 16 samples gets null heave and
draft change and the scans assume 0 for both.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from simbench.algorithms import N_WATER
from simbench.algorithms.attitude import SMOOTH_SAMPLES, tilt_from_accel
from simbench.algorithms.camera import PinholeCamera, StereoRig, look_rotation, to_paper_frame
from simbench.algorithms.detection import PAPER_SCAN, scan
from simbench.algorithms.draft import draft_change
from simbench.algorithms.heave import estimate
from simbench.bench.chain.pipeline import Chain, Corrected, apply_methods, process, scans_for
from simbench.bench.datasets.recording import Recording
from simbench.errors import ConfigError
from simbench.scenes.hull import Hull

WINDOW_S = 2.0
HULL = Hull()
"""USV-G (paper Table I): Eq. 11's lever arms are its length and width."""
SOURCES = ("ir", "depth")
"""What the chain starts from: the IR pair (through the matcher) or the camera's depth."""


def _fail(msg: str):
    raise ConfigError(msg)


def _images(mav: Path, cam: str) -> tuple[np.ndarray, list[Path]]:
    csv = mav / cam / "data.csv"
    if not csv.is_file():
        _fail(f"recording: {csv} is missing (a EuRoC layout needs mav0/cam0 and mav0/cam1)")
    rows = [line.split(",") for line in csv.read_text().splitlines()[1:] if line.strip()]
    stamps = np.array([int(r[0]) for r in rows], dtype=np.int64)
    paths = [mav / cam / "data" / r[1].strip() for r in rows]
    missing = [p for p in paths if not p.is_file()]
    if missing:
        _fail(f"recording: {len(missing)} images of {cam} are missing, first {missing[0]}")
    return stamps, paths


def read_recording(folder: Path | str, source: str | None = None) -> Recording:
    """The recording at ``folder`` (a EuRoC folder, or a RealSense file: module doc);
    ConfigError (one line) for what cannot be processed. source: "ir", "depth" or None (ir
    where the recording has the pair, else depth); a EuRoC folder has the IR pair only."""
    from simbench.bench.datasets.reader import sensor_yaml
    from simbench.bench.datasets.realsense import EXTENSIONS, read_realsense

    if source not in (None, *SOURCES):
        _fail(f"--source: must be one of {SOURCES}, got {source!r}")
    if Path(folder).suffix.lower() in EXTENSIONS and not Path(folder).is_dir():
        return read_realsense(folder, source)
    if source == "depth":
        _fail(f"--source depth: {folder} is a EuRoC folder, which holds no camera depth stream")
    mav = Path(folder) / "mav0"
    if not mav.is_dir():
        _fail(f"recording: {folder} has no mav0/ folder (EuRoC layout) and is no "
              f"{' / '.join(EXTENSIONS)} RealSense recording")
    (t0, left), (t1, right) = _images(mav, "cam0"), _images(mav, "cam1")
    if not np.array_equal(t0, t1) or t0.size == 0:
        _fail("recording: cam0 and cam1 must have the same, non-empty list of timestamps")
    cams = [sensor_yaml(mav / c / "sensor.yaml") for c in ("cam0", "cam1")]
    for c, y in zip(("cam0", "cam1"), cams):
        if any(abs(v) > 1e-12 for v in y.get("distortion_coefficients", [0.0])):
            _fail(f"recording: {c} has lens distortion; process takes rectified pairs only")
    k0, k1 = cams[0]["intrinsics"], cams[1]["intrinsics"]
    if not np.allclose(k0, k1):
        _fail("recording: cam0 and cam1 intrinsics differ; process takes rectified pairs only")
    offset = np.linalg.inv(cams[0]["T_BS"]) @ cams[1]["T_BS"]  # cam1 in cam0's frame
    if not (np.allclose(offset[:3, :3], np.eye(3), atol=1e-6) and offset[0, 3] > 0
            and np.allclose(offset[1:3, 3], 0.0, atol=1e-6)):
        _fail("recording: cam1 must be cam0 moved along its own +x (a rectified pair)")
    imu_csv = mav / "imu0" / "data.csv"
    if not imu_csv.is_file():
        _fail(f"recording: {imu_csv} is missing")
    rows = [line.split(",") for line in imu_csv.read_text().splitlines()[1:] if line.strip()]
    if not rows or len(rows[0]) != 7:
        _fail("recording: imu0/data.csv must have 7 columns (t_ns, w xyz, a xyz)")
    w, h = (int(v) for v in cams[0]["resolution"])
    return Recording(t0, tuple(left), tuple(right), tuple(float(v) for v in k0), (w, h),
                     float(offset[0, 3]), np.array([int(r[0]) for r in rows], dtype=np.int64),
                     np.array([[float(v) for v in r[1:]] for r in rows]))


def rig_of(rec: Recording, height_m: float, pitch_rad: float) -> StereoRig:
    """The pair at the nominal mount: left camera height_m above the water, pitched down
    pitch_rad, heading +x of W, the recording's intrinsics and baseline."""
    fx, fy, cx, cy = rec.intrinsics
    cam = PinholeCamera(center=[0.0, 0.0, height_m], rotation=look_rotation(pitch_rad), fx=fx,
                        fy=fy, cx=cx, cy=cy, width=rec.size[0], height=rec.size[1])
    return StereoRig(cam, rec.baseline)


def level_rotation(mean_reading: np.ndarray) -> np.ndarray:
    """(3, 3) rotation taking the IMU frame to the z-down frame in which the mean specific
    force reads (0, 0, -g): the smallest rotation of the mean's direction onto -z, so the
    IMU's own x / y stay forward / sideways as far as they were (Rodrigues)."""
    u = np.asarray(mean_reading, dtype=float) / np.linalg.norm(mean_reading)
    d = np.array([0.0, 0.0, -1.0])
    v, c = np.cross(u, d), float(u @ d)
    if c < -1.0 + 1e-12:  # reading +g on z: turn half a revolution about x
        return np.diag([1.0, -1.0, -1.0])
    k = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + k + k @ k / (1.0 + c)


def level_accel(rec: Recording) -> np.ndarray:
    """(m, 3) the specific force in the level frame of level_rotation (m/s^2, z down)."""
    return rec.imu[:, 3:6] @ level_rotation(rec.imu[:, 3:6].mean(axis=0)).T


def imu_motion(rec: Recording, t_ns: int, window_s: float = WINDOW_S,
               level: np.ndarray | None = None) -> dict:
    """R_h (m) and D_change (m) from the IMU over the window ending at t_ns (module doc; the
    part of it the recording covers, reported as window_s):
    Algorithm 1 on the specific force along the mean gravity direction, window mean removed;
    Eq. 11 on the roll / pitch of the gravity direction against its mean over the recording.
    level: level_accel(rec), if already at hand (run_process computes it once)."""
    fs = 1e9 / float(np.median(np.diff(rec.imu_t)))
    level = level_accel(rec) if level is None else level
    sel = (rec.imu_t > t_ns - window_s * 1e9) & (rec.imu_t <= t_ns)
    n = int(np.count_nonzero(sel))
    if n < 16:  # under 16 samples (64 ms at 250 Hz) there is no window to integrate
        return {"heave_range_m": math.nan, "draft_change_m": math.nan, "imu_samples": n,
                "window_s": n / fs}
    est = estimate(level[sel, 2], fs, n / fs, 5, gravity="mean")  # the window the IMU covers
    roll, pitch = tilt_from_accel(level[sel], smooth=min(SMOOTH_SAMPLES, n))
    return {"heave_range_m": float(est.range_m), "heave_frequency_hz": float(est.dominant_hz),
            "draft_change_m": float(np.max(draft_change(HULL.length_m, HULL.width_m, roll, pitch))),
            "imu_samples": n, "window_s": n / fs}


def _image(rec: Recording, images: tuple, k: int) -> np.ndarray | None:
    """Frame k's (H, W) uint8 image of ``images`` (a path is read), None if there are none."""
    import cv2

    if not images:
        return None
    img = images[k]
    if not isinstance(img, np.ndarray):
        img = cv2.imread(str(img), cv2.IMREAD_GRAYSCALE)
    if img is None or img.dtype != np.uint8 or img.shape != (rec.size[1], rec.size[0]):
        _fail(f"recording: frame {rec.frames[k]} is not a {rec.size[0]}x{rec.size[1]} 8-bit image")
    return img


def from_depth(z: np.ndarray, left: np.ndarray | None, rig: StereoRig, chain: Chain,
               n_water: float = N_WATER) -> Corrected:
    """The chain from the camera's own z-depth (H, W) (m, left camera, NaN = none): stereo
    points in W back-projected through the left camera (what the matcher path gives from a
    disparity), each depth method's true points and their depth in P; disparity f B / z (px).
    left: the (H, W) uint8 image on the depth's pixel grid, or None (a grey depth image
    stands in; the scans then apply no texture rule)."""
    z = np.asarray(z, dtype=float)
    u, v = np.meshgrid(np.arange(z.shape[1], dtype=float), np.arange(z.shape[0], dtype=float))
    pts = rig.left.back_project(u, v, z)
    points = apply_methods(pts, rig, chain.method_functions(), n_water)
    depth = {m: to_paper_frame(p, rig)[..., 2] for m, p in points.items()}
    if left is None:
        near = np.nanmax(z, initial=0.0) or 1.0
        left = np.nan_to_num(255.0 * (1.0 - z / near), nan=0.0).clip(0, 255).astype(np.uint8)
    disparity = (rig.left.fx * rig.baseline / z).astype(np.float32)
    return Corrected(left, disparity, pts, to_paper_frame(pts, rig), points, depth)


def _scans(c: Corrected, rig: StereoRig, method: str, params, textured: bool):
    """The three scans of ``method``'s depth; the texture rule only with a real left image."""
    if textured:
        return scans_for(c, rig, method, params)
    return scan(c.raw_points_p, rig.height, rectified_depth=c.depth[method], params=params)


def run_process(folder: Path | str, out: Path | str, height_m: float, pitch_rad: float,
                chain: Chain, window_s: float = WINDOW_S, source: str | None = None) -> dict:
    """Process the recording at ``folder`` into ``out`` (module doc); the metrics. source:
    "ir", "depth" or None (``read_recording``)."""
    from simbench.io import file_stem, write_json
    from simbench.render.exr import write_depth_exr

    rec = read_recording(folder, source)
    out = Path(out)
    rig = rig_of(rec, height_m, pitch_rad)
    frames, level = [], level_accel(rec)
    for k, ns in enumerate(rec.frames):
        left = _image(rec, rec.left, k)
        motion = imu_motion(rec, int(ns), window_s, level)
        params = replace(PAPER_SCAN, heave_range=np.nan_to_num(motion["heave_range_m"]),
                         draft_change=np.nan_to_num(motion["draft_change_m"]))
        if rec.source == "ir":
            c = process(left, _image(rec, rec.right, k), rig, chain, N_WATER)
        else:
            if rec.depth[k].shape != (rec.size[1], rec.size[0]):
                _fail(f"recording: depth frame {ns} is not {rec.size[0]}x{rec.size[1]}")
            c = from_depth(rec.depth_m(k), left, rig, chain)
        entry = {"t_ns": int(ns), **motion, "matched_share": float(np.mean(c.matched)), "methods": {}}
        for meth, depth in c.depth.items():
            write_depth_exr(out / "depth" / file_stem(meth) / f"{ns}.exr", depth, "z-depth below "
                            f"the mean water level, corrected by {meth}", "P (paper frame)")
            under = depth[np.isfinite(depth) & (depth > 0)]
            scans = _scans(c, rig, meth, params, textured=left is not None)
            _scan_figure(out / "figures" / "scans" / file_stem(meth) / f"{ns}.png", c, scans, rig,
                         f"{Path(folder).name} t {ns} ns, {rec.source} source, rectified by {meth}; "
                         f"R_h {_cm(motion['heave_range_m'])} cm, D_change "
                         f"{_cm(motion['draft_change_m'])} cm (IMU); no truth")
            entry["methods"][meth] = {
                "median_depth_m": float(np.median(under)) if under.size else None,
                "scans": {s.name: [{"range_m": o.range_m, "bearing_rad": o.bearing_rad,
                                    "top_depth_m": o.top_depth_m, "level": o.level.name,
                                    "n_points": o.n_points} for o in s.obstacles] for s in scans}}
        frames.append(entry)
    metrics = {"recording": str(folder), "source": rec.source, "height_m": height_m,
               "pitch_rad": pitch_rad, "matcher": chain.matcher if rec.source == "ir" else None,
               "methods": list(chain.methods), "frames": frames, "truth": None}
    for f in frames:  # JSON has no NaN
        for k in ("heave_range_m", "draft_change_m"):
            f[k] = None if not math.isfinite(f[k]) else f[k]
    _figures(out, rec, frames)
    _report(out, metrics)
    write_json(out / "metrics.json", metrics)
    return metrics


def _cm(v: float) -> str:
    return "n/a" if not math.isfinite(v) else f"{100 * v:.2f}"


def _scan_figure(path: Path, c: Corrected, scans, rig: StereoRig, conditions: str) -> None:
    """Fig. 11's form (chain.scans.figure): the scans over the left image and from above,
    with no true obstacle drawn (the figure draws only its layout's obstacles: none here)."""
    import matplotlib
    matplotlib.use("Agg")

    from simbench.bench.chain import scans as fig11
    from simbench.scenes.layout import Layout

    no_truth = Layout(name="recording (no truth)", seabed_depth=1.0, obstacles=())
    fig11.figure(path, c.left, scans, c.raw_points_p, no_truth, rig.height, conditions)


def _figures(out: Path, rec: Recording, frames: list) -> None:
    """figures/heave.png: R_h and D_change per frame."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from simbench.io import save_figure

    t = (np.array([f["t_ns"] for f in frames]) - rec.frames[0]) * 1e-9
    fig, ax = plt.subplots(figsize=(7, 3))
    cm = lambda key: [np.nan if f[key] is None else 100 * f[key] for f in frames]  # noqa: E731
    ax.plot(t, cm("heave_range_m"), "o-", label="R_h (Algorithm 1)")
    ax.plot(t, cm("draft_change_m"), "s-", label="D_change (Eq. 11)")
    ax.set_xlabel("time since the first frame (s)")
    ax.set_ylabel("cm")
    ax.set_title(f"IMU estimates over {WINDOW_S:g} s windows (no truth)", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save_figure(fig, out / "figures" / "heave.png")
    plt.close(fig)


def _report(out: Path, metrics: dict) -> None:
    from simbench.io import atomic_write_text

    lines = [f"# simbench process: {metrics['recording']}", "",
             f"Left camera {100 * metrics['height_m']:g} cm above the water, pitched "
             f"{math.degrees(metrics['pitch_rad']):g} deg down (given, not measured); " +
             (f"matcher {metrics['matcher']} on the IR pair" if metrics["source"] == "ir" else
              "the camera's own depth (z16)") +
             f"; depth methods {', '.join(metrics['methods'])}.", "",
             "**No truth**: a recording carries no ground truth, so nothing here is scored; "
             "these are estimates only (metrics.json).", "",
             "| t (ns) | R_h (cm) | D_change (cm) | matched % | " +
             " | ".join(f"median depth {m} (cm)" for m in metrics["methods"]) + " |",
             "|" + "---|" * (4 + len(metrics["methods"]))]
    for f in metrics["frames"]:
        med = [f["methods"][m]["median_depth_m"] for m in metrics["methods"]]
        cm = lambda v: "" if v is None else f"{100 * v:.2f}"  # noqa: E731
        lines.append(f"| {f['t_ns']} | {cm(f['heave_range_m'])} | {cm(f['draft_change_m'])} | "
                     f"{100 * f['matched_share']:.1f} | " +
                     " | ".join("" if v is None else f"{100 * v:.1f}" for v in med) + " |")
    lines += ["", "![heave](figures/heave.png)", "",
              "Scans per frame and method (purple surface, yellow raw underwater, green "
              "rectified underwater): figures/scans/<method>/<t_ns>.png.", ""]
    atomic_write_text(out / "report.md", "\n".join(lines))
