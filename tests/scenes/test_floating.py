"""FloatingHull in MuJoCo: rest, free decay, wave response, IMU truth, determinism; the force kernel."""

import math

import numpy as np
import pytest

from simbench.algorithms.camera import look_rotation
from simbench.scenes import FloatingHull, Hull, HydroConfig, InitialPose, Mount
from simbench.scenes.floating import euler_to_quat, quat_to_matrix
from simbench.scenes.hydro import HydroKernel
from simbench.wave import G, Spectrum, WaveField

mujoco = pytest.importorskip("mujoco")

HULL = Hull()
WEIGHT = HULL.mass * HULL.g
CALM = WaveField([], [], [], [])
POOL = Spectrum.jonswap(0.043, 1.8)  # FINDINGS' pool calibration


def rotation(roll, pitch, yaw):
    return quat_to_matrix(euler_to_quat(roll, pitch, yaw))


def zero_crossing_period(t, x):
    """Mean period (s) between upward zero crossings of x - mean(x), linearly interpolated."""
    x = x - x.mean()
    i = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    crossings = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    return np.diff(crossings).mean()


def regular_wave(wavelength_over_length, amplitude, direction=0.5):
    k = 2 * np.pi / (wavelength_over_length * HULL.length_m)
    return WaveField([amplitude], [math.sqrt(G * k)], [direction], [0.0])


def reference_wrench(field, t, pos, rot, n=(96, 60, 240)):
    """Pressure wrench (N, N m in B) by brute force: p = max(rho g eta_d - rho g z, 0) from
    WaveField.dynamic_pressure at midpoints of a fine grid over the whole box below the deck."""
    nx, ny, nz = n
    lx, ly, hz, t_d = HULL.length_m, HULL.width_m, HULL.height_m, HULL.draft_m
    u = ((np.arange(nx) + 0.5) / nx - 0.5) * lx
    v = ((np.arange(ny) + 0.5) / ny - 0.5) * ly
    w = (np.arange(nz) + 0.5) / nz * hz - t_d
    uu, vv = (a.ravel() for a in np.meshgrid(u, v, indexing="ij"))
    points = [np.column_stack([uu, vv, np.full(uu.size, -t_d)])]
    normals, areas = [np.tile([0.0, 0.0, -1.0], (uu.size, 1))], [np.full(uu.size, lx * ly / (nx * ny))]
    for coords, fixed, axis, sign, width in ((u, ly / 2, 1, 1, lx / nx), (u, -ly / 2, 1, -1, lx / nx),
                                            (v, lx / 2, 0, 1, ly / ny), (v, -lx / 2, 0, -1, ly / ny)):
        cc, ww = (a.ravel() for a in np.meshgrid(coords, w, indexing="ij"))
        p = np.zeros((cc.size, 3))
        p[:, axis], p[:, 1 - axis], p[:, 2] = fixed, cc, ww
        normal = np.zeros(3)
        normal[axis] = sign
        points.append(p)
        normals.append(np.tile(normal, (cc.size, 1)))
        areas.append(np.full(cc.size, width * hz / nz))
    c, n_b, a = np.vstack(points), np.vstack(normals), np.concatenate(areas)
    pw = pos + c @ rot.T
    head = field.dynamic_pressure(pw[:, 0], pw[:, 1], pw[:, 2], t) / (field.rho * G) - pw[:, 2]
    f = -(np.maximum(head, 0.0) * a)[:, None] * n_b * field.rho * G
    return np.concatenate([f.sum(axis=0), np.cross(c, f).sum(axis=0)])


# --- the force kernel ---------------------------------------------------------------------
def test_archimedes_at_rest_pressure_force_equals_weight():
    kernel = HydroKernel(HULL, CALM, HydroConfig(), np.zeros(3), np.zeros(3))
    wrench, _ = kernel.pressure_forces(0.0, np.zeros(3), np.eye(3))
    assert wrench[2] == pytest.approx(WEIGHT, rel=1e-6)
    assert np.all(np.abs(np.delete(wrench, 2)) < 1e-9 * WEIGHT)


