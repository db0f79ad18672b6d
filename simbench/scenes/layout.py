"""Obstacle layouts: what stands in the water in front of the camera (numpy only).

Frame: world W (docs/DESIGN.md, "Frames and units"): z up, z = 0 the mean water level, x forward,
y left; the origin is the camera's foot (the water surface straight below it at rest). SI units.

Shapes (`Obstacle.kind`), all with a yaw about W's z axis through `center`:
- 'box': `size` = full extents (sx, sy, sz); flat top at center z + sz / 2.
- 'rock', 'stone': ellipsoid with radii `size`, plus a small radial bump that leaves its top
  and bottom poles in place (render.meshes), so `top_z` / `bottom_z` are exact. A 'stone' is
  the paper's dry surface stone (Obj_7); a 'rock' lies under water.
- 'pillar': vertical closed cylinder, `size` = (radius, radius, height), `center` at the
  middle of its height.

Seeds (docs/DESIGN.md, "Seeds and determinism"): an int >= 0 or a numpy SeedSequence, never
consumed; children are derived per purpose (placement, albedo, texture seeds), so the same seed
gives the same layout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from simbench.plugins import Registry

KINDS = ("rock", "box", "pillar", "stone")
"""Allowed `Obstacle.kind` values."""

ROCK_BUMP = 0.05
"""Largest radial displacement of rock and stone meshes, as a fraction of the radius."""

BOX_TOP_M = 0.06
"""Side of a benchmark box's square top (m): the paper's sample points, enlarged to be seen."""

_GAP_M = 0.03  # minimum horizontal clearance between random obstacles (m)
_EPS_M = 1e-9  # tolerance on "above the seabed" (m)


def _vector(name: str, value, positive: bool = False) -> tuple[float, float, float]:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)) or (positive and np.any(arr <= 0)):
        what = "three finite values > 0 m" if positive else "three finite values (m)"
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return tuple(float(v) for v in arr)


def _albedo(name: str, value: float) -> float:
    value = float(value)
    if not 0.0 < value <= 1.0:
        raise ValueError(f"{name} must be in (0, 1], got {value!r}")
    return value


def _seed_int(name: str, value: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"{name} must be an int >= 0, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class Obstacle:
    """One obstacle. center (m, W), size (m, see module doc), yaw (rad about W's z),
    albedo (diffuse reflectance in (0, 1], multiplies the texture), texture_seed (int >= 0,
    for render.textures.albedo_texture), obj_id (>= 1; 0 is "no object" in id images)."""

    obj_id: int
    kind: str
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw: float = 0.0
    albedo: float = 0.5
    texture_seed: int = 0

    def __post_init__(self) -> None:
        if isinstance(self.obj_id, bool) or not isinstance(self.obj_id, (int, np.integer)) \
                or self.obj_id < 1:
            raise ValueError(f"obj_id must be an int >= 1 (0 means none), got {self.obj_id!r}")
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {self.kind!r}")
        object.__setattr__(self, "obj_id", int(self.obj_id))
        object.__setattr__(self, "center", _vector("center", self.center))
        object.__setattr__(self, "size", _vector("size", self.size, positive=True))
        if self.kind == "pillar" and self.size[0] != self.size[1]:
            raise ValueError("size of a pillar must be (radius, radius, height) m, "
                             f"got {self.size!r}")
        if not math.isfinite(float(self.yaw)):
            raise ValueError(f"yaw must be finite (rad), got {self.yaw!r}")
        object.__setattr__(self, "yaw", float(self.yaw))
        object.__setattr__(self, "albedo", _albedo("albedo", self.albedo))
        object.__setattr__(self, "texture_seed", _seed_int("texture_seed", self.texture_seed))

    @property
    def half_height(self) -> float:
        """Half the vertical extent (m)."""
        return self.size[2] if self.kind in ("rock", "stone") else self.size[2] / 2.0

    @property
    def top_z(self) -> float:
        """Highest point, W's z (m)."""
        return self.center[2] + self.half_height

    @property
    def bottom_z(self) -> float:
        """Lowest point, W's z (m)."""
        return self.center[2] - self.half_height

    @property
    def footprint_radius(self) -> float:
        """Radius (m) of a vertical cylinder about `center` that holds the whole shape."""
        sx, sy, _ = self.size
        if self.kind == "box":
            return math.hypot(sx, sy) / 2.0
        if self.kind == "pillar":
            return sx
        return max(sx, sy) * (1.0 + ROCK_BUMP)

    @property
    def crosses_surface(self) -> bool:
        """True when the mean water level z = 0 cuts it (bottom below, top above)."""
        return self.bottom_z < 0.0 < self.top_z

    @property
    def underwater(self) -> bool:
        """True when its top is below z = 0."""
        return self.top_z < 0.0

    @property
    def dry(self) -> bool:
        """True when its bottom is above z = 0."""
        return self.bottom_z > 0.0


def overlap(a: Obstacle, b: Obstacle, gap: float = 0.0) -> bool:
    """True when the footprint cylinders of a and b come closer than gap (m) horizontally."""
    dist = math.hypot(a.center[0] - b.center[0], a.center[1] - b.center[1])
    return dist < a.footprint_radius + b.footprint_radius + gap


@dataclass(frozen=True)
class Layout:
    """A scene: a flat seabed at z = -seabed_depth (m, positive down) over extent
    (x_min, x_max, y_min, y_max) (m, W), its albedo and texture seed, and the obstacles."""

    name: str
    seabed_depth: float
    obstacles: tuple[Obstacle, ...]
    seabed_albedo: float = 0.5
    seabed_texture_seed: int = 0
    extent: tuple[float, float, float, float] = (-0.5, 4.5, -3.25, 3.25)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty str, got {self.name!r}")
        depth = float(self.seabed_depth)
        if not (depth > 0 and math.isfinite(depth)):
            raise ValueError(f"seabed_depth must be a finite value > 0 m, "
                             f"got {self.seabed_depth!r}")
        object.__setattr__(self, "seabed_depth", depth)
        object.__setattr__(self, "seabed_albedo", _albedo("seabed_albedo", self.seabed_albedo))
        object.__setattr__(self, "seabed_texture_seed",
                           _seed_int("seabed_texture_seed", self.seabed_texture_seed))
        object.__setattr__(self, "extent", self._checked_extent())
        object.__setattr__(self, "obstacles", self._checked_obstacles())

    def _checked_extent(self) -> tuple[float, float, float, float]:
        ext = np.asarray(self.extent, dtype=float)
        ordered = ext.shape == (4,) and ext[0] < ext[1] and ext[2] < ext[3]
        if not (ordered and np.all(np.isfinite(ext))):
            raise ValueError("extent must be (x_min, x_max, y_min, y_max) m with x_min < x_max "
                             f"and y_min < y_max, got {self.extent!r}")
        return tuple(float(v) for v in ext)

    def _checked_obstacles(self) -> tuple[Obstacle, ...]:
        obstacles = tuple(self.obstacles)
        if not all(isinstance(ob, Obstacle) for ob in obstacles):
            raise ValueError("obstacles must be a tuple of Obstacle")
        ids = [ob.obj_id for ob in obstacles]
        if len(set(ids)) != len(ids):
            raise ValueError(f"obstacles must have unique obj_id values >= 1, got {ids}")
        x0, x1, y0, y1 = self.extent
        for ob in obstacles:
            if ob.bottom_z < -self.seabed_depth - _EPS_M:
                raise ValueError(f"obstacles must lie above the seabed (bottom_z >= "
                                 f"{-self.seabed_depth} m): obj_id {ob.obj_id} has {ob.bottom_z}")
            if not (x0 <= ob.center[0] <= x1 and y0 <= ob.center[1] <= y1):
                raise ValueError(f"obstacles must stand inside extent {self.extent}: "
                                 f"obj_id {ob.obj_id} is at {ob.center}")
        return obstacles

    def obstacle(self, obj_id: int) -> Obstacle:
        """The obstacle with this id; ValueError naming obj_id if there is none."""
        for ob in self.obstacles:
            if ob.obj_id == obj_id:
                return ob
        ids = [o.obj_id for o in self.obstacles]
        raise ValueError(f"obj_id must be one of {ids}, got {obj_id!r}")

    def true_level_depth(self, obj_id: int) -> float:
        """Depth of the obstacle's top below z = 0 (m, positive down; negative = above water)."""
        return -self.obstacle(obj_id).top_z


# ----------------------------------------------------------------------------- constructors


def _seed_sequence(seed: int | np.random.SeedSequence) -> np.random.SeedSequence:
    if isinstance(seed, np.random.SeedSequence):
        return seed
    return np.random.SeedSequence(_seed_int("seed", seed))


def _children(seed, purpose: int) -> np.random.Generator:
    """A generator for one purpose, derived from seed without consuming it."""
    ss = _seed_sequence(seed)
    child = np.random.SeedSequence(ss.entropy, spawn_key=ss.spawn_key + (purpose,))
    return np.random.default_rng(child)


def _appearance(seed, n: int) -> tuple[np.ndarray, np.ndarray, float, int]:
    """(albedos (n,), texture seeds (n,), seabed albedo, seabed texture seed), seeded."""
    rng = _children(seed, 1)
    albedo = rng.uniform(0.35, 0.8, n + 1)
    tex = rng.integers(0, 2**31 - 1, n + 1)
    return albedo[:n], tex[:n], float(albedo[n]), int(tex[n])


def _on_seabed_box(obj_id, xy, top_z, seabed_depth, side, yaw, albedo, tex) -> Obstacle:
    """A box whose top is at top_z (m, W) reaching down to the seabed."""
    bottom = -seabed_depth
    return Obstacle(obj_id, "box", (xy[0], xy[1], (top_z + bottom) / 2.0),
                    (side[0], side[1], top_z - bottom), yaw, albedo, tex)


def _extent_around(obstacles, base: tuple[float, float, float, float], margin: float = 1.0):
    """base grown to hold every obstacle centre plus margin (m)."""
    xs = [o.center[0] for o in obstacles] or [base[0]]
    ys = [o.center[1] for o in obstacles] or [base[2]]
    return (min(base[0], min(xs) - margin), max(base[1], max(xs) + margin),
            min(base[2], min(ys) - margin), max(base[3], max(ys) + margin))


def benchmark_layout(depths_m, ranges_m, bearings_rad, seabed_depth: float = 0.45,
                     seed: int | np.random.SeedSequence = 0, top_size: float = BOX_TOP_M) -> Layout:
    """Table II's sample points: one flat-topped box per benchmark (ids 1..N in order).

    depths_m: true depth of each box's top (m, positive down; < seabed_depth).
    ranges_m: horizontal range from the origin (the camera's foot) to the top's centre (m).
    bearings_rad: azimuth from +x towards +y (rad); the three broadcast together.
    Each box has a square top of side top_size (m, default BOX_TOP_M), faces the camera (yaw = bearing) and stands on the
    seabed at z = -seabed_depth. The seed sets only albedos and texture seeds.
    """
    depth, rng_m, bearing = (np.atleast_1d(a).astype(float) for a in
                             np.broadcast_arrays(depths_m, ranges_m, bearings_rad))
    if not top_size > 0:
        raise ValueError(f"top_size must be > 0 m, got {top_size}")
    if np.any(depth >= seabed_depth):
        raise ValueError(f"depths_m must be < seabed_depth = {seabed_depth} m, "
                         f"got {depth.tolist()}")
    albedo, tex, sea_albedo, sea_tex = _appearance(seed, depth.size)
    boxes = tuple(
        _on_seabed_box(i + 1, (r * math.cos(b), r * math.sin(b)), -d, seabed_depth,
                       (top_size, top_size), b, a, int(s))
        for i, (d, r, b, a, s) in enumerate(zip(depth, rng_m, bearing, albedo, tex)))
    extent = _extent_around(boxes, (-0.5, 3.0, -1.5, 1.5))
    return Layout("benchmark", seabed_depth, boxes, sea_albedo, sea_tex, extent)


THRESHOLD_RANGES_M = (0.5, 0.65, 0.8)
THRESHOLD_BEARINGS_DEG = (-30.0, -10.0, 10.0)
"""Bearings of the threshold tops (deg, + left): off the left image edge, where a matcher
searching 128 px of disparity finds no match at low resolutions."""


def threshold_depths(deadzone_max_m: float, safe_min_m: float, seed: int = 0, per_level: int = 3,
                     margin_m: float = 0.03, gap_m: float = 0.002) -> np.ndarray:
    """Top depths (m) that straddle the two risk thresholds: ``per_level`` each just inside
    DEADZONE (depth in [deadzone_max - margin, deadzone_max - gap]), strictly between
    (SEMISAFE) and just inside SAFE ([safe_min + gap, safe_min + margin]), seeded, shuffled.
    deadzone_max_m: the largest depth still graded DEADZONE; safe_min_m: the smallest SAFE."""
    if not 0 < deadzone_max_m + 2 * gap_m < safe_min_m:
        raise ValueError(f"need 0 < deadzone_max_m < safe_min_m, got {deadzone_max_m}, {safe_min_m}")
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x7E5]))
    levels = [(max(deadzone_max_m - margin_m, 0.01), deadzone_max_m - gap_m),
              (deadzone_max_m + gap_m, safe_min_m - gap_m),
              (safe_min_m + gap_m, safe_min_m + margin_m)]
    depths = np.concatenate([rng.uniform(lo, hi, per_level) for lo, hi in levels])
    return depths[rng.permutation(depths.size)]


