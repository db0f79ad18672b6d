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
    with no change to any ray's first hit."""
    obstacles = tuple((o.obj_id, obstacle_mesh(o, texture_px=texture_px),
                       _texture(o.texture_seed, texture_px), o.albedo) for o in layout.obstacles)
    seabed = (seabed_mesh(layout, texture_px=texture_px),
              _texture(layout.seabed_texture_seed, texture_px), layout.seabed_albedo)
    if wave is None:
        spacing = FLAT_WATER_SPACING_M
    else:
        spacing = water_spacing(wave, layout.extent, max_vertices=max_water_vertices).spacing
    keep = None if view is None else visible_water(view, layout, wave)
    water = water_mesh(wave, t, layout.extent, spacing, texture_px=texture_px, keep=keep)
    return SceneParts(obstacles, seabed, water, sky, optics)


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
