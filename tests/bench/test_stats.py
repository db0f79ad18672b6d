"""Intervals and paired tests against closed forms and scipy's own answers."""

import numpy as np
import pytest

from simbench.bench import stats


def test_wilson_matches_its_closed_form_and_stays_in_range():
    lo, hi = stats.wilson(8, 10)
    # Wilson (1927) for 8 / 10 at z = 1.96: 0.4902 to 0.9433 (textbook value)
    assert lo == pytest.approx(0.4902, abs=1e-4) and hi == pytest.approx(0.9433, abs=1e-4)
    assert stats.wilson(0, 20)[0] == 0.0 and stats.wilson(20, 20)[1] == 1.0
    assert stats.wilson(0, 0) == (0.0, 1.0)
    from scipy.stats import binomtest

    ci = binomtest(37, 120).proportion_ci(method="wilson")
    assert stats.wilson(37, 120) == pytest.approx((ci.low, ci.high), abs=1e-4)


def test_mcnemar_counts_only_the_discordant_items():
    a = np.array([1, 1, 1, 1, 1, 0, 0, 0, 1, 0], bool)
    b = np.array([0, 0, 0, 0, 1, 0, 1, 0, 1, 0], bool)
    got = stats.paired(a, b)
    assert (got.n, got.only_a, got.only_b) == (10, 4, 1)
    assert got.difference == pytest.approx(0.3)
    # exact one-sided binomial: P(X >= 4 | n = 5, 1/2) = 6 / 32
    assert got.p_greater == pytest.approx(6 / 32)
    assert got.interval[0] < 0.3 < got.interval[1]
    assert stats.paired(a, a).p_greater == 1.0 and stats.paired(a, a).difference == 0.0
    with pytest.raises(ValueError, match="same items"):
        stats.paired(a, b[:5])


def test_paired_interval_covers_the_true_difference_95_percent_of_the_time():
    """Coverage by simulation (seeded): 100 items, A only wrong on 15 %, B only on 5 %,
    both on 10 %: the true difference is 0.10. Newcombe's interval must cover it in about
    95 % of 2000 samples (binomial SE of the coverage 0.5 %); with no true difference
    McNemar's exact test may reject at 1 % in at most about 1 % of them (it is conservative)."""
    rng = np.random.default_rng(0)
    covered = rejected = 0
    for _ in range(2000):
        cell = rng.choice(4, size=100, p=[0.15, 0.05, 0.10, 0.70])  # a only, b only, both, none
        got = stats.paired((cell == 0) | (cell == 2), (cell == 1) | (cell == 2))
        covered += got.interval[0] <= 0.10 <= got.interval[1]
        same = rng.choice(4, size=100, p=[0.10, 0.10, 0.10, 0.70])
        rejected += stats.paired(same == 0, same == 1).p_greater < 0.01
    assert 0.93 <= covered / 2000 <= 0.975
    assert rejected / 2000 <= 0.015


def test_obstacle_errors_grade_the_unseen_safe():
    run = {"cases": {"h1": {"label": "x", "metrics": {
        "m": {"risk": {"graded": [[1, 0, -1], [2, 2, 2], [3, 1, 0]]}}}}}}
    assert stats.obstacle_errors(run, "m", "false_safe") == {("h1", 1): True, ("h1", 2): False,
                                                             ("h1", 3): False}
    assert stats.obstacle_errors(run, "m", "false_alarm")[("h1", 3)] is True
    with pytest.raises(KeyError, match="'other'"):
        stats.obstacle_errors(run, "other")
    with pytest.raises(ValueError, match="kind"):
        stats.obstacle_errors(run, "m", "sideways")
