"""The judge: detections associated with true obstacles by the truth's ids, two-sided."""

import numpy as np
import pytest

from simbench.algorithms.assessment import Assessment, Detection
from simbench.algorithms.risk import SafetyLevel
from simbench.bench.chain.verdict import associate, headline, verdict

D, S, F = SafetyLevel.DEADZONE, SafetyLevel.SEMISAFE, SafetyLevel.SAFE


def _det(label, level):
    return Detection(label, (1.0, 0.0), 0.1, 0.1, level, 100)


def test_association_merges_flags_misses_and_false_detections():
    ids = np.zeros((10, 40), int)
    ids[:, 0:10], ids[:, 10:20], ids[:, 20:30] = 1, 2, 3    # obstacles 1-3; 0 = seabed
    labels = np.full((10, 40), -1)
    labels[:, 0:20] = 0        # one detection over obstacles 1 and 2 (merged)
    labels[:, 30:40] = 1       # one over seabed only: a false detection
    labels[:, 20] = 2          # exactly MIN_HIT_PIXELS (10) pixels of obstacle 3
    labels[0, 31] = 3          # a detection of 1 seabed pixel... (never mind its size)
    labels[:9, 21] = 4         # 9 pixels of obstacle 3: too few to match it, a false detection
    labels[0, 31] = 1
    a = Assessment((_det(0, S), _det(1, D), _det(2, D), _det(3, D), _det(4, D)), labels)
    judged = {1: D, 2: S, 3: S, 4: F}
    predicted, false = associate(a, ids, judged)
    # 1 and 2 take the merged detection's level; 3 is matched by its 10-pixel detection;
    # 4 was never flagged: SAFE. False: the seabed one, and the 9-pixel one; label 3 has
    # no pixel at all (matches nothing)
    assert predicted == {1: S, 2: S, 3: D, 4: F}
    assert false == 3


def test_headline_counts_both_ways_with_intervals_and_cost():
    true = {1: D, 2: S, 3: F, 4: S, 5: D}
    pred = {1: S, 2: D, 3: F, 4: S, 5: F}
    got = verdict(true, pred, 2, {"false_safe": 5.0, "false_alarm": 1.0})
    assert got["matrix"] == [[0, 1, 1], [1, 1, 0], [0, 0, 1]]
    assert (got["false_safe"], got["false_alarm"], got["obstacles"]) == (2, 1, 5)
    assert got["false_safe_rate"] == pytest.approx(2 / 4)   # of the 4 not truly SAFE
    assert got["false_alarm_rate"] == pytest.approx(1 / 3)  # of the 3 not truly DEADZONE
    assert got["cost"] == pytest.approx((5 * 2 + 1 * (1 + 2)) / 5)  # false detections count as alarms
    lo, hi = got["false_safe_ci"]
    assert lo < 0.5 < hi
    assert got["graded"] == [[1, 0, 1], [2, 1, 0], [3, 2, 2], [4, 1, 1], [5, 0, 2]]
    assert got["false_detections"] == 2 and got["false_detections_per_frame"] == 2.0
    # both errors raise the cost; a perfect grading costs 0
    assert verdict(true, dict(true), 0)["cost"] == 0.0
    none = headline(np.zeros((3, 3), int), 0, 0)
    assert none["false_safe_rate"] is None and none["cost"] is None


def test_skill_against_flagging_nothing_and_everything():
    """The naive references on the same obstacles: 'flag nothing' (all SAFE) costs 5 per
    obstacle not truly SAFE, 'flag everything' (all DEADZONE) 1 per obstacle not truly
    DEADZONE; skill = 1 - cost / reference, and each naive grading has skill 0 against itself."""
    from simbench.bench.chain.verdict import reference_costs

    m = np.array([[3, 1, 0], [0, 4, 1], [0, 0, 1]])  # 10 obstacles: 4 DEADZONE, 5 SEMISAFE, 1 SAFE
    refs = reference_costs(m)
    assert refs == {"flag_nothing": pytest.approx(5 * 9 / 10), "flag_everything": pytest.approx(6 / 10)}
    h = headline(m, 1, 1)
    assert h["cost"] == pytest.approx((5 * 2 + 1) / 10)
    assert h["skill_vs_flag_nothing"] == pytest.approx(1 - 1.1 / 4.5)
    assert h["skill_vs_flag_everything"] == pytest.approx(1 - 1.1 / 0.6)  # worse than flagging all
    assert h["beats_references"] is False
    nothing = np.zeros((3, 3), int)
    nothing[:, 2] = m.sum(axis=1)
    everything = np.zeros((3, 3), int)
    everything[:, 0] = m.sum(axis=1)
    assert headline(nothing, 0, 1)["skill_vs_flag_nothing"] == pytest.approx(0.0)
    assert headline(everything, 0, 1)["skill_vs_flag_everything"] == pytest.approx(0.0)
    assert headline(np.diag(m.sum(axis=1)), 0, 1)["beats_references"] is True


def test_cost_interval_covers_the_cost_and_narrows_with_obstacles():
    from simbench.bench.chain.verdict import cost_interval

    m = np.array([[3, 1, 0], [1, 3, 1], [0, 1, 2]])
    lo, hi = cost_interval(m, 2)
    cost = headline(m, 2, 1)["cost"]
    assert lo < cost < hi
    assert cost_interval(m, 2) == (lo, hi)                 # seeded: the same on every run
    lo10, hi10 = cost_interval(10 * m, 20)                 # same rates, 10x the obstacles
    assert lo10 > lo and hi10 < hi and lo10 < cost < hi10
    assert cost_interval(np.zeros((3, 3), int), 0) is None
    assert cost_interval(np.diag([2, 2, 2]), 0) == (0.0, 0.0)
