"""The ``sweep_height_pitch`` and ``regression`` kinds: run the height x pitch x sea cases
(``height_pitch.run_case``) and write their table and heatmaps, a column and a panel per
configured depth method."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simbench.bench.chain.pipeline import TRUTH, Chain
from simbench.bench.chain.verdict import HEADLINE_COLUMNS, headline_cells
from simbench.bench.registry import (RENDERED_CASE_CODE, RENDERED_CASE_STACK, RISK_ASSESSOR,
                                     case_identity, identities)
from simbench.bench.experiments.height_pitch import TASK
from simbench.io import file_stem, percent, save_figure, write_table
from simbench.bench.sweep.cases import Case, run_cases



def case_seed(seed: int, index: int) -> int:
    """The seed of case ``index``: its obstacle layout and its sea's phases. Each case draws
    its own (a verdict pooled over cases then rests on distinct obstacles in distinct seas,
    not one layout or one wave field seen again)."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0])


def cases(cfg) -> list[Case]:
    """One resolved case per (sea, height, pitch), in that order."""
    bench = cfg.benchmarks_si()
    code = Chain.of(cfg).identities() | {"assessors": identities(RISK_ASSESSOR, cfg.assessors),
                                         "case": case_identity(TASK, RENDERED_CASE_CODE, RENDERED_CASE_STACK)}
    out = []
    for sea in cfg.seas:
        for h in cfg.heights_m:
            for p in cfg.pitches_deg:
                conf = {"height_m": h, "pitch_deg": p, "sea": sea.model_dump(), "seed": cfg.seed,
                        "case_seed": case_seed(cfg.seed, len(out)),
                        "time_s": cfg.time_s, "resolution": list(cfg.resolution), "spp": cfg.spp,
                        "matcher": cfg.matcher, "methods": list(cfg.methods), "benchmarks": bench,
                        "scenario": cfg.scenario, "tops_per_level": cfg.tops_per_level,
                        "pillars": cfg.pillars, "debris": cfg.debris,
                        "surface": cfg.surface.model_dump(), "assessors": list(cfg.assessors),
                        "costs": cfg.costs.model_dump(), "code": code}
                out.append(Case(conf, f"{sea.name} h={h * 100:g}cm pitch={p:g}deg"))
    return out


def _get(m: dict | None, *keys):
    for k in keys:
        if m is None:
            return None
        m = m.get(k)
    return m



def run(cfg, out: Path, ctx) -> dict:
    """The sweep kinds' runner (registry): ``run_sweep`` on the context's executor."""
    return run_sweep(cfg, out, ctx.workers, ctx.scheduler)


def run_sweep(cfg, out: Path, workers: int | None = None, scheduler: str | None = None) -> dict:
    """Run every case (reusing finished ones), write tables/figures; the experiment metrics."""
    cs = cases(cfg)
    methods = tuple(cfg.methods)
    results = run_cases(cs, TASK, out, workers=workers, scheduler=scheduler)
    rows, per_case = [], {}
    for case, r in zip(cs, results):
        c, m = case.config, r.metrics
        per_case[case.hash] = {"label": case.label, "status": r.status, "metrics": m}
        row = [c["sea"]["name"], round(c["height_m"] * 100, 2), c["pitch_deg"], r.status,
               _get(m, "benchmarks_visible") if m else "", percent(_get(m, "valid_fraction"))]
        row += [percent(_get(m, meth, "error_ratio")) for meth in methods]
        row += [percent(_get(m, meth, "risk", "false_safe_rate")) for meth in methods]
        row += [percent(_get(m, meth, "risk", "false_alarm_rate")) for meth in methods]
        row += [percent(_get(m, "scans", meth, "underwater_rectified", "recall")) for meth in methods]
        rows.append(row)
    header = ["Sea", "Height (cm)", "Pitch (deg)", "Status", "Benchmarks in view", "Valid %"]
    header += [f"{m} error ratio %" for m in methods] + [f"{m} false-safe %" for m in methods]
    header += [f"{m} false-alarm %" for m in methods]
    header += [f"rectified-scan recall % ({m})" for m in methods]
    write_table(out, "sweep_height_pitch", header, rows,
                f"**Camera height x pitch x sea state** ({cfg.scenario} tops, {cfg.resolution[0]}x"
                f"{cfg.resolution[1]} px, {cfg.spp} spp, matcher {cfg.matcher}). Error ratio: |median "
                "depth over a top - truth| / truth, averaged over the tops in view. Per obstacle, "
                "graded from the method's depth against its true level (paper's R_h, D_change, "
                "D_draft, S_c): false-safe = graded safer than true (among those not truly SAFE), "
                "false-alarm = graded more dangerous (among those not truly DEADZONE).")
    _verdict_tables(out, cfg, cs, results, per_case)
    _heatmaps(out, cfg, cs, results)
    failed = [r for r in results if r.status == "failed"]
    return {"cases": per_case, "failed": [f"{r.hash}: {r.error}" for r in failed],
            "n_cases": len(cs), "code": cs[0].config["code"] if cs else {}}


