"""A boat under way: surge resistance, twin-thruster propulsion, speed and heading control,
and the pool guidance that keeps USV-G between the walls.

Frames (docs/DESIGN.md, "Frames and units"): W (z up, z = 0 mean water level), B (x forward, y
left, z up, origin at the waterplane centre at rest; the centre of gravity is on the B z axis).
SI units: m, s, kg, N, N m, rad.

The paper's USV-G runs at "13.51 cm/s in our experiments"; its pool is 6.5 m long and
Table III gives a yaw range of 2.96 deg (harbor, "sea") and 8.55 deg (pool), so the boat held
its heading and did not turn round in the pool.

Pieces:
- ``SurgeResistance``: the calm-water resistance R(u) of the box hull (ITTC-57 friction with
  a form factor plus a residual pressure term; the law and its table are in its docstring).
- ``Pool``: the 6.5 m x 3 m pool, centred at the start, long axis along the start heading.
- ``Propulsion``: the setpoints, the controllers and the guidance; ``Propulsion.params(hull)``
  flattens them (and the resistance) into the float64 array the per-step kernel reads.
- ``propulsion_wrench(params, state, t, dt, x, y, yaw, u, v, r, out)``: the per-step kernel,
  scalar float arithmetic (``math`` only), compiled with numba when numba is installed (the
  ``fast`` extra), the same Python otherwise.
- ``without_surge_damping(config)``: the HydroConfig whose surge damping is zeroed, which the
  integrator must use while the kernel applies R(u) (``Propulsion.apply_resistance``).

Actuators: two fixed thrusters, one per side at y = +-thruster_half_spacing_m (0.2 m: the
demihull centrelines of a catamaran 0.52 m wide; the box stand-in has no demihulls), at the
stern x = -L/2 and z = propeller_z_m (-0.04 m: a small propeller just under a 6.5 cm draft;
the paper gives no drawing), thrust along +x_B, each limited to +-thrust_limit_n / 2 (forward
and astern alike). Their sum X drives surge; their difference makes the yaw moment
N = b (T_right - T_left) (differential thrust, no rudder: it steers at zero speed too).
Force along x_B acts on no lever arm in x, so the stern position does not enter the
moments: the thrust line below the origin gives the pitch moment M_y = z_p X (bow up for
z_p < 0; about the centre of gravity, 5 cm above the origin, the arm is 9 cm, which the
rigid-body dynamics supply since the wrench is given about the B origin as hydro.py's is).

Controllers (gains from ``Propulsion.gains``):
- surge: an acceleration-limited reference u_ref (ramp at accel_mps2 to the setpoint), the
  feed-forward (m + A11) du_ref/dt + R(u_ref), and a PI on u_ref - u placed for a critically
  damped loop of natural frequency speed_omega_rad_s (1 rad/s): kp = 2 w (m + A11) - dR/du,
  ki = w^2 (m + A11); anti-windup by conditional integration (the integrator holds while the
  thrust is saturated in the error's direction) and a clamp |ki I| <= thrust_limit_n.
- heading: PID on the wrapped yaw error with yaw-rate feedback (rate, not the error's
  derivative: no kick at setpoint changes), pole placement after Fossen (2011, Handbook of
  Marine Craft Hydrodynamics and Motion Control, ch. 12.2: kp = J w^2, kd = 2 zeta w J - d,
  ki = kp w / 10), J = Izz + A66 (2.18 + 0.17 kg m^2, A66 at infinite frequency, capytaine,
  usv_g_seakeeping.json), d the linear yaw damping of HydroConfig.planar_linear (0.1 N m s/rad);
  w = 1.25 rad/s (0.2 Hz, the natural frequency of the HeadingHold it replaces: apply one
  or the other, not both), zeta = 0.8; closed-loop -3 dB bandwidth of psi / psi_d 1.19 rad/s.
  Same anti-windup, clamp |ki I| <= N_max / 2, and the integrator runs only within
  HEADING_INTEGRATION_BAND of the setpoint. The yaw moment takes priority: the surge thrust
  is limited to thrust_limit_n - |N| / b so neither thruster exceeds its limit.

Guidance (``Propulsion.guidance``):
- 'straight': hold the line through start_xy along heading_rad (line-of-sight steering,
  psi_d = heading - atan(e / lookahead_m), e the cross-track offset, left positive; with
  lookahead_m = inf a pure heading hold).
- 'shuttle' (for the pool): run along the pool's long axis; before the hull's end gets
  within clearance_m of a wall (allowing the stopping distance u^2 / (2 accel) and the speed
  loop's lag 2 u / w), go astern at the same speed, keeping the heading (line-of-sight steering
  mirrored astern): the yaw stays within a few degrees, as Table III's pool row has it. At
  13.51 cm/s the hull reverses 1.89 m either side of the centre, every 33 s.
- 'turn': the hull turns 180 deg (starting TURN_ADVANCE_S x speed before its end would be
  within clearance_m of the wall) and runs back ahead along the same line; the speed command is scaled by
  max(cos(heading error), 0), so it nearly pivots on its thrusters. The heading reverses, so
  Table III's yaw statistics do not apply, and each turn swings the hull ~0.6 m off the line
  (reference simulation at 13.51 cm/s): keep the pool >= 3 m wide.
The pool walls are not forces: guidance alone keeps the hull inside (tests/scenes/
test_propulsion.py checks 150 s of each mode against a drifting side force).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from simbench.scenes.hull import Hull
from simbench.scenes.hydro import HydroConfig

from simbench.scenes.jit import AVAILABLE, njit  # numba (the `fast` extra) or plain Python

GUIDANCES = ("straight", "shuttle", "turn")
HEADING_INTEGRATION_BAND = 0.25
"""The heading integrator runs only while |yaw error| < this (rad, 14 deg): through a large
transient (a 180 deg turn) it would wind up and the heading would overshoot by ~10 deg."""
TURN_ADVANCE_S = 4.0
"""'turn' guidance: the U-turn's advance along the pool, as time at the approach speed (s):
about 3 s in the reference simulation (tests/scenes/test_propulsion.py), 4 s kept."""
ITTC_NU = 1.0034e-6
"""Kinematic viscosity of fresh water at 20 deg C (m^2/s), ITTC 7.5-02-01-03 (2011)."""

# --- params layout (float64, index by index; units in brackets) -------------------------
R_HALF_RHO_S = 0   # 0.5 rho S, S the wetted surface L W + 2 (L + W) T [kg/m]
R_L_OVER_NU = 1    # L / nu: Re = |u| L / nu [s/m]
R_FORM = 2         # form factor 1 + k [-]
R_RESIDUAL = 3     # 0.5 rho C_R W T, the residual term's u|u| coefficient [kg/m]
R_U_LIN = 4        # speed below which friction is continued linearly to zero [m/s]
R_DEPTH = 5        # z of the resistance's line of action, the wetted-surface centroid [m, B]
N_RESISTANCE = 6
P_SPEED = 6        # speed setpoint [m/s], 0 = thrusters give no net force
P_ACCEL = 7        # reference-speed ramp rate [m/s^2]
P_MASS = 8         # surge mass m + A11 of the feed-forward [kg]
P_KP_U = 9         # speed proportional gain [N s/m]
P_KI_U = 10        # speed integral gain [N/m]
P_THRUST_LIMIT = 11  # total thrust limit; each thruster +- half of it [N]
P_THRUST_Z = 12    # propeller depth z_p [m, B]
P_HALF_SPACING = 13  # thruster y offset b (thrusters at y = +-b) [m]
P_HEADING = 14     # path heading / heading setpoint [rad, W, from +x about +z]
P_KP_PSI = 15      # heading proportional gain [N m/rad]
P_KD_PSI = 16      # yaw-rate gain [N m s/rad]
P_KI_PSI = 17      # heading integral gain [N m/(rad s)]
P_GUIDANCE = 18    # 0 straight, 1 shuttle, 2 turn
P_X0 = 19          # path origin and pool centre x [m, W]
P_Y0 = 20          # path origin and pool centre y [m, W]
P_LOOKAHEAD = 21   # line-of-sight lookahead [m], inf = no cross-track steering
P_REVERSE_AT = 22  # along-track distance from the centre where the run reverses [m], inf = never
P_APPLY_R = 23     # 1: out[0] is thrust - R(u) (zero the hull's surge damping); 0: thrust only
N_PARAMS = 24

# --- state layout (float64) ---------------------------------------------------------------
S_INT_U = 0        # integral of the speed error [m]
S_INT_PSI = 1      # integral of the heading error [rad s]
S_U_REF = 2        # reference speed [m/s]
S_LEG = 3          # +1 ahead along the path axis, -1 back (astern in 'shuttle', turned in 'turn')
S_THRUST = 4       # last total thrust X [N] (diagnostic)
S_LEFT = 5         # last left thruster (y = +b) thrust [N] (diagnostic)
S_RIGHT = 6        # last right thruster (y = -b) thrust [N] (diagnostic)
S_PSI_REF = 7      # last heading setpoint [rad, W] (diagnostic)
N_STATE = 8


def _in_range(name: str, value, lo: float, hi: float, unit: str, lo_open: bool = False,
              allow_inf: bool = False) -> float:
    """value as float, or a one-line ValueError naming the field and the allowed range."""
    value = float(value)
    ok = (lo < value if lo_open else lo <= value) and value <= hi
    if not (ok and (math.isfinite(value) or allow_inf)):
        bracket = "(" if lo_open else "["
        raise ValueError(f"{name} must be in {bracket}{lo:g}, {hi:g}] {unit}, got {value!r}")
    return value


# --- resistance -------------------------------------------------------------------------

@dataclass(frozen=True)
class SurgeResistance:
    """Calm-water resistance R(u) (N, along -x_B) of the box hull at forward speed u (m/s).

        R(u) = sign(u) [0.5 rho S u^2 (1 + k) C_F(Re) + 0.5 rho C_R (W T) u^2]
        C_F = 0.075 / (log10 Re - 2)^2  (ITTC-57 model-ship correlation line), Re = |u| L / nu

    - S = L W + 2 (L + W) T = 0.6006 m^2, the wetted surface of the box at rest;
    - form_factor 1 + k = 1.45: viscous form drag of a full, bluff hull; the order that
      Molland, Turnock & Hudson (Ship Resistance and Propulsion, 2011, the NPL catamaran
      series) report for slender catamarans with hull interference (1 + beta k ~ 1.4-1.6).
      The box (block coefficient 1) lies outside every form-factor regression, so this is
      an assumption, not a derived value;
    - residual_cd C_R = 0.2 on the transverse section W T: wave-making and the blunt ends'
      pressure drag. It is the project's existing surge drag coefficient
      (HydroConfig.drag_coefficients[0]), moved here: at Froude numbers u / sqrt(g L) <= 0.14
      (u <= 0.4 m/s) wave-making is negligible and a constant coefficient is the usual low-Fn
      form; above Fn ~ 0.3 (u ~ 0.85 m/s) wave resistance grows faster than u^2 and this
      law underestimates it;
    - below re_min (5e4, u = 0.061 m/s) ITTC-57 is outside its range (and singular at
      Re = 100): friction is continued linearly in u to zero (slope 0.27 N s/m), so R is
      continuous, odd, monotone, and has a finite slope at u = 0;
    - nu: kinematic viscosity (m^2/s), fresh water at 20 deg C (ITTC 2011).

    Calibration: at the paper's 13.51 cm/s (Re = 1.10e5, Fn = 0.048) R = 0.126 N
    (friction 0.064 N incl. form factor, residual 0.062 N), so that is the thrust that holds
    the paper's speed. The project's old surge damping (1 u + 3.38 u|u|) gave 0.197 N there.

    The law is the hull's whole surge resistance: where it is applied (the kernel, with
    ``Propulsion.apply_resistance``), the hull's own surge damping entries must be zeroed:
    HydroConfig.planar_linear[0] (1 N s/m) and HydroConfig.drag_coefficients[0] (0.2), i.e.
    viscous_coefficients' linear[0] and quadratic[0] (``without_surge_damping``).

    Total resistance of the USV-G box (fresh water, defaults):

        u (m/s)   R (N)     u (m/s)   R (N)
        0.00      0.0000    0.40      0.964
        0.05      0.0222    0.50      1.471
        0.10      0.0723    0.60      2.080
        0.1351    0.1261    0.70      2.790
        0.20      0.262     0.80      3.599
        0.30      0.560     0.90      4.507
                            1.00      5.514
    """

    form_factor: float = 1.45
    residual_cd: float = 0.2
    nu: float = ITTC_NU
    re_min: float = 5.0e4

    def __post_init__(self) -> None:
        _in_range("form_factor", self.form_factor, 1.0, 3.0, "(1 + k)")
        _in_range("residual_cd", self.residual_cd, 0.0, 2.0, "(C_R on W T)")
        _in_range("nu", self.nu, 1e-7, 1e-5, "m^2/s")
        _in_range("re_min", self.re_min, 1e3, 1e6, "(Reynolds number)")

    def block(self, hull: Hull) -> np.ndarray:
        """The resistance entries params[0:6] (see R_* in this module) for ``hull``."""
        lx, ly, t = hull.length_m, hull.width_m, hull.draft_m
        bottom, sides = lx * ly, 2.0 * (lx + ly) * t
        wetted = bottom + sides
        depth = -(bottom * t + sides * 0.5 * t) / wetted
        return np.array([0.5 * hull.rho * wetted, lx / self.nu, self.form_factor,
                         0.5 * hull.rho * self.residual_cd * ly * t, self.re_min * self.nu / lx,
                         depth])

    def force(self, hull: Hull, u) -> np.ndarray:
        """R(u) (N, opposing u) at speeds u (m/s, scalar or array), the kernel's own arithmetic."""
        block = self.block(hull)
        speeds = np.asarray(u, dtype=float)
        return np.array([surge_resistance(block, s) for s in speeds.ravel()]).reshape(speeds.shape)

    def slope(self, hull: Hull, u: float, du: float = 1e-4) -> float:
        """dR/du (N s/m) at u (m/s), a central difference."""
        lo, hi = self.force(hull, [u - du, u + du])
        return float((hi - lo) / (2.0 * du))


