"""The linear seakeeping force model of the hull, per physics step: the Cummins equation.

    (M + A_inf) x'' + int_0^t K(t - tau) x'(tau) dtau + C(x) = F_exc + F_visc + F_ext

in the body frame B about its origin (docs/DESIGN.md, "Frames and units"), with
- A_inf, K(t): capytaine's infinite-frequency added mass (6 x 6, every coupling) and the
  retardation kernels of its B(omega), the convolution replaced by the fitted state-space
  model of radiation.py, advanced once per step with the velocity held over the step (ZOH);
- C(x): the exact still-water hydrostatics of the wall-sided box (Hull.still_water_wrench,
  in closed form, nonlinear in heave, roll and pitch); gravity is MuJoCo's;
- F_exc: linear wave excitation (Froude-Krylov + diffraction, capytaine) superposed over the
  field's components, Re sum_n a_n X(omega_n, theta_n - yaw) exp(i (k_n . x_h + psi_n -
  omega_n t)) at the body origin's horizontal position x_h (W) and the hull's heading;
- F_visc: linear damping (HydroConfig.damping_ratio of critical on heave / roll / pitch,
  planar_linear on surge / sway / yaw) and quadratic drag on the body velocity;
- F_ext: whatever the caller adds (heading hold, thrust, wind: see floating.py).
A_inf enters MuJoCo's joint-space inertia: each step the passive callback adds S^T A_inf S
(S maps the free joint's velocity, world translation and body rotation, to B) to MjData.M and
refactors it (mj_factorM), so the added mass is implicit and couplings such as surge-pitch and
sway-roll are exact. The arithmetic is one compiled (numba) call per step.

Linear seakeeping: the excitation and radiation hold for small motions about the mean
heading; the body-frame velocity (forward speed included) drives the kernels, whose fitted
DC gain is ~0, so a steady speed feels no radiation force.
"""

from __future__ import annotations

import math

import numpy as np

from simbench.scenes.hull import Hull
from simbench.scenes.propulsion import propulsion_wrench

from simbench.scenes.jit import AVAILABLE, njit  # numba (the `fast` extra) or plain Python


@njit(cache=True)
def still_water_wrench(z0, r20, r21, r22, length, width, draft, height, rho_g, out):
    """Exact still-water hydrostatic wrench of the wall-sided box into out (6,): force (N)
    and moment about the origin (N m), both in B (Hull.still_water_wrench's closed form).

    z0: body origin height (m, W); r20, r21, r22: world z of the body axes. Beyond the
    waterline's reach of the side walls (keel or deck cut) the same formula is extrapolated.
    """
    if r22 < 1e-6:
        r22 = 1e-6
    centre = (r22 * draft - z0) / r22
    a, b = r20 / r22, r21 / r22
    area = length * width
    ix, iy = width * length ** 3 / 12.0, length * width ** 3 / 12.0
    volume = area * centre
    mx, my = -a * ix, -b * iy
    mz = 0.5 * (area * centre * centre + a * a * ix + b * b * iy) - draft * volume
    out[0] = rho_g * volume * r20
    out[1] = rho_g * volume * r21
    out[2] = rho_g * volume * r22
    out[3] = rho_g * (my * r22 - mz * r21)
    out[4] = rho_g * (mz * r20 - mx * r22)
    out[5] = rho_g * (mx * r21 - my * r20)