def _grid(cfg, cs, results, sea: str, *keys, scale: float = 100.0) -> np.ndarray:
    g = np.full((len(cfg.heights_m), len(cfg.pitches_deg)), np.nan)
    for case, r in zip(cs, results):
        c = case.config
        if c["sea"]["name"] != sea:
            continue
        v = _get(r.metrics, *keys)
        if v is not None:
            g[cfg.heights_m.index(c["height_m"]), cfg.pitches_deg.index(c["pitch_deg"])] = scale * v
    return g


def _heatmaps(out: Path, cfg, cs, results) -> None:
    import matplotlib.pyplot as plt

    assessor = cfg.assessors[0]
    for name, keys, vmax, label in (("error_ratio", ("error_ratio",), 30.0, "depth error ratio (%)"),
                                    (f"cost_{file_stem(assessor)}", ("verdict", assessor, "cost"), 2.0,
                                     f"verdict cost per obstacle through {assessor!r} "
                                     f"({cfg.costs.false_safe:g} per false-safe, "
                                     f"{cfg.costs.false_alarm:g} per false alarm)"),
                                    ("false_safe", ("risk", "false_safe_rate"), 100.0,
                                     "false-safe rate per obstacle (%)"),
                                    ("false_alarm", ("risk", "false_alarm_rate"), 100.0,
                                     "false-alarm rate per obstacle (%)")):
        methods = tuple(cfg.methods)
        fig, axes = plt.subplots(len(cfg.seas), len(methods), squeeze=False, layout="constrained",
                                 figsize=(3.6 * len(methods), 3.0 * len(cfg.seas)))
        for i, sea in enumerate(cfg.seas):
            for j, meth in enumerate(methods):
                g = _grid(cfg, cs, results, sea.name, meth, *keys,
                          scale=1.0 if keys[0] == "verdict" else 100.0)
                ax = axes[i, j]
                im = ax.imshow(g, origin="lower", cmap="magma_r", vmin=0, vmax=vmax, aspect="auto")
                for (a, b), v in np.ndenumerate(g):
                    ax.text(b, a, "" if np.isnan(v) else f"{v:.0f}" if vmax > 10 else f"{v:.2f}",
                            ha="center", va="center",
                            fontsize=7, color="c")
                ax.set_xticks(range(len(cfg.pitches_deg)), [f"{p:g}" for p in cfg.pitches_deg])
                ax.set_yticks(range(len(cfg.heights_m)), [f"{h * 100:g}" for h in cfg.heights_m])
                ax.set(title=f"{meth}, {sea.name}", xlabel="pitch (deg)", ylabel="height (cm)")
        fig.suptitle(f"{cfg.scenario} tops, {cfg.resolution[0]}x{cfg.resolution[1]} px, "
                     f"{cfg.spp} spp, matcher {cfg.matcher}", fontsize=9)
        fig.colorbar(im, ax=axes, label=label)
        save_figure(fig, out / "figures" / f"sweep_{name}.png")