def without_surge_damping(config: HydroConfig) -> HydroConfig:
    """``config`` with the surge damping entries zeroed (planar_linear[0], drag_coefficients[0]):
    the hull model to use while the propulsion kernel applies the whole resistance R(u)."""
    planar = (0.0,) + tuple(config.planar_linear[1:])
    drag = (0.0,) + tuple(config.drag_coefficients[1:])
    return dataclasses.replace(config, planar_linear=planar, drag_coefficients=drag)


# --- pool -------------------------------------------------------------------------------

@dataclass(frozen=True)
class Pool:
    """A rectangular pool: length_m along the path heading (6.5 m, the paper's pool), width_m
    across it (3 m: the paper gives no width), centred at the run's start (Propulsion.start_xy)."""

    length_m: float = 6.5
    width_m: float = 3.0

    def __post_init__(self) -> None:
        _in_range("length_m", self.length_m, 0.0, 1000.0, "m", lo_open=True)
        _in_range("width_m", self.width_m, 0.0, 1000.0, "m", lo_open=True)

    def clearance(self, hull: Hull, x, y, yaw, centre_xy=(0.0, 0.0), axis_rad: float = 0.0) -> np.ndarray:
        """Least distance (m) from the hull's four waterline corners to the walls for body
        origins (x, y) (m, W) and headings yaw (rad), scalars or arrays; < 0 where a corner is
        outside. The pool is centred at centre_xy (m, W), its length along axis_rad (rad, W)."""
        x, y, yaw = (np.asarray(a, dtype=float) for a in (x, y, yaw))
        ca, sa = math.cos(axis_rad), math.sin(axis_rad)
        rel = yaw - axis_rad
        c, s = np.cos(rel), np.sin(rel)
        dx, dy = x - centre_xy[0], y - centre_xy[1]
        along, across = dx * ca + dy * sa, -dx * sa + dy * ca
        half_l, half_w = 0.5 * hull.length_m, 0.5 * hull.width_m
        reach_along = half_l * np.abs(c) + half_w * np.abs(s)
        reach_across = half_l * np.abs(s) + half_w * np.abs(c)
        return np.minimum(0.5 * self.length_m - (np.abs(along) + reach_along),
                          0.5 * self.width_m - (np.abs(across) + reach_across))


