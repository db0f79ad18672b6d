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
    cases left out: 40 cases of the procedural family, ~550 judged obstacles a method) with
    the biased methods beside exact: the same obstacles for all."""
    need_mitsuba()
    from pathlib import Path

    from simbench.bench.config import parse_experiment
    from simbench.bench.runner import run_experiment

    import tomllib

    doc = tomllib.loads((Path(__file__).resolve().parents[2] / "experiments" / "regression.toml")
                        .read_text())
    doc["motion"] = {"presets": []}
    doc["methods"] = ["exact", *BIASED.values()]
    return run_experiment(parse_experiment(doc), tmp_path_factory.mktemp("suite"), workers=2)


TOP = ("verdict", "top")


def _kinds(run) -> dict:
    return {(h, int(k)): v for h, c in run["cases"].items() for k, v in c["metrics"]["kinds"].items()}


def test_the_suite_grades_enough_obstacles_of_every_kind(regression_sweep):
    from collections import Counter

    from simbench.bench.stats import graded_obstacles

    graded = graded_obstacles(regression_sweep, "exact", TOP)
    assert len(graded) >= 500
    kinds = _kinds(regression_sweep)
    per_kind = Counter(kinds[k] for k in graded)
    print(per_kind)
    assert per_kind["box"] >= 150 and per_kind["rock"] >= 150
    assert per_kind["pillar"] >= 30 and per_kind["debris"] >= 30
    levels = Counter(t for t, _ in graded.values())
    assert min(levels.values()) >= 120          # every true level well represented


def test_truth_through_top_is_never_false_safe_and_paper_is_on_flat_and_rounded_tops(regression_sweep):
    """The true depth field through ``top``: no judged obstacle whose top lies at least 1 cm
    from a threshold is graded safer than it is (measured: 1 of 552 graded safer at all, a
    rock 2 mm above a threshold). Through ``paper`` (D_ob = the cluster's mean) a box or a rock
    top just inside a level reads below it: a finding about the paper's rule, per kind."""
    from collections import Counter

    from simbench.bench.stats import graded_obstacles

    dead, safe = depth_thresholds(PAPER_SCAN.heave_range, PAPER_SCAN.draft_change,
                                  PAPER_SCAN.draft, PAPER_SCAN.safety_coefficient)
    depth = {(h, int(ob)): d for h, c in regression_sweep["cases"].items()
             for ob, d in c["metrics"]["top_depths_m"].items()}
    clear = {k for k, d in depth.items() if min(abs(d - dead), abs(d - safe)) >= 0.01}
    top = graded_obstacles(regression_sweep, "truth", TOP)
    paper = graded_obstacles(regression_sweep, "truth", ("verdict", "paper"))
    assert len(clear & set(top)) > 150
    assert [k for k in clear & set(top) if top[k][1] > top[k][0]] == []
    assert sum(p > t for t, p in top.values()) <= 0.01 * len(top)
    kinds = _kinds(regression_sweep)
    safer = Counter(kinds[k] for k in clear & set(paper) if paper[k][1] > paper[k][0])
    print("truth through paper, graded safer, per kind:", dict(safer), "of", len(clear & set(paper)))
    assert safer["box"] > 20 and safer["rock"] > 20


SHALLOW = ("raw", "x0.9", "/1.333", "eq5 n=1.30")
DEEP = ("x1.1", "x1.2")
"""raw reads far too shallow (no refraction correction) but, graded per obstacle, its points
scatter both ways; the others are exact scaled (or Eq. 5 with n = 1.30, about 3 % shallow)."""


@pytest.mark.parametrize("name", DEEP + ("raw",))
def test_a_deep_bias_or_no_correction_costs_significantly_more_than_exact(regression_sweep, name):
    """Through the ``top`` assessor, paired over the suite's 40 cases: the cost (5 per
    false-safe obstacle, 1 per false alarm and per false detection) of a method that reads
    deeper than exact, or of raw, is higher than exact's with a sign-flip permutation
    p < 0.01 and the 95 % bootstrap interval of the difference above 0 (measured p: x 1.1
    5e-4, x 1.2 and raw 1e-4)."""
    from simbench.bench.chain.verdict import COSTS
    from simbench.bench.stats import case_costs, paired_cost

    got = paired_cost(case_costs(regression_sweep, BIASED[name], TOP, COSTS),
                      case_costs(regression_sweep, "exact", TOP, COSTS))
    print(name, got)
    assert got.n == 40
    assert got.difference > 0 and got.interval[0] > 0 and got.p_greater < 0.01


@pytest.mark.parametrize("name", list(BIASED))
def test_a_bias_makes_significantly_more_of_its_own_error_and_fewer_of_the_other(regression_sweep, name):
    """Both sides of the verdict see a bias, obstacle by obstacle (McNemar, p < 0.01): a
    method reading shallower than exact grades significantly more obstacles more dangerous
    than they are and fewer safer; one reading deeper the reverse; raw (points scattered both
    ways) makes significantly more of both (measured p <= 3e-8 everywhere)."""
    from simbench.bench.stats import paired_methods

    m = BIASED[name]
    more_fs = paired_methods(regression_sweep, m, "exact", "false_safe", TOP)
    more_fa = paired_methods(regression_sweep, m, "exact", "false_alarm", TOP)
    fewer_fs = paired_methods(regression_sweep, "exact", m, "false_safe", TOP)
    fewer_fa = paired_methods(regression_sweep, "exact", m, "false_alarm", TOP)
    print(name, more_fs, more_fa)
    if name == "raw":
        assert more_fs.p_greater < 0.01 and more_fa.p_greater < 0.01
    elif name in SHALLOW:
        assert more_fa.p_greater < 0.01 and fewer_fs.p_greater < 0.01
    else:
        assert more_fs.p_greater < 0.01 and fewer_fa.p_greater < 0.01


@pytest.mark.parametrize("name", ("raw", "x0.9", "/1.333"))
def test_with_symmetric_costs_a_shallow_bias_misgrades_significantly_more_than_exact(regression_sweep, name):
    """With equal weights (the cost is then the misgraded share), a shallow-reading method
    misgrades significantly more obstacles than exact (McNemar, p < 0.01; measured raw 7e-23,
    x 0.9 0.003, / 1.333 8e-6). Under the default 5 : 1 weights it is cheaper than exact on
    this chain: exact's verdict noise here (about 1 cm on a top at 424 x 240) is as large as
    a 10 % margin, and a margin of about one noise sigma is what 5 : 1 pays for (the note
    of issue 22). Eq. 5 with n = 1.30 (about 3 % shallow) misgrades more too, at p = 0.05."""
    from simbench.bench.stats import paired_methods

    got = paired_methods(regression_sweep, BIASED[name], "exact", "misgraded", TOP)
    print(name, got)
    assert got.difference > 0 and got.p_greater < 0.01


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