@pytest.mark.parametrize("roll, pitch, dz", [(0.05, -0.03, 0.01), (-0.1, 0.12, -0.02), (0.0, 0.14, 0.0)])
def test_tilted_in_calm_water_buoyancy_is_the_displaced_weight(roll, pitch, dz):
    """Waterplane cutting only the side walls: V = L W (depth of the keel centre along B z)."""
    kernel = HydroKernel(HULL, CALM, HydroConfig(), np.zeros(3), np.zeros(3))
    rot = rotation(roll, pitch, 0.3)
    wrench, _ = kernel.pressure_forces(0.0, np.array([0.0, 0.0, dz]), rot)
    keel_z = dz - rot[2, 2] * HULL.draft_m
    volume = HULL.length_m * HULL.width_m * (-keel_z / rot[2, 2])
    force_w = rot @ wrench[:3]
    assert force_w[2] == pytest.approx(HULL.rho * G * volume, rel=1e-4)
    assert np.all(np.abs(force_w[:2]) < 1e-4 * WEIGHT)


FIELDS = {
    "calm": (CALM, HydroConfig()),
    "pool": (WaveField.from_spectrum(Spectrum.jonswap(0.043, 1.8, spreading_s=4.0), 64, 3), HydroConfig()),
    "short": (WaveField.from_spectrum(Spectrum.jonswap(0.06, 0.9), 32, 5), HydroConfig(nx=32, ny=20)),
    "depth 0.4 m": (WaveField.from_spectrum(Spectrum.jonswap(0.043, 1.8), 32, 4, depth=0.4), HydroConfig()),
}


