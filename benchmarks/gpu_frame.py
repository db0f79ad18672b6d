"""One whole wavy frame (``bench_frame``'s: harbor, Hs 2 cm, 848x480, 4 spp; stereo pair +
per-pixel truth + mesh update) on the GPU beside the CPU: frames/s per Mitsuba variant.

Each variant runs in its own process (``SIMBENCH_VARIANT``; a process holds one variant):
``cuda_ad_rgb`` when Mitsuba finds a CUDA device, and the CPU's ``llvm_ad_rgb`` as the
same-run baseline. The numba kernels (Fermat crossings, the exact correction) run on the CPU
in both. Without a GPU it says so, times the CPU alone and exits 0 (not a ``bench_*`` file:
``run_all.py`` does not run it).
Run ``python benchmarks/gpu_frame.py [--quick]`` (quick: 212x120, one frame).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

from _common import machine, quick_flag

CHILD = """
import json, sys, time
sys.path.insert(0, {here!r})
import bench_frame
import numpy as np
from simbench.algorithms.camera import StereoRig
from simbench.bench.chain.frames import jonswap_sea, render_frame
from simbench.render.variant import mitsuba
from simbench.scenes.layout import harbor_layout

res = {res!r}
layout, wave = harbor_layout(0), jonswap_sea(bench_frame.HS_M, bench_frame.TP_S, 0)
rig = StereoRig.d435i(0.085, np.radians(25), resolution=res)
render_frame(layout, rig, wave, 0.5, 4, 0)  # JIT compile
times = []
for k in range({frames}):
    t0 = time.perf_counter()
    render_frame(layout, rig, wave, 1.0 + 0.1 * k, 4, k)
    times.append(time.perf_counter() - t0)
print(json.dumps({{"variant": mitsuba().variant(), "seconds": min(times)}}))
"""


def has_cuda() -> bool:
    """True when Mitsuba's cuda_ad_rgb variant starts here (a CUDA device and driver)."""
    probe = "import mitsuba as mi; mi.set_variant('cuda_ad_rgb'); import drjit as dr; print(dr.has_backend(dr.JitBackend.CUDA))"
    try:
        out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return out.returncode == 0 and out.stdout.strip().endswith("True")


def time_variant(variant: str, quick: bool) -> dict:
    """{variant, seconds} of one frame under ``variant``, in a child process."""
    import bench_frame

    res = bench_frame.QUICK_RESOLUTION if quick else bench_frame.RESOLUTION
    code = CHILD.format(here=os.path.dirname(os.path.abspath(__file__)), res=tuple(res),
                        frames=1 if quick else 3)
    env = {**os.environ, "SIMBENCH_VARIANT": variant}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


if __name__ == "__main__":
    quick = quick_flag(__doc__)
    print(f"machine: {machine()}")
    cpu = time_variant("llvm_ad_rgb", quick)
    print(f"CPU ({cpu['variant']}): {cpu['seconds']:.3f} s/frame, {1 / cpu['seconds']:.2f} frames/s")
    if not has_cuda():
        print("GPU: none here (Mitsuba's cuda_ad_rgb does not start): no GPU figure")
        sys.exit(0)
    gpu = time_variant("cuda_ad_rgb", quick)
    print(f"GPU ({gpu['variant']}): {gpu['seconds']:.3f} s/frame, {1 / gpu['seconds']:.2f} frames/s, "
          f"{cpu['seconds'] / gpu['seconds']:.1f}x the CPU")