def threshold_layout(deadzone_max_m: float, safe_min_m: float, seed: int = 0, per_level: int = 3,
                     seabed_depth: float = 0.45, top_size: float = 0.1) -> Layout:
    """Flat-topped boxes whose true top depths straddle the risk thresholds
    (``threshold_depths``), on a grid of THRESHOLD_RANGES_M x THRESHOLD_BEARINGS_DEG (each
    further 9 tops on the same grid 0.45 m farther out); ids 1..N in grid order."""
    depths = threshold_depths(deadzone_max_m, safe_min_m, seed, per_level)
    cells = [(r, b) for r in THRESHOLD_RANGES_M for b in THRESHOLD_BEARINGS_DEG]
    ranges = np.array([cells[k % 9][0] + 0.45 * (k // 9) for k in range(depths.size)])
    bearings = np.radians([cells[k % 9][1] for k in range(depths.size)])
    lay = benchmark_layout(depths, ranges, bearings, seabed_depth=seabed_depth, seed=seed,
                           top_size=top_size)
    return Layout("thresholds", lay.seabed_depth, lay.obstacles, lay.seabed_albedo,
                  lay.seabed_texture_seed, lay.extent)


FAMILY_KINDS = ("box", "rock", "pillar", "debris")
"""What a procedural family (``family_layout``) draws: boxes and rocks with tops straddling
the risk thresholds, pillars that pierce the surface, low debris on the seabed."""
FAMILY_RANGES_M = (0.45, 1.2)
"""Horizontal ranges of a family's underwater obstacles from the camera's foot (m): where a
D435i a few cm above the water sees tops through it (the paper's Table II: 0.42-0.83 m).
Farther, the stereo depth of a top fails in calm water too (measured with ``multirow`` on
this family: median error +107 % at 1.2-1.6 m at 424 x 240, +20 % at 848 x 480), and a
verdict there grades the matcher, not the depth correction."""
FAMILY_PILLAR_RANGES_M = (0.5, 2.5)
"""Pillars stand out of the water, seen farther: out to the paper's scan range (m)."""
FAMILY_BEARINGS_DEG = (-35.0, 12.0)
"""Bearings of a family's obstacles (deg, + left): inside the field a matcher searching 128 px
of disparity matches at 424 x 240 (its left 128 columns, beyond about +20 deg, see nothing in
the right image; the right image edge is at -43.5 deg)."""
FAMILY_GAP_M = 0.06
"""Least horizontal clearance between a family's obstacles (m): a stereo matcher's window
bridges narrower gaps, merging neighbours into one cluster."""


FAMILY_MARGIN_M = 0.02
"""How far from a risk threshold a family's straddling tops lie at most (m)."""


def family_depths(deadzone_max_m: float, safe_min_m: float, seed: int = 0, per_level: int = 3,
                  margin_m: float = FAMILY_MARGIN_M, gap_m: float = 0.002) -> np.ndarray:
    """Top depths (m) straddling both risk thresholds closely: ``per_level`` just inside
    DEADZONE ([deadzone_max - margin, deadzone_max - gap]), ``per_level`` SEMISAFE, each
    within ``margin_m`` of one threshold or the other (a fair coin), and ``per_level`` just
    inside SAFE ([safe_min + gap, safe_min + margin]); seeded, shuffled. Every top is where a
    depth error of a few percent changes its level: a verdict over them has power against
    small biases (a top mid-band tells nothing)."""
    if not 0 < deadzone_max_m + 2 * gap_m < safe_min_m:
        raise ValueError(f"need 0 < deadzone_max_m < safe_min_m, got {deadzone_max_m}, {safe_min_m}")
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0xFA3]))
    half = (safe_min_m - deadzone_max_m) / 2
    m_in = min(margin_m, half)
    dead = rng.uniform(max(deadzone_max_m - margin_m, 0.01), deadzone_max_m - gap_m, per_level)
    lower = rng.uniform(deadzone_max_m + gap_m, deadzone_max_m + m_in, per_level)
    upper = rng.uniform(safe_min_m - m_in, safe_min_m - gap_m, per_level)
    semi = np.where(rng.uniform(size=per_level) < 0.5, lower, upper)
    safe = rng.uniform(safe_min_m + gap_m, safe_min_m + margin_m, per_level)
    depths = np.concatenate([dead, semi, safe])
    return depths[rng.permutation(depths.size)]


