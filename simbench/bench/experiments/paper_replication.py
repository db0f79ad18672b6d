"""Write the paper replication: tables (CSV + Markdown), figures (PNG), summary.json, report.md."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simbench.bench.experiments import paper_data as pd
from simbench.bench.experiments import replication as rp
from simbench.bench.config import PaperReplication, dump_toml
from simbench.bench.experiments.eq5_error import ErrorGrid, breakdown_rows, error_grid
from simbench.io import atomic_write_text, percent, save_figure, write_json, write_table




def _r(x, nd=2) -> float:
    return round(float(x), nd) + 0.0  # no "-0.0" in tables


def _table2(out: Path, t: rp.Table2) -> str:
    header = ["Benchmark (cm)", "Raw S1", "Raw S2", "Raw S3", "Raw mean", "Raw std", "Raw ratio %",
              "Raw ratio % (paper)", "Rect S1", "Rect S2", "Rect S3", "Rect mean", "Rect std",
              "Rect ratio %", "Rect ratio % (paper)"]
    rows = []
    for i, b in enumerate(pd.BENCHMARK_CM):
        rows.append([b, *pd.TABLE2_RAW_CM[i], _r(t.raw_mean[i]), _r(t.raw_std[i]),
                     percent(t.raw_ratio[i]), pd.TABLE2_RAW_RATIO_PCT[i], *pd.TABLE2_RECT_CM[i],
                     _r(t.rect_mean[i]), _r(t.rect_std[i]), percent(t.rect_ratio[i]),
                     pd.TABLE2_RECT_RATIO_PCT[i]])
    rows.append(["Average", "", "", "", "", "", percent(t.raw_average),
                 _r(pd.TABLE2_RAW_RATIO_PCT.mean()), "", "", "", "", "", percent(t.rect_average),
                 _r(pd.TABLE2_RECT_RATIO_PCT.mean())])
    caption = (
        "**Table II recomputed** (depths in cm; error ratio = |mean - benchmark| / benchmark). "
        f"The table's own averages are {percent(t.raw_average)} % raw and {percent(t.rect_average)} % "
        f"rectified, an improvement of {percent(t.improvement)} points; the abstract claims "
        f"{pd.ABSTRACT_RAW_RATIO_PCT} % raw, {pd.ABSTRACT_RECT_RATIO_PCT} % rectified and "
        f"{pd.ABSTRACT_IMPROVEMENT_PCT} % improvement. The raw average agrees; the rectified "
        "average does not: the abstract's 8.94 % is not the mean of the table's rectified column.")
    write_table(out, "table2", header, rows, caption)
    return caption


def _ranges(out: Path, ranges: np.ndarray) -> dict:
    rows = [[b, *np.round(ranges[i], 2)] for i, b in enumerate(pd.BENCHMARK_CM)]
    lo, hi = float(ranges.min()), float(ranges.max())
    ok = abs(lo - pd.STATED_RANGE_CM[0]) < 0.05 and abs(hi - pd.STATED_RANGE_CM[1]) < 0.05
    caption = (f"**Horizontal range (cm) of each Table II sample**, Eq. 5 inverted from its raw and "
               f"rectified depth (h = {pd.CAMERA_HEIGHT_CM} cm, n = {pd.N_WATER}). Recovered span "
               f"{lo:.2f}-{hi:.2f} cm; the paper states {pd.STATED_RANGE_CM[0]}-"
               f"{pd.STATED_RANGE_CM[1]} cm: {'they agree' if ok else 'they DISAGREE'}.")
    write_table(out, "table2_ranges", ["Benchmark (cm)", "Sample 1", "Sample 2", "Sample 3"], rows,
                caption)
    return {"min_cm": lo, "max_cm": hi, "stated_cm": list(pd.STATED_RANGE_CM), "agrees": ok}


def _table4(out: Path, flipped, printed) -> dict:
    header = ["Benchmark (cm)", "beta label", "Case 1", "Case 2", "Case 3", "Mean", "Std",
              "Error ratio %", "Mean error", "Paper Case 1", "Paper Case 2", "Paper Case 3",
              "Diff 1", "Diff 2", "Diff 3", "Paper mean error"]
    rows = []
    for col in flipped:
        for i, b in enumerate(pd.BENCHMARK_CM):
            s, p = col.samples[i], col.published[i]
            rows.append([b, col.beta_label_deg, *np.round(s, 2), _r(col.mean[i]), _r(col.std[i]),
                         percent(col.ratio[i]), _r(col.mean_error[i]), *p, *np.round(s - p, 2),
                         pd.TABLE4_MEAN_ERROR_CM[col.beta_label_deg][i]])
    worst = max(c.max_abs_diff for c in flipped)
    worst_printed = max(c.max_abs_diff for c in printed)
    rounding = rp.table4_rounding_check()
    caption = (
        "**Table IV recomputed** with Eq. 10 from the recovered ranges (cm). The published "
        "columns match Eq. 10 as printed only with beta's sign flipped: the column labelled "
        f"beta = -5 deg is Eq. 10 at beta = +5 deg and vice versa (largest cell difference "
        f"{worst:.3f} cm; moving Table II's inputs within their +-0.05 cm print rounding "
        f"reproduces every cell to {rounding:.4f} cm, i.e. to Table IV's own precision; with "
        f"the labels taken as printed the difference is {worst_printed:.2f} cm). Eq. 10's incidence angle is taken from the "
        "rotated lengths, tan(theta) = (r - h sin beta) / (h cos beta + z).")
    write_table(out, "table4", header, rows, caption)
    return {"max_abs_diff_cm_sign_flipped": worst, "max_abs_diff_cm_as_printed": worst_printed,
            "max_diff_cm_within_table2_rounding": rounding,
            "sign_flipped": worst < worst_printed}


def _fig9(out: Path, t: rp.Table2) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    b = pd.BENCHMARK_CM
    ax.plot(b, b, "k--", label="benchmark (truth)")
    ax.errorbar(b, t.raw_mean, t.raw_std, fmt="o-", capsize=3, label="raw depth (mean +- std)")
    ax.errorbar(b, t.rect_mean, t.rect_std, fmt="s-", capsize=3, label="rectified, Eq. 5")
    ax.set(xlabel="benchmark depth (cm)", ylabel="measured depth (cm)",
           title="Fig. 9 replicated: mean raw and rectified depth")
    ax.legend()
    ax.grid(alpha=0.3)
    save_figure(fig, out / "figures" / "fig9_depths.png")


def _fig10(out: Path, betas: np.ndarray, change: np.ndarray) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(betas, change, "o-", label="+beta in Eq. 10 as printed")
    ax.plot(betas, rp.fig10_curve(-betas), "s-", label="-beta (the paper's +beta, by Table IV)")
    ax.axhspan(-0.5, 0.5, color="g", alpha=0.1, label="+-0.5 cm (paper: 'within 0.5 cm')")
    ax.set(xlabel="rotation angle beta (deg)", ylabel="rectified depth change (cm)",
           title="Fig. 10 replicated: h 8.5 cm, apparent 15 cm, range 70 cm")
    ax.legend()
    ax.grid(alpha=0.3)
    save_figure(fig, out / "figures" / "fig10_rotation.png")


def _eq5_figure(out: Path, grid: ErrorGrid) -> None:
    import matplotlib.pyplot as plt

    bearings = [0, len(grid.bearing_deg) // 2, len(grid.bearing_deg) - 1]
    fig, axes = plt.subplots(len(grid.pitch_deg), len(bearings),
                             figsize=(4 * len(bearings), 2.8 * len(grid.pitch_deg)), squeeze=False,
                             layout="constrained")
    extent = [grid.range_m[0], grid.range_m[-1], grid.depth_m[0] * 100, grid.depth_m[-1] * 100]
    for i, pitch in enumerate(grid.pitch_deg):
        for j, k in enumerate(bearings):
            err = np.where(grid.visible[i, :, k, :], 100 * grid.eq5[i, :, k, :], np.nan)
            im = axes[i, j].imshow(err.T, origin="lower", aspect="auto", extent=extent,
                                   cmap="RdBu_r", vmin=-20, vmax=20)
            axes[i, j].set_title(f"pitch {pitch:.0f} deg, bearing {grid.bearing_deg[k]:.1f} deg",
                                 fontsize=9)
            axes[i, j].set_xlabel("range (m)")
            axes[i, j].set_ylabel("true depth (cm)")
    fig.colorbar(im, ax=axes, label="Eq. 5 depth error (% of true depth); blank = not in view")
    fig.suptitle("Eq. 5 against the exact stereo model (rectify_exact is exact to 1e-13 m)")
    save_figure(fig, out / "figures" / "eq5_error_heatmaps.png")

    fig, ax = plt.subplots(figsize=(6, 4))
    for i, pitch in enumerate(grid.pitch_deg):
        med = [np.median(np.abs(grid.eq5[i, :, k, :][grid.visible[i, :, k, :]]))
               if grid.visible[i, :, k, :].any() else np.nan for k in range(len(grid.bearing_deg))]
        ax.plot(grid.bearing_deg, 100 * np.asarray(med), "o-", label=f"pitch {pitch:.0f} deg")
    ax.axhline(100 * 0.05, color="k", ls=":", label="5 %")
    ax.set(xlabel="bearing (deg)", ylabel="median |Eq. 5 error| (% of depth)",
           title="Eq. 5 breaks down with pitch x bearing")
    ax.legend()
    ax.grid(alpha=0.3)
    save_figure(fig, out / "figures" / "eq5_error_vs_bearing.png")


def _eq5_tables(out: Path, cfg, grid: ErrorGrid) -> dict:
    header = ["Pitch (deg)", "Range band (m)", "Bearing band (deg)", "Visible points",
              "Median |raw| %", "Median |Eq. 5| %", "p95 |Eq. 5| %",
              f"Share |Eq. 5| > {100 * cfg.threshold:.0f} %", "Max exact error (m)"]
    edges_r = np.unique(np.clip([0.1, 0.3, 0.6, 1.0, grid.range_m[-1] + 1e-9], grid.range_m[0],
                                grid.range_m[-1] + 1e-9))
    edges_b = np.unique(np.clip([0, 15, 30, grid.bearing_deg[-1]], grid.bearing_deg[0],
                                grid.bearing_deg[-1]))
    rows = breakdown_rows(grid, edges_r, edges_b, cfg.threshold)
    caption = ("**Eq. 5 against the exact correction** (h = "
               f"{cfg.camera_height_m * 100:.1f} cm, n = {cfg.n_water}, D435i 50 mm baseline; truth "
               "from the Fermat forward model `apparent_point`).")
    write_table(out, "eq5_error", header, rows, caption)
    summary = {}
    for i, pitch in enumerate(grid.pitch_deg):
        vis = grid.visible[i]
        e = np.abs(grid.eq5[i][vis])
        summary[f"pitch_{pitch:g}"] = {
            "visible_share": float(vis.mean()),
            "median_abs_eq5": float(np.median(e)) if e.size else None,
            "max_abs_eq5": float(e.max()) if e.size else None,
            "share_above_threshold": float((e > cfg.threshold).mean()) if e.size else None,
            "median_abs_raw": float(np.median(np.abs(grid.raw[i][vis]))) if e.size else None,
            "max_exact_error_m": float(grid.exact[i][vis].max()) if e.size else None,
        }
    return summary


def _case_study(out: Path) -> dict:
    c = rp.obj1_case()
    o = pd.OBJ1
    rows = [["raw", o["raw_cm"], o["heave_range_cm"], _r(c.draft_change_cm), _r(c.raw_clearance_cm),
             c.raw_level.name, "DEADZONE"],
            ["rectified", o["rectified_cm"], o["heave_range_cm"], _r(c.draft_change_cm),
             _r(c.rect_clearance_cm), c.rect_level.name, "SAFE"]]
    caption = ("**Obj_1 case study** (Section V-D; cm; draft 6.5 cm, S_c = 2, D_change from Eq. 11 "
               "at 5 deg). The paper prints the raw clearance as +0.72 cm; it is "
               f"{c.raw_clearance_cm:.2f} cm (DEADZONE either way).")
    write_table(out, "obj1_case", ["Depth", "D_ob", "R_h", "D_change", "Clearance", "Level",
                                   "Paper"], rows, caption)
    return {"raw_level": c.raw_level.name, "rectified_level": c.rect_level.name,
            "raw_clearance_cm": c.raw_clearance_cm, "rectified_clearance_cm": c.rect_clearance_cm,
            "matches_paper": c.raw_level.name == "DEADZONE" and c.rect_level.name == "SAFE"}


def _within_half_cm(betas: np.ndarray, change: np.ndarray):
    """Largest beta (deg) up to which every |change| stays within 0.5 cm (None if none)."""
    bad = np.abs(change) > 0.5
    if not bad.any():
        return float(betas[-1])
    first = int(bad.argmax())
    return float(betas[first - 1]) if first > 0 else None


def _fig10_summary(betas, plus, minus) -> dict:
    return {"max_abs_change_cm_plus_beta": float(np.abs(plus).max()),
            "max_abs_change_cm_minus_beta": float(np.abs(minus).max()),
            "within_half_cm_up_to_deg_plus_beta": _within_half_cm(betas, plus),
            "within_half_cm_up_to_deg_minus_beta": _within_half_cm(betas, minus)}


def _report(out: Path, cfg: PaperReplication, summary: dict) -> None:
    tables = ["table2", "table2_ranges", "table4", "obj1_case", "eq5_error"]
    parts = ["# Paper replication from its published numbers\n",
             f"Config (resolved):\n\n```toml\n{dump_toml(cfg)}```\n",
             f"Seed: {cfg.seed} (no randomness in this experiment).\n"]
    for name in tables:
        parts.append((out / "tables" / f"{name}.md").read_text())
    for fig in ("fig9_depths", "fig10_rotation", "eq5_error_heatmaps", "eq5_error_vs_bearing"):
        parts.append(f"![{fig}](figures/{fig}.png)\n")
    f10 = summary["fig10"]
    parts.append(
        f"**Fig. 10** (beta {cfg.fig10_beta_deg.start:g}-{cfg.fig10_beta_deg.stop:g} deg): the "
        "paper says the change stays within 0.5 cm. Eq. 10 as printed gives at most "
        f"{f10['max_abs_change_cm_plus_beta']:.2f} cm for +beta (within 0.5 cm up to "
        f"{f10['within_half_cm_up_to_deg_plus_beta']} deg) and "
        f"{f10['max_abs_change_cm_minus_beta']:.2f} cm for -beta (within 0.5 cm up to "
        f"{f10['within_half_cm_up_to_deg_minus_beta']} deg); with Table IV's sign convention the "
        "paper's +beta is our -beta. The 0.5 cm claim holds only for small rotations "
        "(the +-5 deg of Table IV).\n")
    atomic_write_text(out / "report.md", "\n".join(parts))


def run_replication(cfg: PaperReplication, out_dir: Path | str) -> dict:
    """Compute and write everything; returns the summary (also ``summary.json``, written last)."""
    out = Path(out_dir)
    t = rp.table2()
    ranges = rp.recovered_ranges()
    flipped, printed = rp.table4(-1, ranges), rp.table4(+1, ranges)
    betas = cfg.fig10_beta_deg.values()
    change = rp.fig10_curve(betas)
    g = cfg.eq5_error
    grid = error_grid(g.pitches_deg, g.range_m.values(), g.bearing_deg.values(), g.depth_m.values(),
                      g.camera_height_m, g.n_water, g.n_water)
    _table2(out, t)
    summary = {
        "experiment": cfg.name,
        "table2": {"raw_average_pct": percent(t.raw_average), "rect_average_pct": percent(t.rect_average),
                   "improvement_pct": percent(t.improvement),
                   "abstract": {"raw_pct": pd.ABSTRACT_RAW_RATIO_PCT,
                                "rect_pct": pd.ABSTRACT_RECT_RATIO_PCT,
                                "improvement_pct": pd.ABSTRACT_IMPROVEMENT_PCT},
                   "rect_average_matches_abstract": abs(100 * t.rect_average - 8.94) < 0.01},
        "ranges": _ranges(out, ranges),
        "table4": _table4(out, flipped, printed),
        "fig10": _fig10_summary(betas, change, rp.fig10_curve(-betas)),
        "obj1": _case_study(out),
        "eq5_error": _eq5_tables(out, g, grid),
    }
    write_table(out, "fig10", ["beta (deg)", "change +beta (cm)", "change -beta (cm)"],
                [[_r(b, 1), _r(c, 4), _r(m, 4)] for b, c, m in zip(betas, change, rp.fig10_curve(-betas))])
    _fig9(out, t)
    _fig10(out, betas, change)
    _eq5_figure(out, grid)
    _report(out, cfg, summary)
    write_json(out / "summary.json", summary)
    return summary


def run(cfg: PaperReplication, out: Path, ctx) -> dict:
    """The ``paper_replication`` kind (registry runner): ``run_replication``."""
    return run_replication(cfg, out)


def summary_lines(summary: dict) -> list[str]:
    """The replication's headline numbers, one line each (printed by the CLI)."""
    t2, r, t4 = summary["table2"], summary["ranges"], summary["table4"]
    return [f"Table II averages: raw {t2['raw_average_pct']} %, rectified {t2['rect_average_pct']} % "
            f"(abstract: {t2['abstract']['raw_pct']} / {t2['abstract']['rect_pct']} %)",
            f"Recovered ranges {r['min_cm']:.2f}-{r['max_cm']:.2f} cm (paper {r['stated_cm']})",
            f"Table IV max cell difference {t4['max_abs_diff_cm_sign_flipped']:.3f} cm with beta's sign "
            f"flipped ({t4['max_abs_diff_cm_as_printed']:.2f} cm as printed)"]
