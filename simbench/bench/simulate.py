"""``simbench simulate``: a preset's hull run and IMU streams, written in the EuRoC layout, with
Table III and Algorithm 1 scored against the true heave.

Seeds: one root SeedSequence per run; child 0 realises the waves (and the gusts), child 1
the IMU noise. Timestamps are int nanoseconds from BASE_NS.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from simbench.scenes import FloatingHull, InitialPose
from simbench.scenes.floating import quat_to_matrix
from simbench.scenes.imu import EUROC_IMU_HEADER, ImuStreams
from simbench.scenes.presets import Preset
from simbench.wave import WaveField

from .io import atomic_write_text, write_report

BASE_NS = 1_700_000_000_000_000_000
GT_HEADER = ("#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
             "q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], "
             "b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], "
             "b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]")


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
        i = int(np.argmin(np.abs(self.trajectory.t - t_s)))
        return self.trajectory.cam_position[i], self.trajectory.cam_rotation[i]


def simulate(preset: Preset, duration_s: float, seed: int = 0, n_components: int = 64,
             initial: InitialPose = InitialPose()) -> SimRun:
    """Run the hull of ``preset`` for ``duration_s`` s from ``initial`` and sample its IMU."""
    if not duration_s > 0:
        raise ValueError(f"duration_s must be > 0 s, got {duration_s}")
    waves, imu = np.random.SeedSequence(seed).spawn(2)
    field = WaveField.from_spectrum(preset.spectrum, n_components, waves, depth=preset.water_depth)
    hull = FloatingHull(wave_field=field, mount=preset.mount, seed=waves, initial=initial,
                        disturbance=preset.gusts, heading_hold=preset.heading_hold)
    traj = hull.run(duration_s, record_hz=1000.0)
    model = preset.imu_model()
    streams = model.sample(traj.t, traj.imu_specific_force, traj.imu_angular_rate, imu)
    return SimRun(preset, traj, streams, seed, np.asarray(model.axes), field)


def _rows(t_ns: np.ndarray, *cols: np.ndarray) -> str:
    lines = []
    data = np.column_stack(cols)
    for stamp, row in zip(t_ns, data):
        lines.append(f"{int(stamp)}," + ",".join(f"{v + 0.0:.9g}" for v in row))
    return "\n".join(lines) + "\n"


def _quat_from_matrix(r: np.ndarray) -> np.ndarray:
    """(n, 4) unit quaternions (w, x, y, z), w >= 0, of (n, 3, 3) rotations."""
    from scipy.spatial.transform import Rotation

    xyzw = Rotation.from_matrix(r).as_quat()
    q = np.column_stack([xyzw[:, 3], xyzw[:, :3]])
    return q * np.where(q[:, :1] < 0, -1.0, 1.0)


def ground_truth(run: SimRun, t_s: np.ndarray) -> dict:
    """Pose, velocity and biases of the IMU sensor frame S in W at times t_s (s)."""
    tr = run.trajectory
    interp = lambda a: np.column_stack([np.interp(t_s, tr.t, a[:, k]) for k in range(a.shape[1])])  # noqa: E731
    quat = interp(tr.quaternion)
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    r_ws = quat_to_matrix(quat) @ run.axes.T  # world-from-site (= body axes) @ site-from-sensor
    acc, gyr = run.streams.accel, run.streams.gyro
    t_acc, t_gyr = acc.t_ns * 1e-9, gyr.t_ns * 1e-9
    b_a = np.column_stack([np.interp(t_s, t_acc, acc.bias[:, k]) for k in range(3)])
    b_w = np.column_stack([np.interp(t_s, t_gyr, gyr.bias[:, k]) for k in range(3)])
    return {"p": interp(tr.imu_position), "q": _quat_from_matrix(r_ws), "v": interp(tr.imu_velocity),
            "b_w": b_w, "b_a": b_a}


def write_euroc_imu(out_dir: Path | str, run: SimRun) -> list[Path]:
    """mav0/imu0 (noisy), mav0/imu0_clean and mav0/state_groundtruth_estimate0 data.csv files
    at the accelerometer rate (the gyro interpolated onto its stamps)."""
    mav = Path(out_dir) / "mav0"
    written = []
    for folder, clean in (("imu0", False), ("imu0_clean", True)):
        table = run.streams.combined(run.streams.accel.rate_hz, clean=clean)
        text = EUROC_IMU_HEADER + "\n" + _rows(BASE_NS + table.t_ns, table.angular_rate,
                                               table.specific_force)
        written.append(atomic_write_text(mav / folder / "data.csv", text))
    rate = run.streams.accel.rate_hz
    t_s = run.trajectory.t[0] + np.arange(len(run.streams.accel.t_ns)) / rate
    gt = ground_truth(run, t_s)
    t_ns = BASE_NS + np.round(t_s * 1e9).astype(np.int64)
    text = GT_HEADER + "\n" + _rows(t_ns, gt["p"], gt["q"], gt["v"], gt["b_w"], gt["b_a"])
    written.append(atomic_write_text(mav / "state_groundtruth_estimate0" / "data.csv", text))
    return written


def run_simulation(preset: Preset, duration_s: float, out_dir: Path | str, seed: int = 0) -> dict:
    """Simulate, write the EuRoC IMU/ground-truth files, Table III beside the paper's row,
    Algorithm 1's scores (table + figure), metrics.json and report.md; the metrics."""
    from . import heave_score, table3
    from .io import write_json, write_table

    out = Path(out_dir)
    run = simulate(preset, duration_s, seed)
    write_euroc_imu(out, run)
    acc = run.streams.accel
    angles = np.column_stack([run.trajectory.roll, run.trajectory.pitch, run.trajectory.yaw])
    t3 = table3.table3(acc.values, acc.rate_hz, angles)
    table3.write_table3(out, t3, preset.paper_row,
                        f"**Table III ({preset.name}, {duration_s:g} s, seed {seed}) beside the "
                        f"paper's {preset.paper_row} row** (acc in m/s^2, sensor frame; offset = "
                        "Algorithm 1's R over 1 s windows, cm; angles in deg, roll/pitch/yaw).")
    rows = heave_score.score(run)
    keys = ["imu", "gravity", "window_s", "bias_m", "mae_m", "relative_error", "mean_true_m"]
    write_table(out, f"heave_{preset.name}", keys,
                [[r[k] if not isinstance(r[k], float) else round(r[k], 5) for k in keys] for r in rows],
                f"**Algorithm 1 against the true heave range, {preset.name}** (m; the true range "
                "is of the IMU site over the segment the estimate integrated).")
    heave_score.figure(out / "figures" / f"heave_{preset.name}.png", [run])
    metrics = {"preset": preset.name, "duration_s": duration_s, "seed": seed,
               "table3": t3.rows, "heave": rows}
    _report(out, preset, duration_s, seed)
    write_json(out / "metrics.json", metrics)
    return metrics


def _report(out: Path, preset: Preset, duration_s: float, seed: int) -> None:
    parts = [f"# Simulation: {preset.name}, {duration_s:g} s, seed {seed}\n",
             f"Preset: `{preset}`\n",
             "EuRoC files: `mav0/imu0/data.csv` (noisy), `mav0/imu0_clean/data.csv`, "
             "`mav0/state_groundtruth_estimate0/data.csv`.\n"]
    write_report(out, parts)
