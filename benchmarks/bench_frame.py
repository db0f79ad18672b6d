"""One whole wavy dataset frame, piece by piece, as ratios to one split image of that frame.

The harbor layout under a JONSWAP sea of Hs 2 cm (Tp 1.5 s), the D435i at 8.5 cm and 25 deg
pitch, 848x480, 4 spp; the frame is rendered the way ``chain.frames.render_frame`` does it:
- ``water_mesh``: the scene parts for time t (water mesh from the wave field, textures);
- ``scene_build``: Mitsuba loads the scene (meshes, textures, BVH);
- ``pixel_truth``: per-pixel truth (ray casts + Fermat apparent depth on the 1 cm grid);
- ``whole_frame``: ``render_frame`` (stereo pair + truth + mesh update), end to end, as a
  dataset renders it: the scene loaded once (``SceneCache``), its sea updated in place;
- ``whole_frame_fresh``: the same with a fresh scene load per frame.
Baseline: one split-integrator image (left camera, 4 spp) of the same built scene, measured
in the same run. Each piece is timed at a new time t (best of REPEATS), after a warm-up frame
that pays the JIT compile.
Run ``python benchmarks/bench_frame.py [--quick]``; ``quick``: 212x120, one repeat.
"""

from __future__ import annotations

import time

import numpy as np

from _common import machine, quick_flag

RESOLUTION, QUICK_RESOLUTION = (848, 480), (212, 120)
REPEATS, QUICK_REPEATS = 3, 1
HS_M, TP_S = 0.02, 1.5


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def run(quick: bool = False) -> list[dict]:
    from simbench.algorithms.camera import StereoRig
    from simbench.bench.chain.frames import jonswap_sea, render_frame
    from simbench.render import SceneCache, scene_parts, split_integrator
    from simbench.render.mitsuba_scene import build_scene
    from simbench.render.parts import TRUTH_GRID_M, truth_surface
    from simbench.render.stereo_render import integrator_dict, render_linear
    from simbench.render.truth import pixel_truth
    from simbench.render.variant import mitsuba
    from simbench.scenes.layout import harbor_layout

    resolution, repeats = (QUICK_RESOLUTION, QUICK_REPEATS) if quick else (RESOLUTION, REPEATS)
    mi = mitsuba()
    split_integrator.register(mi)
    layout = harbor_layout(0)
    wave = jonswap_sea(HS_M, TP_S, 0)
    rig = StereoRig.d435i(0.085, np.radians(25), resolution=resolution)
    render_frame(layout, rig, wave, 0.5, 4, 0)  # warm-up: JIT compile
    scenes = SceneCache()
    render_frame(layout, rig, wave, 0.55, 4, 0, scenes=scenes)  # the run's first frame loads
    best: dict[str, float] = {}
    for k in range(repeats):
        t = 1.0 + 0.1 * k
        times = {}
        times["water_mesh"], parts = _timed(lambda: scene_parts(layout, wave, t, view=rig))
        times["scene_build"], built = _timed(
            lambda: build_scene(mi, parts, rig, integrator_dict(parts), 4, 0))
        times["split_image"], _ = _timed(lambda: render_linear(mi, built, 0, 4, 0))
        surface = truth_surface(wave, t, layout.extent, TRUTH_GRID_M)
        times["pixel_truth"], _ = _timed(lambda: pixel_truth(mi, built, rig, 1.333, surface))
        del built
        times["whole_frame"], _ = _timed(lambda: render_frame(layout, rig, wave, t + 0.05, 4, k,
                                                              scenes=scenes))
        times["whole_frame_fresh"], _ = _timed(lambda: render_frame(layout, rig, wave, t + 0.07,
                                                                    4, k))
        for name, s in times.items():
            best[name] = min(best.get(name, np.inf), s)
    base = best.pop("split_image")
    frame = f"{resolution[0]}x{resolution[1]}, Hs {100 * HS_M:g} cm, {mi.variant()}"
    return [{"name": f"{name}_wavy", "seconds": s, "baseline_s": base, "ratio": s / base,
             "frame": frame} for name, s in best.items()]


if __name__ == "__main__":
    quick = quick_flag(__doc__)
    print(f"machine: {machine()}")
    for r in run(quick=quick):
        print(f"{r['name']}: {r['seconds']:.3f} s, split image {r['baseline_s']:.3f} s, "
              f"ratio {r['ratio']:.2f} ({r['frame']})")
