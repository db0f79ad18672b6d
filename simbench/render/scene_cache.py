"""One loaded Mitsuba scene kept across the frames of a run and updated in place:
``SceneCache``.

Between two frames of a dataset only the sea and the cameras' poses change. Loading the
scene again (every mesh and its BVH, the textures' BSDFs, the sky, the sensors) is what a
frame pays for its water otherwise; ``SceneCache.built`` instead writes the new water
vertex positions and normals into the loaded scene (``mi.traverse``; both, or Mitsuba
recomputes the normals from the positions), Mitsuba rebuilds the acceleration structure
from the same arrays a fresh load would use, and the frame's two sensors are loaded on
their own (``BuiltScene.sensors``: a sensor's sampler seed is part of its noise, and it
cannot be changed in place): the rendered frame is the fresh one's, bit for bit (tests
compare). Anything else that differs (another obstacle or seabed mesh, a texture, the sky,
the optics, the integrator's settings, the water's faces or texture coordinates, the
Mitsuba variant) loads a fresh scene.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .meshes import MeshArrays
from .mitsuba_scene import BuiltScene, SceneParts, build_scene, sensor_dict


def _same_mesh(a: MeshArrays, b: MeshArrays, water: bool = False) -> bool:
    """The meshes are equal (the water: equal but for its vertex heights and normals)."""
    if a is b:
        return True
    if water:
        return (a.vertices.shape == b.vertices.shape and np.array_equal(a.faces, b.faces)
                and np.array_equal(a.uv, b.uv)
                and np.array_equal(a.vertices[:, :2], b.vertices[:, :2]))
    return all(np.array_equal(getattr(a, k), getattr(b, k)) for k in ("vertices", "faces",
                                                                        "normals", "uv"))


def _same_texture(a: np.ndarray, b: np.ndarray) -> bool:
    return a is b or np.array_equal(a, b)


def _same_parts(a: SceneParts, b: SceneParts) -> bool:
    """Equal scene parts but for the water's heights and normals."""
    if len(a.obstacles) != len(b.obstacles) or a.sky != b.sky or a.optics != b.optics:
        return False
    for (ia, ma, ta, aa), (ib, mb, tb, ab) in zip(a.obstacles, b.obstacles):
        if ia != ib or aa != ab or not _same_mesh(ma, mb) or not _same_texture(ta, tb):
            return False
    (ma, ta, aa), (mb, tb, ab) = a.seabed, b.seabed
    return (aa == ab and _same_mesh(ma, mb) and _same_texture(ta, tb)
            and _same_mesh(a.water, b.water, water=True))


def _key(integrator: dict, variant: str) -> tuple:
    """What besides the parts must be equal: the variant and the integrator's settings."""
    return (variant, tuple(sorted((k, repr(v)) for k, v in integrator.items())))


@dataclass(eq=False)
class _Kept:
    built: BuiltScene
    parts: SceneParts
    key: tuple
    params: object


class SceneCache:
    """Keeps the last loaded scene; ``built`` returns it updated in place when only the
    sea's heights and normals changed (and the rig, whose sensors it loads anew), else loads
    a fresh one. One cache per process and run (it holds one scene); not for use from two
    threads."""

    def __init__(self) -> None:
        self._kept: _Kept | None = None
        self.loads = 0
        self.updates = 0

    def built(self, mi, parts: SceneParts, rig, integrator: dict, spp: int = 4,
              seed: int = 0) -> BuiltScene:
        """The scene of ``parts`` seen by ``rig`` (as ``mitsuba_scene.build_scene``)."""
        key = _key(integrator, mi.variant())
        kept = self._kept
        if kept is not None and kept.key == key and _same_parts(kept.parts, parts):
            p = kept.params
            for name, values in (("vertex_positions", parts.water.vertices),
                                 ("vertex_normals", parts.water.normals)):
                p[f"water.{name}"] = type(p[f"water.{name}"])(
                    np.ascontiguousarray(values, np.float32).ravel())
            p.update()
            kept.parts = parts
            self.updates += 1
            sensors = tuple(mi.load_dict(sensor_dict(mi, cam, spp, s))
                            for cam, s in ((rig.left, seed), (rig.right, seed + 1)))
            return replace(kept.built, sensors=sensors)
        self._kept = None  # the old scene goes before the new one is loaded
        built = build_scene(mi, parts, rig, integrator, spp, seed)
        self._kept = _Kept(built, parts, key, mi.traverse(built.scene))
        self.loads += 1
        return built
