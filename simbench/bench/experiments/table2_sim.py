"""Table II from rendered stereo: benchmark tops at the paper's depths, seen through (wavy)
water by a D435i at 8.5 cm, measured by the configured matcher and corrected by each
configured depth method (default raw, Eq. 5, exact; plug-ins alike).

Each benchmark is a box whose flat top sits at the true depth; a sample is the median
depth over the matched pixels of the top's interior (``chain.frames``), one sample per
wave phase. The methods assume calm water (they do not know the waves), as on the boat.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from simbench.algorithms import N_WATER
from simbench.algorithms.camera import StereoRig
from simbench.bench.chain.frames import MIN_TOP_PIXELS, jonswap_sea, render_frame, top_masks, top_medians
from simbench.bench.chain.pipeline import Chain, process
from simbench.bench.config import DEFAULT_METHODS, BenchmarkTops
from simbench.render.scene_cache import SceneCache
from simbench.scenes.layout import benchmark_layout


_TOPS = BenchmarkTops().benchmarks_si()


@dataclass(frozen=True)
class Table2Setup:
    """Benchmarks and camera. Lengths in m, angles in rad.

    depths: true top depths; ranges, bearings: horizontal position from the camera's foot;
    height, pitch: the camera; hs, tp: the sea (hs = 0: calm); times: frame times (s), one
    sample each; seed: wave phases; resolution, spp: rendering; chain: matcher and methods.
    """

    # the paper's benchmarks (config.BenchmarkTops, stated once there in cm and deg)
    depths: tuple[float, ...] = tuple(_TOPS["depths_m"])
    ranges: tuple[float, ...] = tuple(_TOPS["ranges_m"])
    bearings: tuple[float, ...] = tuple(_TOPS["bearings_rad"])
    height: float = 0.085
    pitch: float = np.radians(25.0)
    hs: float = 0.01
    tp: float = 1.5
    times: tuple[float, ...] = (0.0, 0.4, 0.8)
    seed: int = 0
    resolution: tuple[int, int] = (848, 480)
    spp: int = 4
    top_size: float = _TOPS["top_size_m"]
    seabed_depth: float = _TOPS["seabed_depth_m"]
    chain: Chain = field(default_factory=lambda: Chain("multirow", DEFAULT_METHODS))

    @classmethod
    def of(cls, cfg) -> "Table2Setup":
        """The setup of a ``table2_sim`` / ``table4_sim`` config (cm, deg -> m, rad)."""
        b = cfg.benchmarks_si()
        return cls(depths=tuple(b["depths_m"]), ranges=tuple(b["ranges_m"]),
                   bearings=tuple(b["bearings_rad"]), height=cfg.camera_height_m,
                   pitch=float(np.radians(cfg.pitch_deg)), hs=cfg.hs_m, tp=cfg.tp_s,
                   times=cfg.times_s, seed=cfg.seed, resolution=tuple(cfg.resolution),
                   spp=cfg.spp, top_size=b["top_size_m"], seabed_depth=b["seabed_depth_m"],
                   chain=Chain.of(cfg))

    def layout(self):
        return benchmark_layout(self.depths, self.ranges, self.bearings, seed=self.seed,
                                seabed_depth=self.seabed_depth, top_size=self.top_size)


@dataclass(frozen=True, eq=False)
class Table2Samples:
    """samples: {method: (n_benchmarks, n_times) depths in m}; pixels: matched top pixels
    behind each sample; NaN where a top had too few (``frames.MIN_TOP_PIXELS``)."""

    depths: np.ndarray
    samples: dict[str, np.ndarray]
    pixels: np.ndarray
    variant: str


def measure(s: Table2Setup = Table2Setup()) -> Table2Samples:
    """Render every phase and take one sample per benchmark, phase and method."""
    layout = s.layout()
    rig = StereoRig.d435i(s.height, s.pitch, resolution=s.resolution)
    wave = jonswap_sea(s.hs, s.tp, s.seed)
    ids = [ob.obj_id for ob in layout.obstacles[:len(s.depths)]]
    shape = (len(ids), len(s.times))
    samples = {m: np.full(shape, np.nan) for m in s.chain.methods}
    pixels = np.zeros(shape)
    variant = ""
    scenes = SceneCache()  # the phases differ only in the sea: one scene, updated in place
    for j, t in enumerate(s.times):
        frame = render_frame(layout, rig, wave, t, s.spp, seed=s.seed + 2 * j, scenes=scenes)
        variant = frame.variant
        tops = {k: m for k, m in top_masks(frame.truth, layout).items() if k in ids}
        c = process(frame.left, frame.right, rig, s.chain, N_WATER, mask=np.any(list(tops.values()), axis=0))
        medians, counts = top_medians(c.depth, c.matched, tops)
        for i, k in enumerate(ids):
            pixels[i, j] = counts[k]
            for m in s.chain.methods:
                samples[m][i, j] = medians[m][k]
    return Table2Samples(np.asarray(s.depths), samples, pixels, variant)


def run(cfg, out: Path, ctx) -> dict:
    """The ``table2_sim`` kind (registry runner)."""
    setup = Table2Setup.of(cfg)
    samples = measure(setup)
    return {**write_table2_sim(out, samples, setup), "variant": samples.variant,
            "code": setup.chain.identities()}


def write_table2_sim(out_dir, samples: Table2Samples, setup: Table2Setup) -> dict:
    """tables/table2_sim.{csv,md}, figures/table2_sim.png; returns the summary numbers."""
    from simbench.bench.experiments import paper_data as pd
    from simbench.io import save_figure, write_table
    from simbench.bench.experiments.replication import mean_std_ratio

    truth_cm = samples.depths * 100
    methods = tuple(samples.samples)
    n_times = next(iter(samples.samples.values())).shape[1]
    cols = {name: mean_std_ratio(samples.samples[name] * 100, truth_cm) for name in methods}
    header = ["Benchmark (cm)"]
    for name in methods:
        header += [f"{name} S{j + 1}" for j in range(n_times)]
        header += [f"{name} mean", f"{name} std", f"{name} ratio %"]
    header += ["paper raw mean", "paper rect mean"]
    rows = []
    for i, b in enumerate(truth_cm):
        row = [round(b, 1)]
        for name in methods:
            mean, std, ratio = cols[name]
            row += [round(v, 2) for v in samples.samples[name][i] * 100]
            row += [round(mean[i], 2), round(std[i], 2),
                    round(100 * ratio[i], 2) if np.isfinite(ratio[i]) else "failed"]
        paper = i < len(pd.BENCHMARK_CM) and abs(pd.BENCHMARK_CM[i] - b) < 1e-6
        row += [pd.TABLE2_RAW_MEAN_CM[i] if paper else "", pd.TABLE2_RECT_MEAN_CM[i] if paper else ""]
        rows.append(row)
    sampled = np.isfinite(samples.pixels) & (samples.pixels >= MIN_TOP_PIXELS)
    missing = [f"{b:g}" for b, ok in zip(truth_cm, sampled.any(axis=1)) if not ok]
    # a benchmark a method could not measure in every wave phase is FAILED for that method
    # (its mean has a NaN sample): reported as failed, never averaged away
    failed = {n: [float(round(b, 6)) for b, r in zip(truth_cm, cols[n][2]) if not np.isfinite(r)]
              for n in methods}
    averaged = {n: int(np.isfinite(cols[n][2]).sum()) for n in methods}
    avg = {n: float(np.mean(cols[n][2][np.isfinite(cols[n][2])])) if averaged[n] else None
           for n in methods}
    pct = lambda v: "failed" if v is None else round(100 * v, 2)  # noqa: E731
    rows.append(["Average"] + sum(([""] * (n_times + 2) + [pct(avg[n])] for n in methods), [])
                + ["", ""])
    caption = (f"**Table II from rendered stereo** (cm; camera {setup.height * 100:.1f} cm, pitch "
               f"{np.degrees(setup.pitch):.0f} deg, sea Hs {setup.hs * 100:.1f} cm, matcher "
               f"{setup.chain.matcher}, {samples.variant}). Average error ratio: "
               + ", ".join(f"{n} {pct(avg[n])} % over {averaged[n]} of {len(truth_cm)} benchmarks"
                           + (f" (FAILED: {', '.join(f'{b:g}' for b in failed[n])} cm)" if failed[n] else "")
                           for n in methods)
               + " (paper: 74.38 % raw, 11.91 % rectified from its table). Samples are medians "
               "over each top's matched interior pixels, one per wave phase."
               + (f" **Not in the average (no top pixels matched): {', '.join(missing)} cm.**"
                  if missing else ""))
    write_table(out_dir, "table2_sim", header, rows, caption)
    _figure(out_dir, truth_cm, cols, setup, save_figure)
    return {"average_ratio": avg, "pixels_min": float(np.nanmin(samples.pixels)),
            "benchmarks_missing_cm": [float(m) for m in missing],
            "benchmarks_failed_cm": failed, "benchmarks_averaged": averaged}


def _figure(out_dir, truth_cm, cols, setup: Table2Setup, save_figure):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(truth_cm, truth_cm, "k--", label="benchmark (truth)")
    for name, marker in zip(cols, "os^vD<>ph*"):
        mean, std, _ = cols[name]
        ax.errorbar(truth_cm, mean, std, fmt=marker + "-", capsize=3, label=name)
    ax.set(xlabel="benchmark depth (cm)", ylabel="measured depth (cm)",
           title=f"Table II simulated: h {setup.height * 100:.1f} cm, pitch "
                 f"{np.degrees(setup.pitch):.0f} deg, Hs {setup.hs * 100:.1f} cm")
    ax.legend()
    ax.grid(alpha=0.3)
    save_figure(fig, Path(out_dir) / "figures" / "table2_sim.png")
