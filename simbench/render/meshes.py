"""Triangle meshes of a layout's obstacles, seabed and water surface (numpy + trimesh).

All vertices are in the world frame W (docs/DESIGN.md, "Frames and units": z up, z = 0 mean water
level), in metres. Faces are counter-clockwise seen from outside (outward normals); the seabed
and water face up (+z). UVs are in texture tiles: metres / (texture_scale * texture_px), with
texture_scale the metres per texture pixel (default textures.DEFAULT_TEXTURE_SCALE_M) and
texture_px the texture's side, so one UV unit is one full tile of
textures.albedo_texture, repeated (Mitsuba's bitmap with wrap_mode 'repeat'); texture
density on a surface is uniform in metres. Sharp edges (box edges, cylinder rims) and UV
seams duplicate vertices at bitwise identical positions: the surface is closed, and
trimesh's `merge_vertices()` makes it topologically watertight.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from simbench.render.textures import DEFAULT_TEXTURE_SCALE_M, TEXTURE_PX
from simbench.scenes.layout import ROCK_BUMP, Layout, Obstacle

CYLINDER_TOLERANCE_M = 0.2e-3
"""Largest radial faceting error of pillar meshes (m); the budget is 0.5 mm."""

SPHERE_TOLERANCE_M = 0.5e-3
"""Largest faceting (sagitta) error rock and stone meshes aim for (m) before displacement."""

WAVELENGTH_SAMPLES = 15
"""Water mesh vertices per shortest wavelength (FINDINGS.md)."""


@dataclass(frozen=True, eq=False)
class MeshArrays:
    """A triangle mesh: vertices (V, 3) float64 m in W, faces (F, 3) int32 (CCW from
    outside), normals (V, 3) unit shading normals in W, uv (V, 2) in texture tiles."""

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    uv: np.ndarray

    def __post_init__(self) -> None:
        arrays = {"vertices": (np.float64, 3), "faces": (np.int32, 3),
                  "normals": (np.float64, 3), "uv": (np.float64, 2)}
        for name, (dtype, cols) in arrays.items():
            arr = np.array(getattr(self, name), dtype=dtype)
            if arr.ndim != 2 or arr.shape[1] != cols:
                raise ValueError(f"{name} must have shape (n, {cols}), got {arr.shape}")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        n = len(self.vertices)
        if len(self.normals) != n or len(self.uv) != n:
            raise ValueError("normals and uv must have one row per vertex")
        if self.faces.size and (self.faces.min() < 0 or self.faces.max() >= n):
            raise ValueError(f"faces must index vertices 0..{n - 1}")

    def face_normals(self) -> np.ndarray:
        """(F, 3) unit geometric normals from the winding (right-hand rule)."""
        v = self.vertices[self.faces]
        n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    def to_trimesh(self):
        """A trimesh.Trimesh with these vertex normals and UVs (no processing)."""
        import trimesh

        visual = trimesh.visual.TextureVisuals(uv=self.uv)
        return trimesh.Trimesh(self.vertices, self.faces, vertex_normals=self.normals,
                               visual=visual, process=False)


def _tile_m(texture_scale: float, texture_px: int) -> float:
    """Metres of surface per UV unit (one texture tile)."""
    if not (texture_scale > 0 and texture_px >= 1):
        raise ValueError(f"texture_scale must be > 0 m/px and texture_px >= 1, "
                         f"got {texture_scale!r}, {texture_px!r}")
    return float(texture_scale) * int(texture_px)


def _yaw_matrix(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _placed(ob: Obstacle, local: np.ndarray, normals: np.ndarray, uv_m: np.ndarray,
            faces: np.ndarray, tile_m: float) -> MeshArrays:
    """Rotate local (obstacle-frame, m) geometry by yaw and move it to the centre."""
    rot = _yaw_matrix(ob.yaw)
    return MeshArrays(local @ rot.T + np.asarray(ob.center), faces, normals @ rot.T,
                      uv_m / tile_m)


# --------------------------------------------------------------------------------- box

_BOX_AXES = ((0, 1, 2), (1, 2, 0), (2, 0, 1))  # (normal axis, u axis, v axis), right-handed


def _box_local(size) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """24 vertices (4 per face, own normals), 12 faces, UVs in metres; box frame."""
    half = np.asarray(size) / 2.0
    verts, norms, uvs, faces = [], [], [], []
    for n_ax, u_ax, v_ax in _BOX_AXES:
        for sign in (1.0, -1.0):
            corners = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
            base = len(verts)
            for cu, cv in corners:
                p = np.zeros(3)
                p[n_ax], p[u_ax], p[v_ax] = sign * half[n_ax], cu * half[u_ax], cv * half[v_ax]
                verts.append(p)
                uvs.append((p[u_ax] * sign, p[v_ax]))
            quad = [(0, 1, 2), (0, 2, 3)] if sign > 0 else [(0, 2, 1), (0, 3, 2)]
            faces += [[base + a, base + b, base + c] for a, b, c in quad]
            norms += [np.eye(3)[n_ax] * sign] * 4
    return np.array(verts), np.array(norms), np.array(uvs), np.array(faces)


# ------------------------------------------------------------------------------ pillar


def cylinder_segments(radius: float, tolerance: float = CYLINDER_TOLERANCE_M,
                      minimum: int = 16) -> int:
    """Segments n so a regular n-gon inscribed in radius (m) deviates < tolerance (m):
    r (1 - cos(pi / n)) < tolerance."""
    if tolerance >= radius:
        return minimum
    return max(minimum, math.ceil(math.pi / math.acos(1.0 - tolerance / radius)) + 1)


def _ring(n: int, radius: float, z: float) -> np.ndarray:
    """(n + 1, 3) points on a circle at height z; the last repeats the first (UV seam)."""
    theta = 2.0 * math.pi * np.arange(n + 1) / n
    theta[-1] = 0.0  # bitwise identical to the first point
    return np.stack([radius * np.cos(theta), radius * np.sin(theta), np.full(n + 1, z)], axis=1)


def _cylinder_side(n: int, radius: float, half_h: float):
    bottom, top = _ring(n, radius, -half_h), _ring(n, radius, half_h)
    verts = np.vstack([bottom, top])
    normals = verts * np.array([1.0, 1.0, 0.0]) / radius
    arc = radius * 2.0 * math.pi * np.arange(n + 1) / n
    uv = np.column_stack([np.tile(arc, 2), verts[:, 2]])
    i = np.arange(n)
    faces = np.vstack([np.column_stack([i, i + 1, i + n + 2]),
                       np.column_stack([i, i + n + 2, i + n + 1])])
    return verts, normals, uv, faces


def _cylinder_cap(n: int, radius: float, z: float, up: bool):
    rim = _ring(n, radius, z)[:n]
    verts = np.vstack([[0.0, 0.0, z], rim])
    normals = np.tile([0.0, 0.0, 1.0 if up else -1.0], (n + 1, 1))
    i = np.arange(n)
    faces = np.column_stack([np.zeros(n, int), 1 + i, 1 + (i + 1) % n])
    return verts, normals, verts[:, :2].copy(), faces if up else faces[:, ::-1]


def _pillar_local(size, detail: int):
    radius, half_h = size[0], size[2] / 2.0
    n = max(cylinder_segments(radius), 8 * detail)
    parts = [_cylinder_side(n, radius, half_h), _cylinder_cap(n, radius, half_h, True),
             _cylinder_cap(n, radius, -half_h, False)]
    return _concatenate(parts)


def _concatenate(parts):
    """Stack (verts, normals, uv, faces) parts, offsetting face indices."""
    offsets = np.cumsum([0] + [len(p[0]) for p in parts[:-1]])
    return (np.vstack([p[0] for p in parts]), np.vstack([p[1] for p in parts]),
            np.vstack([p[2] for p in parts]), np.vstack([p[3] + o for p, o in zip(parts, offsets)]))


# ----------------------------------------------------------------------- rock / stone


def _polar_icosphere(level: int):
    """Unit icosphere (vertices, faces) turned so one vertex sits exactly at +z, its
    antipode exactly at -z (so an ellipsoid's top and bottom are exact)."""
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=level)
    verts, faces = np.array(sphere.vertices), np.array(sphere.faces)
    a = verts[np.argmax(verts[:, 2])]
    a = a / np.linalg.norm(a)
    axis = np.cross(a, [0.0, 0.0, 1.0])
    s, c = np.linalg.norm(axis), a[2]
    if s > 1e-12:  # Rodrigues: the rotation taking a to +z
        k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]]) / s
        verts = verts @ (np.eye(3) + s * k + (1 - c) * k @ k).T
    verts /= np.linalg.norm(verts, axis=1, keepdims=True)
    verts[np.argmax(verts[:, 2])] = (0.0, 0.0, 1.0)
    verts[np.argmin(verts[:, 2])] = (0.0, 0.0, -1.0)
    return verts, faces