@njit(cache=True, fastmath=True)
def excitation(t, x, y, yaw, waves, table, step, out):
    """Linear wave excitation (N, N m, B) at time t (s), body origin at (x, y) (m, W) with
    heading yaw (rad), into out (6,).

    waves: (N, 6) per component: amplitude (m), k_x, k_y (rad/m, W), omega (rad/s), phase
    (rad), direction theta (rad, W). table: (N, m, 12) each component's force per unit
    amplitude at the m headings 0, step, ..., (m - 1) step = pi (rad): real parts of the 6
    dofs, then imaginary parts. The relative heading theta - yaw is folded onto [0, pi] (the
    box's x-z symmetry flips sway, roll and yaw) and interpolated linearly.
    """
    for d in range(6):
        out[d] = 0.0
    m = table.shape[1]
    for n in range(waves.shape[0]):
        chi = waves[n, 1] * x + waves[n, 2] * y - waves[n, 3] * t + waves[n, 4]
        beta = waves[n, 5] - yaw  # directions are in [-pi, pi], yaw in [-pi, pi]
        if beta > math.pi:
            beta -= 2.0 * math.pi
        elif beta < -math.pi:
            beta += 2.0 * math.pi
        sign = 1.0
        if beta < 0.0:
            beta, sign = -beta, -1.0
        h, f = 0, 0.0
        if m > 1:
            u = beta / step
            h = min(int(u), m - 2)
            f = min(u - h, 1.0)
        h1 = min(h + 1, m - 1)
        amp = waves[n, 0]
        c, s = amp * math.cos(chi), amp * math.sin(chi)
        g = 1.0 - f
        r0, r1 = table[n, h], table[n, h1]
        for d in range(6):
            value = (g * r0[d] + f * r1[d]) * c - (g * r0[d + 6] + f * r1[d + 6]) * s
            if d == 1 or d == 3 or d == 5:
                value *= sign
            out[d] += value


@njit(cache=True)
def advance_memory(ad, bd, x, v, scratch, blocks):
    """One zero-order-hold step of the radiation state: x <- ad x + bd v (in place), block
    by block: blocks (nb, 4) [first state, end state, velocity dof, force dof] (ad is block
    diagonal, each block fed by one velocity and read by one force)."""
    for b in range(blocks.shape[0]):
        lo, hi, j = blocks[b, 0], blocks[b, 1], blocks[b, 2]
        vj = v[j]
        for i in range(lo, hi):
            acc = bd[i, j] * vj
            for k in range(lo, hi):
                acc += ad[i, k] * x[k]
            scratch[i] = acc
    for i in range(x.shape[0]):
        x[i] = scratch[i]


# fpar layout (float64): the constants of one kernel (see CumminsKernel.params)
F_GEOMETRY, F_VISC_LIN, F_VISC_QUAD, F_A_INF = 0, 5, 11, 17
F_HEADING_STEP, F_HOLD, F_DT, F_FIRST_STEP, F_WIND, F_MOOR, F_SIZE = 53, 56, 60, 61, 62, 70, 75
EXT_COLUMNS = 8  # ext rows: body wrench (6; N, N m, B), wind velocity x, y (m/s, W)