# --- controller -------------------------------------------------------------------------

@dataclass(frozen=True)
class Gains:
    """Controller gains and their design numbers.

    kp_u (N s/m), ki_u (N/m): speed PI. kp_psi (N m/rad), kd_psi (N m s/rad), ki_psi
    (N m/(rad s)): heading PID with yaw-rate feedback. surge_mass (kg) and yaw_inertia
    (kg m^2): the design values m + A11 and Izz + A66. max_yaw_moment: b x thrust limit (N m).
    heading_bandwidth_rad_s: the -3 dB frequency of the closed heading loop psi / psi_d.
    reverse_at_m: along-track distance from the pool centre where the run reverses (m; inf
    without a pool).
    """

    kp_u: float
    ki_u: float
    kp_psi: float
    kd_psi: float
    ki_psi: float
    surge_mass: float
    yaw_inertia: float
    max_yaw_moment: float
    heading_bandwidth_rad_s: float
    reverse_at_m: float


@dataclass(frozen=True)
class Propulsion:
    """Speed and heading setpoints, controllers, actuators and guidance (see the module doc).

    speed_mps: forward speed setpoint in [0, 1] m/s (0.1351, the paper's); 0 makes the
        thrusters give no net force (heading hold stays on, as a pure couple).
    heading_rad: heading setpoint and path direction (rad, W). start_xy: a point of the path
        and the pool's centre (m, W): the body origin at the start.
    guidance: 'straight', 'shuttle' or 'turn' (the last two need ``pool``).
    lookahead_m: line-of-sight lookahead (m, > 0; inf: heading hold only, no cross-track).
    clearance_m: least gap kept between the hull's ends and the pool walls (m).
    accel_mps2: reference-speed ramp rate (m/s^2). speed_omega_rad_s: speed-loop natural
        frequency (rad/s, critically damped). heading_omega_rad_s, heading_damping: heading
        loop natural frequency (rad/s) and damping ratio.
    thrust_limit_n: total thrust limit (N), each thruster +- half. propeller_z_m: thrust line
        height (m, B, below the waterline). thruster_half_spacing_m: thrusters at y = +-this (m).
    added_surge_kg, added_yaw_kgm2: design added mass A11 (kg) and inertia A66 (kg m^2), at
        infinite frequency (capytaine, usv_g_seakeeping.json: 1.74 kg, 0.171 kg m^2).
    resistance: the hull's R(u), in the feed-forward and (apply_resistance) in the wrench.
    apply_resistance: True: the kernel's force is thrust - R(u) and the hull model must run
        ``without_surge_damping``; False: thrust only, the hull's own surge damping stays.
    """

    speed_mps: float = 0.1351
    heading_rad: float = 0.0
    start_xy: tuple[float, float] = (0.0, 0.0)
    guidance: str = "straight"
    pool: Pool | None = None
    lookahead_m: float = 2.0
    clearance_m: float = 0.5
    accel_mps2: float = 0.05
    speed_omega_rad_s: float = 1.0
    heading_omega_rad_s: float = 1.25
    heading_damping: float = 0.8
    thrust_limit_n: float = 10.0
    propeller_z_m: float = -0.04
    thruster_half_spacing_m: float = 0.2
    added_surge_kg: float = 1.7
    added_yaw_kgm2: float = 0.17
    resistance: SurgeResistance = field(default_factory=SurgeResistance)
    apply_resistance: bool = True

    def __post_init__(self) -> None:
        _in_range("speed_mps", self.speed_mps, 0.0, 1.0, "m/s")
        _in_range("heading_rad", self.heading_rad, -2 * math.pi, 2 * math.pi, "rad")
        if len(self.start_xy) != 2:
            raise ValueError(f"start_xy must be 2 values (x, y) in m, got {self.start_xy!r}")
        for v in self.start_xy:
            _in_range("start_xy", v, -1e6, 1e6, "m")
        if self.guidance not in GUIDANCES:
            raise ValueError(f"guidance must be one of {', '.join(GUIDANCES)}, got {self.guidance!r}")
        if self.guidance != "straight" and not isinstance(self.pool, Pool):
            raise ValueError(f"pool must be a Pool when guidance is {self.guidance!r}, got {self.pool!r}")
        _in_range("lookahead_m", self.lookahead_m, 0.0, math.inf, "m", lo_open=True, allow_inf=True)
        _in_range("clearance_m", self.clearance_m, 0.0, 10.0, "m")
        _in_range("accel_mps2", self.accel_mps2, 0.0, 1.0, "m/s^2", lo_open=True)
        _in_range("speed_omega_rad_s", self.speed_omega_rad_s, 0.0, 10.0, "rad/s", lo_open=True)
        _in_range("heading_omega_rad_s", self.heading_omega_rad_s, 0.0, 10.0, "rad/s", lo_open=True)
        _in_range("heading_damping", self.heading_damping, 0.0, 2.0, "", lo_open=True)
        _in_range("thrust_limit_n", self.thrust_limit_n, 0.0, 100.0, "N", lo_open=True)
        _in_range("propeller_z_m", self.propeller_z_m, -0.5, 0.0, "m")
        _in_range("thruster_half_spacing_m", self.thruster_half_spacing_m, 0.0, 1.0, "m", lo_open=True)
        _in_range("added_surge_kg", self.added_surge_kg, 0.0, 100.0, "kg")
        _in_range("added_yaw_kgm2", self.added_yaw_kgm2, 0.0, 10.0, "kg m^2")
        if not isinstance(self.resistance, SurgeResistance):
            raise ValueError(f"resistance must be a SurgeResistance, got {self.resistance!r}")

    # --- design --------------------------------------------------------------------------
    def gains(self, hull: Hull, config: HydroConfig | None = None) -> Gains:
        """The controller gains for ``hull`` (yaw damping from ``config``, default HydroConfig())."""
        config = HydroConfig() if config is None else config
        if self.thruster_half_spacing_m > 0.5 * hull.width_m:
            raise ValueError(f"thruster_half_spacing_m must be in (0, {0.5 * hull.width_m:g}] m "
                             f"(half the hull width), got {self.thruster_half_spacing_m!r}")
        mass = hull.mass + self.added_surge_kg
        w = self.speed_omega_rad_s
        kp_u = max(2.0 * w * mass - self.resistance.slope(hull, self.speed_mps), 0.0)
        inertia = float(hull.inertia[2]) + self.added_yaw_kgm2
        wn, zeta, d = self.heading_omega_rad_s, self.heading_damping, float(config.planar_linear[2])
        kp_psi = inertia * wn * wn
        kd_psi = max(2.0 * zeta * wn * inertia - d, 0.0)
        ki_psi = kp_psi * wn / 10.0
        bandwidth = heading_bandwidth(inertia, d, kp_psi, kd_psi, ki_psi)
        return Gains(kp_u, w * w * mass, kp_psi, kd_psi, ki_psi, mass, inertia,
                     self.thruster_half_spacing_m * self.thrust_limit_n, bandwidth,
                     self._reverse_at(hull))

    def stopping_distance(self) -> float:
        """Along-track distance (m) the shuttle needs to stop: the ramp's u^2 / (2 a) and the
        speed loop's lag 2 / w at the setpoint (u w = 2 time constants of a critically damped loop)."""
        u = self.speed_mps
        return u * u / (2.0 * self.accel_mps2) + 2.0 * u / self.speed_omega_rad_s

    def _reverse_at(self, hull: Hull) -> float:
        if self.guidance == "straight":
            return math.inf
        half = 0.5 * self.pool.length_m - 0.5 * hull.length_m - self.clearance_m
        stop = self.stopping_distance() if self.guidance == "shuttle" else TURN_ADVANCE_S * self.speed_mps
        if half - stop <= 0.0:
            raise ValueError(f"pool.length_m must exceed {2 * (0.5 * hull.length_m + self.clearance_m + stop):.3g} m "
                             f"for speed_mps = {self.speed_mps:g} m/s and accel_mps2 = {self.accel_mps2:g} m/s^2, "
                             f"got {self.pool.length_m!r}")
        return half - stop

    def params(self, hull: Hull, config: HydroConfig | None = None) -> np.ndarray:
        """The kernel's float64 parameter array (N_PARAMS,), laid out as the module's R_* / P_*."""
        g = self.gains(hull, config)
        p = np.zeros(N_PARAMS)
        p[:N_RESISTANCE] = self.resistance.block(hull)
        p[P_SPEED], p[P_ACCEL], p[P_MASS] = self.speed_mps, self.accel_mps2, g.surge_mass
        p[P_KP_U], p[P_KI_U], p[P_THRUST_LIMIT] = g.kp_u, g.ki_u, self.thrust_limit_n
        p[P_THRUST_Z], p[P_HALF_SPACING] = self.propeller_z_m, self.thruster_half_spacing_m
        p[P_HEADING], p[P_KP_PSI], p[P_KD_PSI], p[P_KI_PSI] = self.heading_rad, g.kp_psi, g.kd_psi, g.ki_psi
        p[P_GUIDANCE] = GUIDANCES.index(self.guidance)
        p[P_X0], p[P_Y0] = self.start_xy
        p[P_LOOKAHEAD], p[P_REVERSE_AT] = self.lookahead_m, g.reverse_at_m
        p[P_APPLY_R] = 1.0 if self.apply_resistance else 0.0
        return p

    def initial_state(self) -> np.ndarray:
        """A fresh kernel state (N_STATE,): integrators and reference speed 0, leg +1 (ahead)."""
        s = np.zeros(N_STATE)
        s[S_LEG], s[S_PSI_REF] = 1.0, self.heading_rad
        return s


