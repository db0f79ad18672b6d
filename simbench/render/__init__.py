"""Rendering: Mitsuba 3 stereo pairs through the water surface, with per-pixel truth.

Mitsuba is imported lazily (``variant.mitsuba()``), only when something is rendered.
"""

from simbench.algorithms.camera import StereoRig

from .mitsuba_scene import SceneParts, WaterOptics
from .parts import FrozenSurface, scene_parts
from .scene_cache import SceneCache
from .sky import Sky
from .stereo_render import StereoFrame, render_stereo

__all__ = ["FrozenSurface", "SceneCache", "SceneParts", "Sky", "StereoFrame", "StereoRig",
           "WaterOptics", "render_stereo", "scene_parts"]