@njit(cache=True)
def generalized_force(t, pos, xmat, qvel, mass_matrix, qfrc, fpar, ipar, waves, table,
                      ad, bd, cd, blocks, state, scratch, dyn, ext, prop_par, prop_state):
    """Adds the Cummins forces of one step to qfrc (6,) and S^T A_inf S to mass_matrix.

    t: time (s). pos: body origin (m, W). xmat: (9,) world-from-body rotation, row-major.
    qvel: free-joint velocity (world translation m/s, body rotation rad/s). mass_matrix:
    MjData.M. fpar: the constants (F_* offsets): geometry (length, width, draft, height m,
    rho g N/m^3), linear (6) and quadratic (6) damping in B, A_inf (6 x 6, B), the heading
    table's step (rad) and count, heading hold (kp N m/rad, kd N m s/rad, yaw0 rad, on),
    dt (s), the physics step of ext's first row, the windage (wind.Windage.coefficients, 7)
    and a wind switch (F_WIND + 7), station keeping (kp N/m, kd N s/m, x0, y0 m, on). ipar: (E, 3) MjData.M entries of the free
    joint: row, column, index. waves, table: see `excitation` (headings 0, step, 2 step...).
    ad, bd, cd, blocks, state: the radiation state-space step (radiation.RadiationStep; blocks
    (nb, 4): first state, end state, velocity dof, force dof) and its state; scratch: the state's size. dyn: (32,) [last step time (s), steps taken, body
    velocity of the last step (6), work (18), propulsion wrench of this step (6)]: a second
    call at the same time advances neither the radiation state nor the propulsion's. ext: (n, EXT_COLUMNS) per physics step from fpar[F_FIRST_STEP] (held
    at its ends; n = 0: none): a body wrench (N, N m, B) and the wind velocity (m/s, W), whose
    force on the windage (Fossen's model, wind.wind_wrench_scalar) uses the relative wind.
    """
    r = xmat
    vb = dyn[8:14]  # body-frame velocity v_B = R^T v_W, omega_B
    for i in range(3):
        vb[i] = r[i] * qvel[0] + r[3 + i] * qvel[1] + r[6 + i] * qvel[2]
        vb[3 + i] = qvel[3 + i]
    yaw = math.atan2(r[3], r[0])
    prop = dyn[26:32]
    if t > dyn[0] + 1e-12 or dyn[1] == 0.0:  # a new physics step
        if dyn[1] > 0.0 and state.shape[0] > 0:
            advance_memory(ad, bd, state, dyn[2:8], scratch, blocks)
        if prop_par.shape[0] > 0:
            propulsion_wrench(prop_par, prop_state, t, fpar[F_DT], pos[0], pos[1], yaw, vb[0], vb[1],
                              vb[5], prop)
        dyn[0] = t
        dyn[1] += 1.0
    for i in range(6):
        dyn[2 + i] = vb[i]
    force, exc = dyn[14:20], dyn[20:26]
    g = F_GEOMETRY
    still_water_wrench(pos[2], r[6], r[7], r[8], fpar[g], fpar[g + 1], fpar[g + 2], fpar[g + 3],
                       fpar[g + 4], force)
    excitation(t, pos[0], pos[1], yaw, waves, table, fpar[F_HEADING_STEP], exc)
    row = -1
    if ext.shape[0] > 0:
        row = min(max(int(round(t / fpar[F_DT])) - int(fpar[F_FIRST_STEP]), 0), ext.shape[0] - 1)
    for b in range(blocks.shape[0]):  # the memory force -cd x, block by block
        i, mem = blocks[b, 3], 0.0
        for j in range(blocks[b, 0], blocks[b, 1]):
            mem += cd[i, j] * state[j]
        force[i] -= mem
    for i in range(6):
        damp = fpar[F_VISC_LIN + i] + fpar[F_VISC_QUAD + i] * abs(vb[i])
        force[i] += exc[i] - damp * vb[i] + prop[i]
        if row >= 0:
            force[i] += ext[row, i]
    if row >= 0 and fpar[F_WIND + 7] != 0.0:
        _wind(fpar, r, ext[row, 6] - qvel[0], ext[row, 7] - qvel[1], force)
    if fpar[F_HOLD + 3] != 0.0:  # heading hold: a yaw moment about W z
        err = (yaw - fpar[F_HOLD + 2] + math.pi) % (2.0 * math.pi) - math.pi
        rate = r[6] * qvel[3] + r[7] * qvel[4] + r[8] * qvel[5]
        tau = -fpar[F_HOLD] * err - fpar[F_HOLD + 1] * rate
        force[3] += r[6] * tau
        force[4] += r[7] * tau
        force[5] += r[8] * tau
    for i in range(3):
        qfrc[i] += r[3 * i] * force[0] + r[3 * i + 1] * force[1] + r[3 * i + 2] * force[2]
        qfrc[3 + i] += force[3 + i]
    if fpar[F_MOOR + 4] != 0.0:  # station keeping: a horizontal spring-damper in W
        qfrc[0] += -fpar[F_MOOR] * (pos[0] - fpar[F_MOOR + 2]) - fpar[F_MOOR + 1] * qvel[0]
        qfrc[1] += -fpar[F_MOOR] * (pos[1] - fpar[F_MOOR + 3]) - fpar[F_MOOR + 1] * qvel[1]
    for e in range(ipar.shape[0]):
        mass_matrix[ipar[e, 2]] += _generalized_added(fpar, r, ipar[e, 0], ipar[e, 1])


@njit(cache=True)
def _wind(fpar, r, ax, ay, force):
    """Adds the windage's wrench (body force, moment about the origin; B) of the relative
    horizontal wind (ax, ay) (m/s, W): wind.wind_wrench_scalar's formula."""
    k = F_WIND
    u = r[0] * ax + r[3] * ay
    v = r[1] * ax + r[4] * ay
    s = math.sqrt(u * u + v * v)
    fx, fy = fpar[k] * u * s, fpar[k + 1] * v * s
    force[0] += fx
    force[1] += fy
    force[3] += -fpar[k + 6] * fy
    force[4] += fpar[k + 4] * fx
    force[5] += fpar[k + 5] * fy - fpar[k + 3] * fx - fpar[k + 2] * u * v