def _family_obstacle(kind: str, obj_id: int, rng: np.random.Generator, top_depth: float,
                     seabed: float, xy, albedo: float, tex: int) -> Obstacle:
    """One family obstacle at plan position ``xy`` (m, W). box: a 5-10 cm top at
    ``top_depth``, any yaw, on the seabed; rock: an ellipsoid resting on the seabed with its
    pole at ``top_depth``, 0.8-1.2 times as wide as high (radii at most 6 cm); pillar:
    radius 3-6 cm from the seabed to 5-30 cm above the water; debris: a 5-12 cm flat box or
    rock 2-6 cm high on the seabed."""
    yaw = float(rng.uniform(-math.pi, math.pi))
    if kind == "box":
        side = rng.uniform(0.05, 0.10, 2)
        return _on_seabed_box(obj_id, xy, -top_depth, seabed, side, yaw, albedo, tex)
    if kind == "rock":
        rz = (seabed - top_depth) / 2.0
        r = np.minimum(rz * rng.uniform(0.8, 1.2, 2), 0.06)
        return Obstacle(obj_id, "rock", (xy[0], xy[1], -seabed + rz), (r[0], r[1], rz), yaw, albedo, tex)
    if kind == "pillar":
        radius, top = rng.uniform(0.03, 0.06), rng.uniform(0.05, 0.3)
        return Obstacle(obj_id, "pillar", (xy[0], xy[1], (top - seabed) / 2.0),
                        (radius, radius, top + seabed), 0.0, albedo, tex)
    if kind == "debris":
        height, side = rng.uniform(0.02, 0.06), rng.uniform(0.05, 0.12, 2)
        if rng.uniform() < 0.5:
            return _on_seabed_box(obj_id, xy, -seabed + height, seabed, side, yaw, albedo, tex)
        return Obstacle(obj_id, "rock", (xy[0], xy[1], -seabed + height / 2.0),
                        (side[0] / 2.0, side[1] / 2.0, height / 2.0), yaw, albedo, tex)
    raise ValueError(f"kind: must be one of {', '.join(FAMILY_KINDS)}, got {kind!r}")


