"""The judge: an assessor's detections against the true obstacles, per obstacle, two-sided.

Association (the judge's, never the assessor's): a detection matches every true obstacle
holding at least MIN_HIT_PIXELS of its pixels in the truth's object-id image; it is a false
detection if it matches none or if at most half its pixels belong to the obstacles it
matches (mostly seabed or water). A true obstacle in view that no detection matches was
not flagged and counts as graded SAFE, because that is what the boat does with it; one
that several match takes the most dangerous of their levels.

Obstacles judged: every obstacle whose true level the camera sees, on at least as many
truth pixels as an obstacle needs (``min_points_for``: the paper's 40 at 848 x 480, 10 at
424 x 240; at least MIN_HIT_PIXELS) lying on it under water at a true depth of that level,
and whose footprint reaches within the scan's range. One that shows fewer (a far top seen on
a few pixels above its SAFE faces) no depth image could grade. Its true level grades its
top's true depth with the TRUE dynamic allowance (``true_params``).

Headline, over the obstacles judged: the 3x3 confusion [true][predicted]; false-safe rate
(graded safer than true, among the not truly SAFE); false-alarm rate (graded more dangerous
than true, among the not truly DEADZONE); false detections; and the cost
(COSTS['false_safe'] x false-safe + COSTS['false_alarm'] x (false-alarm + false detections))
/ obstacles, which every error raises (a detection of nothing sends the boat around water
as a false alarm does). Rates come with 95 % Wilson intervals, the cost with a bootstrap
interval over the obstacles, and beside it its skill (1 - cost / reference cost) against the
two naive assessors on the same obstacles: "flag nothing" (every obstacle SAFE) and "flag
everything" (every obstacle DEADZONE). An assessor that does not beat both is marked.
"""

from __future__ import annotations

import numpy as np

from simbench.algorithms.assessment import Assessment, min_points_for
from simbench.algorithms.camera import StereoRig, to_paper_frame
from simbench.algorithms.detection import ScanParams
from simbench.algorithms.risk import SafetyLevel, assess
from simbench.bench.chain.scans import MIN_HIT_PIXELS
from simbench.bench.chain.scoring import true_obstacle_levels
from simbench.bench.stats import wilson
from simbench.scenes.layout import Layout

COSTS = {"false_safe": 5.0, "false_alarm": 1.0}
"""Default cost of each error per obstacle: a missed danger is costlier than a detour."""


def judged_obstacles(layout: Layout, object_ids: np.ndarray, true_depth_p: np.ndarray, rig: StereoRig,
                     true_params: ScanParams) -> dict[int, SafetyLevel]:
    """{id: true level} of the underwater obstacles in view that show their true level: at
    least as many truth pixels as an obstacle needs (``min_points_for``, and MIN_HIT_PIXELS)
    lie on the obstacle under water at a true depth of that level (``true_depth_p`` (H, W):
    the true depth in P, m, NaN where the truth has none), and its footprint reaches within
    the scan's range of the rig's P origin (``true_params``: the true R_h, D_change, D_draft,
    S_c and the scan range). A DEADZONE box whose top the camera sees on 3 pixels shows the
    boat only its SAFE faces: no depth image can grade it, so it is not judged."""
    ids = np.asarray(object_ids)
    z = np.asarray(true_depth_p, float)
    under = np.isfinite(z) & (z >= 0.0)
    level = np.full(ids.shape, -1)
    level[under] = assess(z[under], true_params.heave_range, true_params.draft_change,
                          true_params.draft, true_params.safety_coefficient)
    need = max(MIN_HIT_PIXELS, min_points_for(true_params, ids.shape))
    levels = true_obstacle_levels(layout, true_params)
    shown = {k for k, v in levels.items() if np.count_nonzero((ids == k) & (level == int(v))) >= need}
    near = {o.obj_id for o in layout.obstacles
            if np.hypot(*to_paper_frame(np.array(o.center), rig)[:2]) - o.footprint_radius
            <= true_params.max_range}
    return {k: v for k, v in levels.items() if k in shown and k in near}


def associate(assessment: Assessment, object_ids: np.ndarray,
              judged: dict[int, SafetyLevel]) -> tuple[dict[int, SafetyLevel], int]:
    """({id: predicted level} of every judged obstacle, false detections)."""
    ids = np.asarray(object_ids)
    predicted = {k: SafetyLevel.SAFE for k in judged}
    false = 0
    for det in assessment.detections:
        counts = np.bincount(ids[assessment.labels == det.label].ravel())
        hit = [int(k) for k in np.flatnonzero(counts >= MIN_HIT_PIXELS) if k]
        if not hit or 2 * counts[hit].sum() <= counts.sum():
            false += 1
            continue
        for k in hit:
            if k in predicted:
                predicted[k] = min(predicted[k], det.level)
    return predicted, false


def verdict(true: dict[int, SafetyLevel], predicted: dict[int, SafetyLevel], false_detections: int,
            costs: dict[str, float] = COSTS) -> dict:
    """The headline of one frame (module docstring): matrix, counts, rates with Wilson
    intervals, false detections, cost, and ``graded`` [[id, true, predicted]] for paired
    tests and pooling."""
    m = np.zeros((3, 3), int)
    for k, t in true.items():
        m[t, predicted[k]] += 1
    return headline(m, false_detections, 1, costs) | {
        "graded": [[int(k), int(t), int(predicted[k])] for k, t in sorted(true.items())]}