def heading_bandwidth(inertia: float, damping: float, kp: float, kd: float, ki: float) -> float:
    """-3 dB frequency (rad/s) of psi / psi_d = (kp s + ki) / (J s^3 + (d + kd) s^2 + kp s + ki)
    (yaw-rate feedback, so the setpoint passes through kp and ki only), by bisection."""
    def gain(w: float) -> float:
        s = 1j * w
        return abs((kp * s + ki) / (inertia * s**3 + (damping + kd) * s**2 + kp * s + ki))

    lo, hi = 1e-4, 1e3
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if gain(mid) > 1.0 / math.sqrt(2.0) else (lo, mid)
    return math.sqrt(lo * hi)


# --- per-step kernel (scalar float arithmetic, numba-compilable) ------------------------

@njit(cache=True)
def friction_coefficient(re):
    """ITTC-57 line C_F = 0.075 / (log10 Re - 2)^2 (-), for Re > 100."""
    d = math.log10(re) - 2.0
    return 0.075 / (d * d)


@njit(cache=True)
def surge_resistance(p, u):
    """R(u) (N, positive for u > 0, acting along -x_B) from params p (R_* entries) at surge
    speed through the water u (m/s)."""
    a = abs(u)
    u_lin = p[R_U_LIN]
    if a < u_lin:
        friction = p[R_HALF_RHO_S] * friction_coefficient(u_lin * p[R_L_OVER_NU]) * u_lin * a
    else:
        friction = p[R_HALF_RHO_S] * friction_coefficient(a * p[R_L_OVER_NU]) * a * a
    total = p[R_FORM] * friction + p[R_RESIDUAL] * a * a
    return total if u >= 0.0 else -total


