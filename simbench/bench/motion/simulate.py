"""``simbench simulate``: a preset's hull run and IMU streams, written in the EuRoC layout, with
Table III and Algorithm 1 scored against the true heave.

Seeds: one root SeedSequence per run; child 0 realises the waves (and the gusts), child 1
the IMU noise. Timestamps are int nanoseconds from BASE_NS.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np

from simbench.scenes import FloatingHull, InitialPose
from simbench.scenes.imu import ImuStreams
from simbench.scenes.presets import Preset
from simbench.wave import WaveField

from simbench.bench.datasets import euroc_imu
from simbench.bench.datasets.euroc_imu import BASE_NS, GT_HEADER, EurocImuWriter  # noqa: F401  (re-exported)

RECORD_HZ = 1000.0
"""Rate (Hz) the hull's trajectory is recorded at (every physics step)."""


def sample_index(t_s: float) -> int:
    """Index of the trajectory sample nearest t_s (s from the start)."""
    return int(np.rint(t_s * RECORD_HZ))


@dataclass(frozen=True, eq=False)
class SimRun:
    """One simulated run: the preset, the 1 kHz trajectory, the IMU streams, the seed."""

    preset: Preset
    trajectory: object
    streams: ImuStreams
    seed: int
    axes: np.ndarray
    wave_field: WaveField

    def camera_pose(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(left camera centre in W, world-from-camera rotation) at the sample nearest t_s:
        the hull pose times the mount (the trajectory's cam site)."""
        i = min(max(sample_index(t_s), 0), self.trajectory.t.size - 1)
        return self.trajectory.cam_position[i], self.trajectory.cam_rotation[i]

    def imu_attitude(self, t_s: float) -> tuple[float, float]:
        """(roll, pitch) in rad the IMU gives at t_s: the gravity direction of the noisy
        accelerometer over the last ``attitude.SMOOTH_SAMPLES`` samples (less the mount tilt)."""
        from simbench.algorithms.attitude import SMOOTH_SAMPLES, tilt_from_accel

        acc = self.streams.accel
        i = min(max(int(round((t_s - self.trajectory.t[0]) * acc.rate_hz)), SMOOTH_SAMPLES),
                acc.values.shape[0])
        roll, pitch = tilt_from_accel(acc.values[i - SMOOTH_SAMPLES:i], self.preset.imu_tilt)
        return float(roll[-1]), float(pitch[-1])

    def boat_rig(self, t_s: float, resolution=(848, 480)):
        """The stereo rig as the boat knows it at t_s: the preset's nominal mount on a hull at
        the IMU's roll / pitch, its waterplane centre at the mean water level (no true pose,
        no heave): what the depth methods get."""
        from simbench.algorithms.camera import mounted_rig

        m = self.preset.mount
        roll, pitch = self.imu_attitude(t_s)
        return mounted_rig((m.x_m, m.y_m, m.height_m), m.pitch_rad, roll, pitch, resolution=resolution)


def static_imu_attitude(preset: Preset, roll: float, pitch: float, seed: int,
                        duration_s: float = 1.0) -> tuple[float, float]:
    """(roll, pitch) in rad that the preset's IMU (noise, bias, mount tilt) gives on a hull held
    still at the true ``roll`` / ``pitch`` (rad, ``camera.body_rotation``): the gravity
    direction of its noisy accelerometer averaged over ``duration_s`` (s), less the known
    mount tilt. What a boat pitched on purpose in calm water (Table IV) knows of its pitch."""
    from simbench.algorithms.attitude import tilt_from_accel
    from simbench.algorithms.camera import body_rotation
    from simbench.scenes.imu import STANDARD_GRAVITY

    t = np.arange(int(round(duration_s * RECORD_HZ)) + 1) / RECORD_HZ
    force = body_rotation(roll, pitch).T @ np.array([0.0, 0.0, STANDARD_GRAVITY])  # in B
    acc = preset.imu_model().sample(t, np.tile(force, (t.size, 1)), np.zeros((t.size, 3)),
                                    seed).accel.values
    r, p = tilt_from_accel(acc, preset.imu_tilt, smooth=acc.shape[0])
    return float(r[0]), float(p[0])


@dataclass(frozen=True, eq=False)
class SimPiece:
    """A stretch of a streamed run: its trajectory samples (global sample indices ``first``
    onward) and the IMU samples completed with it."""

    trajectory: object
    streams: ImuStreams
    first: int


class SimStream:
    """A preset's run simulated piece by piece (``iter``), holding one piece at a time.

    The hull runs from ``initial`` for duration_s (s); seeds: one root SeedSequence(seed),
    child 0 realises the waves (and the gusts), child 1 the IMU noise. Joined, the pieces
    are ``simulate``'s run bit for bit, whatever chunk_s (s).
    """

    def __init__(self, preset: Preset, duration_s: float, seed: int = 0, n_components: int = 64,
                 initial: InitialPose = InitialPose(), chunk_s: float = 10.0) -> None:
        if not duration_s > 0:
            raise ValueError(f"duration_s must be > 0 s, got {duration_s}")
        waves, self._imu_seed = np.random.SeedSequence(seed).spawn(2)
        self.preset, self.duration_s, self.seed, self.chunk_s = preset, duration_s, seed, chunk_s
        self.wave_field = WaveField.from_spectrum(preset.spectrum, n_components, waves,
                                                  depth=preset.water_depth)
        self.hull = FloatingHull(wave_field=self.wave_field, seed=waves, initial=initial,
                                 **preset.hull_kwargs())
        self.model = preset.imu_model()
        self.axes = np.asarray(self.model.axes)

    def __iter__(self) -> Iterator[SimPiece]:
        sampler = self.model.sampler(self._imu_seed)
        chunks = self.hull.run_chunks(self.duration_s, RECORD_HZ, self.chunk_s)
        ahead, first = next(chunks), 0
        while ahead is not None:
            tr, ahead = ahead, next(chunks, None)
            streams = sampler.feed(tr.t, tr.imu_specific_force, tr.imu_angular_rate,
                                   final=ahead is None)
            yield SimPiece(tr, streams, first)
            first += tr.t.size


def simulate(preset: Preset, duration_s: float, seed: int = 0, n_components: int = 64,
             initial: InitialPose = InitialPose()) -> SimRun:
    """Run the hull of ``preset`` for ``duration_s`` s from ``initial`` and sample its IMU."""
    stream = SimStream(preset, duration_s, seed, n_components, initial, chunk_s=math.inf)
    (piece,) = list(stream)
    return SimRun(preset, piece.trajectory, piece.streams, seed, stream.axes, stream.wave_field)


def ground_truth(run: SimRun, t_s: np.ndarray) -> dict:
    """Pose, velocity and biases of the IMU sensor frame S in W at times t_s (s)."""
    tr, acc, gyr = run.trajectory, run.streams.accel, run.streams.gyro
    traj = {k: getattr(tr, k) for k in ("t", "quaternion", "imu_position", "imu_velocity")}
    return euroc_imu.ground_truth(t_s, traj, {"t_ns": acc.t_ns, "bias": acc.bias},
                                  {"t_ns": gyr.t_ns, "bias": gyr.bias}, run.axes)


def write_euroc_imu(out_dir: Path | str, run: SimRun) -> list[Path]:
    """mav0/imu0 (noisy), mav0/imu0_clean and mav0/state_groundtruth_estimate0 data.csv files
    at the accelerometer rate (the gyro interpolated onto its stamps)."""
    with EurocImuWriter(out_dir, run.axes) as writer:
        writer.add(run.trajectory, run.streams)
        return writer.close()
