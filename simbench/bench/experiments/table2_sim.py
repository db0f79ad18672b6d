"""Table II from rendered stereo: benchmark tops at the paper's depths, seen through (wavy)
water by a D435i at 8.5 cm, measured by SGBM, corrected by Eq. 5 and by the exact inverse.

Each benchmark is a box whose flat top sits at the true depth; a sample is the median
depth over the valid pixels of the top's interior (mask eroded by 2 px), one sample per
wave phase. The corrections assume calm water (they do not know the waves), as on the boat.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from simbench.algorithms.camera import StereoRig
from simbench.render import render_stereo, scene_parts
from simbench.render.parts import TRUTH_GRID_M, truth_surface
from simbench.scenes.layout import benchmark_layout
from simbench.wave import Spectrum, WaveField

from simbench.bench.chain.pipeline import process


@dataclass(frozen=True)
class Table2Setup:
    """Benchmarks and camera. Lengths in m, angles in rad.

    depths: true top depths; ranges, bearings: horizontal position from the camera's foot;
    height, pitch: the camera; hs, tp: the sea (hs = 0: calm); times: frame times (s), one
    sample each; seed: wave phases; resolution, spp: rendering.
    """

    depths: tuple[float, ...] = (0.11, 0.14, 0.17, 0.20, 0.21, 0.29, 0.38)
    # the mean horizontal range of each benchmark's samples, recovered from Table II (cm / 100)
    ranges: tuple[float, ...] = (0.677, 0.556, 0.502, 0.709, 0.711, 0.568, 0.749)
    bearings: tuple[float, ...] = tuple(np.radians([-27.0, -18.0, -9.0, 0.0, 9.0, 18.0, 27.0]))
    height: float = 0.085
    pitch: float = np.radians(25.0)
    hs: float = 0.01
    tp: float = 1.5
    times: tuple[float, ...] = (0.0, 0.4, 0.8)
    seed: int = 0
    resolution: tuple[int, int] = (848, 480)
    spp: int = 4
    top_size: float = 0.1
    seabed_depth: float = 0.45
    matcher: str = "multirow"


@dataclass(frozen=True, eq=False)
class Table2Samples:
    """Samples (n_benchmarks, n_times) in m of the raw, Eq. 5 and exact depths, and the
    number of valid top pixels behind each; NaN where a top had no valid pixel."""

    depths: np.ndarray
    raw: np.ndarray
    eq5: np.ndarray
    exact: np.ndarray
    pixels: np.ndarray
    variant: str


def _wave(s: Table2Setup):
    if s.hs <= 0:
        return None
    return WaveField.from_spectrum(Spectrum.jonswap(s.hs, s.tp), 64, seed=s.seed)


def _top_masks(truth, layout, n: int) -> list[np.ndarray]:
    out = []
    for k, ob in enumerate(layout.obstacles[:n], start=1):
        top = (truth.object_ids == k) & (np.abs(truth.true_points[..., 2] - ob.top_z) < 1e-3)
        out.append(ndimage.binary_erosion(top, iterations=2))
    return out


def measure(s: Table2Setup = Table2Setup()) -> Table2Samples:
    """Render every phase and take one sample per benchmark and phase."""
    layout = benchmark_layout(s.depths, s.ranges, s.bearings, seabed_depth=s.seabed_depth,
                              top_size=s.top_size, seed=s.seed)
    rig = StereoRig.d435i(s.height, s.pitch, resolution=s.resolution)
    wave = _wave(s)
    shape = (len(s.depths), len(s.times))
    raw, eq5, exact, pixels = (np.full(shape, np.nan) for _ in range(4))
    variant = ""
    for j, t in enumerate(s.times):
        surface = None if wave is None else truth_surface(wave, t, layout.extent, TRUTH_GRID_M)
        frame = render_stereo(scene_parts(layout, wave, t), rig, s.spp, seed=s.seed + 2 * j,
                              surface=surface)
        variant = frame.variant
        tops = _top_masks(frame.truth, layout, len(s.depths))
        c = process(frame.left, frame.right, rig, 1.333, exact_mask=np.any(tops, axis=0),
                    matcher=s.matcher)
        for i, top in enumerate(tops):
            sel = top & np.isfinite(c.depth_raw)
            pixels[i, j] = sel.sum()
            if sel.any():
                raw[i, j], eq5[i, j], exact[i, j] = (float(np.median(d[sel])) for d in
                                                     (c.depth_raw, c.depth_eq5, c.depth_exact))
    return Table2Samples(np.asarray(s.depths), raw, eq5, exact, pixels, variant)


def write_table2_sim(out_dir, samples: Table2Samples, setup: Table2Setup) -> dict:
    """tables/table2_sim.{csv,md}, figures/table2_sim.png; returns the summary numbers."""
    from simbench.bench.experiments import paper_data as pd
    from simbench.io import save_figure, write_table
    from simbench.bench.experiments.replication import mean_std_ratio

    truth_cm = samples.depths * 100
    cols = {name: mean_std_ratio(getattr(samples, name) * 100, truth_cm)
            for name in ("raw", "eq5", "exact")}
    header = ["Benchmark (cm)"]
    for name in ("raw", "eq5", "exact"):
        header += [f"{name} S{j + 1}" for j in range(samples.raw.shape[1])]
        header += [f"{name} mean", f"{name} std", f"{name} ratio %"]
    header += ["paper raw mean", "paper rect mean"]
    rows = []
    for i, b in enumerate(truth_cm):
        row = [round(b, 1)]
        for name in ("raw", "eq5", "exact"):
            mean, std, ratio = cols[name]
            row += [round(v, 2) for v in getattr(samples, name)[i] * 100]
            row += [round(mean[i], 2), round(std[i], 2), round(100 * ratio[i], 2)]
        paper = i < len(pd.BENCHMARK_CM) and abs(pd.BENCHMARK_CM[i] - b) < 1e-6
        row += [pd.TABLE2_RAW_MEAN_CM[i] if paper else "", pd.TABLE2_RECT_MEAN_CM[i] if paper else ""]
        rows.append(row)
    avg = {name: float(np.nanmean(cols[name][2])) for name in cols}
    rows.append(["Average"] + sum(([""] * (samples.raw.shape[1] + 2) + [round(100 * avg[n], 2)]
                                   for n in ("raw", "eq5", "exact")), []) + ["", ""])
    caption = (f"**Table II from rendered stereo** (cm; camera {setup.height * 100:.1f} cm, pitch "
               f"{np.degrees(setup.pitch):.0f} deg, sea Hs {setup.hs * 100:.1f} cm, {samples.variant}). "
               f"Average error ratio: raw {100 * avg['raw']:.2f} %, Eq. 5 {100 * avg['eq5']:.2f} %, "
               f"exact {100 * avg['exact']:.2f} % (paper: 74.38 % raw, 11.91 % rectified from its "
               "table). Samples are medians over each top's valid pixels, one per wave phase.")
    write_table(out_dir, "table2_sim", header, rows, caption)
    _figure(out_dir, truth_cm, cols, save_figure)
    return {"average_ratio": avg, "pixels_min": float(np.nanmin(samples.pixels))}


def _figure(out_dir, truth_cm, cols, save_figure):
    import matplotlib.pyplot as plt
    from pathlib import Path

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(truth_cm, truth_cm, "k--", label="benchmark (truth)")
    for name, marker in (("raw", "o"), ("eq5", "s"), ("exact", "^")):
        mean, std, _ = cols[name]
        ax.errorbar(truth_cm, mean, std, fmt=marker + "-", capsize=3, label=name)
    ax.set(xlabel="benchmark depth (cm)", ylabel="measured depth (cm)",
           title="Table II simulated: raw, Eq. 5 and exact")
    ax.legend()
    ax.grid(alpha=0.3)
    save_figure(fig, Path(out_dir) / "figures" / "table2_sim.png")