@njit(cache=True)
def _clip(value, lo, hi):
    return lo if value < lo else (hi if value > hi else value)


@njit(cache=True)
def _wrap(angle):
    """angle wrapped to [-pi, pi] (rad)."""
    return math.atan2(math.sin(angle), math.cos(angle))


@njit(cache=True)
def _guidance(p, s, x, y):
    """(speed command (m/s, B x), heading setpoint (rad, W)) at body origin (x, y) (m, W);
    updates the leg s[S_LEG] at the reversal points."""
    psi0, speed, mode = p[P_HEADING], p[P_SPEED], p[P_GUIDANCE]
    c, sn = math.cos(psi0), math.sin(psi0)
    dx, dy = x - p[P_X0], y - p[P_Y0]
    along, cross = dx * c + dy * sn, -dx * sn + dy * c
    leg = s[S_LEG]
    if mode != 0.0:
        rev = p[P_REVERSE_AT]
        if leg > 0.0 and along > rev:
            leg = -1.0
        elif leg < 0.0 and along < -rev:
            leg = 1.0
        s[S_LEG] = leg
    steer = math.atan(cross / p[P_LOOKAHEAD])
    if mode == 1.0:  # shuttle: astern on the way back, same heading
        return leg * speed, psi0 - leg * steer
    if mode == 2.0 and leg < 0.0:  # turn: ahead on the way back, heading reversed
        return speed, _wrap(psi0 + math.pi + steer)
    return speed, psi0 - steer


