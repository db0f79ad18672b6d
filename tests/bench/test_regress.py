"""`simbench regress` passes on an unchanged algorithm and fails on a deliberately broken one."""

import numpy as np

from simbench.bench.sweep import regress
from simbench.bench.config import parse_experiment
from simbench.bench.runner import run_experiment

from ..render.conftest import need_mitsuba

TINY = {"kind": "regression", "heights_m": [0.085], "pitches_deg": [30.0],
        "seas": [{"name": "calm"}], "resolution": [212, 120], "motion": {"presets": []}}


def _metrics(tmp_path, name):
    return regress.flatten(run_experiment(parse_experiment(TINY), tmp_path / name, workers=1))


def test_compare_rules():
    base = {"suite/eq5/pooled_median_error_ratio": 0.02, "a/valid_fraction": 0.8,
            "a/eq5/risk/false_safe_rate": 0.1}
    same = regress.compare(base, dict(base))
    assert not regress.failed(same) and {v.verdict for v in same} == {"ok"}
    worse = regress.compare(base, {**base, "suite/eq5/pooled_median_error_ratio": 0.06, "a/valid_fraction": 0.9})
    verdicts = {v.metric: v.verdict for v in worse}
    assert verdicts == {"suite/eq5/pooled_median_error_ratio": "REGRESSION", "a/valid_fraction": "better",
                        "a/eq5/risk/false_safe_rate": "ok"}
    # the paper's mean error ratio (one wrong top decides it) and a case's own median are
    # reported, never compared (their median over the cases is)
    assert regress.compare({"a/eq5/error_ratio": 0.02}, {"a/eq5/error_ratio": 0.5}) == []
    assert regress.compare({"a/eq5/error_ratio_median": 0.02}, {"a/eq5/error_ratio_median": 0.5}) == []
    assert regress.failed(regress.compare(base, {"a/valid_fraction": 0.8,
                                                 "a/eq5/risk/false_safe_rate": 0.1}))  # missing
    assert "REGRESSION" in regress.table(worse)


def test_regress_catches_a_dropped_refraction_correction(tmp_path, monkeypatch):
    need_mitsuba()
    baseline = _metrics(tmp_path, "base")
    again = _metrics(tmp_path, "again")
    assert not regress.failed(regress.compare(baseline, again))  # deterministic: no change
    from simbench.algorithms import depth_methods

    monkeypatch.setattr(depth_methods, "rectify_depth", lambda x, y, z, h, beta=0.0, n_water=1.33: np.asarray(z))
    broken = _metrics(tmp_path, "broken")
    verdicts = regress.compare(baseline, broken)
    assert regress.failed(verdicts)
    bad = {v.metric for v in verdicts if v.verdict == "REGRESSION"}
    assert any(m.endswith("eq5/pooled_median_error_ratio") for m in bad)


def test_a_baselines_own_tolerances_are_the_ones_compared():
    """The baseline's ``tolerances`` block overrides the defaults family by family (and may
    add a family); a malformed entry is a one-line ConfigError naming it."""
    import pytest

    from simbench.errors import ConfigError

    base, now = {"a/valid_fraction": 0.8}, {"a/valid_fraction": 0.75}
    assert regress.failed(regress.compare(base, now))  # default: 0.02
    rules = regress.rules_of({"tolerances": {"valid_fraction": {"higher_is_worse": False,
                                                                "abs": 0.06, "rel": 0.0}}})
    assert not regress.failed(regress.compare(base, now, rules))
    assert rules["p95_abs"] == regress.DEFAULT_RULES["p95_abs"]  # the others stay
    extra = regress.rules_of({"tolerances": {"my_score": {"higher_is_worse": True, "abs": 0.1}}})
    assert regress.failed(regress.compare({"c/my_score": 0.1}, {"c/my_score": 0.3}, extra))
    with pytest.raises(ConfigError, match="tolerances.valid_fraction"):
        regress.rules_of({"tolerances": {"valid_fraction": {"abs": 0.1}}})
    with pytest.raises(ConfigError, match=">= 0"):
        regress.rules_of({"tolerances": {"valid_fraction": {"higher_is_worse": False, "abs": -1}}})


def test_regress_cli_without_baseline_is_usage_error(tmp_path):
    from simbench.cli import main

    assert main(["regress", "--baseline", str(tmp_path / "none.json")]) == 2
    assert main(["regress", "--experiment", str(tmp_path / "none.toml")]) == 2
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2]")
    assert main(["regress", "--baseline", str(bad)]) == 2