@njit(cache=True)
def _generalized_added(fpar, r, i, j):
    """Entry (i, j) of S^T A_inf S, S = blkdiag(R^T, I), R row-major (9,), A_inf in fpar."""
    total = 0.0
    for p in range(6):
        sp = _s(r, p, i)
        if sp == 0.0:
            continue
        for q in range(6):
            sq = _s(r, q, j)
            if sq != 0.0:
                total += sp * fpar[F_A_INF + 6 * p + q] * sq
    return total


@njit(cache=True)
def _s(r, p, i):
    """Entry (p, i) of S = blkdiag(R^T, I): body dof p from generalized dof i."""
    if p < 3 and i < 3:
        return r[3 * i + p]
    if p >= 3 and i >= 3:
        return 1.0 if p == i else 0.0
    return 0.0


def geometry(hull: Hull) -> np.ndarray:
    """(length, width, draft, height (m), rho g (N/m^3)) for the compiled kernels."""
    return np.array([hull.length_m, hull.width_m, hull.draft_m, hull.height_m, hull.rho * hull.g])


# --- the kernel's arrays, made once per hull and field ----------------------------------
def wave_rows(field) -> np.ndarray:
    """(N, 6) per component: amplitude (m), k_x, k_y (rad/m, W), omega (rad/s), phase (rad),
    direction (rad, W, wrapped to [-pi, pi]) of a simbench.wave.WaveField."""
    k, th = field.wavenumber, np.angle(np.exp(1j * np.asarray(field.direction, dtype=float)))
    return np.ascontiguousarray(np.column_stack(
        [field.amplitude, k * np.cos(th), k * np.sin(th), field.omega, field.phase, th]), dtype=float)


def excitation_rows(tables, field, part: str = "total") -> np.ndarray:
    """(N, m, 12) each component's force per unit amplitude (real 6, imaginary 6) at the
    tables' m headings, interpolated to its frequency."""
    from simbench.scenes.seakeeping import excitation_over_headings

    x = excitation_over_headings(tables, field.omega, part) if field.n_components else \
        np.zeros((0, tables.headings.size, 6), complex)
    return np.ascontiguousarray(np.concatenate([x.real, x.imag], axis=-1))


