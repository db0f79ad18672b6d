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


BIASED = {"raw": "raw", "x0.9": f"{FIX}:exact_shallow_10pct", "x1.1": f"{FIX}:exact_deep_10pct",
          "x1.2": f"{FIX}:exact_deep_20pct", "/1.333": f"{FIX}:exact_paraxial_shallow",
          "eq5 n=1.30": f"{FIX}:eq5_n130"}


@pytest.fixture(scope="module")
def regression_sweep(tmp_path_factory):
    """The committed regression suite's rendered cases (experiments/regression.toml, motion
    cases left out) with the biased methods beside exact and eq5: ~490 judged obstacles a
    method, the same obstacles for all."""
    need_mitsuba()
    from pathlib import Path

    from simbench.bench.config import parse_experiment
    from simbench.bench.runner import run_experiment

    import tomllib

    doc = tomllib.loads((Path(__file__).resolve().parents[2] / "experiments" / "regression.toml")
                        .read_text())
    doc["motion"] = {"presets": []}
    doc["methods"] = ["exact", "eq5", *BIASED.values()]
    return run_experiment(parse_experiment(doc), tmp_path_factory.mktemp("suite"), workers=2)


def test_the_suite_grades_enough_obstacles_for_power(regression_sweep):
    from simbench.bench.stats import graded_obstacles

    for c in regression_sweep["cases"].values():
        assert c["metrics"]["true_levels"] == [6, 6, 6]
    assert len(graded_obstacles(regression_sweep, "exact", ("verdict", "top"))) >= 480


POWERED = ("raw", "x1.2", "/1.333")
"""The biased methods whose extra cost the suite resolves at p < 0.01 (measured p: 1e-4,
8e-4, 0.005); x0.9, x1.1 and Eq. 5 with n = 1.30 cost more too (+1.3, +0.9, +0.9 a case on
22.6) but at p = 0.04, 0.16, 0.04: 30 cases cannot resolve them yet."""


@pytest.mark.parametrize("name", [n for n in BIASED if n not in POWERED])
def test_a_small_bias_is_never_significantly_cheaper_than_exact(regression_sweep, name):
    from simbench.bench.chain.verdict import COSTS
    from simbench.bench.stats import case_costs, paired_cost

    where = ("verdict", "top")
    got = paired_cost(case_costs(regression_sweep, "exact", where, COSTS),
                      case_costs(regression_sweep, BIASED[name], where, COSTS))
    print(name, got)
    assert got.p_greater > 0.05


@pytest.mark.parametrize("name", POWERED)
def test_a_biased_method_costs_significantly_more_than_exact(regression_sweep, name):
    """Through the ``top`` assessor, paired over the same 30 cases (~490 obstacles): every
    biased method's cost (5 per false-safe obstacle, 1 per false alarm and per false
    detection) is higher than exact's, with a sign-flip permutation p < 0.01 and the 95 %
    bootstrap interval of the difference above 0."""
    from simbench.bench.chain.verdict import COSTS
    from simbench.bench.stats import case_costs, paired_cost

    where = ("verdict", "top")
    got = paired_cost(case_costs(regression_sweep, BIASED[name], where, COSTS),
                      case_costs(regression_sweep, "exact", where, COSTS))
    print(name, got)
    assert got.n == 30
    assert got.difference > 0 and got.interval[0] > 0 and got.p_greater < 0.01


def test_truth_through_top_is_never_false_safe_away_from_the_thresholds(regression_sweep):
    """The true depth field through ``top``: no obstacle whose top lies at least 1 cm from a
    threshold, and is in view (not hidden behind another), is graded safer than it is;
    through ``paper`` (D_ob = the mean over the cluster) many are: a finding about the
    paper's rule."""
    from simbench.bench.stats import graded_obstacles

    depth = {}
    for h, c in regression_sweep["cases"].items():
        seen = c["metrics"]["seen_top_depths_m"]
        for ob, top_m in c["metrics"]["top_depths_m"].items():
            if ob in seen and seen[ob] < top_m + 0.005:
                depth[(h, int(ob))] = top_m
    dead, safe = depth_thresholds(PAPER_SCAN.heave_range, PAPER_SCAN.draft_change,
                                  PAPER_SCAN.draft, PAPER_SCAN.safety_coefficient)
    clear = {k for k, d in depth.items() if min(abs(d - dead), abs(d - safe)) >= 0.01}
    top = graded_obstacles(regression_sweep, "truth", ("verdict", "top"))
    paper = graded_obstacles(regression_sweep, "truth", ("verdict", "paper"))
    assert len(clear & set(top)) > 200
    assert [k for k in clear & set(top) if top[k][1] > top[k][0]] == []
    paper_safer = sum(paper[k][1] > paper[k][0] for k in clear & set(paper))
    print("truth through paper: graded safer", paper_safer, "of", len(clear & set(paper)))
    assert paper_safer > 20


def test_regress_fails_when_exact_is_swapped_for_depth_x_1_1(regression_sweep):
    """The committed suite's own rules catch a drift of exact to 10 % deeper: exact's metrics
    against x 1.1's under exact's name, with experiments/baseline.json's tolerances."""
    from pathlib import Path

    from simbench.bench.sweep import regress

    rules = regress.rules_of(regress.read_baseline(
        Path(__file__).resolve().parents[2] / "experiments" / "baseline.json"))
    flat = regress.flatten(regression_sweep, rules)
    deep = f"/{BIASED['x1.1']}/"
    base = {k: v for k, v in flat.items() if "/exact/" in k}
    swapped = {k.replace(deep, "/exact/"): v for k, v in flat.items() if deep in k}
    verdicts = regress.compare(base, swapped, rules)
    bad = sorted(v.metric for v in verdicts if v.verdict == "REGRESSION")
    print(bad)
    assert regress.failed(verdicts)
    assert any("verdict/top/pooled" in m for m in bad)
    assert not regress.failed(regress.compare(base, dict(base), rules))
