"""Datasets in the EuRoC / ASL layout (docs/DESIGN.md, "File formats"): writer, reader and
verifier.

``generate`` builds the dataset in ``<out>.partial`` (frames written as they are rendered,
each file atomically), writes ``manifest.json`` (config, seed, versions, render variant,
sha256 of every file) and ``COMPLETE`` last, then renames the folder into place: a folder
named like the dataset is always complete. A rerun after a crash resumes in the partial
folder, skipping frames whose files are all there (renders are deterministic).
Beside the frames, the truth a user needs to score a detector (``datasets.truth``):
``objects.json`` and, per frame, the hull's motion truths and each visible obstacle's true
clearance and level (``mav0/motion0``, ``mav0/obstacles0``).
"""

from __future__ import annotations

import hashlib
import json
import platform
import shutil
from collections import deque
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from simbench.bench.datasets.formats import FORMAT, FORMATS, OutputFormat, output_path  # noqa: F401
from simbench.errors import ConfigError

from simbench.io import atomic_write_bytes, atomic_write_text, write_json

from simbench.bench.datasets.euroc_imu import KALIBR_IMU_HEADER  # noqa: F401  (re-exported)

CAM_HEADER = "#timestamp [ns],filename"
CHUNK_S = 10.0
"""Seconds of the run simulated, written and rendered per piece (memory holds one piece)."""
FOLDERS = ("cam0", "cam1", "depth0", "apparent0", "objects0")


class DatasetError(ValueError):
    """A dataset that is partial, missing files or corrupt."""



def _target(spec: str):
    """The module (``"module"``) or the function (``"module:function"``) a spec names."""
    import importlib

    module, _, name = spec.partition(":")
    mod = importlib.import_module(module)
    return getattr(mod, name) if name else mod


def check_format(name: str) -> None:
    """ConfigError (one line, naming the extra) if format ``name`` cannot be written here."""
    fmt = FORMAT.get(name)
    for spec in fmt.needs if fmt else ():
        try:
            target = _target(spec)
        except ImportError as err:
            raise ConfigError(f"--format {name}: missing dependency {err.name or spec!r}: "
                              f"pip install 'simbench[{fmt.extra}]'") from None
        if callable(target):
            target()


def write_format(name: str, dataset: Path | str) -> Path | None:
    """Write the complete dataset at ``dataset`` in format ``name`` to its sibling path
    (OutputFormat.suffix); that path, or None for "euroc" (the dataset is all)."""
    fmt = FORMAT.get(name)
    if fmt is None:
        return None
    check_format(name)
    return _target(fmt.writer)(Path(dataset), output_path(name, dataset))


@dataclass(frozen=True)
class GenerateConfig:
    """What to generate: the fields of ``bench.config.GenerateSettings`` (their meaning and
    ranges are stated there, once), as a plain domain object the generator reads."""

    preset: str = "harbor"
    duration_s: float = 10.0
    fps: float = 10.0
    seed: int = 0
    layout: str = "harbor"
    resolution: tuple[int, int] = (848, 480)
    spp: int = 4

    def __post_init__(self) -> None:
        from simbench.bench.config import GenerateSettings, validated

        fields = {**asdict(self), "resolution": list(self.resolution)}
        validated(GenerateSettings, fields, "generate")  # ConfigError naming the field

    @classmethod
    def of(cls, settings) -> "GenerateConfig":
        """The config of validated ``GenerateSettings`` (a ``dataset`` experiment's)."""
        return cls(preset=settings.preset, duration_s=settings.duration_s, fps=settings.fps,
                   seed=settings.seed, layout=settings.layout,
                   resolution=tuple(settings.resolution), spp=settings.spp)

    @property
    def frame_times(self) -> np.ndarray:
        """Frame times (s) from 0, every 1/fps, within the duration."""
        return np.arange(int(np.floor(self.duration_s * self.fps + 1e-9))) / self.fps


