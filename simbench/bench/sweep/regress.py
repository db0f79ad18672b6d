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

from simbench.errors import ConfigError

# (suffix, higher_is_worse, absolute tolerance[, relative tolerance]): a change counts once it
# exceeds the larger of the absolute and the relative (to the baseline) tolerance
TOLERANCES = (
    ("band_median_relative_error", True, 0.02, 0.01),
    ("median_relative_error", True, 0.02, 0.01),
    ("error_ratio", True, 0.005),
    ("median_abs", True, 0.0005),
    ("p95_abs", True, 0.002),
    ("false_safe_rate", True, 0.02),
    ("false_alarm_rate", True, 0.02),
    ("valid_fraction", False, 0.02),
    ("recall", False, 0.01),
    ("precision", False, 0.01),
    ("benchmarks_visible", False, 0.0),
    ("false_clusters", True, 0.0),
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


def flatten(metrics: dict) -> dict[str, float]:
    """``{label/method/metric: value}`` of a sweep's metrics, for the metric families in
    TOLERANCES (None values are kept out)."""
    out = {}
    for case in metrics["cases"].values():
        _walk(case["label"], case["metrics"] or {}, out)
    return dict(sorted(out.items()))


def _walk(prefix: str, d: dict, out: dict) -> None:
    for k, v in d.items():
        path = f"{prefix}/{k}"
        if isinstance(v, dict):
            _walk(path, v, out)
        elif isinstance(v, (int, float)) and not isinstance(v, bool) and _rule(path):
            out[path] = float(v)


def _rule(path: str):
    """(higher_is_worse, absolute tolerance, relative tolerance) of a metric path, or None."""
    for suffix, worse_up, tol, *rel in TOLERANCES:
        if path.endswith("/" + suffix):
            return worse_up, tol, (rel[0] if rel else 0.0)
    return None


def compare(baseline: dict[str, float], now: dict[str, float]) -> list[Verdict]:
    """A verdict per metric in either set."""
    out = []
    for key in sorted(set(baseline) | set(now)):
        b, n = baseline.get(key), now.get(key)
        if b is None:
            out.append(Verdict(key, None, n, "new"))
        elif n is None:
            out.append(Verdict(key, b, None, "missing"))
        else:
            worse_up, tol, rel = _rule(key)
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


def load_baseline(path: Path) -> dict[str, float]:
    """The baseline's flattened metrics."""
    return read_baseline(path)["metrics"]


def baseline_document(metrics: dict[str, float], experiment: str, run: dict | None = None,
                      cfg=None) -> dict:
    """What ``--update`` writes: the metrics, tolerances, and what produced them (simbench's
    version, render variants seen, resolution and spp, the algorithms' code identities)."""
    from simbench import __version__

    doc = {"experiment": experiment, "metrics": metrics, "simbench": __version__,
           "tolerances": {s: {"higher_is_worse": w, "abs": t, "rel": r[0] if r else 0.0}
                          for s, w, t, *r in TOLERANCES}}
    if run is not None:
        cases = run.get("cases", {}).values()
        doc["variants"] = sorted({(c["metrics"] or {}).get("variant", "") for c in cases} - {""})
        doc["code"] = run.get("code", {})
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