def family_layout(deadzone_max_m: float, safe_min_m: float, seed: int | np.random.SeedSequence = 0,
                  per_level: int = 3, seabed_depth: float = 0.45, pillars: int = 1, debris: int = 1,
                  ranges_m: tuple[float, float] = FAMILY_RANGES_M,
                  bearings_deg: tuple[float, float] = FAMILY_BEARINGS_DEG,
                  gap_m: float = FAMILY_GAP_M) -> Layout:
    """A seeded member of the procedural scenario family (FAMILY_KINDS): 3 x ``per_level``
    boxes and rocks (a fair coin each) whose tops straddle the two risk thresholds
    (``family_depths``: as many truly DEADZONE, SEMISAFE and SAFE, all within 2 cm of a
    threshold), ``pillars`` pillars
    piercing the surface (truly DEADZONE) and ``debris`` low debris (truly SAFE), placed
    uniformly over the ``ranges_m`` x ``bearings_deg`` sector at least ``gap_m`` apart
    (m, deg; + left). ``kinds()`` of the result names each id's family kind. Ids 1..N:
    the straddling tops first, then pillars, then debris."""
    if not 0 < ranges_m[0] < ranges_m[1] or not bearings_deg[0] < bearings_deg[1]:
        raise ValueError(f"need 0 < ranges_m[0] < ranges_m[1] and bearings_deg[0] < bearings_deg[1], "
                         f"got {ranges_m}, {bearings_deg}")
    ss = _seed_sequence(seed)
    rng = _children(ss, 4)
    depths = family_depths(deadzone_max_m, safe_min_m, int(rng.integers(2**31)), per_level)
    kinds = [("box", "rock")[int(rng.integers(2))] for _ in depths] + ["pillar"] * pillars + \
        ["debris"] * debris
    tops = list(depths) + [0.0] * (pillars + debris)
    albedo, tex, sea_albedo, sea_tex = _appearance(ss, len(kinds))
    lo, hi = np.radians(bearings_deg)
    for _ in range(100):  # a draw that paints itself into a corner starts over
        placed: list[Obstacle] = []
        for i, (kind, top) in enumerate(zip(kinds, tops)):
            reach = ranges_m
            if kind == "pillar":
                reach = (ranges_m[0], max(ranges_m[1], FAMILY_PILLAR_RANGES_M[1]))
            for _ in range(200):
                r, b = rng.uniform(*reach), rng.uniform(lo, hi)
                ob = _family_obstacle(kind, i + 1, rng, float(top), seabed_depth,
                                      (r * math.cos(b), r * math.sin(b)), float(albedo[i]), int(tex[i]))
                if not any(overlap(ob, other, gap_m) for other in placed):
                    placed.append(ob)
                    break
            else:
                break
        if len(placed) == len(kinds):
            break
    else:
        raise ValueError(f"family_layout: cannot place {len(kinds)} obstacles {gap_m} m apart in "
                         f"ranges {ranges_m} m x bearings {bearings_deg} deg; use fewer")
    extent = _extent_around(placed, (-0.5, 3.0, -1.5, 1.5))
    return Layout("family", seabed_depth, tuple(placed), sea_albedo, sea_tex, extent)