def _layout(cfg: GenerateConfig):
    from simbench.scenes.layout import LAYOUT

    return LAYOUT.get(cfg.layout)(cfg.seed)


def _yaml(d: dict) -> str:
    lines = []
    for k, v in d.items():
        if isinstance(v, dict):
            lines.append(f"{k}:")
            lines += [f"  {kk}: {json.dumps(vv)}" for kk, vv in v.items()]
        else:
            lines.append(f"{k}: {json.dumps(v) if not isinstance(v, str) else v}")
    return "\n".join(lines) + "\n"


def _t_bs(rot: np.ndarray, pos: np.ndarray) -> dict:
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rot, pos
    return {"cols": 4, "rows": 4, "data": [float(f"{v:.12g}") for v in m.ravel()]}


def _sensor_yamls(cfg: GenerateConfig, rig, preset, imu_axes, noise_fields, imu_rate) -> dict:
    mount = preset.mount
    cam = rig.left
    common = {"camera_model": "pinhole", "intrinsics": [cam.fx, cam.fy, cam.cx, cam.cy],
              "distortion_model": "radial-tangential", "distortion_coefficients": [0.0] * 4}
    out = {}
    for k, (name, offset) in enumerate((("cam0", 0.0), ("cam1", rig.baseline))):
        pos = mount.position + mount.camera_rotation[:, 0] * offset
        out[name] = {"sensor_type": "camera", "comment": f"D435i {'left' if k == 0 else 'right'} "
                     "imager (rendered, rectified, 8-bit mono)",
                     "T_BS": _t_bs(mount.camera_rotation, pos), "rate_hz": cfg.fps,
                     "resolution": [cam.width, cam.height], **common}
    imu = {"sensor_type": "imu", "comment": "D435i BMI055 (simulated); axes: the paper's, z down",
           "T_BS": _t_bs(np.asarray(imu_axes).T, mount.position), "rate_hz": imu_rate, **noise_fields}
    out["imu0"] = imu
    out["imu0_clean"] = {**imu, "comment": "the same IMU without noise, bias or vibration"}
    out["state_groundtruth_estimate0"] = {"sensor_type": "visual-inertial", "comment": "truth of "
                                          "the imu0 sensor frame S in the world R (z up)",
                                          "T_BS": _t_bs(np.eye(3), np.zeros(3))}
    for name, what in (("depth0", "true z-depth (m) of the first opaque surface along the "
                        "refracted path, left camera frame, float32 EXR, NaN = none"),
                       ("apparent0", "apparent z-depth (m) a rectified stereo pair measures "
                        "(refraction-distorted), left camera frame, float32 EXR, NaN = invalid"),
                       ("objects0", "obstacle id per left pixel, uint16 PNG, 0 = none")):
        out[name] = {"sensor_type": "camera", "comment": what,
                     "T_BS": _t_bs(mount.camera_rotation, mount.position), "rate_hz": cfg.fps,
                     "resolution": [cam.width, cam.height], **common}
    return out


def _png(path: Path, img: np.ndarray) -> None:
    import cv2

    ok, buf = cv2.imencode(".png", img)
    if not ok:
        raise DatasetError(f"could not encode {path}")
    atomic_write_bytes(path, buf.tobytes())


def _frame_done(mav: Path, name: str) -> bool:
    return all((mav / f / "data" / (name + (".exr" if f in ("depth0", "apparent0") else ".png"))).exists()
               for f in FOLDERS)


def _write_frame(mav: Path, name: str, frame) -> None:
    from simbench.render.exr import write_depth_exr

    _png(mav / "cam0" / "data" / f"{name}.png", frame.left)
    _png(mav / "cam1" / "data" / f"{name}.png", frame.right)
    t = frame.truth
    write_depth_exr(mav / "depth0" / "data" / f"{name}.exr", t.true_depth, "true z-depth",
                    "left camera (OpenCV: x right, y down, z optical axis)")
    write_depth_exr(mav / "apparent0" / "data" / f"{name}.exr", t.apparent_depth,
                    "apparent (refracted) z-depth: what rectified stereo measures",
                    "left camera (OpenCV: x right, y down, z optical axis)")
    _png(mav / "objects0" / "data" / f"{name}.png", t.object_ids)


