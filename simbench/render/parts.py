"""From a layout (and a wave field at a time) to the meshes and textures of one frame."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from simbench.scenes.layout import Layout

from .footprint import visible_water
from .meshes import obstacle_mesh, seabed_mesh, water_mesh, water_spacing
from .mitsuba_scene import SceneParts, WaterOptics
from .sky import Sky
from .textures import albedo_texture

FLAT_WATER_SPACING_M = 0.25
TRUTH_GRID_M = 0.01
"""Node spacing (m) of the height field the truth's Fermat paths use."""


@lru_cache(maxsize=64)
def _texture(seed: int, size_px: int) -> np.ndarray:
    tex = albedo_texture(seed, size_px)
    tex.setflags(write=False)
    return tex


def scene_parts(layout: Layout, wave=None, t: float = 0.0, sky: Sky = Sky(),
                optics: WaterOptics = WaterOptics(), texture_px: int = 1024,
                max_water_vertices: int = 400_000, view=None) -> SceneParts:
    """Meshes (W, m) and textures for ``layout`` with the water of ``wave`` at time ``t`` (s)
    (flat water when None; mesh spacing <= shortest wavelength / 15, capped in vertices).

    view: None (water over the whole extent), or the StereoRig that will render the frame:
    the water mesh then covers only what its cameras can see (``footprint.visible_water``),
    with no change to any ray's first hit, and thins out where a pixel's footprint is two
    uniform spacings or more (``meshes.graded_nodes``; at 848x480 and 424x240 nowhere over
    the harbor, at 212x120 beyond about 3 m), about a centre quantised to GRADE_QUANTUM_M so
    that a run's frames keep one topology (``SceneCache``)."""
    obstacles = tuple((o.obj_id, obstacle_mesh(o, texture_px=texture_px),
                       _texture(o.texture_seed, texture_px), o.albedo) for o in layout.obstacles)
    seabed = (seabed_mesh(layout, texture_px=texture_px),
              _texture(layout.seabed_texture_seed, texture_px), layout.seabed_albedo)
    if wave is None:
        spacing = FLAT_WATER_SPACING_M
    else:
        spacing = water_spacing(wave, layout.extent, max_vertices=max_water_vertices).spacing
    keep = None if view is None else visible_water(view, layout, wave)
    water = water_mesh(wave, t, layout.extent, spacing, texture_px=texture_px, keep=keep,
                       graded=None if view is None else _grading(view))
    return SceneParts(obstacles, seabed, water, sky, optics)


GRADE_QUANTUM_M = 0.5
"""Step (m) the water mesh's grading centre moves in: the mesh keeps its nodes while the
cameras stay within a cell of it (their distance is counted GRADE_QUANTUM_M / 2 short)."""


def _grading(rig) -> tuple[float, float, float, float]:
    """``water_mesh``'s graded: the cameras' midpoint quantised, the smaller pixel angle (rad),
    half a quantum of slack."""
    c = 0.5 * (np.asarray(rig.left.center) + np.asarray(rig.right.center))
    q = GRADE_QUANTUM_M
    return (float(np.round(c[0] / q) * q), float(np.round(c[1] / q) * q),
            1.0 / float(max(rig.left.fx, rig.left.fy)), 0.5 * q + 0.5 * float(rig.baseline))


def truth_surface(wave, t: float, extent, spacing: float):
    """The water at time t as a GridSurface over ``extent`` (x_min, x_max, y_min, y_max) at
    ``spacing`` (m): what the truth's Fermat paths use (fast: no per-point wave sums)."""
    from simbench.algorithms.surface import GridSurface

    xs = np.arange(extent[0], extent[1] + 0.5 * spacing, spacing)
    ys = np.arange(extent[2], extent[3] + 0.5 * spacing, spacing)
    return GridSurface.from_wave_grid(wave.grid(xs, ys, t))


class FrozenSurface:
    """A wave field frozen at time t, as the height field the refraction code expects."""

    def __init__(self, wave, t: float):
        self.wave, self.t = wave, float(t)

    def elevation(self, x, y):
        with np.errstate(invalid="ignore"):  # NaN points (no pixel) stay NaN
            return self.wave.elevation(x, y, self.t)

    def slope(self, x, y):
        with np.errstate(invalid="ignore"):
            return self.wave.slope(x, y, self.t)