def test_a_failed_case_is_an_error_never_a_partial_baseline(tmp_path):
    need_mitsuba()
    from simbench.cli import main

    exp = tmp_path / "suite" / "regression.toml"
    exp.parent.mkdir()
    exp.write_text('kind = "regression"\nheights_m = [0.085]\npitches_deg = [30.0]\n'
                   'seas = [{name = "calm"}]\nresolution = [212, 120]\nmatcher = "sgbm"\n'
                   'methods = ["raw", "tests.bench.plugin_fixtures:drops_points"]\n'
                   '[motion]\npresets = []\n')
    assert main(["regress", "--experiment", str(exp), "--update", "--workers", "1"]) == 1
    assert not (exp.parent / "baseline.json").exists()
    assert main(["run", str(exp), "--out", str(tmp_path / "run"), "--workers", "1"]) == 1


def test_regress_refuses_a_baseline_of_another_render_variant(tmp_path, capsys):
    from simbench.cli import main
    from simbench.io import write_json

    exp = tmp_path / "regression.toml"
    exp.write_text('kind = "regression"\n[motion]\npresets = []\n')
    write_json(tmp_path / "baseline.json", {"metrics": {"a/eq5/error_ratio": 0.1},
                                            "variants": ["no_such_variant"]})
    assert main(["regress", "--experiment", str(exp)]) == 2
    err = capsys.readouterr().err
    assert "no_such_variant" in err and "--allow-variant" in err and len(err.strip().splitlines()) == 1


def _motion_metrics(tmp_path, name):
    from simbench.bench.config import MotionSuite
    from simbench.bench.motion import suite

    cases = suite.cases(MotionSuite(presets=("harbor",), seeds=(1,), duration_s=8.0,
                                    windows_s=(2.0,), step_s=1.0))
    return regress.flatten({"cases": {c.hash: {"label": c.label,
                                               "metrics": suite.run_case(c.config, tmp_path)}
                                      for c in cases}})


def test_regress_catches_a_dropped_zero_mean_step_in_algorithm1(tmp_path, monkeypatch):
    from simbench.algorithms import heave

    baseline = _motion_metrics(tmp_path, "base")
    assert any("/heave/algorithm1_online/" in k for k in baseline)
    assert any(k.endswith("draft/w2s/draft_change/median_relative_error") for k in baseline)
    assert not regress.failed(regress.compare(baseline, _motion_metrics(tmp_path, "again")))
    integrate = heave._cumulative_trapezoid
    monkeypatch.setattr(heave, "_displacement",
                        lambda acc, fs: integrate(integrate(acc, fs), fs))  # Eq. 7 dropped
    verdicts = regress.compare(baseline, _motion_metrics(tmp_path, "broken"))
    assert regress.failed(verdicts)
    bad = {v.metric for v in verdicts if v.verdict == "REGRESSION"}
    # harbor-v2, 2 s windows: the causal variant's median error goes 0.30 -> 1.21; the batch
    # variants happen to score better without the step (0.57 -> 0.48 debiased) on this
    # 3 mm sea, which is why the suite scores every estimator, not one
    assert any("/heave/algorithm1_online/" in m for m in bad)


def test_update_keeps_the_suites_own_tolerances(tmp_path):
    """A suite's baseline may widen a family (one small case: one detection is 1 / frame);
    ``--update`` rewrites the metrics and keeps that block."""
    need_mitsuba()
    import json

    from simbench.cli import main

    exp = tmp_path / "regression.toml"
    exp.write_text('kind = "regression"\nheights_m = [0.085]\npitches_deg = [30.0]\n'
                   'seas = [{name = "calm"}]\nresolution = [212, 120]\nmatcher = "sgbm"\n'
                   'methods = ["exact"]\n[motion]\npresets = []\n')
    assert main(["regress", "--experiment", str(exp), "--update", "--workers", "1"]) == 0
    doc = json.loads((tmp_path / "baseline.json").read_text())
    doc["tolerances"]["pooled_cost"]["abs"] = 0.5
    (tmp_path / "baseline.json").write_text(json.dumps(doc))
    assert main(["regress", "--experiment", str(exp), "--update", "--workers", "1"]) == 0
    again = json.loads((tmp_path / "baseline.json").read_text())
    assert again["tolerances"]["pooled_cost"]["abs"] == 0.5
    assert any(k.endswith("/verdict/top/pooled_cost") for k in again["metrics"])
