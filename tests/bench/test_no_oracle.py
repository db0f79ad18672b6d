"""No oracle inputs: on the simulated hull, the depth methods get the rig the boat can know
(nominal mount + IMU attitude), never the simulator's pose or water surface; heave
estimators get the IMU streams only.

Every test here runs under ``oracle_guard`` (autouse): the simulator's truth is tainted at
its sources and any registry algorithm other than the oracle that receives it fails the
test (see oracle_guard's docstring); the tests also check what a recording plug-in saw.
"""

import numpy as np
import pytest

from simbench.algorithms.camera import StereoRig, mounted_rig
from simbench.bench.chain.pipeline import Chain

from ..render.conftest import need_mitsuba
from . import oracle_guard, plugin_fixtures


@pytest.fixture(autouse=True)
def guard(monkeypatch):
    """The truth guard, installed for the test; afterwards it must have checked calls."""
    g = oracle_guard.install(monkeypatch)
    yield g
    assert g.calls, "the guard saw no algorithm call: it is not wired in"


def test_demo_methods_see_the_boats_rig_not_the_true_pose(tmp_path):
    need_mitsuba()
    from simbench.bench.experiments.demo import FRAME_TIMES_S, ORACLE, run_demo
    from simbench.scenes import get_preset

    plugin_fixtures.SEEN.clear()
    metrics = run_demo(tmp_path, resolution=(212, 120),
                       chain=Chain("sgbm", ("raw", "tests.bench.plugin_fixtures:recording_method")))
    assert len(plugin_fixtures.SEEN) == len(FRAME_TIMES_S)
    mount = get_preset("harbor").mount
    for (center, rotation, surface), f in zip(plugin_fixtures.SEEN, metrics["frames"]):
        assert surface is None
        boat = mounted_rig((mount.x_m, mount.y_m, mount.height_m), mount.pitch_rad,
                           f["roll_est"], f["pitch_est"], resolution=(212, 120))
        np.testing.assert_allclose(center, boat.left.center, atol=1e-12)
        np.testing.assert_allclose(rotation, boat.left.rotation, atol=1e-12)
        truth = mounted_rig((mount.x_m, mount.y_m, mount.height_m), mount.pitch_rad,
                            f["roll_true"], f["pitch_true"], resolution=(212, 120))
        assert not np.allclose(rotation, truth.left.rotation, atol=1e-6)  # the IMU's, not the truth
        assert ORACLE in f["risk"] and "recording_method" not in ORACLE


def test_table4_methods_see_the_imu_pitch_not_the_true_one(tmp_path):
    """Table IV pitches the boat on purpose; the methods get the rig at the attitude its IMU
    reads (held still, with its bias), the true pose only through exact+true_pose."""
    need_mitsuba()
    from simbench.bench.chain.pipeline import ORACLE
    from simbench.bench.config import parse_experiment
    from simbench.bench.experiments import table4_sim
    from simbench.bench.experiments.table2_sim import Table2Setup
    from simbench.bench.motion.simulate import static_imu_attitude
    from simbench.scenes import get_preset

    cfg = parse_experiment({"kind": "table4_sim", "resolution": [212, 120], "matcher": "sgbm",
                            "methods": ["raw", "tests.bench.plugin_fixtures:recording_method"]})
    setup = Table2Setup.of(cfg)
    plugin_fixtures.SEEN.clear()
    samples = table4_sim.measure(setup)
    assert len(plugin_fixtures.SEEN) == len(table4_sim.BETAS_DEG)
    for k, ((center, rotation, surface), beta) in enumerate(zip(plugin_fixtures.SEEN,
                                                                 table4_sim.BETAS_DEG)):
        assert surface is None
        roll, pitch = static_imu_attitude(get_preset(table4_sim.IMU_PRESET), 0.0, np.radians(beta),
                                          seed=setup.seed + k)
        boat = table4_sim.pitched_rig(setup, pitch, roll)
        np.testing.assert_allclose(rotation, boat.left.rotation, atol=1e-12)
        np.testing.assert_allclose(center, boat.left.center, atol=1e-12)
        true = table4_sim.pitched_rig(setup, np.radians(beta))
        assert not np.allclose(rotation, true.left.rotation, atol=1e-6)
        assert samples[beta]["imu_pitch_error_deg"] == np.degrees(pitch) - beta
        assert ORACLE in samples[beta]


def test_fig11_on_the_hull_gives_methods_the_boats_rig(tmp_path):
    need_mitsuba()
    from simbench.algorithms.camera import StereoRig
    from simbench.bench.config import parse_experiment
    from simbench.bench.experiments.fig11_scans import _riding, run_fig11

    cfg = parse_experiment({"kind": "fig11_scans", "pose": "hull", "preset": "harbor",
                            "resolution": [212, 120], "matcher": "sgbm", "time_s": 1.0,
                            "methods": ["tests.bench.plugin_fixtures:recording_method"]})
    plugin_fixtures.SEEN.clear()
    run_fig11(cfg, tmp_path)
    (center, rotation, surface), = plugin_fixtures.SEEN
    nominal = StereoRig.d435i(cfg.camera_height_m, np.radians(cfg.pitch_deg), resolution=(212, 120))
    true_rig, boat, _ = _riding(cfg, nominal)
    assert surface is None
    np.testing.assert_allclose(rotation, boat.left.rotation, atol=1e-12)
    np.testing.assert_allclose(center, boat.left.center, atol=1e-12)
    assert not np.allclose(center, true_rig.left.center, atol=1e-6)


