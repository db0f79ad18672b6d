"""``simbench compare RUN A B``: is method A's verdict better than B's, with a number.

Both methods graded the same obstacles in the same frames of one sweep run, so the
comparison is paired: the cost headline per case (``stats.case_costs``: a case is the
independent unit) by a sign-flip permutation test and a bootstrap interval over cases, and
each error kind per obstacle by McNemar's exact test with Newcombe's interval.
"""

from __future__ import annotations

import json
from pathlib import Path

from simbench.bench.chain.verdict import COSTS
from simbench.bench.stats import ERRORS, case_costs, paired_cost, paired_methods
from simbench.errors import ConfigError


def load_run(path: Path) -> dict:
    """The sweep metrics of a run folder (or its metrics.json); ConfigError if it has none."""
    path = Path(path)
    file = path / "metrics.json" if path.is_dir() else path
    try:
        doc = json.loads(file.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise ConfigError(f"RUN: cannot read {file}: {err}") from None
    run = doc.get("metrics", doc) if isinstance(doc, dict) else None
    if not isinstance(run, dict) or not isinstance(run.get("cases"), dict):
        raise ConfigError(f"RUN: {file} holds no sweep cases (run a sweep or regression first)")
    return run


def compare(run: dict, a: str, b: str, assessor: str = "top") -> dict:
    """{'cost': PairedCost as a dict, 'errors': {kind: Paired as a dict}} of A against B."""
    where = ("verdict", assessor)
    first = next(iter(run["cases"].values()), {}).get("metrics") or {}
    graded = sorted(m for m, v in first.items() if isinstance(v, dict) and "verdict" in v)
    for name in (a, b):
        if name not in graded:
            raise ConfigError(f"compare: method {name!r} has no verdict in this run; it has: "
                              f"{', '.join(graded) or 'none'}")
    assessors = sorted(first[a]["verdict"])
    if assessor not in assessors:
        raise ConfigError(f"--assessor: {assessor!r} is not in this run; it has: {', '.join(assessors)}")
    try:
        costs = next(iter(run["cases"].values()))["metrics"][a]["verdict"][assessor].get("costs", COSTS)
        cost = paired_cost(case_costs(run, a, where, costs), case_costs(run, b, where, costs))
        errors = {k: paired_methods(run, a, b, k, where) for k in ERRORS}
    except (KeyError, TypeError) as err:
        raise ConfigError(f"compare: {err.args[0] if err.args else err} (methods and assessors "
                          "must be in the run)") from None
    return {"a": a, "b": b, "assessor": assessor, "costs": costs, "cost": cost.__dict__,
            "errors": {k: v.__dict__ for k, v in errors.items()}}


def report(result: dict) -> str:
    """The comparison as text: the cost headline, then each error kind."""
    c = result["cost"]
    lines = [f"{result['a']} vs {result['b']} through {result['assessor']!r}, paired over "
             f"{c['n']} cases (cost {result['costs']['false_safe']:g} per false-safe, "
             f"{result['costs']['false_alarm']:g} per false alarm or false detection):",
             f"  cost per case {c['cost_a']:.3f} vs {c['cost_b']:.3f}: difference "
             f"{c['difference']:+.3f}, 95 % interval [{c['interval'][0]:+.3f}, "
             f"{c['interval'][1]:+.3f}], p(A costs more) = {c['p_greater']:.3g}"]
    for kind, p in result["errors"].items():
        lines.append(f"  {kind:<11} per obstacle: {p['only_a']} only A vs {p['only_b']} only B of "
                     f"{p['n']}; difference {p['difference']:+.3f}, 95 % interval "
                     f"[{p['interval'][0]:+.3f}, {p['interval'][1]:+.3f}], p(A errs more) = "
                     f"{p['p_greater']:.3g}")
    return "\n".join(lines)
