"""Presets, the simulate command's EuRoC files, Table III and Algorithm 1 against truth."""

import csv

import numpy as np
import pytest

from simbench.bench.motion.heave_score import series
from simbench.bench.motion.simulate import GT_HEADER, simulate, write_euroc_imu
from simbench.bench.motion.table3 import table3
from simbench.errors import ConfigError
from simbench.scenes.imu import EUROC_IMU_HEADER
from simbench.scenes.presets import PRESETS, get_preset


@pytest.fixture(scope="module")
def harbor_run():
    return simulate(get_preset("harbor"), 12.0, seed=3)


def test_unknown_preset_lists_the_allowed_names():
    with pytest.raises(ConfigError, match="pool-v1"):
        get_preset("lake")
    assert get_preset("pool") is PRESETS["pool-v2"]


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_preset_is_deterministic(name):
    a = simulate(PRESETS[name], 2.0, seed=5)
    b = simulate(PRESETS[name], 2.0, seed=5)
    assert np.array_equal(a.trajectory.position, b.trajectory.position)
    assert np.array_equal(a.streams.accel.values, b.streams.accel.values)
    c = simulate(PRESETS[name], 2.0, seed=6)
    assert not np.array_equal(a.streams.accel.values, c.streams.accel.values)


def test_euroc_files_parse_with_the_exact_headers(tmp_path, harbor_run):
    write_euroc_imu(tmp_path, harbor_run)
    for folder, header, cols in (("imu0", EUROC_IMU_HEADER, 7), ("imu0_clean", EUROC_IMU_HEADER, 7),
                                 ("state_groundtruth_estimate0", GT_HEADER, 17)):
        lines = (tmp_path / "mav0" / folder / "data.csv").read_text().splitlines()
        assert lines[0] == header
        rows = list(csv.reader(lines[1:]))
        assert all(len(r) == cols for r in rows)
        stamps = np.array([int(r[0]) for r in rows])
        assert np.all(np.diff(stamps) > 0)
        assert abs(np.median(np.diff(stamps)) - 4e6) < 1e3  # 250 Hz
    gt = np.loadtxt(tmp_path / "mav0/state_groundtruth_estimate0/data.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(np.linalg.norm(gt[:, 4:8], axis=1), 1.0, atol=1e-8)
    imu = np.loadtxt(tmp_path / "mav0/imu0_clean/data.csv", delimiter=",", skiprows=1)
    # the paper's frame: Z reads about -g at rest, X the camera tilt (Table III sea: +1.07)
    assert np.mean(imu[:, 6]) == pytest.approx(-9.68, abs=0.1)
    assert np.mean(imu[:, 4]) == pytest.approx(1.07, abs=0.15)


def test_ground_truth_gravity_matches_the_clean_accelerometer(harbor_run):
    """Rotating W's specific force of a resting IMU (0, 0, +g) by the GT quaternion gives the
    clean accelerometer's mean reading."""
    from simbench.bench.motion.simulate import ground_truth
    from simbench.scenes.floating import quat_to_matrix

    t = harbor_run.trajectory.t[0] + np.arange(len(harbor_run.streams.accel.t_ns)) / 250.0
    gt = ground_truth(harbor_run, t)
    f_s = np.einsum("nji,j->ni", quat_to_matrix(gt["q"]), [0.0, 0.0, 9.80665])
    np.testing.assert_allclose(f_s.mean(0), harbor_run.streams.accel.clean.mean(0), atol=0.05)


def test_harbor_preset_reproduces_table3_sea_row(harbor_run):
    """harbor-v2's Z row: mean, spread and the 2-3 Hz typical frequency of the propeller's
    pulsation; Algorithm 1's offsets stay below the paper's 0.57 cm max (0.2-0.35 cm: the
    harbor's 3 mm sea and the pulsation move the IMU less than the paper's boat moved)."""
    acc = harbor_run.streams.accel
    tr = harbor_run.trajectory
    t = table3(acc.values, acc.rate_hz, np.column_stack([tr.roll, tr.pitch, tr.yaw]))
    z = t.rows["Z"]
    assert z[2] == pytest.approx(-9.68, abs=0.1)       # mean
    assert z[3] == pytest.approx(0.06, rel=0.25)        # std
    assert 2.0 <= z[4] <= 3.0                           # typical frequency from the pulsation
    assert 0.1 < z[5] < 0.57                            # offset max (cm), paper 0.57


def test_debiased_algorithm1_beats_nominal_gravity(harbor_run):
    nominal = series(harbor_run, "algorithm1", 2.0, clean=False).stats()
    debiased = series(harbor_run, "algorithm1_debiased", 2.0, clean=False).stats()
    assert abs(debiased["bias_m"]) < abs(nominal["bias_m"]) / 5
    assert debiased["mae_m"] < 0.01


def test_simulate_cli(tmp_path):
    from simbench.cli import main

    assert main(["simulate", "--preset", "harbor", "--duration", "3", "--out", str(tmp_path)]) == 0
    for f in ("mav0/imu0/data.csv", "metrics.json", "report.md", "tables/table3_sea.md",
              "tables/heave_harbor-v2.md", "figures/heave_harbor-v2.png"):
        assert (tmp_path / f).is_file(), f
    assert main(["simulate", "--preset", "nope", "--out", str(tmp_path)]) == 2


def test_camera_pose_rides_the_hull(harbor_run):
    from simbench.algorithms.camera import look_rotation

    c0, r0 = harbor_run.camera_pose(0.0)
    np.testing.assert_allclose(c0, [0.41, 0.0, 0.085], atol=1e-9)
    np.testing.assert_allclose(r0, look_rotation(get_preset("harbor").mount.pitch_rad), atol=1e-9)
    c1, r1 = harbor_run.camera_pose(10.0)
    assert np.linalg.norm(c1 - c0) > 1e-4 and not np.allclose(r1, r0)


def test_imu_attitude_follows_the_hull_not_its_mirror_image():
    """The IMU's roll / pitch track the true ones: besides the accelerometer bias's constant
    offset the error is well below the motion itself (a flipped sign makes it twice the
    motion, and the correlation -1). harbor-v1: its slow (0.05-0.5 Hz) gust-driven rocking
    is what a gravity-based tilt can follow; the pool's 1 Hz waves accelerate the IMU enough
    to throw it off by about the motion itself (pool-v2: error 0.77 / 0.54 deg rms against
    1.0 / 0.58 deg of roll / pitch)."""
    pool_run = simulate(get_preset("harbor-v1"), 12.0, seed=3)
    tr = pool_run.trajectory
    times = np.arange(1.0, 12.0, 0.1)
    est = np.array([pool_run.imu_attitude(t) for t in times])
    idx = np.rint(times * 1000).astype(int)
    true = np.column_stack([tr.roll[idx], tr.pitch[idx]])
    err = est - true
    motion = true.std(axis=0)
    assert np.all(motion > np.radians(0.2))  # there is motion to follow
    assert np.all(err.std(axis=0) < 0.5 * motion), (np.degrees(err.std(axis=0)), np.degrees(motion))
    assert np.all(np.abs(err.mean(axis=0)) < np.radians(1.5))  # the bias's offset
    assert np.all([np.corrcoef(est[:, k], true[:, k])[0, 1] > 0.8 for k in range(2)])


@pytest.mark.parametrize("roll_deg, pitch_deg", [(0.0, 5.0), (0.0, -5.0), (3.0, 1.0)])
def test_static_imu_attitude_reads_a_held_pitch_within_the_bias(roll_deg, pitch_deg):
    from simbench.bench.motion.simulate import static_imu_attitude

    for seed in range(3):
        r, p = static_imu_attitude(get_preset("pool"), np.radians(roll_deg), np.radians(pitch_deg), seed)
        # the accelerometer bias (calibrated to the paper's X / Y scatter) leaves < 1 deg
        assert abs(np.degrees(r) - roll_deg) < 1.0 and abs(np.degrees(p) - pitch_deg) < 1.0


def _band_coherence(run, lo=2.0, hi=3.0):
    from scipy.signal import coherence

    acc = run.streams.accel
    f, c = coherence(acc.values[:, 2], acc.clean[:, 2], fs=acc.rate_hz, nperseg=1024)
    return float(c[(f >= lo) & (f <= hi)].mean())


def test_the_imu_2_to_3_hz_line_is_motion_that_happened():
    """harbor-v2: the 2-3 Hz content of the noisy accelerometer is coherent with the true
    (clean) specific force at the IMU site (> 0.8): the propeller shakes the hull and the
    sprung mast. harbor-v1 added its 2.5 Hz line to the accelerometer alone (coherence ~0.1)."""
    v2 = simulate(PRESETS["harbor-v2"], 30.0, seed=2)
    v1 = simulate(PRESETS["harbor-v1"], 30.0, seed=2)
    assert _band_coherence(v2) > 0.8
    assert _band_coherence(v1) < 0.3


def test_the_pool_preset_stays_in_the_pool_and_the_harbor_one_sails_at_the_papers_speed():
    """pool-v2 shuttles in the 6.5 m x 3 m pool for 120 s without a hull corner reaching a
    wall; harbor-v2 holds the paper's 13.51 cm/s on its heading while the beam wind drifts
    it sideways (the sea row's 5.7 cm per 1 s window)."""
    from simbench.scenes.propulsion import Pool
    from simbench.scenes.hull import Hull

    pool = simulate(get_preset("pool"), 120.0, seed=1).trajectory
    clearance = Pool().clearance(Hull(), pool.position[:, 0], pool.position[:, 1], pool.yaw)
    assert clearance.min() > 0.2
    assert np.ptp(pool.position[:, 0]) > 3.0  # it does travel
    harbor = simulate(get_preset("harbor"), 30.0, seed=1).trajectory
    c, s = np.cos(harbor.yaw), np.sin(harbor.yaw)
    surge = c * harbor.velocity[:, 0] + s * harbor.velocity[:, 1]
    sway = -s * harbor.velocity[:, 0] + c * harbor.velocity[:, 1]
    assert surge[-10000:].mean() == pytest.approx(0.1351, rel=0.03)
    assert 0.03 < sway[-10000:].mean() < 0.08


def test_a_constant_heave_estimator_has_no_skill_and_is_marked(tmp_path):
    """On harbor-v2 a constant 2 mm beats Algorithm 1's median relative error, but not the
    naive reference that always says the run's mean true range (about 2 mm over 1 s windows,
    where the two nearly coincide): its skill there is about 0 or below (measured 0.09,
    -0.17, -1.18 at 1, 2, 4 s), and it is marked as not beating its references."""
    from simbench.bench.motion import heave_score
    from simbench.bench.motion.simulate import simulate
    from simbench.scenes.presets import get_preset

    run = simulate(get_preset("harbor"), 20.0, 0)
    for w in heave_score.WINDOWS_S:
        s = heave_score.series(run, "tests.bench.plugin_fixtures:constant_2mm", w, False).stats()
        assert s["skill_vs_mean_true"] < 0.15
        assert s["beats_references"] is (s["skill_vs_mean_true"] > 0)
        assert s["skill_vs_zero"] == pytest.approx(1 - s["median_relative_error"])
        if w >= 2.0:
            assert s["beats_references"] is False
    good = heave_score.series(run, "algorithm1_online", 4.0, True).stats()
    assert good["skill_vs_zero"] > 0