def family_kinds(layout: Layout) -> dict[int, str]:
    """{id: family kind} of a ``family_layout``: 'pillar' if it pierces the surface, 'debris'
    if its top lies within 6 cm of the seabed, else its shape ('box' or 'rock')."""
    out = {}
    for o in layout.obstacles:
        if o.crosses_surface:
            out[o.obj_id] = "pillar"
        elif o.top_z + layout.seabed_depth <= 0.06 + 1e-9:
            out[o.obj_id] = "debris"
        else:
            out[o.obj_id] = o.kind
    return out


def fig11_layout(seed: int | np.random.SeedSequence = 0) -> Layout:
    """A scene like the paper's Fig. 11 in the 0.4 m deep pool (ids as in the paper).

    The seed sets only albedos and texture seeds; positions are fixed.
    """
    a, s, sea_a, sea_s = _appearance(seed, 7)
    sea = 0.40  # pool depth (Section V-A)
    obstacles = (
        # Obj_1: Fig. 11's enlarged underwater box, benchmark depth 21 cm (Table II, V-D risk case).
        _on_seabed_box(1, (0.70, 0.10), -0.21, sea, (0.10, 0.10), 0.0, a[0], int(s[0])),
        # Obj_2: supporting pillar, underwater and above-water parts (beside Obj_1 in the inset).
        Obstacle(2, "pillar", (0.90, 0.40, (0.20 - sea) / 2), (0.04, 0.04, 0.20 + sea),
                 0.0, a[1], int(s[1])),
        # Obj_3: underwater obstacle, shallow (top 10 cm), near and to the right.
        _on_seabed_box(3, (0.45, -0.25), -0.10, sea, (0.08, 0.08), 0.3, a[2], int(s[2])),
        # Obj_4: underwater rock on the seabed, top 30 cm deep.
        Obstacle(4, "rock", (1.00, -0.05, -sea + 0.05), (0.09, 0.07, 0.05), 0.5, a[3], int(s[3])),
        # Obj_5: second supporting pillar, crossing the surface, far left.
        Obstacle(5, "pillar", (1.40, 0.60, (0.25 - sea) / 2), (0.05, 0.05, 0.25 + sea),
                 0.0, a[4], int(s[4])),
        # Obj_6: underwater rock on the seabed, top 20 cm deep, far.
        Obstacle(6, "rock", (1.20, 0.25, -sea + 0.10), (0.12, 0.10, 0.10), -0.4, a[5], int(s[5])),
        # Obj_7: the dry surface stone, ~1.1 m ahead to the right, seen only by the purple scan.
        Obstacle(7, "stone", (1.10, -0.45, 0.06), (0.08, 0.06, 0.05), 0.2, a[6], int(s[6])),
    )
    return Layout("fig11", sea, obstacles, sea_a, sea_s, (-0.5, 4.5, -3.25, 3.25))


