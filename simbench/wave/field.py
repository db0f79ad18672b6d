"""Linear (Airy) wave field: a sum of sinusoidal components, evaluated in chunks.

Component i has amplitude a_i (m), angular frequency omega_i (rad/s), wavenumber k_i
(rad/m, from the dispersion relation at the field's depth), direction theta_i (rad, the
way it travels in W's x-y plane, from +x towards +y) and phase psi_i (rad):

    eta(x, y, t) = sum_i a_i cos(chi_i),  chi_i = k_i (x cos theta_i + y sin theta_i) - omega_i t + psi_i

Positions are in the world frame W (docs/DESIGN.md, "Frames and units": z up, z = 0 mean
water level), in m; times in s. Below the surface the orbital motion decays with depth as
cosh(k (z + d)) / sinh(k d) (horizontal), sinh(k (z + d)) / sinh(k d) (vertical) and
cosh(k (z + d)) / cosh(k d) (pressure), all exp(k z) in deep water. Above z = 0 the
kinematics are clamped to their z = 0 values (constant extrapolation, no Wheeler stretching).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from simbench.wave.dispersion import G, wavenumber
from simbench.wave.spectra import Spectrum

RHO_WATER = 1000.0  # default water density (kg/m^3)
BAND_BELOW_PEAK = 0.5  # default f_range = (0.5 f_p, 4 f_p): loses < 0.5 % of m0 for these spectra
BAND_ABOVE_PEAK = 4.0
_CHUNK_PAIRS = 2**15  # point-component pairs per chunk: temporaries of ~0.25 MB, cache-resident
_TRIG = {"cos": np.cos, "sin": np.sin}


@dataclass(frozen=True)
class WaveGrid:
    """The surface sampled on a meshgrid, for the renderer to mesh.

    x, y: (n_y, n_x) horizontal coordinates in W (m), meshgrid 'xy' indexing.
    z: (n_y, n_x) elevation eta in W (m).
    normals: (n_y, n_x, 3) unit upward surface normals in W, (-eta_x, -eta_y, 1) normalised.
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    normals: np.ndarray


@dataclass(frozen=True)
class _Term:
    """One group of output columns: sum_i coef[i, j] * trig(chi_i) * decay_i(z)."""

    trig: str  # "cos" or "sin"
    decay: str  # "none", "horizontal", "vertical" or "pressure"
    coef: np.ndarray  # (n_components, n_columns)


def _frozen(values: np.ndarray, name: str) -> np.ndarray:
    """A read-only 1-D float copy; ValueError naming `name` unless finite and at most 1-D."""
    arr = np.array(values, dtype=float)
    if arr.ndim > 1 or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite 1-D array, got {values!r}")
    arr = arr.reshape(-1)
    arr.setflags(write=False)
    return arr


def _positive(name: str, value: float, unit: str, allow_inf: bool = False) -> float:
    value = float(value)
    if not (value > 0 and (allow_inf or math.isfinite(value))):
        raise ValueError(f"{name} must be > 0 {unit}, got {value!r}")
    return value


def _rng(seed: int | np.random.SeedSequence) -> np.random.Generator:
    integer = isinstance(seed, (int, np.integer)) and not isinstance(seed, bool)
    if not (isinstance(seed, np.random.SeedSequence) or (integer and seed >= 0)):
        raise ValueError(f"seed must be an int >= 0 or a numpy.random.SeedSequence, got {seed!r}")
    return np.random.default_rng(seed)