@pytest.mark.parametrize("name", FIELDS)
@pytest.mark.parametrize("angles, pos", [((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
                                         ((0.06, -0.04, 0.7), (0.3, -0.2, 0.01)),
                                         ((0.12, 0.08, 2.0), (1.0, 2.0, 0.02))])
def test_kernel_matches_brute_force_pressure_integration(name, angles, pos):
    """The separable grid kernel against WaveField.dynamic_pressure on ~60k surface points."""
    field, config = FIELDS[name]
    kernel = HydroKernel(HULL, field, config, np.zeros(3), np.zeros(3))
    rot, pos = rotation(*angles), np.array(pos)
    wrench, _ = kernel.pressure_forces(1.3, pos, rot)
    assert np.abs(wrench - reference_wrench(field, 1.3, pos, rot)).max() < 2e-3 * WEIGHT


def test_water_motion_is_the_keel_average_of_the_incident_field():
    field = regular_wave(30.0, 0.01, direction=0.0)
    kernel = HydroKernel(HULL, field, HydroConfig(), np.zeros(3), np.zeros(3))
    _, water = kernel.pressure_forces(0.4, np.zeros(3), np.eye(3))
    k = field.wavenumber[0]
    sinc = math.sin(k * HULL.length_m / 2) / (k * HULL.length_m / 2)
    decay = math.exp(-k * HULL.draft_m)
    assert water[0, 0] == pytest.approx(field.elevation(0.0, 0.0, 0.4) * decay * sinc, rel=1e-4)
    _, _, w = field.velocity(0.0, 0.0, -HULL.draft_m, 0.4)
    assert water[0, 1] == pytest.approx(w * sinc, rel=1e-4)


def test_generalized_force_convention_matches_mj_apply_ft():
    """qfrc = [F_W, M_B]: world force at the body origin, moment about it in the body frame."""
    fh = FloatingHull(initial=InitialPose(0.01, 0.1, -0.05, 0.4, 0.2, -0.3))
    data = mujoco.MjData(fh.model)
    data.qpos[:] = fh.initial.qpos
    mujoco.mj_forward(fh.model, data)
    rot, origin = data.xmat[1].reshape(3, 3), data.xpos[1].copy()
    force_b, moment_b = np.array([1.0, -2.0, 3.0]), np.array([0.5, 0.25, -0.75])
    qfrc = np.zeros(fh.model.nv)
    mujoco.mj_applyFT(fh.model, data, rot @ force_b, rot @ moment_b, origin, 1, qfrc)
    assert np.allclose(qfrc, np.concatenate([rot @ force_b, moment_b]), atol=1e-12)


def test_grid_too_coarse_for_the_waves_is_refused():
    with pytest.raises(ValueError, match="nx, ny"):
        HydroKernel(HULL, regular_wave(0.1, 0.001), HydroConfig(), np.zeros(3), np.zeros(3))


# --- floating in calm water ---------------------------------------------------------------
@pytest.mark.parametrize("initial", [InitialPose(), InitialPose(height_m=0.03), InitialPose(height_m=-0.02),
                                     InitialPose(roll_rad=math.radians(5)),
                                     InitialPose(pitch_rad=math.radians(5))],
                         ids=["rest", "dropped +3 cm", "pushed -2 cm", "rolled 5 deg", "pitched 5 deg"])
def test_resting_draft_is_6_5_cm_from_any_start(initial):
    trajectory = FloatingHull(initial=initial).run(8.0, record_hz=100)
    draft = HULL.draft_m - trajectory.heave[-1]  # keel depth below the still water
    assert abs(draft - 0.065) < 1e-3
    assert abs(trajectory.roll[-1]) < 1e-3 and abs(trajectory.pitch[-1]) < 1e-3


@pytest.mark.parametrize("dof, initial", [("heave", InitialPose(height_m=0.01)),
                                          ("roll", InitialPose(roll_rad=math.radians(3))),
                                          ("pitch", InitialPose(pitch_rad=math.radians(2)))])
def test_undamped_natural_periods_match_the_hydrostatic_formula(dof, initial):
    fh = FloatingHull(initial=initial, hydro=HydroConfig().undamped())
    trajectory = fh.run(6.0)
    motion = {"heave": trajectory.heave, "roll": trajectory.roll, "pitch": trajectory.pitch}[dof]
    expected = HULL.natural_periods(fh.added_mass)[["heave", "roll", "pitch"].index(dof)]
    assert zero_crossing_period(trajectory.t, motion) == pytest.approx(expected, rel=0.05)
    half_range = np.ptp(motion[-1000:]) / 2  # no damping: the amplitude stays
    assert half_range == pytest.approx(np.ptp(motion[:1000]) / 2, rel=0.02)


def test_damped_free_decay_settles():
    trajectory = FloatingHull(initial=InitialPose(height_m=0.02)).run(4.0, record_hz=100)
    assert np.ptp(trajectory.heave[-100:]) < 0.02 * 0.04


def test_imu_at_rest_reads_plus_g_on_z_and_no_rotation():
    trajectory = FloatingHull().run(0.05)
    assert np.allclose(trajectory.imu_specific_force, [0.0, 0.0, HULL.g], atol=1e-9)
    assert np.allclose(trajectory.imu_angular_rate, 0.0, atol=1e-12)


def test_camera_site_pose_at_rest_is_the_mount_with_opencv_axes():
    mount = Mount(x_m=0.35, y_m=0.05, height_m=0.085, pitch_rad=math.radians(20))
    trajectory = FloatingHull(mount=mount).run(0.01)
    assert np.allclose(trajectory.cam_position[0], [0.35, 0.05, 0.085], atol=1e-12)
    assert np.allclose(trajectory.cam_rotation[0], look_rotation(math.radians(20)), atol=1e-12)
    assert trajectory.cam_heave[0] == pytest.approx(0.085, abs=1e-12)
    assert np.allclose(trajectory.imu_position[0], [0.35, 0.05, 0.085], atol=1e-12)


def test_initial_pose_is_recovered_from_the_trajectory():
    initial = InitialPose(height_m=0.01, roll_rad=0.04, pitch_rad=-0.03, yaw_rad=1.2, x_m=0.5, y_m=-0.5)
    trajectory = FloatingHull(initial=initial).run(0.0)
    assert trajectory.t.tolist() == [0.0]
    assert (trajectory.roll[0], trajectory.pitch[0], trajectory.yaw[0]) == pytest.approx((0.04, -0.03, 1.2))
    assert np.allclose(trajectory.position[0], [0.5, -0.5, 0.01])


# --- in waves ------------------------------------------------------------------------------
@pytest.mark.parametrize("wavelength_over_length, amplitude, low, high", [(10.0, 0.01, 0.9, 1.1),
                                                                          (0.25, 0.003, 0.0, 0.3)])
def test_heave_follows_long_waves_and_filters_short_ones(wavelength_over_length, amplitude, low, high):
    field = regular_wave(wavelength_over_length, amplitude)
    period = 2 * np.pi / field.omega[0]
    duration = max(12.0, 12 * period)
    trajectory = FloatingHull(wave_field=field).run(duration)
    late = trajectory.t > duration - 2 * period
    ratio = np.ptp(trajectory.heave[late]) / 2 / amplitude
    assert low < ratio < high


@pytest.fixture(scope="module")
def pool_trajectory():
    initial = InitialPose(height_m=0.01, roll_rad=0.05, pitch_rad=-0.03)
    fh = FloatingHull(wave_field=POOL, seed=2, initial=initial)
    return fh.run(2.0)


def test_accelerometer_is_site_acceleration_plus_gravity_in_the_site_frame(pool_trajectory):
    """Second differences of the recorded IMU position (dt = 1 ms): within 1e-3 m/s^2."""
    tr, dt = pool_trajectory, 0.001
    p = tr.imu_position
    a_fd = (p[2:] - 2 * p[1:-1] + p[:-2]) / dt**2
    specific = np.einsum("nji,nj->ni", tr.rotation[1:-1], a_fd + [0.0, 0.0, G])  # IMU axes = body axes
    assert np.abs(specific - tr.imu_specific_force[1:-1]).max() < 1e-3
    assert np.abs(a_fd - tr.imu_acceleration[1:-1]).max() < 1e-3
    assert np.abs(tr.imu_specific_force).max() > 1.0  # the sea moves it


def test_gyro_is_the_body_rate_in_the_site_frame(pool_trajectory):
    tr = pool_trajectory
    omega_b = np.einsum("nji,nj->ni", tr.rotation, tr.angular_velocity)
    assert np.allclose(tr.imu_angular_rate, omega_b, atol=1e-12)


def test_trajectory_arrays_are_read_only_and_aligned(pool_trajectory):
    tr = pool_trajectory
    n = tr.t.size
    assert n == 2001 and tr.cam_rotation.shape == (n, 3, 3) and tr.quaternion.shape == (n, 4)
    assert np.allclose(np.linalg.norm(tr.quaternion, axis=1), 1.0)
    with pytest.raises(ValueError):
        tr.position[0, 0] = 1.0


def test_same_seed_and_config_give_identical_trajectories():
    runs = [FloatingHull(wave_field=POOL, seed=7).run(1.0) for _ in range(2)]
    for name in runs[0].__dataclass_fields__:
        assert np.array_equal(getattr(runs[0], name), getattr(runs[1], name)), name
    other = FloatingHull(wave_field=POOL, seed=8).run(1.0)
    assert not np.array_equal(other.position, runs[0].position)


def test_recording_at_a_lower_rate_subsamples_the_same_run():
    fh = FloatingHull(wave_field=POOL, seed=1)
    fine, coarse = fh.run(0.5), fh.run(0.5, record_hz=100)
    assert coarse.t.size == 51 and np.allclose(coarse.t, fine.t[::10], atol=1e-12)
    assert np.array_equal(coarse.imu_specific_force, fine.imu_specific_force[::10])


def test_run_leaves_no_passive_callback_installed():
    FloatingHull().run(0.01)
    assert mujoco.get_mjcb_passive() is None


def test_unseeded_spectrum_keeps_the_seed_it_used():
    fh = FloatingHull(wave_field=POOL)
    again = FloatingHull(wave_field=POOL, seed=fh.seed)
    assert np.array_equal(fh.wave_field.phase, again.wave_field.phase)


@pytest.mark.parametrize("call, field", [
    (lambda: FloatingHull().run(1.0, record_hz=300), "record_hz"),
    (lambda: FloatingHull().run(-1.0), "duration_s"),
    (lambda: FloatingHull(dt=0.0), "dt"),
    (lambda: FloatingHull(seed=-1), "seed"),
    (lambda: FloatingHull(wave_field="sea"), "wave_field"),
    (lambda: Mount(height_m=0.0), "height_m"),
    (lambda: Mount(pitch_rad=2.0), "pitch_rad"),
    (lambda: InitialPose(roll_rad=2.0), "roll_rad"),
    (lambda: HydroConfig(nx=0), "nx"),
    (lambda: HydroConfig(radiation_omega=-1.0), "radiation_omega"),
])
def test_invalid_arguments_name_the_field(call, field):
    with pytest.raises(ValueError, match=field):
        call()


def test_kernel_pressure_equals_still_water_wrench_in_calm_water():
    kernel = HydroKernel(HULL, CALM, HydroConfig(), np.zeros(3), np.zeros(3))
    rot = rotation(0.07, -0.05, 0.4)
    wrench, _ = kernel.pressure_forces(0.0, np.array([0.0, 0.0, 0.008]), rot)
    exact = HULL.still_water_wrench(0.008, tuple(rot[2]))
    assert np.abs(wrench - exact).max() < 1e-4 * WEIGHT


def test_wave_update_every_5_ms_stays_close_to_every_step():
    exact, held = (FloatingHull(wave_field=POOL, seed=2, hydro=HydroConfig(wave_update_s=s),
                                initial=InitialPose(roll_rad=0.03)).run(4.0) for s in (0.0, 0.005))
    assert np.abs(held.heave - exact.heave).max() < 1e-4
    assert np.abs(held.roll - exact.roll).max() < 5e-4 and np.abs(held.pitch - exact.pitch).max() < 5e-4
    assert np.abs(held.imu_specific_force - exact.imu_specific_force).max() < 0.02


def test_template_xml_holds_the_default_hull_and_mount():
    from simbench.scenes.usv_g import XML_PATH, build_model

    template, built = mujoco.MjModel.from_xml_path(str(XML_PATH)), build_model()
    for name in ("body_mass", "body_inertia", "body_ipos", "geom_size", "geom_pos", "site_pos", "site_quat"):
        assert np.allclose(getattr(template, name), getattr(built, name), atol=1e-5), name


def test_run_in_chunks_joins_to_the_whole_run_bit_for_bit():
    from simbench.scenes.disturbance import Gusts, HeadingHold

    def hull():
        return FloatingHull(wave_field=Spectrum.jonswap(0.05, 1.5), seed=3,
                            disturbance=Gusts(0.5, 1.0), heading_hold=HeadingHold())
    whole = hull().run(2.0, record_hz=500.0)
    pieces = list(hull().run_chunks(2.0, record_hz=500.0, chunk_s=0.3))
    assert [p.t.size for p in pieces] == [150] * 6 + [101]
    for name in whole.__dataclass_fields__:
        np.testing.assert_array_equal(np.concatenate([getattr(p, name) for p in pieces]),
                                      getattr(whole, name), err_msg=name)
    assert mujoco.get_mjcb_passive() is None
