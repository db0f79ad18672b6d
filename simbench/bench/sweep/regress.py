"""``simbench regress``: rerun the regression experiment and compare every metric with the
committed baseline under per-metric tolerances.

Metrics are flattened to ``<case label>/<method>/<metric>`` paths. Each metric family has a
direction (is higher worse?) and an absolute tolerance; a change beyond the tolerance in the
bad direction is a REGRESSION, in the good direction "better" (rewrite the baseline with
``--update`` to keep it). The run goes to a fresh folder (case caches are keyed by config and
code identity, but a regression run should never depend on what a folder happens to hold).
Any sweep experiment can be a regression suite: a user's package keeps its own TOML and
baseline (``simbench regress --experiment FILE --baseline FILE``). Method names are part of
the metric paths, so a plug-in is compared under its own name.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from simbench.errors import ConfigError

# (suffix, higher_is_worse, absolute tolerance[, relative tolerance]): a change counts once it
# exceeds the larger of the absolute and the relative (to the baseline) tolerance. These are
# the defaults; a baseline's own ``tolerances`` block overrides them family by family.
# ``error_ratio`` (the paper's mean over the tops) is not compared: one wrongly matched top
# decides it, and another CPU's renders (Embree's and Dr.Jit's code paths) pick another top
# (0.568 -> 0.299 on one case between an AVX-512 and an AVX2 machine); its median twin is.
TOLERANCES = (
    # motion: MuJoCo and NumPy only; moved < 2e-10 across the emulated CPU paths
    ("band_median_relative_error", True, 0.02, 0.01),
    ("median_relative_error", True, 0.02, 0.01),
    # rendered cases: the renders' last bits move with the CPU (Embree, Dr.Jit's vector
    # width), which moves the matcher's pixels near edges. Each tolerance covers the largest
    # move measured between the native and sse42 paths on this suite (in parentheses; the
    # Hs 3 cm 'chop3' cases move most), about twice it where that still means something
    # the median top error ratio of one case rests on its 3-8 visible tops: on the family's
    # small tops at 424 x 240 one top flips it (0.06 -> 1.33 between native and sse42), so
    # only the median over the suite's cases is compared (measured 0.0081 on 0.052)
    ("pooled_median_error_ratio", True, 0.02, 0.3),
    ("median_abs", True, 0.001, 0.01),             # m (0.00029)
    ("p95_abs", True, 0.002, 0.05),                # m (0.00099 on 0.11 m)
    ("risk_pixels/false_safe_rate", True, 0.08),   # (0.045)
    # per-obstacle rates of one case rest on 5-14 obstacles: one obstacle moves them by
    # 0.07-0.2 (measured 0.14), so a case catches two; the rates pooled over the suite's
    # ~550 judged obstacles a method catch small drifts (measured spreads in parentheses,
    # all on raw through paper; depth x 1.1 in exact's place moves exact's by 0.085 and 0.18)
    ("risk/false_safe_rate", True, 0.26),
    ("risk/false_alarm_rate", True, 0.26),
    ("pooled_false_safe_rate", True, 0.04),        # (0.021)
    ("pooled_false_alarm_rate", True, 0.03),       # (0.016)
    ("pooled_cost", True, 0.1),                    # per obstacle (0.054)
    ("pooled_false_detections_per_frame", True, 0.3),  # (0.125)
    ("valid_fraction", False, 0.02),               # (0.0015)
    # scans: 1-6 clusters a case, one cluster moves a case's precision by up to 0.5 (measured
    # 0.5): the means over the suite's cases are compared (one cluster moves them by 1/80)
    ("pooled_mean_recall", False, 0.05),           # (0.0025)
    ("pooled_mean_precision", False, 0.05),        # (0.0125)
    ("benchmarks_visible", False, 2.0),            # tops (1)
    ("false_clusters", True, 2.0),                 # (1)
)


@dataclass(frozen=True)
class Verdict:
    """One metric's comparison: baseline and current values (None = missing) and verdict
    'ok', 'better', 'REGRESSION', 'new' or 'missing'."""

    metric: str
    baseline: float | None
    now: float | None
    verdict: str

    @property
    def delta(self) -> float | None:
        if self.baseline is None or self.now is None:
            return None
        return self.now - self.baseline


Rules = dict[str, tuple[bool, float, float]]
"""{family suffix: (higher_is_worse, absolute tolerance, relative tolerance)}."""

DEFAULT_RULES: Rules = {s: (w, t, r[0] if r else 0.0) for s, w, t, *r in TOLERANCES}


def rules_of(baseline: dict) -> Rules:
    """The comparison rules of a baseline document: DEFAULT_RULES, with the families of its
    ``tolerances`` block ({suffix: {higher_is_worse, abs, rel}}) in their place (a family the
    block adds is compared too). ConfigError naming the family if an entry is malformed."""
    rules = dict(DEFAULT_RULES)
    for suffix, entry in (baseline.get("tolerances") or {}).items():
        try:
            worse, tol, rel = bool(entry["higher_is_worse"]), float(entry["abs"]), float(entry.get("rel", 0.0))
        except (TypeError, KeyError, ValueError):
            raise ConfigError(f"--baseline: tolerances.{suffix}: must be {{higher_is_worse, abs, rel}}, "
                              f"got {entry!r}") from None
        if tol < 0 or rel < 0:
            raise ConfigError(f"--baseline: tolerances.{suffix}: abs and rel must be >= 0, got {entry!r}")
        rules[suffix] = (worse, tol, rel)
    return rules


def flatten(metrics: dict, rules: Rules = DEFAULT_RULES) -> dict[str, float]:
    """``{label/method/metric: value}`` of a sweep's metrics, for the metric families of
    ``rules`` (None values are kept out)."""
    out = {}
    for case in metrics["cases"].values():
        _walk(case["label"], case["metrics"] or {}, out, rules)
    _walk("suite", pooled_risk(metrics), out, rules)
    return dict(sorted(out.items()))


def pooled_risk(metrics: dict) -> dict:
    """Each method's per-obstacle confusions summed over every case, so a rate rests on all
    the suite's graded obstacles (one obstacle moves a case's rate by 1/8-1/6, the pooled one
    by about 1/100):

    - ``{method: {'risk': {obstacles, pooled_false_safe_rate, pooled_false_alarm_rate}}}``
      from the cases' ``risk.matrix`` (the per-pixel-selection rule);
    - ``{method: {'verdict': {assessor: {obstacles, pooled_false_safe_rate,
      pooled_false_alarm_rate, pooled_cost, pooled_false_detections_per_frame}}}}`` from the cases'
      ``verdict`` (bench.chain.verdict), with the cost weights the cases used;
    - the pooled case statistics of ``_pooled_case_stats``.
    """
    from simbench.bench.chain.verdict import headline

    risk: dict[str, np.ndarray] = {}
    for case in metrics["cases"].values():
        for method, entry in (case["metrics"] or {}).items():
            if not isinstance(entry, dict):
                continue
            matrix = (entry.get("risk") or {}).get("matrix")
            if matrix is not None:
                risk[method] = risk.get(method, 0) + np.asarray(matrix, int)
    out: dict = {}
    for method, m in sorted(risk.items()):
        h = headline(m, 0, 1)
        out.setdefault(method, {})["risk"] = {"obstacles": h["obstacles"],
                                              "pooled_false_safe_rate": h["false_safe_rate"],
                                              "pooled_false_alarm_rate": h["false_alarm_rate"]}
    for method, v in _pooled_case_stats(metrics).items():
        out.setdefault(method, {}).update(v)
    for method, by in pooled_headlines(metrics).items():
        for assessor, h in by.items():
            out.setdefault(method, {}).setdefault("verdict", {})[assessor] = {
                "obstacles": h["obstacles"], "pooled_false_safe_rate": h["false_safe_rate"],
                "pooled_false_alarm_rate": h["false_alarm_rate"], "pooled_cost": h["cost"],
                "pooled_false_detections_per_frame": h["false_detections_per_frame"]}
    return out


def _pooled_case_stats(metrics: dict) -> dict:
    """Per method, statistics over the cases of values that one case holds too few of to
    compare: ``pooled_median_error_ratio`` (the median over the cases of their
    ``error_ratio_median``) and, under ``scans/<scan>``, ``pooled_mean_precision`` and
    ``pooled_mean_recall`` (the means over the cases that have them)."""
    ratios: dict[str, list] = {}
    scans: dict[tuple[str, str, str], list] = {}
    for case in metrics["cases"].values():
        m = case["metrics"] or {}
        for method, entry in m.items():
            if isinstance(entry, dict) and entry.get("error_ratio_median") is not None:
                ratios.setdefault(method, []).append(entry["error_ratio_median"])
        for method, by_scan in (m.get("scans") or {}).items():
            for scan, v in by_scan.items():
                for key in ("precision", "recall"):
                    if v.get(key) is not None:
                        scans.setdefault((method, scan, key), []).append(v[key])
    out: dict = {}
    for method, v in sorted(ratios.items()):
        out.setdefault(method, {})["pooled_median_error_ratio"] = float(np.median(v))
    for (method, scan, key), v in sorted(scans.items()):
        out.setdefault("scans", {}).setdefault(method, {}).setdefault(scan, {})[
            f"pooled_mean_{key}"] = float(np.mean(v))
    return out


def pooled_headlines(metrics: dict) -> dict[str, dict[str, dict]]:
    """{method: {assessor: headline}} of a sweep's cases' ``verdict`` entries summed over the
    cases (confusions and false detections; a case is one frame), with the costs the cases
    used (bench.chain.verdict.headline)."""
    from simbench.bench.chain.verdict import COSTS, headline

    judged: dict[tuple[str, str], list] = {}
    for case in metrics["cases"].values():
        for method, entry in (case["metrics"] or {}).items():
            if not isinstance(entry, dict):
                continue
            for assessor, v in (entry.get("verdict") or {}).items():
                acc = judged.setdefault((method, assessor), [0, 0, 0, v.get("costs", COSTS)])
                acc[0] = acc[0] + np.asarray(v["matrix"], int)
                acc[1] += v["false_detections"]
                acc[2] += 1
    out: dict = {}
    for (method, assessor), (m, false, frames, costs) in sorted(judged.items()):
        out.setdefault(method, {})[assessor] = headline(m, false, frames, costs)
    return out


def _walk(prefix: str, d: dict, out: dict, rules: Rules) -> None:
    for k, v in d.items():
        path = f"{prefix}/{k}"
        if isinstance(v, dict):
            _walk(path, v, out, rules)
        elif isinstance(v, (int, float)) and not isinstance(v, bool) and _rule(path, rules):
            out[path] = float(v)


def _rule(path: str, rules: Rules = DEFAULT_RULES):
    """(higher_is_worse, absolute tolerance, relative tolerance) of a metric path (the
    longest matching family suffix), or None."""
    best = None
    for suffix, rule in rules.items():
        if path.endswith("/" + suffix) and (best is None or len(suffix) > len(best[0])):
            best = suffix, rule
    return best and best[1]


def compare(baseline: dict[str, float], now: dict[str, float],
            rules: Rules = DEFAULT_RULES) -> list[Verdict]:
    """A verdict per metric in either set (of the families in ``rules``)."""
    out = []
    baseline = {k: v for k, v in baseline.items() if _rule(k, rules)}
    now = {k: v for k, v in now.items() if _rule(k, rules)}
    for key in sorted(set(baseline) | set(now)):
        b, n = baseline.get(key), now.get(key)
        if b is None:
            out.append(Verdict(key, None, n, "new"))
        elif n is None:
            out.append(Verdict(key, b, None, "missing"))
        else:
            worse_up, tol, rel = _rule(key, rules)
            tol = max(tol, rel * abs(b))
            change = (n - b) if worse_up else (b - n)
            verdict = "REGRESSION" if change > tol + 1e-12 else ("better" if change < -tol else "ok")
            out.append(Verdict(key, b, n, verdict))
    return out


def failed(verdicts: list[Verdict]) -> bool:
    """True if any metric regressed or went missing."""
    return any(v.verdict in ("REGRESSION", "missing") for v in verdicts)


def table(verdicts: list[Verdict], only_changes: bool = False) -> str:
    """The plain-text table: metric, baseline, now, delta, verdict."""
    fmt = lambda x: "-" if x is None else f"{x:.6g}"  # noqa: E731
    rows = [v for v in verdicts if not only_changes or v.verdict != "ok"]
    width = max([len(v.metric) for v in rows] + [6])
    lines = [f"{'metric':<{width}}  {'baseline':>11}  {'now':>11}  {'delta':>11}  verdict"]
    lines += [f"{v.metric:<{width}}  {fmt(v.baseline):>11}  {fmt(v.now):>11}  {fmt(v.delta):>11}  "
              f"{v.verdict}" for v in rows]
    return "\n".join(lines)


def read_baseline(path: Path) -> dict:
    """The baseline document at ``path``; ConfigError (one line) if unreadable or malformed."""
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as err:
        raise ConfigError(f"--baseline: cannot read {path}: {err}") from None
    metrics = doc.get("metrics") if isinstance(doc, dict) else None
    if not isinstance(metrics, dict) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in metrics.values()):
        raise ConfigError(f"--baseline: {path} has no 'metrics' mapping of numbers")
    return doc


def baseline_document(metrics: dict[str, float], experiment: str, run: dict | None = None,
                      cfg=None, rules: Rules = DEFAULT_RULES, made_by: dict | None = None) -> dict:
    """What ``--update`` writes: the metrics, the tolerances they are compared under, and
    what produced them (simbench's version, render variants seen, resolution and spp;
    ``made_by``: provenance's stack and machine facts). Never the code identities: those key
    caches and sit in each run's metadata; a baseline changes when accepted numbers do."""
    from simbench import __version__

    doc = {"experiment": experiment, "metrics": metrics, "simbench": __version__,
           "tolerances": {s: {"higher_is_worse": w, "abs": t, "rel": r}
                          for s, (w, t, r) in sorted(rules.items())}}
    if made_by is not None:
        doc["made_by"] = made_by
    if run is not None:
        cases = run.get("cases", {}).values()
        doc["variants"] = sorted({(c["metrics"] or {}).get("variant", "") for c in cases} - {""})
    if cfg is not None:
        doc["resolution"], doc["spp"] = list(cfg.resolution), cfg.spp
    return doc


def variant_mismatch(baseline: dict, variant: str) -> str | None:
    """Why a run rendering with ``variant`` cannot be compared with ``baseline``, or None."""
    recorded = baseline.get("variants") or []
    if recorded and variant not in recorded:
        return (f"--baseline: recorded with render variant {', '.join(recorded)}, this machine "
                f"renders with {variant}; its numbers would differ (--allow-variant to compare anyway)")
    return None