class CumminsKernel:
    """The per-step force model (module doc) bound to one hull, field and radiation step.

    hull: Hull. field: WaveField. tables: seakeeping.SeakeepingTables of the hull in the
    field's depth (headings evenly spaced over [0, pi]). step: radiation.RadiationStep
    (None: no memory). visc_lin, visc_quad: (6,) damping in B (hydro.viscous_coefficients).
    model: the MjModel (for the layout of MjData.M). added_mass: False leaves A_inf out.
    excitation: 'linear' (the tables' FK + diffraction) or 'diffraction' (the caller adds
    Froude-Krylov and hydrostatics, as the nonlinear pressure option does). hold:
    disturbance.HeadingHold or None, holding yaw0 (rad). windage: wind.Windage or None (the
    wind velocity comes per step in ext's last two columns). propulsion:
    propulsion.Propulsion or None (its params made with the hull and the surge damping it
    replaces: build visc_lin / visc_quad from propulsion.without_surge_damping(config)).
    station: disturbance.StationKeeping or None, holding the origin at start_xy (m, W).
    """

    def __init__(self, hull: Hull, field, tables, step, visc_lin, visc_quad, model,
                 added_mass: bool = True, excitation: str = "linear", hold=None,
                 yaw0: float = 0.0, windage=None, propulsion=None, station=None,
                 start_xy: tuple[float, float] = (0.0, 0.0)) -> None:
        heads = np.asarray(tables.headings, dtype=float)
        step_rad = math.pi / (heads.size - 1) if heads.size > 1 else math.pi
        if not np.allclose(heads, np.arange(heads.size) * step_rad, atol=1e-9):
            raise ValueError("tables.headings must be evenly spaced from 0 to pi rad")
        self.waves = wave_rows(field)
        self.table = excitation_rows(tables, field, "total" if excitation == "linear" else "diffraction")
        if step is None:
            self.ad, self.bd, self.cd = np.zeros((0, 0)), np.zeros((0, 6)), np.zeros((6, 0))
            self.blocks = np.zeros((0, 4), dtype=np.int64)
        else:
            self.ad, self.bd, self.cd = (np.ascontiguousarray(a, dtype=float) for a in (step.ad, step.bd, step.cd))
            self.blocks = np.array([[lo, hi, j, i] for _, i, j, lo, hi in step.blocks],
                                   dtype=np.int64).reshape(-1, 4)
        fpar = np.zeros(F_SIZE)
        fpar[F_GEOMETRY:F_GEOMETRY + 5] = geometry(hull)
        if excitation == "diffraction":
            fpar[F_GEOMETRY + 4] = 0.0  # no closed-form hydrostatics: the caller's pressure has them
        fpar[F_VISC_LIN:F_VISC_LIN + 6], fpar[F_VISC_QUAD:F_VISC_QUAD + 6] = visc_lin, visc_quad
        if added_mass:
            fpar[F_A_INF:F_A_INF + 36] = np.asarray(tables.added_mass_inf, dtype=float).ravel()
        fpar[F_HEADING_STEP] = step_rad
        if hold is not None:
            fpar[F_HOLD:F_HOLD + 4] = hold.kp, hold.kd, yaw0, 1.0
        fpar[F_DT] = model.opt.timestep
        if station is not None:
            fpar[F_MOOR:F_MOOR + 5] = station.kp, station.kd, start_xy[0], start_xy[1], 1.0
        if windage is not None:
            fpar[F_WIND:F_WIND + 7] = windage.coefficients
            fpar[F_WIND + 7] = 1.0
        self.fpar = fpar
        rows = np.repeat(np.arange(model.nv), model.M_rownnz)
        cols = np.asarray(model.M_colind)
        keep = np.flatnonzero((rows < 6) & (cols < 6))  # the free joint's block
        self.ipar = np.ascontiguousarray(np.column_stack([rows[keep], cols[keep], keep]), dtype=np.int64)
        self.state = np.zeros(self.ad.shape[0])
        self.scratch = np.zeros_like(self.state)
        self.dyn = np.zeros(32)
        self.no_ext = np.zeros((0, EXT_COLUMNS))
        self.propulsion = propulsion
        self.prop_par = np.zeros(0) if propulsion is None else np.ascontiguousarray(propulsion.params(hull), float)
        self.prop_state = np.zeros(0) if propulsion is None else propulsion.initial_state()

    def reset(self) -> None:
        """Zero the radiation memory (call before a new run)."""
        self.state[:] = 0.0
        self.dyn[:] = 0.0
        if self.propulsion is not None:
            self.prop_state[:] = self.propulsion.initial_state()

    def add(self, t: float, pos: np.ndarray, xmat: np.ndarray, qvel: np.ndarray,
            mass_matrix: np.ndarray, qfrc: np.ndarray, ext: np.ndarray | None = None) -> None:
        """Add this step's forces to qfrc (6,) and S^T A_inf S to mass_matrix (MjData.M)."""
        generalized_force(t, pos, xmat, qvel, mass_matrix, qfrc, self.fpar, self.ipar, self.waves,
                          self.table, self.ad, self.bd, self.cd, self.blocks, self.state, self.scratch, self.dyn,
                          self.no_ext if ext is None else ext, self.prop_par, self.prop_state)

    def bound(self, pos, xmat, qvel, mass_matrix, qfrc, ext: np.ndarray | None = None):
        """add(t) with everything but the time bound once: the per-step call of a run."""
        args = (self.fpar, self.ipar, self.waves, self.table, self.ad, self.bd, self.cd, self.blocks, self.state,
                self.scratch, self.dyn, self.no_ext if ext is None else ext, self.prop_par,
                self.prop_state)
        kernel = generalized_force

        def call(t: float) -> None:
            kernel(t, pos, xmat, qvel, mass_matrix, qfrc, *args)

        return call
