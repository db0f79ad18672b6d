"""Hull geometry and hydrostatics of a wall-sided box hull (USV-G, paper Table I), pure numpy.

Body frame B (docs/DESIGN.md, "Frames and units"): x forward, y left, z up, origin at the centre
of the waterplane at rest; the keel is at z = -draft, the deck at z = height - draft. SI units.

The hull is a box of length x width x height floating at `draft` in water of density rho:
its mass is the displaced mass rho L W T (27.716 kg for USV-G). Its mass is distributed as
a uniform solid box of the outer dimensions unless `cog_height_m` moves the centre of
gravity (the inertia is then still the uniform box's, taken about the centre of gravity).
A box is a stand-in for the real catamaran-like USV-G, whose hull lines the paper does not
give; Table I gives only L, W, H and the draft.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from simbench.wave import G, RHO_WATER

DOF_NAMES = ("heave", "roll", "pitch")


def _positive(name: str, value: float, unit: str) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0 {unit}, got {value!r}")
    return value


@dataclass(frozen=True)
class Patches:
    """Flat surface patches of the hull in B.

    centroids: (n, 3) patch centres (m, B). normals: (n, 3) unit outward normals (B).
    areas: (n,) patch areas (m^2).
    """

    centroids: np.ndarray
    normals: np.ndarray
    areas: np.ndarray


@dataclass(frozen=True)
class Strips:
    """Vertical side strips from the keel to the deck, wetted from the keel up.

    keel_points: (n, 3) strip centre at the keel (m, B). normals: (n, 3) unit outward
    normals (B, horizontal). widths: (n,) strip widths (m). length: strip length, the hull
    height (m). Order: left side (+y), right side (-y), bow (+x), stern (-x).
    """

    keel_points: np.ndarray
    normals: np.ndarray
    widths: np.ndarray
    length: float


@dataclass(frozen=True)
class Hull:
    """A box hull floating at its design draft (defaults: USV-G, paper Table I).

    length_m, width_m, height_m: outer dimensions (m). draft_m: depth of the keel below the
    water at rest (m, < height). rho: water density (kg/m^3), fresh water by default.
    g: gravity (m/s^2). cog_height_m: centre of gravity above the keel (m); None is the
    uniform box's height / 2.
    """

    length_m: float = 0.82
    width_m: float = 0.52
    height_m: float = 0.23
    draft_m: float = 0.065
    rho: float = RHO_WATER
    g: float = G
    cog_height_m: float | None = None
    _cog: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name, unit in (("length_m", "m"), ("width_m", "m"), ("height_m", "m"),
                           ("draft_m", "m"), ("rho", "kg/m^3"), ("g", "m/s^2")):
            object.__setattr__(self, name, _positive(name, getattr(self, name), unit))
        if self.draft_m >= self.height_m:
            raise ValueError(f"draft_m must be < height_m = {self.height_m} m, got {self.draft_m}")
        cog = 0.5 * self.height_m if self.cog_height_m is None else float(self.cog_height_m)
        if not 0.0 <= cog <= self.height_m:
            raise ValueError(f"cog_height_m must be in [0, height_m = {self.height_m}] m, got {cog}")
        object.__setattr__(self, "_cog", cog)

    # --- mass properties -------------------------------------------------------------
    @property
    def displaced_volume(self) -> float:
        """Volume below the waterline at rest, L W T (m^3)."""
        return self.length_m * self.width_m * self.draft_m

    @property
    def mass(self) -> float:
        """Mass (kg): the displaced mass rho L W T, so the hull floats at its draft."""
        return self.rho * self.displaced_volume

    @property
    def center_of_gravity(self) -> np.ndarray:
        """Centre of gravity (m, B): on the centreline, cog height above the keel."""
        return np.array([0.0, 0.0, self._cog - self.draft_m])

    @property
    def center_of_buoyancy(self) -> np.ndarray:
        """Centre of buoyancy at rest (m, B): the centroid of the wetted box."""
        return np.array([0.0, 0.0, -0.5 * self.draft_m])

    @property
    def inertia(self) -> np.ndarray:
        """Principal moments (Ixx, Iyy, Izz) (kg m^2) of a uniform box of this mass, about
        the CoG, B axes."""
        lx, ly, lz = self.length_m, self.width_m, self.height_m
        return self.mass / 12.0 * np.array([ly**2 + lz**2, lx**2 + lz**2, lx**2 + ly**2])

    # --- hydrostatics ----------------------------------------------------------------
    @property
    def waterplane_area(self) -> float:
        """Waterplane area A_wp = L W (m^2)."""
        return self.length_m * self.width_m

    @property
    def waterplane_moments(self) -> tuple[float, float]:
        """Second moments of the waterplane (m^4): about x (roll), L W^3 / 12; about y (pitch), W L^3 / 12."""
        lx, ly = self.length_m, self.width_m
        return lx * ly**3 / 12.0, ly * lx**3 / 12.0

    @property
    def metacentric_heights(self) -> tuple[float, float]:
        """(GM_roll, GM_pitch) (m): KB + BM - KG with BM = I_wp / V (wall-sided, small angles)."""
        zb, zg, v = self.center_of_buoyancy[2], self.center_of_gravity[2], self.displaced_volume
        i_roll, i_pitch = self.waterplane_moments
        return zb + i_roll / v - zg, zb + i_pitch / v - zg

    @property
    def stiffness(self) -> np.ndarray:
        """Hydrostatic stiffness (C33 N/m, C44 N m/rad, C55 N m/rad): rho g A_wp and rho g V GM."""
        weight = self.rho * self.g
        gm_roll, gm_pitch = self.metacentric_heights
        v = self.displaced_volume
        return weight * np.array([self.waterplane_area, v * gm_roll, v * gm_pitch])

    @property
    def rigid_inertia(self) -> np.ndarray:
        """(mass kg, Ixx kg m^2, Iyy kg m^2): the rigid-body inertia of heave, roll and pitch."""
        ixx, iyy, _ = self.inertia
        return np.array([self.mass, ixx, iyy])

    def natural_periods(self, added: np.ndarray = (0.0, 0.0, 0.0)) -> np.ndarray:
        """Undamped natural periods T = 2 pi sqrt((M + A) / C) (s) of heave, roll, pitch.

        added: added mass (kg) and added roll / pitch inertia (kg m^2), in that order.
        """
        added = np.asarray(added, dtype=float)
        if added.shape != (3,) or np.any(added < 0):
            raise ValueError(f"added must be 3 values >= 0 (kg, kg m^2, kg m^2), got {added!r}")
        return 2.0 * np.pi * np.sqrt((self.rigid_inertia + added) / self.stiffness)

    def still_water_wrench(self, z0: float, rz: tuple[float, float, float]) -> list[float] | None:
        """Hydrostatic wrench in still water, exactly, while the waterline stays on the side walls.

        z0: body origin height (m, W). rz: world z components of the body axes (row 3 of the
        world-from-body rotation). Returns [force (N), moment about the origin (N m)] in B, the
        buoyancy rho g V through the centroid of the submerged volume; None when the water
        plane cuts the keel or the deck (then integrate the pressure instead).
        """
        rz0, rz1, rz2 = rz
        if rz2 <= 0.0:
            return None
        lx, ly, t = self.length_m, self.width_m, self.draft_m
        centre = (rz2 * t - z0) / rz2  # wet height above the keel at the bottom's centre (m)
        a, b = rz0 / rz2, rz1 / rz2  # the wet height falls by a per m of x, b per m of y
        spread = 0.5 * (abs(a) * lx + abs(b) * ly)
        if centre - spread < 0.0 or centre + spread > self.height_m:
            return None
        area, ix, iy = lx * ly, ly * lx**3 / 12.0, lx * ly**3 / 12.0
        volume = area * centre
        mx, my = -a * ix, -b * iy  # first moments of the wet volume in x and y (m^4)
        mz = 0.5 * (area * centre**2 + a * a * ix + b * b * iy) - t * volume
        weight = self.rho * self.g
        force = [weight * volume * rz0, weight * volume * rz1, weight * volume * rz2]
        first = (weight * mx, weight * my, weight * mz)  # buoyancy moment = first moments x rz
        return force + [first[1] * rz2 - first[2] * rz1, first[2] * rz0 - first[0] * rz2,
                        first[0] * rz1 - first[1] * rz0]

    # --- surface discretisation ------------------------------------------------------
    def grid(self, nx: int, ny: int) -> tuple[np.ndarray, np.ndarray]:
        """Cell centres along x (nx,) and y (ny,) (m, B) of an nx x ny grid on the bottom."""
        for name, n in (("nx", nx), ("ny", ny)):
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
                raise ValueError(f"{name} must be an int >= 1, got {n!r}")
        du, dv = self.length_m / nx, self.width_m / ny
        u = (np.arange(nx) + 0.5) * du - 0.5 * self.length_m
        return u, (np.arange(ny) + 0.5) * dv - 0.5 * self.width_m

    def bottom_patches(self, nx: int, ny: int) -> Patches:
        """nx x ny bottom patches at z = -draft (B), x-major order, normals -z."""
        u, v = self.grid(nx, ny)
        uu, vv = (a.ravel() for a in np.meshgrid(u, v, indexing="ij"))
        centroids = np.column_stack([uu, vv, np.full(uu.size, -self.draft_m)])
        normals = np.tile([0.0, 0.0, -1.0], (uu.size, 1))
        areas = np.full(uu.size, self.waterplane_area / (nx * ny))
        return Patches(centroids, normals, areas)

    def side_strips(self, nx: int, ny: int) -> Strips:
        """2 nx + 2 ny vertical strips on the sides (left, right, bow, stern),
        one per bottom-grid column along each side."""
        u, v = self.grid(nx, ny)
        half_l, half_w, keel = 0.5 * self.length_m, 0.5 * self.width_m, -self.draft_m
        sides = ((u, half_w, (0, 1)), (u, -half_w, (0, -1)), (v, half_l, (1, 0)), (v, -half_l, (-1, 0)))
        points, normals, widths = [], [], []
        for coords, offset, (nx_dir, ny_dir) in sides:
            along_x = nx_dir == 0
            xy = np.column_stack([coords, np.full(coords.size, offset)] if along_x
                                 else [np.full(coords.size, offset), coords])
            points.append(np.column_stack([xy, np.full(coords.size, keel)]))
            normals.append(np.tile([nx_dir, ny_dir, 0.0], (coords.size, 1)))
            widths.append(np.full(coords.size, (self.length_m / nx) if along_x else (self.width_m / ny)))
        return Strips(np.vstack(points), np.vstack(normals).astype(float), np.concatenate(widths),
                      self.height_m)

    def patches(self, nx: int, ny: int) -> Patches:
        """Bottom patches and the side strips' wetted parts at rest, as flat patches (B).

        The side patches span keel to waterline (the wetted side at rest); the force kernel
        clips the strips at the local wave elevation instead.
        """
        bottom, strips = self.bottom_patches(nx, ny), self.side_strips(nx, ny)
        side_centres = strips.keel_points + [0.0, 0.0, 0.5 * self.draft_m]
        return Patches(np.vstack([bottom.centroids, side_centres]),
                       np.vstack([bottom.normals, strips.normals]),
                       np.concatenate([bottom.areas, strips.widths * self.draft_m]))
