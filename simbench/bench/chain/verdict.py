"""The judge: an assessor's detections against the true obstacles, per obstacle, two-sided.

Association (the judge's, never the assessor's): a detection matches every true obstacle
holding at least MIN_HIT_PIXELS of its pixels in the truth's object-id image; it is a false
detection if it matches none or if at most half its pixels belong to the obstacles it
matches (mostly seabed or water). A true obstacle in view that no detection matches was
not flagged and counts as graded SAFE, because that is what the boat does with it; one
that several match takes the most dangerous of their levels.

Obstacles judged: every obstacle with an underwater part that the camera sees on at least
as many truth pixels as an obstacle needs (``min_points_for``: the paper's 40 at 848 x 480,
10 at 424 x 240) and at least MIN_HIT_PIXELS,
whose footprint reaches within the scan's range. A smaller one no assessor could report. Its true level grades its top's true
depth with the TRUE dynamic allowance (``true_params``).

Headline, over the obstacles judged: the 3x3 confusion [true][predicted]; false-safe rate
(graded safer than true, among the not truly SAFE); false-alarm rate (graded more dangerous
than true, among the not truly DEADZONE); false detections; and the cost
(COSTS['false_safe'] x false-safe + COSTS['false_alarm'] x (false-alarm + false detections))
/ obstacles, which every error raises (a detection of nothing sends the boat around water
as a false alarm does). Rates come with 95 % Wilson intervals.
"""

from __future__ import annotations

import numpy as np

from simbench.algorithms.assessment import Assessment, min_points_for
from simbench.algorithms.camera import StereoRig, to_paper_frame
from simbench.algorithms.detection import ScanParams
from simbench.algorithms.risk import SafetyLevel
from simbench.bench.chain.scans import MIN_HIT_PIXELS
from simbench.bench.chain.scoring import true_obstacle_levels
from simbench.bench.stats import wilson
from simbench.scenes.layout import Layout

COSTS = {"false_safe": 5.0, "false_alarm": 1.0}
"""Default cost of each error per obstacle: a missed danger is costlier than a detour."""


def judged_obstacles(layout: Layout, object_ids: np.ndarray, rig: StereoRig,
                     true_params: ScanParams) -> dict[int, SafetyLevel]:
    """{id: true level} of the underwater obstacles in view (truth ids) whose footprint
    reaches within the scan's range of the rig's P origin (``true_params``: the true R_h,
    D_change, D_draft, S_c and the scan range)."""
    ids = np.asarray(object_ids)
    counts = np.bincount(ids.ravel())
    need = max(MIN_HIT_PIXELS, min_points_for(true_params, ids.shape))
    seen = {int(k) for k in np.flatnonzero(counts >= need) if k}
    levels = true_obstacle_levels(layout, true_params)
    near = {o.obj_id for o in layout.obstacles
            if np.hypot(*to_paper_frame(np.array(o.center), rig)[:2]) - o.footprint_radius
            <= true_params.max_range}
    return {k: v for k, v in levels.items() if k in seen and k in near}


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


def headline(m: np.ndarray, false_detections: int, frames: int, costs: dict[str, float] = COSTS) -> dict:
    """Rates, intervals and cost of a confusion ``m`` [true][predicted] over ``frames``."""
    m = np.asarray(m, int)
    n = int(m.sum())
    safer, worse = int(np.triu(m, 1).sum()), int(np.tril(m, -1).sum())
    n_fs, n_fa = int(m[:2].sum()), int(m[1:].sum())
    rate = lambda k, d: float(k / d) if d else None  # noqa: E731
    return {"matrix": m.tolist(), "obstacles": n, "false_safe": safer, "false_alarm": worse,
            "costs": dict(costs),
            "false_safe_rate": rate(safer, n_fs), "false_safe_ci": list(wilson(safer, n_fs)),
            "false_alarm_rate": rate(worse, n_fa), "false_alarm_ci": list(wilson(worse, n_fa)),
            "false_detections": int(false_detections),
            "false_detections_per_frame": float(false_detections / frames) if frames else None,
            "cost": rate(costs["false_safe"] * safer + costs["false_alarm"] * (worse + false_detections), n)}
