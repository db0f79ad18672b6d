"""Rendering costs on one 848x480 fig. 11 frame, as ratios to baselines measured in this run.

- split integrator (4 spp) vs Mitsuba's volpath reference (4 spp): one image each;
- per-pixel truth (ray casts + Fermat apparent depth) vs the split image;
- the refraction-tolerant matcher (``match_multirow``: plain SGBM, the vertical-disparity field,
  one SGBM pass on the field-warped band, ZNCC selection) vs plain SGBM on the rendered pair;
  its target is <= 5x; each matcher's result also carries its quality against the truth's
  disparity f B / apparent depth: ``valid`` (share of the truth's valid pixels it matched)
  and ``over_1px`` (share of those matches more than 1 px off).
The first render of a process pays the JIT compile; every case is timed after a warm-up.
Run ``python benchmarks/bench_render.py [--quick]``; ``run()`` returns the numbers for run_all.py.
``quick`` renders a 212x120 frame (same FOV, scene and integrators) and times both matchers best
of 2 instead of 3: the same code paths, noisier ratios.
"""

from __future__ import annotations

import numpy as np

from _common import best, machine, quick_flag

RESOLUTION, QUICK_RESOLUTION = (848, 480), (212, 120)


def run(quick: bool = False) -> list[dict]:
    from simbench.algorithms.camera import StereoRig
    from simbench.algorithms.stereo import match, match_multirow
    from simbench.render import scene_parts, split_integrator
    from simbench.render.mitsuba_scene import build_scene
    from simbench.render.stereo_render import integrator_dict, render_linear, to_mono8
    from simbench.render.truth import pixel_truth
    from simbench.render.variant import mitsuba
    from simbench.scenes.layout import fig11_layout

    mi = mitsuba()
    split_integrator.register(mi)
    parts = scene_parts(fig11_layout(0))
    resolution = QUICK_RESOLUTION if quick else RESOLUTION
    rig = StereoRig.d435i(0.085, np.radians(25), resolution=resolution)
    built = {k: build_scene(mi, parts, rig, integrator_dict(parts, k), 4, 0) for k in ("fresnel_split", "path")}
    times = {k: best(lambda b=b: render_linear(mi, b, 0, 4, 0), 2) for k, b in built.items()}
    t_truth = best(lambda: pixel_truth(mi, built["fresnel_split"], rig, 1.333), 2)
    truth = pixel_truth(mi, built["fresnel_split"], rig, 1.333)
    left = to_mono8(render_linear(mi, built["fresnel_split"], 0, 4, 0))
    right = to_mono8(render_linear(mi, built["fresnel_split"], 1, 4, 1))
    repeats = 2 if quick else 3
    t_sgbm = best(lambda: match(left, right), repeats)
    t_multi = best(lambda: match_multirow(left, right), repeats)
    quality = {name: _quality(fn(left, right), truth, rig) for name, fn in
               (("sgbm", match), ("multirow", match_multirow))}
    variant = mi.variant()
    frame = f"{resolution[0]}x{resolution[1]}"
    return [
        {"name": f"split_integrator_4spp ({variant})", "seconds": times["fresnel_split"],
         "baseline_s": times["path"], "ratio": times["fresnel_split"] / times["path"], "frame": frame},
        {"name": "pixel_truth_frame", "seconds": t_truth, "baseline_s": times["fresnel_split"],
         "ratio": t_truth / times["fresnel_split"], "frame": frame},
        {"name": "match_multirow_frame", "seconds": t_multi, "baseline_s": t_sgbm,
         "ratio": t_multi / t_sgbm, "frame": frame, "multirow": quality["multirow"],
         "sgbm": quality["sgbm"]},
    ]


def _quality(disparity: np.ndarray, truth, rig) -> dict:
    """{valid: share of the truth's valid pixels matched, over_1px: share of those matches
    more than 1 px from the truth's disparity f B / apparent depth}."""
    ok = truth.valid
    true_d = rig.focal_baseline / truth.apparent_depth[ok]
    got = disparity[ok]
    matched = np.isfinite(got)
    off = np.abs(got[matched] - true_d[matched]) > 1.0
    return {"valid": float(matched.mean()), "over_1px": float(off.mean()) if off.size else 0.0}


if __name__ == "__main__":
    quick = quick_flag(__doc__)
    print(f"machine: {machine()}")
    for r in run(quick=quick):
        print(f"{r['name']}: {r['seconds']:.3f} s, baseline {r['baseline_s']:.3f} s, ratio {r['ratio']:.2f}")
        for name in ("sgbm", "multirow"):
            if name in r:
                print(f"  {name}: valid {100 * r[name]['valid']:.1f} %, "
                      f"> 1 px {100 * r[name]['over_1px']:.2f} %")
