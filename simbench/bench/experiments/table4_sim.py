"""Table IV from rendered frames: the boat pitched by beta = -5 / 0 / +5 deg.

The camera sits at the bow (0.41 m ahead of the pitch axis, 8.5 cm up), so pitching the
boat both tilts and lowers or raises it. The same stereo points are rectified
- by ``eq10_boat``, the paper's way: points expressed in the boat's (unrotated) frame,
  corrected by Eq. 10 with the rotation angle (sign as the paper's Table IV uses it, see
  replication); it needs beta, so it is this table's own column, not a depth method;
- by each configured depth method (default raw, Eq. 5, exact; plug-ins alike), given the
  true camera pose (what an IMU attitude provides).
Samples: median over each benchmark top's matched interior pixels (``chain.frames``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simbench.algorithms import N_WATER
from simbench.algorithms.camera import StereoRig, look_rotation, to_paper_frame
from simbench.algorithms.refraction import rectify_depth
from simbench.bench.chain.frames import render_frame, top_masks, top_medians
from simbench.bench.chain.pipeline import process
from simbench.bench.experiments.table2_sim import Table2Setup

BOW_M = 0.41
PAPER_COLUMN = "eq10_boat"
BETAS_DEG = (-5.0, 0.0, 5.0)


def pitched_rig(setup: Table2Setup, beta: float) -> StereoRig:
    """The rig with the boat pitched nose-down by beta (rad) about an axis BOW_M behind it."""
    rot_y = np.array([[np.cos(beta), 0, np.sin(beta)], [0, 1, 0], [-np.sin(beta), 0, np.cos(beta)]])
    center = rot_y @ np.array([BOW_M, 0.0, setup.height]) - np.array([BOW_M, 0.0, 0.0])
    rig = StereoRig.d435i(setup.height, setup.pitch, resolution=setup.resolution)
    return rig.moved(center, look_rotation(setup.pitch + beta))


def measure(setup: Table2Setup, betas_deg=BETAS_DEG) -> dict:
    """{beta: {column: (n_benchmarks,) samples in m, "pixels": counts}}; the columns are
    PAPER_COLUMN and every configured method."""
    layout = setup.layout()
    nominal = StereoRig.d435i(setup.height, setup.pitch, resolution=setup.resolution)
    out = {}
    for k, b in enumerate(betas_deg):
        rig = pitched_rig(setup, np.radians(b))
        frame = render_frame(layout, rig, None, 0.0, setup.spp, seed=setup.seed + k)
        tops = top_masks(frame.truth, layout)
        c = process(frame.left, frame.right, rig, setup.chain, N_WATER,
                    mask=np.any(list(tops.values()), axis=0))
        boat = to_paper_frame(nominal.left.to_world(rig.left.to_camera(c.raw_points_w)), nominal)
        # the paper's Table IV is Eq. 10 with beta's sign flipped (see bench.experiments.replication)
        eq10 = rectify_depth(boat[..., 0], boat[..., 1], boat[..., 2], nominal.height,
                             beta=-np.radians(b), n_water=N_WATER)
        medians, pixels = top_medians({PAPER_COLUMN: eq10, **c.depth}, c.matched, tops)
        out[b] = {m: np.array(list(v.values())) for m, v in medians.items()}
        out[b]["pixels"] = np.array(list(pixels.values()))
    return out


def run(cfg, out: Path, ctx) -> dict:
    """The ``table4_sim`` kind (registry runner)."""
    setup = Table2Setup.of(cfg)
    return {**write_table4_sim(out, measure(setup), setup), "code": setup.chain.identities()}


def write_table4_sim(out_dir: Path, samples: dict, setup: Table2Setup) -> dict:
    """tables/table4_sim.{csv,md}: per benchmark and beta, each method's depth (cm), its error
    ratio and the change against beta = 0 (the paper's 'mean error')."""
    from simbench.bench.experiments import paper_data as pd
    from simbench.io import write_table

    columns = (PAPER_COLUMN, *setup.chain.methods)
    header = ["Benchmark (cm)", "beta (deg)"]
    for m in columns:
        header += [f"{m} (cm)", f"{m} change vs beta 0 (cm)"]
    header += ["paper Table IV mean (cm)"]
    rows, summary = [], {}
    base = samples[0.0]
    for b in (-5.0, 5.0):
        s = samples[b]
        for i, d in enumerate(setup.depths):
            row = [round(100 * d, 1), b]
            for m in columns:
                row += [round(100 * s[m][i], 2), round(100 * (s[m][i] - base[m][i]), 2)]
            paper = pd.TABLE4_CM[int(b)][i].mean() if i < 7 else ""
            rows.append(row + [round(float(paper), 2) if paper != "" else ""])
        summary[b] = {m: {"error_ratio": float(np.nanmean(np.abs(s[m] - np.array(setup.depths))
                                                          / np.array(setup.depths))),
                          "max_abs_change_cm": float(np.nanmax(np.abs(s[m] - base[m])) * 100)}
                      for m in columns}
    caption = ("**Table IV from rendered frames** (boat pitched nose-down by beta; camera at the "
               "bow). eq10_boat: the paper's correction in the boat frame; every other column: that "
               "depth method given the true camera pose. "
               "Error ratios: " + "; ".join(f"beta {b:+g}: " + ", ".join(
                   f"{m} {100 * v['error_ratio']:.1f} %" for m, v in summary[b].items())
                   for b in (-5.0, 5.0)))
    write_table(out_dir, "table4_sim", header, rows, caption)
    return {str(b): v for b, v in summary.items()}

