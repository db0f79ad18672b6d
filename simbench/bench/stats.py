"""Intervals and paired tests for rates over graded obstacles (scipy.stats underneath).

A claim that one method grades obstacles better than another is a paired question: both
graded the same obstacles in the same frames, so only the obstacles where they disagree
carry information (McNemar's test). A rate over n obstacles comes with its Wilson 95 %
interval, which stays inside [0, 1] and is honest at small n.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Paired:
    """McNemar's exact test of two methods' errors on the same items.

    n: items both graded; only_a / only_b: items only method A / only B got wrong;
    difference: (only_a - only_b) / n, A's error rate minus B's; p_greater: one-sided p of
    'A errs more often than B' (exact binomial on the discordant items, 1.0 if none);
    interval: 95 % Wilson interval of the difference (Newcombe's method 10 for paired rates).
    """

    n: int
    only_a: int
    only_b: int
    difference: float
    p_greater: float
    interval: tuple[float, float]


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95 % Wilson score interval of the rate k / n (z: the normal quantile); (0, 1) if n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return float(max(centre - half, 0.0)), float(min(centre + half, 1.0))


def paired(errors_a, errors_b) -> Paired:
    """McNemar's exact test of A's errors against B's, item by item (boolean arrays of the
    same items, True = that method got the item wrong)."""
    from scipy.stats import binomtest

    a, b = np.asarray(errors_a, bool), np.asarray(errors_b, bool)
    if a.shape != b.shape:
        raise ValueError(f"paired: errors_a and errors_b must grade the same items, got "
                         f"{a.shape} and {b.shape}")
    n, only_a, only_b = a.size, int((a & ~b).sum()), int((~a & b).sum())
    p = binomtest(only_a, only_a + only_b, 0.5, alternative="greater").pvalue if only_a + only_b else 1.0
    return Paired(n, only_a, only_b, (only_a - only_b) / n if n else 0.0, float(p),
                  _newcombe(int(a.sum()), int(b.sum()), only_a, only_b, n))


def _newcombe(k_a: int, k_b: int, only_a: int, only_b: int, n: int) -> tuple[float, float]:
    """Newcombe's (1998, method 10) 95 % interval of a paired difference of two rates."""
    if n == 0:
        return -1.0, 1.0
    pa, pb = k_a / n, k_b / n
    la, ua = wilson(k_a, n)
    lb, ub = wilson(k_b, n)
    both, neither = k_a - only_a, n - k_a - only_b
    denom = np.sqrt(float(k_a) * (n - k_a) * k_b * (n - k_b))
    phi = (both * neither - only_a * only_b) / denom if denom > 0 else 0.0
    d = pa - pb
    lo = d - np.sqrt(max((pa - la) ** 2 - 2 * phi * (pa - la) * (ub - pb) + (ub - pb) ** 2, 0.0))
    hi = d + np.sqrt(max((ua - pa) ** 2 - 2 * phi * (ua - pa) * (pb - lb) + (pb - lb) ** 2, 0.0))
    return float(max(lo, -1.0)), float(min(hi, 1.0))


ERRORS = {
    "misgraded": lambda t, p: p != t,
    "false_safe": lambda t, p: p > t,
    "false_alarm": lambda t, p: p < t,
}
"""What counts as an obstacle's error, from its true and predicted levels (0 DEADZONE, 1
SEMISAFE, 2 SAFE): any wrong level, graded safer than true, graded more dangerous."""


def graded_obstacles(run: dict, method: str, where: tuple[str, ...] = ("risk",)) -> dict[tuple, tuple[int, int]]:
    """{(case hash, obstacle id): (true level, predicted level)} of ``method`` over a sweep
    run's metrics: the ``graded`` list found at ``<method>/<where...>`` in every case
    (``("risk",)``, or ``("verdict", ASSESSOR)``). An obstacle left ungraded (-1, unseen)
    is graded SAFE, as the boat treats it. KeyError naming the method if a case lacks it."""
    out = {}
    for h, case in run["cases"].items():
        try:
            entry = case["metrics"][method]
            for key in where:
                entry = entry[key]
            graded = entry["graded"]
        except (KeyError, TypeError):
            raise KeyError(f"method {method!r} has no graded obstacles at {'/'.join(where)} in "
                           f"case {case.get('label', h)!r}") from None
        for ob, true, pred in graded:
            out[(h, ob)] = (int(true), 2 if pred < 0 else int(pred))
    return out