def _count(name: str, value: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be an int >= 1, got {value!r}")
    return int(value)


def _band_edges(spectrum: Spectrum, n: int, f_range: tuple[float, float] | None) -> np.ndarray:
    fp = spectrum.peak_frequency
    lo, hi = f_range if f_range is not None else (BAND_BELOW_PEAK * fp, BAND_ABOVE_PEAK * fp)
    if not (0 < lo < hi < math.inf):
        raise ValueError(f"f_range must be (f_min, f_max) Hz with 0 < f_min < f_max, got {f_range!r}")
    return np.linspace(lo, hi, n + 1)


@dataclass(frozen=True, eq=False)
class WaveField:
    """A linear wave field: amplitude (m), omega (rad/s, > 0), direction (rad), phase (rad).

    depth: water depth (m); None or inf is deep water. rho: water density (kg/m^3).
    wavenumber (rad/m) is derived from omega and depth by the dispersion relation.
    """

    amplitude: np.ndarray
    omega: np.ndarray
    direction: np.ndarray
    phase: np.ndarray
    depth: float | None = None
    rho: float = RHO_WATER
    wavenumber: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("amplitude", "omega", "direction", "phase"):
            object.__setattr__(self, name, _frozen(getattr(self, name), name))
        if any(getattr(self, a).size != self.amplitude.size for a in ("omega", "direction", "phase")):
            raise ValueError("amplitude, omega, direction and phase must have the same length")
        if np.any(self.amplitude < 0):
            raise ValueError("amplitude must be >= 0 m")
        if np.any(self.omega <= 0):
            raise ValueError("omega must be > 0 rad/s")
        depth = math.inf if self.depth is None else self.depth
        object.__setattr__(self, "depth", _positive("depth", depth, "m (or None / inf for deep water)", True))
        object.__setattr__(self, "rho", _positive("rho", self.rho, "kg/m^3"))
        object.__setattr__(self, "wavenumber", _frozen(wavenumber(self.omega, self.depth), "wavenumber"))

    @classmethod
    def from_spectrum(cls, spectrum: Spectrum, n_components: int, seed: int | np.random.SeedSequence,
                      depth: float | None = None, f_range: tuple[float, float] | None = None,
                      rho: float = RHO_WATER) -> WaveField:
        """A random realization of `spectrum` with n_components components.

        The band f_range (Hz; default (0.5, 4) times the peak frequency) is cut into n equal
        bins; component i gets a frequency uniform in bin i, amplitude sqrt(2 E_i) with E_i
        the spectrum's variance in that bin (so sum a_i^2 / 2 = m0 over the band), a direction
        drawn from the spreading D(theta) and a phase uniform in [-pi, pi). The same seed (int
        or SeedSequence, which is not consumed) gives identical components.
        """
        n_components = _count("n_components", n_components)
        edges = _band_edges(spectrum, n_components, f_range)
        rng = _rng(seed)
        f = edges[:-1] + rng.random(n_components) * np.diff(edges)
        phase = rng.uniform(-math.pi, math.pi, n_components)
        direction = spectrum.sample_directions(rng, n_components)
        amplitude = np.sqrt(2.0 * spectrum.band_energy(edges))
        return cls(amplitude, 2.0 * math.pi * f, direction, phase, depth, rho)

    @classmethod
    def sum(cls, *fields: WaveField) -> WaveField:
        """Superpose wave systems (e.g. swell + chop); all must share depth and rho."""
        if not fields:
            raise ValueError("fields must hold at least one WaveField")
        if any(f.depth != fields[0].depth or f.rho != fields[0].rho for f in fields):
            raise ValueError("fields must share the same depth and rho to be superposed")
        parts = [np.concatenate([getattr(f, a) for f in fields])
                 for a in ("amplitude", "omega", "direction", "phase")]
        return cls(*parts, depth=fields[0].depth, rho=fields[0].rho)

    def __add__(self, other: WaveField) -> WaveField:
        if not isinstance(other, WaveField):
            return NotImplemented
        return WaveField.sum(self, other)

    @property
    def n_components(self) -> int:
        """Number of sinusoidal components."""
        return int(self.amplitude.size)

    @property
    def shortest_wavelength(self) -> float:
        """2 pi / max k (m); a surface mesh needs spacing <= this / 15. inf with no components."""
        return 2.0 * math.pi / float(self.wavenumber.max()) if self.n_components else math.inf

    @property
    def significant_height(self) -> float:
        """Significant wave height 4 sqrt(sum a_i^2 / 2) (m) of this realization."""
        return 4.0 * math.sqrt(float(np.sum(self.amplitude**2)) / 2.0)

    def elevation(self, x: np.ndarray, y: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Surface elevation eta (m, W's z) at (x, y) in W (m), time t (s); arrays broadcast."""
        (eta,) = self._evaluate(x, y, t, None, (_Term("cos", "none", self.amplitude[:, None]),))
        return eta[..., 0]

    def slope(self, x: np.ndarray, y: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Surface gradient (d eta / dx, d eta / dy) (dimensionless) at (x, y) in W (m), t (s)."""
        (s,) = self._evaluate(x, y, t, None, (_Term("sin", "none", -self._weights(self.wavenumber)),))
        return s[..., 0], s[..., 1]

    def velocity(self, x: np.ndarray, y: np.ndarray, z: np.ndarray,
                 t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Orbital velocity (u, v, w) in W (m/s) at (x, y, z) in W (m), time t (s).

        z must be >= -depth; for z > 0 the z = 0 value is returned (clamped).
        """
        aw = self.amplitude * self.omega
        terms = (_Term("cos", "horizontal", self._weights(self.omega)),
                 _Term("sin", "vertical", aw[:, None]))
        h, v = self._evaluate(x, y, t, z, terms)
        return h[..., 0], h[..., 1], v[..., 0]

    def acceleration(self, x: np.ndarray, y: np.ndarray, z: np.ndarray,
                     t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Local fluid acceleration d(u, v, w)/dt in W (m/s^2) at (x, y, z) in W (m), t (s).

        The partial time derivative of `velocity` (no convective term); z clamped as there.
        """
        aw2 = self.amplitude * self.omega**2
        terms = (_Term("sin", "horizontal", self._weights(self.omega**2)),
                 _Term("cos", "vertical", -aw2[:, None]))
        h, v = self._evaluate(x, y, t, z, terms)
        return h[..., 0], h[..., 1], v[..., 0]

    def dynamic_pressure(self, x: np.ndarray, y: np.ndarray, z: np.ndarray,
                         t: np.ndarray) -> np.ndarray:
        """Froude-Krylov (incident, linear) dynamic pressure (Pa) at (x, y, z) in W (m), t (s).

        rho g sum_i a_i cos(chi_i) cosh(k_i (z + d)) / cosh(k_i d); hydrostatic part excluded;
        z clamped to <= 0 as in `velocity`.
        """
        coef = (self.rho * G * self.amplitude)[:, None]
        (p,) = self._evaluate(x, y, t, z, (_Term("cos", "pressure", coef),))
        return p[..., 0]

    def grid(self, x_coords: np.ndarray, y_coords: np.ndarray, t: float) -> WaveGrid:
        """Elevation and analytic unit normals on meshgrid(x_coords, y_coords) (m, W) at t (s).

        Separable: exp(i k.x) factors into x and y parts, so the sum is one complex matrix
        product per row chunk, far cheaper than `elevation` on the same points.
        """
        xs, ys = (np.asarray(c, dtype=float) for c in (x_coords, y_coords))
        if xs.ndim != 1 or ys.ndim != 1:
            raise ValueError("x_coords and y_coords must be 1-D arrays of coordinates (m)")
        kx, ky = self._phase_matrix()[:2]
        ex = np.exp(1j * np.outer(kx, xs))  # (n, n_x)
        amp = self.amplitude * np.exp(1j * (self.phase - self.omega * float(t)))
        w = np.stack([amp, 1j * kx * amp, 1j * ky * amp])  # eta, eta_x, eta_y
        rows = max(1, _CHUNK_PAIRS // max(1, 3 * max(xs.size, self.n_components)))
        out = np.empty((3, ys.size, xs.size))
        for lo in range(0, ys.size, rows):
            ey = np.exp(1j * np.outer(ys[lo:lo + rows], ky))  # (rows, n)
            out[:, lo:lo + rows] = ((ey[None] * w[:, None]) @ ex).real
        eta, gx, gy = out
        normals = np.stack([-gx, -gy, np.ones_like(eta)], axis=-1)
        normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
        x_mesh, y_mesh = np.meshgrid(xs, ys)
        return WaveGrid(x_mesh, y_mesh, eta, normals)

    def _weights(self, scale: np.ndarray) -> np.ndarray:
        """(n, 2) columns a_i scale_i cos(theta_i), a_i scale_i sin(theta_i)."""
        a = self.amplitude * scale
        return np.stack([a * np.cos(self.direction), a * np.sin(self.direction)], axis=1)

    def _evaluate(self, x, y, t, z, terms: tuple[_Term, ...]) -> list[np.ndarray]:
        """Sum each term over components at broadcast points, chunked over points."""
        arrays = [np.asarray(a, dtype=float) for a in (x, y, t) + (() if z is None else (z,))]
        shape = np.broadcast_shapes(*(a.shape for a in arrays))
        cols = [np.broadcast_to(a, shape).reshape(-1) for a in arrays]
        if z is not None:
            cols[3] = self._clamped_z(cols[3])
        n_points = cols[0].size
        outs = [np.empty((n_points, term.coef.shape[1])) for term in terms]
        phase_matrix = self._phase_matrix()
        step = max(1, _CHUNK_PAIRS // max(1, self.n_components))
        for lo in range(0, n_points, step):
            chunk = [c[lo:lo + step] for c in cols]
            self._evaluate_chunk(chunk, phase_matrix, terms, [o[lo:lo + step] for o in outs])
        return [o.reshape(shape + o.shape[1:]) for o in outs]

    def _phase_matrix(self) -> np.ndarray:
        """(4, n) matrix M with chi = [x, y, t, 1] @ M."""
        kx = self.wavenumber * np.cos(self.direction)
        ky = self.wavenumber * np.sin(self.direction)
        return np.stack([kx, ky, -self.omega, self.phase])

    def _clamped_z(self, z: np.ndarray) -> np.ndarray:
        if np.any(z < -self.depth):
            raise ValueError(f"z must be >= -depth = {-self.depth} m (the seabed), got min {z.min()}")
        return np.minimum(z, 0.0)

    def _evaluate_chunk(self, chunk: list[np.ndarray], phase_matrix: np.ndarray,
                        terms: tuple[_Term, ...], outs: list[np.ndarray]) -> None:
        points = np.stack([chunk[0], chunk[1], chunk[2], np.ones_like(chunk[0])], axis=1)
        chi = points @ phase_matrix
        names = sorted({term.trig for term in terms})
        trig = {name: _TRIG[name](chi, out=chi if name == names[-1] else None) for name in names}
        for term, out in zip(terms, outs):
            values = trig[term.trig]
            if term.decay != "none":
                values = values * self._decay(chunk[3], term.decay)
            np.matmul(values, term.coef, out=out)

    def _decay(self, z: np.ndarray, kind: str) -> np.ndarray:
        """(points, n) depth factor: horizontal cosh/sinh, vertical sinh/sinh, pressure cosh/cosh.

        Written with exponentials that stay finite for any k d (deep water: exp(k z)).
        """
        k = self.wavenumber
        near = np.exp(np.outer(z, k))
        if math.isinf(self.depth):
            return near
        far = np.exp(-np.outer(z + 2.0 * self.depth, k))
        if kind == "horizontal":
            return (near + far) / -np.expm1(-2.0 * k * self.depth)
        if kind == "vertical":
            return (near - far) / -np.expm1(-2.0 * k * self.depth)
        return (near + far) / (1.0 + np.exp(-2.0 * k * self.depth))