# ----------------------------------------------------------------------- random placements


def _random_shape(kind: str, rng: np.random.Generator, sea: float) -> tuple[float, tuple]:
    """(center z, size) of one random obstacle of `kind` (m, W) in water sea m deep."""
    if kind == "box":  # top 6-35 cm deep, standing on the seabed
        top = -rng.uniform(0.06, min(0.35, sea - 0.05))
        side = rng.uniform(0.05, 0.15, 2)
        return (top - sea) / 2.0, (side[0], side[1], top + sea)
    if kind == "rock":  # resting on the seabed
        rz = rng.uniform(0.04, min(0.2, (sea - 0.06) / 2.0))
        r = rz * rng.uniform(0.9, 1.6, 2)
        return -sea + rz, (r[0], r[1], rz)
    if kind == "pillar":  # seabed to 5-30 cm above the water
        radius, top = rng.uniform(0.03, 0.06), rng.uniform(0.05, 0.3)
        return (top - sea) / 2.0, (radius, radius, top + sea)
    r = rng.uniform(0.04, 0.10, 3)  # dry stone, bottom 5-30 mm above the water
    return rng.uniform(0.005, 0.03) + r[2], tuple(r)


def _place(kind, obj_id, rng, sea, placed, albedo, tex) -> Obstacle:
    """One obstacle of `kind` 0.3-2.5 m ahead, +-1 m lateral, clear of `placed` (m, W)."""
    z, size = _random_shape(kind, rng, sea)
    yaw = rng.uniform(-math.pi, math.pi)
    r = Obstacle(obj_id, kind, (0.0, 0.0, z), size, yaw, albedo, tex).footprint_radius
    for _ in range(1000):
        xy = rng.uniform((0.3 + r, -1.0 + r), (2.5 - r, 1.0 - r))
        ob = Obstacle(obj_id, kind, (xy[0], xy[1], z), size, yaw, albedo, tex)
        if not any(overlap(ob, other, _GAP_M) for other in placed):
            return ob
    raise RuntimeError(f"could not place obstacle {obj_id} ({kind}) without overlap")