def test_fixed_camera_experiments_give_no_surface(tmp_path):
    """Over a wavy sea the fixed camera's methods get its mount (its true pose by
    construction, the camera does not move) and never the true water surface."""
    need_mitsuba()
    from simbench.bench.config import parse_experiment
    from simbench.bench.experiments.table2_sim import Table2Setup, measure

    cfg = parse_experiment({"kind": "table2_sim", "resolution": [212, 120], "matcher": "sgbm",
                            "hs_m": 0.01, "times_s": [0.0, 0.3],
                            "methods": ["tests.bench.plugin_fixtures:recording_method"]})
    plugin_fixtures.SEEN.clear()
    measure(Table2Setup.of(cfg))
    assert len(plugin_fixtures.SEEN) == 2 and all(s is None for _, _, s in plugin_fixtures.SEEN)


def test_heave_estimators_get_the_imu_streams_only(tmp_path, guard):
    """table3_sim scores every heave estimator (plug-ins alike) on the IMU streams; the
    trajectory they are scored against is tainted and never reaches them."""
    from simbench.cli import main

    exp = tmp_path / "t3.toml"
    exp.write_text('kind = "table3_sim"\npresets = ["pool"]\nduration_s = 4.0\nheave_estimators = '
                   '["algorithm1", "algorithm1_debiased", "algorithm1_online"]\n')
    assert main(["run", str(exp), "--out", str(tmp_path / "out")]) == 0
    assert guard.calls.get("heave_estimators", 0) >= 3


def test_the_guard_catches_a_method_given_the_true_pose(tmp_path, monkeypatch):
    """If the demo handed its methods the simulator's camera pose instead of the boat's rig,
    the guard fails the run (so the tests above can fail)."""
    need_mitsuba()
    from simbench.bench.experiments.demo import run_demo
    from simbench.bench.motion.simulate import SimRun

    def leaky_rig(self, t_s, resolution=(848, 480)):
        from simbench.algorithms.camera import StereoRig

        m = self.preset.mount
        return StereoRig.d435i(m.height_m, m.pitch_rad, resolution=resolution).moved(
            *self.camera_pose(t_s))

    monkeypatch.setattr(SimRun, "boat_rig", leaky_rig)
    with pytest.raises(oracle_guard.OracleLeak, match="methods 'simbench"):
        run_demo(tmp_path, resolution=(212, 120), chain=Chain("sgbm", ("raw",)))


def test_the_guard_catches_an_estimator_given_the_true_motion(guard):
    """A heave estimator handed the hull's true vertical acceleration fails the guard."""
    from simbench.bench.motion.simulate import simulate
    from simbench.bench.registry import HEAVE_ESTIMATOR, resolve
    from simbench.scenes.presets import get_preset

    run = simulate(get_preset("pool"), 2.0, 0)
    fn = resolve(HEAVE_ESTIMATOR, "algorithm1")
    with pytest.raises(oracle_guard.OracleLeak, match="heave_estimators"):
        fn(run.trajectory.acceleration, run.trajectory.acceleration, 1000.0)
    fn(run.streams.accel.values, run.streams.gyro.values, run.streams.accel.rate_hz)  # clean


def test_assessors_see_method_points_and_only_the_truth_oracle_gets_truth(tmp_path, guard):
    """A sweep case sends every method's points through the registered assessors under the
    guard (no leak); the true depth field reaches them only through
    ``pipeline.oracle_assessments``; an assessor handed the rendered truth directly fails."""
    need_mitsuba()
    from simbench.algorithms.detection import PAPER_SCAN
    from simbench.bench.chain import frames
    from simbench.bench.config import parse_experiment
    from simbench.bench.registry import RISK_ASSESSOR, resolve
    from simbench.bench.runner import run_experiment
    from simbench.scenes.layout import threshold_layout

    cfg = parse_experiment({"kind": "sweep_height_pitch", "heights_m": [0.085], "pitches_deg": [25.0],
                            "seas": [{"name": "calm"}], "resolution": [212, 120],
                            "matcher": "sgbm", "methods": ["exact"]})
    run_experiment(cfg, tmp_path / "run", workers=1)
    assert guard.calls.get("assessors", 0) >= 2  # exact through paper and top
    rig = StereoRig.d435i(0.085, np.radians(25), resolution=(160, 90))
    frame = frames.render_frame(threshold_layout(0.11, 0.18), rig, None, 0.0, 1, 0)
    with pytest.raises(oracle_guard.OracleLeak, match="assessors"):
        resolve(RISK_ASSESSOR, "top")(frame.truth.true_points, params=PAPER_SCAN)
