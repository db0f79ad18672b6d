"""Building the Mitsuba scene: meshes from arrays, textured Lambertian obstacles and seabed,
the water surface as a smooth dielectric (with an absorbing interior medium for ``path``),
the sky environment, and the two D435i sensors.

Mitsuba is imported through ``variant.mitsuba()`` only.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from simbench.algorithms import N_WATER
from simbench.algorithms.camera import PinholeCamera, StereoRig

from .meshes import MeshArrays
from .sky import ENVMAP_TO_WORLD, Sky

_SPECTRAL = None


@dataclass(frozen=True)
class WaterOptics:
    """Optical water properties.

    ior: refractive index; absorption: Beer-Lambert coefficient per RGB channel (1/m,
    clear fresh water is strongest in red); turbidity: extra grey extinction (1/m), treated
    as absorption (no scattering).
    """

    ior: float = N_WATER
    absorption: tuple[float, float, float] = (0.45, 0.07, 0.04)
    turbidity: float = 0.0

    def __post_init__(self) -> None:
        if not 1.0 < self.ior < 2.0:
            raise ValueError(f"ior must be in (1, 2), got {self.ior}")
        if min(self.absorption) < 0 or self.turbidity < 0:
            raise ValueError("absorption and turbidity must be >= 0 1/m")

    @property
    def sigma(self) -> np.ndarray:
        """Total extinction per channel (1/m)."""
        return np.asarray(self.absorption) + self.turbidity


@dataclass(frozen=True, eq=False)
class SceneParts:
    """What goes into one frame's scene: meshes (W, m) with their albedo textures.

    obstacles: (obj_id, mesh, texture (H, W) in [0, 1], mean albedo) per obstacle;
    seabed: (mesh, texture, albedo); water: the surface mesh; tex_scale_m: metres per
    texture pixel used for the UVs (for the record).
    """

    obstacles: tuple
    seabed: tuple
    water: MeshArrays
    sky: Sky = field(default_factory=Sky)
    optics: WaterOptics = field(default_factory=WaterOptics)


@dataclass(frozen=True, eq=False)
class BuiltScene:
    """A loaded Mitsuba scene plus the map from Mitsuba shape ids to our object ids.

    sensors: () to render the scene's own sensors (0 left, 1 right), else the (left, right)
    sensors loaded for this frame (``scene_cache``: a kept scene seen from a new pose)."""

    scene: object
    shape_obj_ids: dict
    water_shape_id: int
    variant: str
    integrator: str
    sensors: tuple = ()


def _mesh(mi, name: str, m: MeshArrays, bsdf, interior: dict | None = None):
    """A Mitsuba mesh of ``m`` with ``bsdf`` (a dict to load, or a loaded BSDF to share)."""
    props = mi.Properties()
    props["bsdf"] = mi.load_dict(bsdf) if isinstance(bsdf, dict) else bsdf
    if interior is not None:
        props["interior"] = mi.load_dict(interior)
    mesh = mi.Mesh(name, vertex_count=len(m.vertices), face_count=len(m.faces),
                   has_vertex_normals=True, has_vertex_texcoords=True, props=props)
    p = mi.traverse(mesh)
    # each buffer in the variant's own flat type (a JIT array, or drjit.scalar.ArrayX* under
    # scalar_rgb), row-major x0 y0 z0 x1 ...
    for key, values, dtype in (("vertex_positions", m.vertices, np.float32),
                               ("faces", m.faces, np.uint32),
                               ("vertex_normals", m.normals, np.float32),
                               ("vertex_texcoords", m.uv, np.float32)):
        p[key] = type(p[key])(np.ascontiguousarray(values, dtype=dtype).ravel())
    p.update()
    return mesh


def _diffuse(mi, texture: np.ndarray, albedo: float) -> dict:
    """Lambertian BSDF whose reflectance is ``albedo`` modulated by the texture (grey)."""
    tex = np.clip(albedo * (0.35 + 1.3 * texture), 0.02, 0.95).astype(np.float32)
    bitmap = mi.Bitmap(np.repeat(tex[..., None], 3, axis=2))
    return {"type": "diffuse", "reflectance": {"type": "bitmap", "bitmap": bitmap,
                                                "filter_type": "bilinear", "wrap_mode": "repeat",
                                                "raw": True}}


_BSDFS: dict = {}
"""Loaded diffuse BSDFs by (variant, id(texture), albedo), each beside its texture array so
that a recycled id never matches: a frame's scene shares them with the frames before (a
1024 px texture is 12 MB to convert; the textures themselves are cached, read-only, in
``parts``). At most BSDF_CACHE entries."""
BSDF_CACHE = 64


def diffuse_bsdf(mi, texture: np.ndarray, albedo: float):
    """The loaded BSDF of ``_diffuse(mi, texture, albedo)``, shared between scenes when the
    same (read-only) texture array comes again."""
    key = (mi.variant(), id(texture), float(albedo))
    hit = _BSDFS.get(key)
    if hit is not None and hit[0] is texture and not texture.flags.writeable:
        return hit[1]
    bsdf = mi.load_dict(_diffuse(mi, texture, albedo))
    if not texture.flags.writeable:
        if len(_BSDFS) >= BSDF_CACHE:
            _BSDFS.pop(next(iter(_BSDFS)))
        _BSDFS[key] = (texture, bsdf)
    return bsdf


@lru_cache(maxsize=8)
def _sky_bitmap(sky: Sky) -> np.ndarray:
    return sky.bitmap()


def sensor_pose(mi, cam: PinholeCamera):
    """The Mitsuba sensor's to_world (a ScalarTransform4f) for the camera's pose: looking
    along its optical axis, image up = -y (OpenCV's y points down)."""
    c, z, y = cam.center, cam.rotation[:, 2], cam.rotation[:, 1]
    return mi.ScalarTransform4f().look_at(origin=c.tolist(), target=(c + z).tolist(),
                                          up=(-y).tolist())


def sensor_dict(mi, cam: PinholeCamera, spp: int, seed: int) -> dict:
    """Mitsuba perspective sensor matching a PinholeCamera (square pixels, centred principal
    point: cx = (W - 1) / 2 in our pixel-centre convention is Mitsuba's default centre)."""
    if abs(cam.cx - (cam.width - 1) / 2) > 1e-9 or abs(cam.cy - (cam.height - 1) / 2) > 1e-9:
        raise ValueError("only a centred principal point is supported by the renderer")
    if abs(cam.fx - cam.fy) > 1e-9:
        raise ValueError("only square pixels (fx == fy) are supported by the renderer")
    fov = float(np.degrees(2.0 * np.arctan(cam.width / 2.0 / cam.fx)))
    return {"type": "perspective", "fov": fov, "fov_axis": "x", "to_world": sensor_pose(mi, cam),
            "near_clip": 1e-3, "far_clip": 1e3,
            "sampler": {"type": "independent", "sample_count": int(spp), "seed": int(seed)},
            "film": {"type": "hdrfilm", "width": cam.width, "height": cam.height,
                     "rfilter": {"type": "box"}, "pixel_format": "rgb"}}


def build_scene(mi, parts: SceneParts, rig: StereoRig, integrator: dict, spp: int = 4,
                seed: int = 0) -> BuiltScene:
    """Load the scene with the left (sensor 0) and right (sensor 1) cameras of ``rig``."""
    sigma = parts.optics.sigma
    medium = {"type": "homogeneous", "albedo": {"type": "rgb", "value": [0.0, 0.0, 0.0]},
              "sigma_t": {"type": "rgb", "value": [float(s) for s in np.maximum(sigma, 1e-6)]},
              "scale": 1.0}
    water_bsdf = {"type": "dielectric", "int_ior": parts.optics.ior, "ext_ior": 1.0}
    shapes = {"water": _mesh(mi, "water", parts.water, water_bsdf, medium)}
    mesh, tex, albedo = parts.seabed
    shapes["seabed"] = _mesh(mi, "seabed", mesh, diffuse_bsdf(mi, tex, albedo))
    ids = {}
    for obj_id, mesh, tex, albedo in parts.obstacles:
        shapes[f"obj_{obj_id}"] = _mesh(mi, f"obj_{obj_id}", mesh, diffuse_bsdf(mi, tex, albedo))
    scene_dict = {"type": "scene", "integrator": integrator,
                  "sky": {"type": "envmap", "bitmap": mi.Bitmap(_sky_bitmap(parts.sky)),
                          "to_world": mi.ScalarTransform4f(ENVMAP_TO_WORLD.tolist())},
                  "left": sensor_dict(mi, rig.left, spp, seed),
                  "right": sensor_dict(mi, rig.right, spp, seed + 1), **shapes}
    scene = mi.load_dict(scene_dict)
    for name, sid in shape_ids(mi, scene).items():
        ids[sid] = int(name[4:]) if name.startswith("obj_") else 0
        if name == "water":
            water_id = sid
    return BuiltScene(scene, ids, water_id, mi.variant(), integrator["type"])


def shape_ids(mi, scene) -> dict[str, int]:
    """{shape name: its id in ray-cast results (> 0; 0 = miss)}: the shape's registry index
    (what a JIT variant's SurfaceInteraction3f.shape holds); under scalar_rgb, where a hit
    returns the shape object itself, its position in ``scene.shapes()`` plus one."""
    if mi.variant().startswith("scalar"):
        return {shape.id(): k + 1 for k, shape in enumerate(scene.shapes())}
    import drjit as dr

    return {shape.id(): int(np.array(dr.reinterpret_array(mi.UInt32, mi.ShapePtr(shape)))[0])
            for shape in scene.shapes()}