@njit(cache=True)
def _heading_moment(p, s, yaw, r, psi_d, n_max, dt):
    """Yaw moment (N m, B z) of the PID with yaw-rate feedback, within +-n_max; advances the
    heading integrator (only within HEADING_INTEGRATION_BAND of the setpoint and while the
    moment is not saturated in the error's direction; clamp |ki I| <= n_max / 2)."""
    e = _wrap(yaw - psi_d)
    ki = p[P_KI_PSI]
    n_free = -(p[P_KP_PSI] * e + p[P_KD_PSI] * r + ki * s[S_INT_PSI])
    n = _clip(n_free, -n_max, n_max)
    if abs(e) < HEADING_INTEGRATION_BAND and (n == n_free or e * (n_free - n) > 0.0):
        s[S_INT_PSI] += e * dt
    if ki > 0.0:
        bound = 0.5 * n_max / ki
        s[S_INT_PSI] = _clip(s[S_INT_PSI], -bound, bound)
    return n


@njit(cache=True)
def _surge_thrust(p, s, u, u_cmd, x_max, dt):
    """Total thrust X (N) within +-x_max: ramped reference, feed-forward (m + A11) a_ref +
    R(u_ref), PI on u_ref - u (conditional integration, clamp |ki I| <= thrust limit).
    Zero, with the integrator reset, when the speed setpoint is 0."""
    if p[P_SPEED] == 0.0:
        s[S_INT_U], s[S_U_REF] = 0.0, 0.0
        return 0.0
    step = p[P_ACCEL] * dt
    gap = u_cmd - s[S_U_REF]
    accel = 0.0
    if gap > step:
        s[S_U_REF] += step
        accel = p[P_ACCEL]
    elif gap < -step:
        s[S_U_REF] -= step
        accel = -p[P_ACCEL]
    else:
        s[S_U_REF] = u_cmd
    e = s[S_U_REF] - u
    ki = p[P_KI_U]
    ff = p[P_MASS] * accel + surge_resistance(p, s[S_U_REF])
    x_free = ff + p[P_KP_U] * e + ki * s[S_INT_U]
    thrust = _clip(x_free, -x_max, x_max)
    if thrust == x_free or e * (x_free - thrust) < 0.0:
        s[S_INT_U] += e * dt
    if ki > 0.0:
        bound = p[P_THRUST_LIMIT] / ki
        s[S_INT_U] = _clip(s[S_INT_U], -bound, bound)
    return thrust


