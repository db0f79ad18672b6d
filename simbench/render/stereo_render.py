"""Render a D435i stereo pair through the water with its per-pixel truth: ``render_stereo``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simbench.algorithms.camera import StereoRig

from . import split_integrator
from .ambient import ambient_fit
from .mitsuba_scene import BuiltScene, SceneParts, build_scene
from .truth import PixelTruth, pixel_truth
from .variant import active_variant, mitsuba

LUMA = np.array([0.2126, 0.7152, 0.0722])


@dataclass(frozen=True, eq=False)
class StereoFrame:
    """One rendered stereo pair and its truth.

    left, right: 8-bit mono images (H, W); truth: per-pixel truth of the left camera;
    variant: Mitsuba variant used; integrator: 'fresnel_split' or 'path'; spp: samples per
    pixel; seed: render seed; libllvm: the libLLVM used by llvm variants.
    """

    left: np.ndarray
    right: np.ndarray
    truth: PixelTruth
    variant: str
    integrator: str
    spp: int
    seed: int
    libllvm: str = ""


def integrator_dict(parts: SceneParts, kind: str = "fresnel_split", max_depth: int = 8,
                    seabed_depth: float = 0.4) -> dict:
    """Mitsuba integrator settings for ``kind``: our split integrator, or the reference
    ``volpath`` (Mitsuba's path tracer with the absorbing water medium)."""
    if kind == "path":
        return {"type": "volpath", "max_depth": int(max_depth)}
    if kind != "fresnel_split":
        raise ValueError(f"integrator must be 'fresnel_split' or 'path', got {kind!r}")
    sky, optics = parts.sky, parts.optics
    d = {"type": split_integrator.NAME, "water_ior": float(optics.ior)}
    amb = ambient_fit(sky, optics.ior, parts.seabed[2], seabed_depth, optics.sigma)
    terms = [("sigma_a", optics.sigma), ("e_sun", sky.sun_irradiance)]
    terms += [(f"e_air_c{k}", amb.air[k]) for k in range(4)]
    terms += [(f"e_water_c{k}", amb.water[k]) for k in range(4)]
    terms += [(f"e_window_c{k}", amb.window[k]) for k in range(4)]
    terms += [("l_bed", amb.seabed_radiance)]
    for key, rgb in terms:
        d.update({f"{key}_{c}": float(v) for c, v in zip("rgb", rgb)})
    d.update({f"tir_c{k}": float(amb.tir[k]) for k in range(4)})
    d.update({f"sun_{c}": float(v) for c, v in zip("xyz", sky.sun_direction)})
    return d


def to_mono8(rgb: np.ndarray, exposure: float = 1.0, gamma: float = 2.2) -> np.ndarray:
    """Linear RGB (H, W, 3) -> 8-bit mono: luminance x exposure, clipped, gamma-encoded."""
    y = np.clip(np.asarray(rgb, float)[..., :3] @ LUMA * exposure, 0.0, 1.0)
    return np.round(255.0 * y ** (1.0 / gamma)).astype(np.uint8)


def render_linear(mi, built: BuiltScene, sensor: int, spp: int, seed: int) -> np.ndarray:
    """Linear RGB image (H, W, 3) of sensor 0 (left) or 1 (right)."""
    img = mi.render(built.scene, sensor=built.sensors[sensor] if built.sensors else sensor,
                    spp=spp, seed=seed)
    return np.array(img, dtype=np.float64)[..., :3]


def render_stereo(parts: SceneParts, rig: StereoRig, spp: int = 4, integrator: str = "fresnel_split",
                  seed: int = 0, surface=None, exposure: float = 1.0,
                  variant: str | None = None, scenes=None) -> StereoFrame:
    """Render left and right images of ``parts`` seen by ``rig`` and the left camera's truth.

    surface: the water height field at the frame time for the truth's Fermat paths (None =
    flat water); it must describe the same water as ``parts.water``. scenes: a
    ``scene_cache.SceneCache`` to load the scene from (updated in place when only the sea
    and the pose changed since its last frame; the same frame either way), None: a fresh load.
    """
    if spp < 1:
        raise ValueError(f"spp must be >= 1, got {spp}")
    mi = mitsuba(variant)
    if integrator == "fresnel_split":
        split_integrator.register(mi)
    settings = integrator_dict(parts, integrator)
    built = (build_scene(mi, parts, rig, settings, spp, seed) if scenes is None
             else scenes.built(mi, parts, rig, settings, spp, seed))
    left = to_mono8(render_linear(mi, built, 0, spp, seed), exposure)
    right = to_mono8(render_linear(mi, built, 1, spp, seed + 1), exposure)
    truth = pixel_truth(mi, built, rig, parts.optics.ior, surface)
    choice = active_variant()
    return StereoFrame(left, right, truth, built.variant, integrator, spp, seed,
                       choice.libllvm if choice else "")
