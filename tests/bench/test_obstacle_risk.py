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


@pytest.fixture(scope="module")
def biased_sweep(tmp_path_factory):
    """raw, exact and exact x 0.9 / x 1.1 over 8 camera poses and seas, 27 tops each
    straddling the risk thresholds: 216 graded obstacles per method, the same for all."""
    need_mitsuba()
    from simbench.bench.config import parse_experiment
    from simbench.bench.runner import run_experiment

    methods = ["raw", "exact", f"{FIX}:exact_shallow_10pct", f"{FIX}:exact_deep_10pct"]
    cfg = parse_experiment({"kind": "sweep_height_pitch", "heights_m": [0.085, 0.15],
                            "pitches_deg": [20.0, 30.0],
                            "seas": [{"name": "calm"}, {"name": "ripple", "hs_m": 0.01, "tp_s": 1.5}],
                            "resolution": [424, 240], "matcher": "sgbm", "methods": methods,
                            "tops_per_level": 9})
    return run_experiment(cfg, tmp_path_factory.mktemp("biased"), workers=2)


def test_the_graded_obstacles_are_enough_for_power(biased_sweep):
    from simbench.bench.stats import obstacle_errors

    for c in biased_sweep["cases"].values():
        assert c["metrics"]["true_levels"] == [9, 9, 9]
    assert len(obstacle_errors(biased_sweep, "exact")) == 8 * 27


@pytest.mark.parametrize("method, kind", [
    ("raw", "misgraded"), ("raw", "false_alarm"), (f"{FIX}:exact_deep_10pct", "false_safe")])
def test_a_biased_method_errs_significantly_more_than_exact(biased_sweep, method, kind):
    """Paired over the same 216 obstacles (McNemar, exact binomial on the discordant ones,
    an unseen obstacle counted SAFE): raw misgrades more obstacles than exact and grades
    more of them too dangerous; depth x 1.1 grades more of them safer than they are; each
    with p < 0.01 and the 95 % interval of the difference above 0. (Measured on an AVX2
    machine: raw 31 vs 2 discordant, 37 vs 0; x 1.1 10 vs 0, p = 0.001.)"""
    from simbench.bench.stats import paired_methods

    got = paired_methods(biased_sweep, method, "exact", kind)
    print(method, kind, got)
    assert got.n == 216
    assert got.difference > 0 and got.interval[0] > 0 and got.p_greater < 0.01


def test_a_shallow_bias_never_grades_significantly_better_than_exact(biased_sweep):
    """depth x 0.9 cannot be told from exact here (3 vs 1 discordant misgraded, 3 vs 0 false
    alarms of 216): the obstacle rule (5th percentile over the obstacle's pixels) already
    grades exact's tops on their shallowest pixels, so a 10 % shallower reading flips few
    more. What holds with power: it is never the better of the two."""
    from simbench.bench.stats import paired_methods

    for kind in ("misgraded", "false_alarm"):
        assert paired_methods(biased_sweep, "exact", f"{FIX}:exact_shallow_10pct", kind).p_greater > 0.05
