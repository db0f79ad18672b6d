"""Risk scored per obstacle, both ways: a biased depth method never beats an unbiased one."""

import numpy as np
import pytest

from simbench.algorithms.detection import PAPER_SCAN
from simbench.algorithms.risk import SafetyLevel, depth_thresholds
from simbench.bench.chain.scoring import (obstacle_confusion, predicted_obstacle_levels,
                                          true_obstacle_levels)
from simbench.scenes.layout import threshold_depths, threshold_layout

from ..render.conftest import need_mitsuba

D, S, F = SafetyLevel.DEADZONE, SafetyLevel.SEMISAFE, SafetyLevel.SAFE
FIX = "tests.bench.plugin_fixtures"


def test_confusion_counts_both_ways():
    true = {1: D, 2: S, 3: F, 4: S, 5: D}
    got = obstacle_confusion(true, {1: S, 2: D, 3: F, 4: S, 5: None})
    assert got["matrix"] == [[0, 1, 0], [1, 1, 0], [0, 0, 1]]
    assert got["n"] == 4 and got["unseen"] == 1
    assert got["false_safe_rate"] == pytest.approx(1 / 3)   # 1 of 3 seen non-SAFE graded safer
    assert got["false_alarm_rate"] == pytest.approx(1 / 3)  # 1 of 3 seen non-DEADZONE graded worse
    assert obstacle_confusion({1: F}, {1: F})["false_safe_rate"] is None


def test_threshold_tops_straddle_the_levels():
    dead, safe = depth_thresholds(PAPER_SCAN.heave_range, PAPER_SCAN.draft_change,
                                  PAPER_SCAN.draft, PAPER_SCAN.safety_coefficient)
    assert dead == pytest.approx(0.1145) and safe == pytest.approx(0.1795)
    for seed in range(5):
        levels = true_obstacle_levels(threshold_layout(dead, safe, seed, per_level=4), PAPER_SCAN)
        assert sorted(levels.values()).count(D) == sorted(levels.values()).count(S) == 4
        assert list(levels.values()).count(F) == 4
    d = threshold_depths(dead, safe, 0, per_level=50)
    assert d.min() >= dead - 0.03 - 1e-12 and d.max() <= safe + 0.03 + 1e-12


def test_predicted_level_uses_a_low_percentile_of_the_obstacle_pixels():
    ids = np.zeros((10, 10), int)
    ids[:5] = 7
    depth = np.full((10, 10), 0.30)
    depth[0, :2] = 0.10            # 4 % of the obstacle's 50 pixels: noise, ignored
    depth[1:3] = 0.12              # its shallowest 40 %: what it is graded by
    under = np.ones((10, 10), bool)
    got = predicted_obstacle_levels(depth, ids, under, [7, 8], PAPER_SCAN)
    assert got == {7: S, 8: None}


def test_biased_methods_lose_to_exact_on_the_headline_pair(tmp_path):
    need_mitsuba()
    from simbench.bench.config import parse_experiment
    from simbench.bench.runner import run_experiment

    methods = ["raw", "exact", f"{FIX}:exact_shallow_10pct", f"{FIX}:exact_deep_10pct"]
    cfg = parse_experiment({"kind": "sweep_height_pitch", "heights_m": [0.085, 0.15],
                            "pitches_deg": [25.0], "seas": [{"name": "calm"}],
                            "resolution": [424, 240], "matcher": "sgbm", "methods": methods,
                            "tops_per_level": 4})
    cases = list(run_experiment(cfg, tmp_path, workers=1)["cases"].values())
    pair = {m: np.array([[c["metrics"][m]["risk"]["false_safe_rate"],
                          c["metrics"][m]["risk"]["false_alarm_rate"]] for c in cases]).sum(0)
            for m in methods}
    exact, shallow, deep = pair["exact"], pair[methods[2]], pair[methods[3]]
    print({m: p.round(3).tolist() for m, p in pair.items()})
    # each bias errs its own way more often, and in all (false-safe + false-alarm) more often
    assert shallow[1] > exact[1] and shallow.sum() > exact.sum()
    assert deep[0] > exact[0] and deep.sum() > exact.sum()
    assert pair["raw"][1] > exact[1] and pair["raw"].sum() > exact.sum()
    for c in cases:
        assert c["metrics"]["true_levels"] == [4, 4, 4]
