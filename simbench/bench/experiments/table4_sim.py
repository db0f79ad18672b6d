"""Table IV from rendered frames: the boat pitched by beta = -5 / 0 / +5 deg.

The camera sits at the bow (0.41 m ahead of the pitch axis, 8.5 cm up), so pitching the
boat both tilts and lowers or raises it. Three ways to rectify the same stereo points:
- ``eq10``: the paper's way: points expressed in the boat's (unrotated) frame, corrected by
  Eq. 10 with the rotation angle (sign as the paper's Table IV uses it, see replication);
- ``eq5_pose``: points put into the level paper frame with the true camera pose (IMU
  attitude), then Eq. 5;
- ``exact``: the exact inverse with the true pose.
Samples: median over each benchmark top's valid interior pixels.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy import ndimage

from simbench.algorithms.camera import StereoRig, look_rotation, to_paper_frame
from simbench.algorithms.refraction import rectify_depth

from simbench.bench.experiments.table2_sim import Table2Setup

BOW_M = 0.41
METHODS = ("raw", "eq10", "eq5_pose", "exact")


def pitched_rig(setup: Table2Setup, beta: float) -> StereoRig:
    """The rig with the boat pitched nose-down by beta (rad) about an axis BOW_M behind it."""
    rot_y = np.array([[np.cos(beta), 0, np.sin(beta)], [0, 1, 0], [-np.sin(beta), 0, np.cos(beta)]])
    center = rot_y @ np.array([BOW_M, 0.0, setup.height]) - np.array([BOW_M, 0.0, 0.0])
    rig = StereoRig.d435i(setup.height, setup.pitch, resolution=setup.resolution)
    return rig.moved(center, look_rotation(setup.pitch + beta))


def measure(setup: Table2Setup, betas_deg=(-5.0, 0.0, 5.0)) -> dict:
    """{beta: {method: (n_benchmarks,) samples in m}} plus pixel counts."""
    from simbench.render import render_stereo, scene_parts
    from simbench.scenes.layout import benchmark_layout

    from simbench.bench.chain.pipeline import process

    layout = benchmark_layout(setup.depths, setup.ranges, setup.bearings, seed=setup.seed,
                              seabed_depth=setup.seabed_depth, top_size=setup.top_size)
    nominal = StereoRig.d435i(setup.height, setup.pitch, resolution=setup.resolution)
    parts = scene_parts(layout)
    out = {}
    for k, b in enumerate(betas_deg):
        rig = pitched_rig(setup, np.radians(b))
        frame = render_stereo(parts, rig, setup.spp, seed=setup.seed + k)
        tops = [ndimage.binary_erosion((frame.truth.object_ids == o.obj_id)
                                       & (np.abs(frame.truth.true_points[..., 2] - o.top_z) < 1e-3), iterations=2)
                for o in layout.obstacles]
        c = process(frame.left, frame.right, rig, 1.333, exact_mask=np.any(tops, axis=0),
                    matcher=setup.matcher)
        boat = to_paper_frame(nominal.left.to_world(rig.left.to_camera(c.raw_points_w)), nominal)
        # the paper's Table IV is Eq. 10 with beta's sign flipped (see bench.replication)
        eq10 = rectify_depth(boat[..., 0], boat[..., 1], boat[..., 2], nominal.height,
                             beta=-np.radians(b), n_water=1.333)
        depth = {"raw": boat[..., 2], "eq10": eq10, "eq5_pose": c.depth_eq5, "exact": c.depth_exact}
        out[b] = {m: np.array([np.median(depth[m][t & np.isfinite(c.depth_raw)])
                               if (t & np.isfinite(c.depth_raw)).sum() >= 10 else np.nan for t in tops])
                  for m in METHODS}
        out[b]["pixels"] = np.array([int((t & np.isfinite(c.depth_raw)).sum()) for t in tops])
    return out


def write_table4_sim(out_dir: Path, samples: dict, setup: Table2Setup) -> dict:
    """tables/table4_sim.{csv,md}: per benchmark and beta, each method's depth (cm), its error
    ratio and the change against beta = 0 (the paper's 'mean error')."""
    from simbench.bench.experiments import paper_data as pd
    from simbench.io import write_table

    header = ["Benchmark (cm)", "beta (deg)"]
    for m in METHODS:
        header += [f"{m} (cm)", f"{m} change vs beta 0 (cm)"]
    header += ["paper Table IV mean (cm)"]
    rows, summary = [], {}
    base = samples[0.0]
    for b in (-5.0, 5.0):
        s = samples[b]
        for i, d in enumerate(setup.depths):
            row = [round(100 * d, 1), b]
            for m in METHODS:
                row += [round(100 * s[m][i], 2), round(100 * (s[m][i] - base[m][i]), 2)]
            paper = pd.TABLE4_CM[int(b)][i].mean() if i < 7 else ""
            rows.append(row + [round(float(paper), 2) if paper != "" else ""])
        summary[b] = {m: {"error_ratio": float(np.nanmean(np.abs(s[m] - np.array(setup.depths))
                                                          / np.array(setup.depths))),
                          "max_abs_change_cm": float(np.nanmax(np.abs(s[m] - base[m])) * 100)}
                      for m in METHODS}
    caption = ("**Table IV from rendered frames** (boat pitched nose-down by beta; camera at the "
               "bow). eq10: the paper's correction in the boat frame; eq5_pose: the level frame "
               "from the true pose, then Eq. 5; exact: the exact inverse with the true pose. "
               "Error ratios: " + "; ".join(f"beta {b:+g}: " + ", ".join(
                   f"{m} {100 * v['error_ratio']:.1f} %" for m, v in summary[b].items())
                   for b in (-5.0, 5.0)))
    write_table(out_dir, "table4_sim", header, rows, caption)
    return {str(b): v for b, v in summary.items()}