def _verdict_tables(out: Path, cfg, cs, results, per_case: dict) -> None:
    """tables/sweep_verdict: per cell (sea, height, pitch), method (``truth`` beside them)
    and assessor, the verdict headline with its intervals and skills (one row each: a long
    table that stays narrow); tables/sweep_verdict_pooled: the same pooled over every cell,
    with each depth method's skill against raw (1 - median over the cells of error_ratio_median
    / raw's; NO where it does not beat raw)."""
    from simbench.bench.sweep.regress import pooled_headlines

    rows = []
    for case, r in zip(cs, results):
        c, m = case.config, r.metrics or {}
        where = [c["sea"]["name"], round(c["height_m"] * 100, 2), c["pitch_deg"]]
        for meth in (*cfg.methods, TRUTH):
            for a, h in (_get(m, meth, "verdict") or {}).items():
                rows.append([*where, meth, a, *headline_cells(h)])
    write_table(out, "sweep_verdict", ["Sea", "Height (cm)", "Pitch (deg)", "method", "assessor",
                                       *HEADLINE_COLUMNS], rows,
                f"**The verdict per obstacle, per cell** ({cfg.scenario} tops, {cfg.resolution[0]}x"
                f"{cfg.resolution[1]} px, matcher {cfg.matcher}, costs {cfg.costs.false_safe:g} per "
                f"false-safe / {cfg.costs.false_alarm:g} per false alarm or false detection): each "
                "method's points through each risk assessor, matched to the true obstacles by the "
                f"judge (an obstacle no detection matches counts as graded SAFE); {TRUTH}: the true "
                "depth field through the same assessor. Intervals: Wilson (rates), bootstrap over "
                "the cell's obstacles (cost). Skill: 1 - cost / the cost of flagging nothing (all "
                "SAFE) or everything (all DEADZONE) on the same obstacles; NO: does not beat both.")
    pooled = pooled_headlines({"cases": per_case})
    raw = _median_over(per_case, "raw", "error_ratio_median")
    rows = []
    for meth in (*cfg.methods, TRUTH):
        er = _median_over(per_case, meth, "error_ratio_median")
        skill = None if er is None or not raw or meth == TRUTH else 1.0 - er / raw
        for a, h in pooled.get(meth, {}).items():
            rows.append([meth, a, *headline_cells(h), "-" if er is None else round(100 * er, 2),
                         "-" if skill is None else round(skill, 2),
                         "-" if skill is None else ("yes" if skill > 0 else "NO")])
    _kinds_table(out, cfg, per_case, len(cs))
    write_table(out, "sweep_verdict_pooled",
                ["method", "assessor", *HEADLINE_COLUMNS, "median error ratio %",
                 "depth skill vs raw", "beats raw"], rows,
                f"**The verdict pooled over the {len(cs)} cells** (as sweep_verdict). Depth skill: "
                "1 - the method's median over the cells of its median top error ratio / raw's.")


def _median_over(per_case: dict, meth: str, key: str) -> float | None:
    v = [x for c in per_case.values() if (x := _get(c["metrics"], meth, key)) is not None]
    return float(np.median(v)) if v else None


def _kinds_table(out: Path, cfg, per_case: dict, n_cases: int) -> None:
    """tables/sweep_verdict_kinds: the verdict pooled over the cells per obstacle kind (the
    cases' ``kinds``: box, rock, pillar, debris), per method (``truth`` beside them) and
    assessor: where an assessor's rule fails, and on what."""
    from simbench.bench.chain.verdict import headline
    from simbench.bench.stats import graded_obstacles

    kinds = {(h, int(k)): v for h, c in per_case.items() for k, v in ((c["metrics"] or {}).get("kinds") or {}).items()}
    rows = []
    for meth in (*cfg.methods, TRUTH):
        for a in cfg.assessors:
            try:
                graded = graded_obstacles({"cases": per_case}, meth, ("verdict", a))
            except KeyError:
                continue
            for kind in sorted(set(kinds.values())):
                m = np.zeros((3, 3), int)
                for key, (t, p) in graded.items():
                    if kinds.get(key) == kind:
                        m[t, p] += 1
                if m.sum():
                    h = headline(m, 0, n_cases, dict(cfg.costs.model_dump()))
                    rows.append([meth, a, kind, *headline_cells(h)[:3]])
    write_table(out, "sweep_verdict_kinds", ["method", "assessor", "kind", *HEADLINE_COLUMNS[:3]], rows,
                f"**The verdict per obstacle kind**, pooled over the {n_cases} cells (false "
                "detections belong to no kind, see sweep_verdict_pooled).")