def _versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for pkg in ("simbench", "numpy", "scipy", "mujoco", "mitsuba", "drjit", "opencv-python-headless",
                "OpenEXR"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = None
    return out


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@dataclass
class GenerationTimes:
    """Wall seconds spent simulating (hull + IMU), rendering (images + truth), writing."""

    simulation_s: float = 0.0
    rendering_s: float = 0.0
    writing_s: float = 0.0
    frames_rendered: int = 0


def generate(cfg: GenerateConfig, out: Path | str, progress: bool = True,
             times: GenerationTimes | None = None) -> Path:
    """Generate the dataset at ``out`` (see the module docstring); returns its path.
    ``times``, if given, accumulates where the wall time went.

    Streaming: the run is simulated CHUNK_S seconds at a time; each piece's IMU and
    ground-truth rows are appended to the CSVs and its frames rendered and written before
    the next piece is simulated, so memory does not grow with the duration. On a rerun the
    simulation (cheap, deterministic) is redone and frames already on disk are kept."""
    import time

    clock = times if times is not None else GenerationTimes()
    from simbench.algorithms.camera import StereoRig
    from simbench.bench.datasets import truth
    from simbench.scenes import Hull, InitialPose
    from simbench.scenes.presets import get_preset

    from simbench.bench.datasets.euroc_imu import EurocImuWriter
    from simbench.bench.motion.simulate import BASE_NS, SimStream, sample_index

    out = Path(out)
    if (out / "COMPLETE").exists():
        return out
    if out.exists():
        raise DatasetError(f"--out: {out} exists and is not a complete dataset; remove it")
    partial = out.with_name(out.name + ".partial")
    _claim(partial, cfg)
    for stale in partial.rglob(".*.tmp"):  # half-written files of a killed run
        stale.unlink()
    mav = partial / "mav0"
    preset = get_preset(cfg.preset)
    layout = _layout(cfg)
    write_json(partial / "objects.json", truth.objects_document(layout))
    motion = truth.MotionWindow(preset, Hull())
    motion_rows, obstacle_rows = [], []
    rig0 = StereoRig.d435i(preset.mount.height_m, preset.mount.pitch_rad, resolution=cfg.resolution)
    stamps = [BASE_NS + int(round(t * 1e9)) for t in cfg.frame_times]
    frames = deque((k, float(t), ns, sample_index(float(t))) for k, (t, ns) in
                   enumerate(zip(cfg.frame_times, stamps)))
    bar = _progress(len(stamps), progress)
    t0 = time.perf_counter()
    sim = SimStream(preset, cfg.duration_s, cfg.seed, initial=InitialPose(x_m=-preset.mount.x_m),
                    chunk_s=CHUNK_S)
    pieces = iter(sim)
    clock.simulation_s += time.perf_counter() - t0  # the wave field and the hull model
    from simbench.render.scene_cache import SceneCache

    scenes = SceneCache()  # one loaded scene, its sea updated in place frame by frame
    left_layout = False
    with EurocImuWriter(partial, sim.axes, kalibr=True) as writer:
        while True:
            t0 = time.perf_counter()
            piece = next(pieces, None)
            t1 = time.perf_counter()
            clock.simulation_s += t1 - t0
            if piece is None:
                break
            writer.add(piece.trajectory, piece.streams)
            motion.add(piece.trajectory)
            clock.writing_s += time.perf_counter() - t1
            end = piece.first + piece.trajectory.t.size
            while frames and frames[0][3] < end:
                k, t, ns, i = frames.popleft()
                if not _frame_done(mav, str(ns)):
                    tr = piece.trajectory
                    pose = (tr.cam_position[i - piece.first], tr.cam_rotation[i - piece.first])
                    left_layout = left_layout or _warn_outside(layout, pose[0], t)
                    ids = _render_frame(cfg, mav, layout, sim.wave_field, rig0.moved(*pose), k,
                                        t, ns, clock, scenes)
                else:  # rendered by an earlier (killed) run: its id image is on disk
                    ids = _read_ids(mav, str(ns))
                m = motion.truth(t)
                motion_rows.append(truth.motion_row(ns, m))
                obstacle_rows += truth.obstacle_rows(ns, ids, layout, m)
                bar.update(1)
        t1 = time.perf_counter()
        writer.close()
    bar.close()
    variant_file = partial / VARIANT_FILE
    variant = json.loads(variant_file.read_text())  # every frame's, recorded as it rendered
    _write_indexes(partial, stamps)
    atomic_write_text(mav / "motion0" / "data.csv",
                      "\n".join([truth.MOTION_HEADER, *motion_rows]) + "\n")
    atomic_write_text(mav / "obstacles0" / "data.csv",
                      "\n".join([truth.OBSTACLES_HEADER, *obstacle_rows]) + "\n")
    model = preset.imu_model()
    yamls = _sensor_yamls(cfg, rig0, preset, model.axes,
                          model.noise.sensor_yaml_fields(model.accel_hz), model.accel_hz)
    for name, d in yamls.items():
        atomic_write_text(mav / name / "sensor.yaml", _yaml(d))
    atomic_write_text(mav / "body.yaml", _body_yaml(preset, rig0))
    (partial / ".generate_config.json").unlink(missing_ok=True)
    variant_file.unlink()
    _manifest(partial, cfg, variant)
    atomic_write_text(partial / "COMPLETE", "complete\n")
    partial.rename(out)
    clock.writing_s += time.perf_counter() - t1
    return out


def _warn_outside(layout, camera_w: np.ndarray, t: float) -> bool:
    """Warn (once per run: the caller stops asking) when the camera has left the layout's
    extent, where the scene has no seabed and no obstacles (a boat under way for long enough
    leaves any layout: the harbor's at about 42 s); True when it has."""
    import warnings

    x0, x1, y0, y1 = layout.extent
    if x0 <= camera_w[0] <= x1 and y0 <= camera_w[1] <= y1:
        return False
    warnings.warn(f"the camera left the layout's extent {tuple(layout.extent)} m at t = {t:.1f} s "
                  f"(x {camera_w[0]:.2f}, y {camera_w[1]:.2f} m): the frames from there on see no "
                  "seabed and no obstacles; use a shorter --duration", RuntimeWarning, stacklevel=2)
    return True


def _render_frame(cfg: GenerateConfig, mav: Path, layout, wave_field, rig, k: int, t: float,
                  ns: int, clock: GenerationTimes, scenes=None) -> np.ndarray:
    """Render frame k (time t s, stamp ns) seen by ``rig``, write its files; its id image.
    scenes: the run's ``render.SceneCache`` (None: a fresh scene)."""
    import time

    from simbench.bench.chain.frames import render_frame

    t0 = time.perf_counter()
    frame = render_frame(layout, rig, wave_field, t, cfg.spp, seed=cfg.seed + 2 * k,
                         scenes=scenes)
    t1 = time.perf_counter()
    _record_variant(mav.parent, frame.variant, frame.libllvm)
    _write_frame(mav, str(ns), frame)
    clock.rendering_s += t1 - t0
    clock.writing_s += time.perf_counter() - t1
    clock.frames_rendered += 1
    return frame.truth.object_ids


def _read_ids(mav: Path, name: str) -> np.ndarray:
    """The obstacle-id image of a frame already on disk (uint16 PNG)."""
    import cv2

    ids = cv2.imread(str(mav / "objects0" / "data" / f"{name}.png"), cv2.IMREAD_UNCHANGED)
    if ids is None:
        raise DatasetError(f"{mav / 'objects0' / 'data' / name}.png: unreadable; rerun with --restart")
    return ids


VARIANT_FILE = ".render_variant.json"
"""In a partial build: the render variant (and libLLVM) its frames were rendered with."""


def _record_variant(partial: Path, name: str, libllvm: str) -> None:
    """Record the variant of a frame about to be written; a resume that renders with another
    variant than the frames already on disk is refused (the dataset would mix them)."""
    now = {"name": name, "libllvm": libllvm}
    path = partial / VARIANT_FILE
    if path.is_file():
        before = json.loads(path.read_text())
        if before["name"] != now["name"]:
            raise DatasetError(f"{partial}: its frames were rendered with {before['name']}, this "
                               f"run renders with {now['name']}; rerun with --restart")
        return
    atomic_write_text(path, json.dumps(now, sort_keys=True))


def _claim(partial: Path, cfg: GenerateConfig) -> None:
    """Mark a partial build with its config; resuming one built with another is refused."""
    stamp = partial / ".generate_config.json"
    want = json.dumps(asdict(cfg), sort_keys=True)
    if stamp.is_file() and stamp.read_text() != want:
        raise DatasetError(f"{partial} holds a partial build with another config; rerun with "
                           "--restart to discard it")
    atomic_write_text(stamp, want)


def _progress(n: int, on: bool):
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        on = False
    if not on:
        class _Null:
            def update(self, _):
                pass

            def close(self):
                pass
        return _Null()
    return tqdm(total=n, desc="frames", unit="frame")


def _write_indexes(root: Path, stamps: list[int]) -> None:
    mav = root / "mav0"
    for folder in FOLDERS:
        ext = ".exr" if folder in ("depth0", "apparent0") else ".png"
        rows = "".join(f"{ns},{ns}{ext}\n" for ns in stamps)
        atomic_write_text(mav / folder / "data.csv", CAM_HEADER + "\n" + rows)
    atomic_write_text(root / "times.txt", "".join(f"{ns}\n" for ns in stamps))


def _body_yaml(preset, rig) -> str:
    from simbench.scenes import Hull

    hull = Hull()
    return _yaml({"comment": "USV-G hull (paper Table I) and the D435i mount; body frame B: x "
                  "forward, y left, z up, origin at the waterplane centre at rest",
                  "hull": {"length_m": hull.length_m, "width_m": hull.width_m,
                           "height_m": hull.height_m, "draft_m": hull.draft_m,
                           "mass_kg": float(hull.mass)},
                  "mount": {"x_m": preset.mount.x_m, "y_m": preset.mount.y_m,
                            "height_m": preset.mount.height_m,
                            "pitch_rad": preset.mount.pitch_rad, "baseline_m": rig.baseline},
                  "preset": preset.name})


UNLISTED = ("manifest.json", "COMPLETE")
"""The dataset's only files that the manifest does not list (it cannot hash itself)."""


def manifest_digest(manifest: dict) -> str:
    """sha256 of the manifest's canonical JSON without its ``manifest_sha256`` field: covers
    the config, seed, versions, render variant and the file list with every file's hash."""
    body = {k: v for k, v in manifest.items() if k != "manifest_sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":"))
                          .encode("utf-8")).hexdigest()


def _manifest(root: Path, cfg: GenerateConfig, variant: dict) -> None:
    files = sorted(p for p in root.rglob("*") if p.is_file() and p.name not in UNLISTED)
    manifest = {"format": "simbench-euroc-1", "config": asdict(cfg), "seed": cfg.seed,
                "versions": _versions(), "render_variant": variant,
                "files": {p.relative_to(root).as_posix(): sha256_file(p) for p in files}}
    manifest["manifest_sha256"] = manifest_digest(manifest)
    write_json(root / "manifest.json", manifest)


def clean_partial(out: Path | str) -> None:
    """Remove a partial build of ``out`` (start clean instead of resuming)."""
    shutil.rmtree(Path(out).with_name(Path(out).name + ".partial"), ignore_errors=True)