def obstacle_errors(run: dict, method: str, kind: str = "misgraded",
                    where: tuple[str, ...] = ("risk",)) -> dict[tuple, bool]:
    """{(case hash, obstacle id): error} of ``method`` (``graded_obstacles``), with ``kind``
    one of ERRORS."""
    if kind not in ERRORS:
        raise ValueError(f"kind: must be one of {', '.join(ERRORS)}, got {kind!r}")
    return {k: bool(ERRORS[kind](t, p)) for k, (t, p) in graded_obstacles(run, method, where).items()}


def paired_methods(run: dict, a: str, b: str, kind: str = "misgraded",
                   where: tuple[str, ...] = ("risk",)) -> Paired:
    """McNemar's test of method ``a`` against ``b`` over every obstacle of a sweep run."""
    ea, eb = obstacle_errors(run, a, kind, where), obstacle_errors(run, b, kind, where)
    keys = sorted(set(ea) & set(eb))
    return paired([ea[k] for k in keys], [eb[k] for k in keys])


@dataclass(frozen=True)
class PairedCost:
    """A paired comparison of two methods' cost on the same items (obstacles or cases).

    n: items; cost_a / cost_b: mean cost per item; difference: cost_a - cost_b;
    interval: 95 % bootstrap (percentile) interval of the difference over items;
    p_greater: one-sided p of 'A costs more than B' (sign-flip permutation test of the
    per-obstacle differences; 1.0 if they are all 0).
    """

    n: int
    cost_a: float
    cost_b: float
    difference: float
    interval: tuple[float, float]
    p_greater: float


def case_costs(run: dict, method: str, where: tuple[str, ...], costs: dict[str, float]) -> dict[str, float]:
    """{case hash: cost} of ``method``: costs['false_safe'] per obstacle graded safer than
    true plus costs['false_alarm'] per obstacle graded more dangerous and per false detection,
    from the verdict at ``<method>/<where...>`` of each case (a case is the independent unit:
    its obstacles share one frame, one sea and one layout)."""
    out = {}
    for h, case in run["cases"].items():
        v = case["metrics"][method]
        for key in where:
            v = v[key]
        out[h] = costs["false_safe"] * v["false_safe"] + costs["false_alarm"] * (
            v["false_alarm"] + v["false_detections"])
    return out


def paired_cost(ca: dict[tuple, float], cb: dict[tuple, float], seed: int = 0,
                resamples: int = 10000) -> PairedCost:
    """The paired cost difference of A and B over the items both have (obstacles, or cases
    from ``case_costs``), seeded."""
    keys = sorted(set(ca) & set(cb))
    d = np.array([ca[k] - cb[k] for k in keys], float)
    n = d.size
    if n == 0:
        return PairedCost(0, 0.0, 0.0, 0.0, (0.0, 0.0), 1.0)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0xC057]))
    boot = d[rng.integers(0, n, (resamples, n))].mean(axis=1)
    lo, hi = np.percentile(boot, [2.5, 97.5])
    nonzero = d[d != 0]
    if nonzero.size == 0:
        p = 1.0
    else:
        signs = rng.choice((-1.0, 1.0), (resamples, nonzero.size))
        p = float((1 + np.sum((signs * np.abs(nonzero)).sum(axis=1) >= nonzero.sum())) / (resamples + 1))
    return PairedCost(n, float(np.mean([ca[k] for k in keys])), float(np.mean([cb[k] for k in keys])),
                      float(d.mean()), (float(lo), float(hi)), p)