def _sphere_level(radius: float, detail: int) -> int:
    """Icosphere subdivision level >= detail with sagitta r theta^2 / 8 < SPHERE_TOLERANCE_M."""
    level = max(0, int(detail))
    edge = 1.1071487  # icosahedron edge angle (rad), halved at each level
    while level < 5 and radius * (edge / 2**level) ** 2 / 8.0 > SPHERE_TOLERANCE_M:
        level += 1
    return level


def _bump(u: np.ndarray, rng: np.random.Generator, waves: int = 6) -> np.ndarray:
    """Low-frequency field on the unit sphere in [-1, 1]: a few random plane waves
    cos(k d.u + phi) with |k| <= 2.5 rad per unit radius."""
    d = rng.standard_normal((waves, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    k, phi, w = rng.uniform(1.0, 2.5, waves), rng.uniform(0, 2 * math.pi, waves), rng.random(waves)
    return (np.cos((u @ d.T) * k + phi) @ w) / w.sum()


def _vertex_normals(verts: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted mean of adjacent face normals, unit."""
    v = verts[faces]
    fn = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    acc = np.zeros_like(verts)
    for j in range(3):
        np.add.at(acc, faces[:, j], fn)
    return acc / np.linalg.norm(acc, axis=1, keepdims=True)


def _box_projected(verts, normals, faces):
    """Split vertices per dominant face axis (6 charts) and project UVs (m) on that plane."""
    v = verts[faces]
    fn = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    axis = np.argmax(np.abs(fn), axis=1)
    chart = axis * 2 + (fn[np.arange(len(fn)), axis] < 0)
    keys = faces * 6 + chart[:, None]
    uniq, inverse = np.unique(keys.reshape(-1), return_inverse=True)
    src, src_chart = uniq // 6, uniq % 6
    p = verts[src]
    u_ax = np.array([1, 1, 2, 2, 0, 0])[src_chart]
    v_ax = np.array([2, 2, 0, 0, 1, 1])[src_chart]
    sign = np.where(src_chart % 2 == 0, 1.0, -1.0)
    rows = np.arange(len(src))
    uv = np.column_stack([p[rows, u_ax] * sign, p[rows, v_ax]])
    return p, normals[src], uv, inverse.reshape(faces.shape)


def _rock_local(ob: Obstacle, detail: int):
    """Ellipsoid icosphere with a seeded radial bump (<= ROCK_BUMP of the radius) that
    vanishes at the poles, so z stays within +-rz and reaches it exactly at the poles."""
    radii = np.asarray(ob.size)
    u, faces = _polar_icosphere(_sphere_level(float(radii.max()), detail))
    rng = np.random.default_rng(np.random.SeedSequence(ob.texture_seed, spawn_key=(ob.obj_id,)))
    scale = 1.0 + ROCK_BUMP * _bump(u, rng) * (1.0 - u[:, 2] ** 2)
    verts = u * scale[:, None] * radii
    verts[:, 2] = np.clip(verts[:, 2], -radii[2], radii[2])
    return _box_projected(verts, _vertex_normals(verts, faces), faces)


# ------------------------------------------------------------------------------ public


def obstacle_mesh(ob: Obstacle, detail: int = 2, texture_scale: float = DEFAULT_TEXTURE_SCALE_M,
                  texture_px: int = TEXTURE_PX) -> MeshArrays:
    """Closed, outward-facing mesh of one obstacle in W (m).

    box: 24 vertices, sharp edges, per-face planar UVs. pillar: closed cylinder with enough
    segments for < CYLINDER_TOLERANCE_M faceting (at least 8 * detail). rock / stone:
    icosphere of level >= detail (raised until faceting < SPHERE_TOLERANCE_M), seeded by
    texture_seed and obj_id, smooth area-weighted normals, box-projected UVs.
    """
    tile = _tile_m(texture_scale, texture_px)
    if ob.kind == "box":
        verts, normals, uv, faces = _box_local(ob.size)
    elif ob.kind == "pillar":
        verts, normals, uv, faces = _pillar_local(ob.size, detail)
    else:
        verts, normals, uv, faces = _rock_local(ob, detail)
    return _placed(ob, verts, normals, uv, faces, tile)


def _grid(extent, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """1-D x and y coordinates (m) spanning extent exactly with spacing <= `spacing`."""
    x0, x1, y0, y1 = (float(v) for v in extent)
    if not (spacing > 0 and x1 > x0 and y1 > y0):
        raise ValueError(f"spacing must be > 0 m and extent (x_min, x_max, y_min, y_max) "
                         f"non-empty, got {spacing!r}, {extent!r}")
    nx, ny = (math.ceil((b - a) / spacing - 1e-9) + 1 for a, b in ((x0, x1), (y0, y1)))
    return np.linspace(x0, x1, max(nx, 2)), np.linspace(y0, y1, max(ny, 2))


def graded_nodes(nodes: np.ndarray, spacing: float, centre: float, rad_per_px: float,
                 slack: float = 0.0) -> np.ndarray:
    """The subset of the uniform 1-D ``nodes`` (m) that a camera at ``centre`` (m, along
    the same axis, known to within ``slack`` m) needs: consecutive nodes at most
    max(spacing, (d - slack) * rad_per_px) apart, d the distance from ``centre`` to the
    nearer node of the pair (a pixel's footprint at range r >= d - slack is at least
    r * rad_per_px, so the mesh is never coarser than one pixel). The first and last nodes
    always stay; the nodes kept are the uniform ones, so where nothing thins out (the
    footprint below two uniform spacings) the mesh is the uniform mesh."""
    nodes = np.asarray(nodes, float)
    if nodes.size <= 2 or not rad_per_px > 0:
        return nodes
    keep = np.zeros(nodes.size, bool)
    keep[[0, -1]] = True
    start = int(np.clip(np.searchsorted(nodes, centre), 0, nodes.size - 1))
    for step in (1, -1):  # outward from the centre, each side greedily
        k = start
        keep[k] = True
        while 0 <= k + step < nodes.size:
            reach = max(spacing, (abs(nodes[k] - centre) - slack) * rad_per_px) + 1e-12
            j = k + step
            while 0 <= j + step < nodes.size and abs(nodes[j + step] - nodes[k]) <= reach:
                j += step
            keep[j] = True
            k = j
    return nodes[keep]


def _grid_faces(nx: int, ny: int) -> np.ndarray:
    """Two CCW-from-above triangles per cell of an (ny, nx) 'xy' meshgrid."""
    j, i = np.mgrid[0:ny - 1, 0:nx - 1]
    v00 = (j * nx + i).reshape(-1)
    v10, v01, v11 = v00 + 1, v00 + nx, v00 + nx + 1
    return np.vstack([np.column_stack([v00, v10, v11]), np.column_stack([v00, v11, v01])])


def _height_field(xs, ys, z, normals, tile_m: float, cells: np.ndarray | None = None) -> MeshArrays:
    """The grid (ys.size, xs.size) as a mesh; with ``cells`` (ny - 1, nx - 1) bool, only the
    cells marked, and only the vertices they use (in grid order)."""
    xm, ym = np.meshgrid(xs, ys)
    verts = np.column_stack([xm.reshape(-1), ym.reshape(-1), np.reshape(z, -1)])
    faces = _grid_faces(xs.size, ys.size)
    normals = np.reshape(normals, (-1, 3))
    if cells is not None:
        faces = faces[np.tile(np.asarray(cells, bool).reshape(-1), 2)]
        used = np.zeros(len(verts), bool)
        used[faces] = True
        index = np.cumsum(used) - 1
        faces, verts, normals = index[faces], verts[used], normals[used]
    return MeshArrays(verts, faces, normals, verts[:, :2] / tile_m)


def seabed_mesh(layout: Layout, spacing: float = 0.05,
                texture_scale: float = DEFAULT_TEXTURE_SCALE_M,
                texture_px: int = TEXTURE_PX) -> MeshArrays:
    """Flat grid at z = -seabed_depth (m, W) over layout.extent, facing +z, UVs = (x, y) / tile."""
    xs, ys = _grid(layout.extent, spacing)
    z = np.full((ys.size, xs.size), -layout.seabed_depth)
    up = np.broadcast_to([0.0, 0.0, 1.0], z.shape + (3,))
    return _height_field(xs, ys, z, up, _tile_m(texture_scale, texture_px))


@dataclass(frozen=True)
class WaterSpacing:
    """Chosen water mesh spacing (m); rule_spacing = shortest wavelength / 15 capped at
    max_spacing (m); capped = True when the vertex cap forced spacing > rule_spacing."""

    spacing: float
    rule_spacing: float
    capped: bool


def _vertex_count(extent, spacing: float) -> int:
    xs, ys = _grid(extent, spacing)
    return xs.size * ys.size


def water_spacing(field, extent, max_vertices: int = 1_000_000,
                  max_spacing: float = 0.05) -> WaterSpacing:
    """Spacing (m) <= field.shortest_wavelength / 15 (and <= max_spacing; flat water when
    field is None), widened only if the grid over extent would exceed max_vertices; then
    capped is True and a RuntimeWarning says so."""
    wavelength = math.inf if field is None else float(field.shortest_wavelength)
    rule = min(wavelength / WAVELENGTH_SAMPLES, float(max_spacing))
    if max_vertices < 4:
        raise ValueError(f"max_vertices must be >= 4, got {max_vertices!r}")
    x0, x1, y0, y1 = (float(v) for v in extent)
    spacing = max(rule, math.sqrt((x1 - x0) * (y1 - y0) / max_vertices))
    while _vertex_count(extent, spacing) > max_vertices:
        spacing *= 1.01
    capped = spacing > rule
    if capped:
        warnings.warn(f"water mesh spacing {spacing * 1e3:.2f} mm exceeds shortest wavelength / "
                      f"{WAVELENGTH_SAMPLES} = {rule * 1e3:.2f} mm: capped at {max_vertices} "
                      "vertices", RuntimeWarning, stacklevel=2)
    return WaterSpacing(spacing, rule, capped)


KEEP_BLOCK = 16
"""Cells per side of the blocks ``water_mesh`` asks its ``keep`` about."""
KEEP_WORTH = 0.75
"""``water_mesh`` crops only when ``keep`` keeps at most this share of the blocks: leaving out
cells costs a re-indexing of the mesh (about 40 ms for 240k vertices) that a BVH a few per
cent smaller does not pay back (measured on the harbor frame: 94 % kept, 0.05 -> 0.11 s)."""


def _kept_cells(xs, ys, keep) -> np.ndarray | None:
    """(ny - 1, nx - 1) bool of the cells in blocks that ``keep`` keeps; None (all cells) when
    it keeps none of them or more than KEEP_WORTH of them."""
    nx, ny = xs.size - 1, ys.size - 1
    bx, by = np.arange(0, nx, KEEP_BLOCK), np.arange(0, ny, KEEP_BLOCK)
    # block centres and the radius that reaches every corner of the block's cells
    x_lo, x_hi = xs[bx], xs[np.minimum(bx + KEEP_BLOCK, nx)]
    y_lo, y_hi = ys[by], ys[np.minimum(by + KEEP_BLOCK, ny)]
    radius = 0.5 * math.hypot(float(np.max(x_hi - x_lo)), float(np.max(y_hi - y_lo)))
    xm, ym = np.meshgrid(0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi))
    blocks = np.asarray(keep(xm, ym, radius), bool)
    if blocks.mean() > KEEP_WORTH or not blocks.any():
        return None
    cells = np.repeat(np.repeat(blocks, KEEP_BLOCK, axis=0), KEEP_BLOCK, axis=1)
    return cells[:ny, :nx]


def water_mesh(field, t: float, extent, spacing: float,
               texture_scale: float = DEFAULT_TEXTURE_SCALE_M,
               texture_px: int = TEXTURE_PX, keep=None, graded=None) -> MeshArrays:
    """Water surface at time t (s) over extent (m, W): a regular grid (spacing <= `spacing`
    m) at z = eta from field.grid, with the field's analytic unit normals (up, +z); flat
    z = 0 with normals +z when field is None. Faces are CCW from above (face normals up).

    keep: None (the whole extent), or a function keep(x, y, r) of points (x, y) (m, W) and a
    radius r (m), True where the disc of radius r about (x, y) reaches the water wanted
    (``footprint.visible_water``: what the cameras can see); it is asked about blocks of
    KEEP_BLOCK x KEEP_BLOCK cells, and only the cells of blocks it keeps are meshed (the grid's
    nodes stay where they are; the whole extent when it keeps none, or most: KEEP_WORTH).

    graded: None (uniform), or (centre x, centre y, rad_per_px, slack): the x and y nodes
    thinned out with the distance from that centre (``graded_nodes``): the spacing a view
    needs is the larger of ``spacing`` and a pixel's footprint there, and the range is at
    least the distance along each axis, so neither axis is ever coarser than a pixel."""
    xs, ys = _grid(extent, spacing)
    if graded is not None:
        cx, cy, rad, slack = graded
        xs = graded_nodes(xs, spacing, cx, rad, slack)
        ys = graded_nodes(ys, spacing, cy, rad, slack)
    cells = None
    if keep is not None:
        cells = _kept_cells(xs, ys, keep)
        if cells is not None:  # only the nodes of the kept cells' bounding box are evaluated
            rows, cols = np.flatnonzero(cells.any(1)), np.flatnonzero(cells.any(0))
            cells = cells[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]
            xs, ys = xs[cols[0]:cols[-1] + 2], ys[rows[0]:rows[-1] + 2]
    if field is None:
        z = np.zeros((ys.size, xs.size))
        normals = np.broadcast_to([0.0, 0.0, 1.0], z.shape + (3,))
    else:
        grid = field.grid(xs, ys, t)
        z, normals = grid.z, grid.normals
    return _height_field(xs, ys, z, normals, _tile_m(texture_scale, texture_px), cells)