def _random_layout(name: str, sea: float, extent, seed, purpose: int) -> Layout:
    """A handful of obstacles (1-2 of each kind), placed at random without overlap."""
    rng = _children(seed, purpose)
    kinds = [k for k in KINDS for _ in range(int(rng.integers(1, 3)))]
    kinds = [kinds[i] for i in rng.permutation(len(kinds))]
    albedo, tex, sea_albedo, sea_tex = _appearance(seed, len(kinds))
    placed: list[Obstacle] = []
    for i, kind in enumerate(kinds):
        placed.append(_place(kind, i + 1, rng, sea, placed, albedo[i], int(tex[i])))
    return Layout(name, sea, tuple(placed), sea_albedo, sea_tex, extent)


def pool_layout(seed: int | np.random.SeedSequence = 0) -> Layout:
    """Random obstacles in the 0.40 m deep pool (6.5 m wide; the patch spans its width)."""
    return _random_layout("pool", 0.40, (-0.5, 4.5, -3.25, 3.25), seed, 2)


def harbor_layout(seed: int | np.random.SeedSequence = 0) -> Layout:
    """Random obstacles in 0.8 m deep nearshore harbor water."""
    return _random_layout("harbor", 0.80, (-0.5, 6.0, -4.0, 4.0), seed, 3)


LAYOUT = Registry("layout", "simbench.layouts", "layout(seed) -> Layout",
                  {"harbor": harbor_layout, "pool": pool_layout, "fig11": fig11_layout})
"""Every layout a dataset config can name: the built-ins and any a package registers in the
entry-point group ``simbench.layouts`` (``name = "module:function"``, seed -> Layout)."""