@njit(cache=True)
def propulsion_wrench(params, state, t, dt, x, y, yaw, u, v, r, out):
    """One control step: the propulsion wrench in B into out (6,).

    params: ``Propulsion.params(hull)``. state: (N_STATE,) float64, ``Propulsion.initial_state()``,
    updated in place (integrators, reference speed, leg, diagnostics). t: time (s; unused,
    kept for time-scheduled setpoints). dt: step (s). x, y: body origin (m, W). yaw: heading
    (rad, W). u, v: surge and sway velocity through the water (m/s, B). r: yaw rate (rad/s, B z).

    out: force (N) and moment about the B origin (N m), both in B: out[0] = X (- R(u) when
    params[P_APPLY_R]), out[4] = z_p X (+ the resistance's -z_R R), out[5] = the yaw moment
    b (T_right - T_left); out[1], out[2], out[3] = 0.
    """
    u_cmd, psi_d = _guidance(params, state, x, y)
    if params[P_GUIDANCE] == 2.0:  # 'turn': slow down while the heading is far off (the U-turn)
        u_cmd *= max(math.cos(_wrap(yaw - psi_d)), 0.0)
    b, limit = params[P_HALF_SPACING], params[P_THRUST_LIMIT]
    n = _heading_moment(params, state, yaw, r, psi_d, b * limit, dt)
    thrust = _surge_thrust(params, state, u, u_cmd, limit - abs(n) / b, dt)
    state[S_THRUST], state[S_PSI_REF] = thrust, psi_d
    state[S_LEFT], state[S_RIGHT] = 0.5 * thrust - 0.5 * n / b, 0.5 * thrust + 0.5 * n / b
    force, pitch = thrust, params[P_THRUST_Z] * thrust
    if params[P_APPLY_R] != 0.0:
        drag = surge_resistance(params, u)
        force -= drag
        pitch -= params[R_DEPTH] * drag
    out[0], out[1], out[2] = force, 0.0, 0.0
    out[3], out[4], out[5] = 0.0, pitch, n