def reference_costs(m: np.ndarray, costs: dict[str, float] = COSTS) -> dict[str, float | None]:
    """The cost per obstacle of the two naive assessors on the obstacles of confusion ``m``:
    ``flag_nothing`` grades every obstacle SAFE (a false-safe for each one not truly SAFE),
    ``flag_everything`` grades every one DEADZONE (a false alarm for each one not truly
    DEADZONE); neither makes false detections. None without obstacles."""
    m = np.asarray(m, int)
    n = int(m.sum())
    if not n:
        return {"flag_nothing": None, "flag_everything": None}
    return {"flag_nothing": costs["false_safe"] * int(m[:2].sum()) / n,
            "flag_everything": costs["false_alarm"] * int(m[1:].sum()) / n}


def cost_interval(m: np.ndarray, false_detections: int, costs: dict[str, float] = COSTS,
                  resamples: int = 4000, seed: int = 0) -> tuple[float, float] | None:
    """95 % bootstrap (percentile) interval of the cost per obstacle: the obstacles resampled
    with replacement (multinomial over the cells of ``m``, seeded: the same numbers on every
    run), the false detections held fixed. None without obstacles."""
    m = np.asarray(m, int)
    n = int(m.sum())
    if not n:
        return None
    t, p = np.indices((3, 3))
    cell = np.where(p > t, costs["false_safe"], np.where(p < t, costs["false_alarm"], 0.0)).ravel()
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0xB007]))
    draws = rng.multinomial(n, m.ravel() / n, size=resamples)
    boot = (draws @ cell + costs["false_alarm"] * false_detections) / n
    lo, hi = np.percentile(boot, [2.5, 97.5])
    return float(lo), float(hi)


def skill(cost: float | None, reference: float | None) -> float | None:
    """1 - cost / reference cost: 1 perfect, 0 no better than the reference, negative worse;
    None where either is missing or the reference costs nothing."""
    if cost is None or not reference:
        return None
    return 1.0 - cost / reference


def headline(m: np.ndarray, false_detections: int, frames: int, costs: dict[str, float] = COSTS) -> dict:
    """Rates, intervals, cost (with its bootstrap interval) and the cost's skill against the
    naive assessors (``reference_costs``) of a confusion ``m`` [true][predicted] over
    ``frames``. ``beats_references``: both skills > 0 (None without obstacles)."""
    m = np.asarray(m, int)
    n = int(m.sum())
    safer, worse = int(np.triu(m, 1).sum()), int(np.tril(m, -1).sum())
    n_fs, n_fa = int(m[:2].sum()), int(m[1:].sum())
    rate = lambda k, d: float(k / d) if d else None  # noqa: E731
    cost = rate(costs["false_safe"] * safer + costs["false_alarm"] * (worse + false_detections), n)
    refs = reference_costs(m, costs)
    skills = {f"skill_vs_{k}": skill(cost, v) for k, v in refs.items()}
    beats = None if cost is None else all(v is not None and v > 0 for v in skills.values())
    return {"matrix": m.tolist(), "obstacles": n, "false_safe": safer, "false_alarm": worse,
            "costs": dict(costs),
            "false_safe_rate": rate(safer, n_fs), "false_safe_ci": list(wilson(safer, n_fs)),
            "false_alarm_rate": rate(worse, n_fa), "false_alarm_ci": list(wilson(worse, n_fa)),
            "false_detections": int(false_detections),
            "false_detections_per_frame": float(false_detections / frames) if frames else None,
            "cost": cost, "cost_ci": cost_interval(m, false_detections, costs),
            "reference_costs": refs, **skills, "beats_references": beats}


HEADLINE_COLUMNS = ("obstacles", "false-safe % [95 % CI]", "false-alarm % [95 % CI]",
                    "false detections / frame", "cost / obstacle [95 % CI]",
                    "skill vs flag nothing", "skill vs flag everything", "beats references")
"""The columns ``headline_cells`` fills, for every table of verdicts (demo, sweeps)."""


def headline_cells(h: dict) -> list:
    """A headline (``headline``) as table cells, in HEADLINE_COLUMNS order: rates in % with
    their Wilson interval, the cost with its bootstrap interval, the two skills, and 'NO'
    where the assessor does not beat both naive references."""
    def pct(r, ci):
        return "-" if r is None else f"{100 * r:.0f} [{100 * ci[0]:.0f}-{100 * ci[1]:.0f}]"

    def num(v, digits=2):
        return "-" if v is None else round(v, digits)

    cost = "-" if h["cost"] is None else f"{h['cost']:.2f} [{h['cost_ci'][0]:.2f}-{h['cost_ci'][1]:.2f}]"
    beats = h.get("beats_references")
    return [h["obstacles"], pct(h["false_safe_rate"], h["false_safe_ci"]),
            pct(h["false_alarm_rate"], h["false_alarm_ci"]), num(h["false_detections_per_frame"]),
            cost, num(h.get("skill_vs_flag_nothing")), num(h.get("skill_vs_flag_everything")),
            "-" if beats is None else ("yes" if beats else "NO")]
