"""The paper replicated from its own numbers: the facts a reader of the report relies on."""

import json

import numpy as np
import pytest

from simbench.bench.experiments import paper_data as pd
from simbench.bench.experiments import replication as rp
from simbench.bench.config import PaperReplication
from simbench.bench.experiments.paper_replication import run_replication


def test_table2_recomputed_matches_published_columns():
    t = rp.table2()
    np.testing.assert_allclose(t.raw_mean, pd.TABLE2_RAW_MEAN_CM, atol=0.006)
    np.testing.assert_allclose(t.raw_std, pd.TABLE2_RAW_STD_CM, atol=0.006)
    np.testing.assert_allclose(t.rect_mean, pd.TABLE2_RECT_MEAN_CM, atol=0.006)
    np.testing.assert_allclose(t.rect_std, pd.TABLE2_RECT_STD_CM, atol=0.011)
    np.testing.assert_allclose(100 * t.raw_ratio, pd.TABLE2_RAW_RATIO_PCT, atol=0.05)
    np.testing.assert_allclose(100 * t.rect_ratio, pd.TABLE2_RECT_RATIO_PCT, atol=0.05)


def test_table2_averages_raw_agrees_with_abstract_rectified_does_not():
    t = rp.table2()
    assert 100 * t.raw_average == pytest.approx(pd.ABSTRACT_RAW_RATIO_PCT, abs=0.01)
    assert 100 * t.rect_average == pytest.approx(11.91, abs=0.01)
    assert abs(100 * t.rect_average - pd.ABSTRACT_RECT_RATIO_PCT) > 2.5


def test_recovered_ranges_span_the_papers_stated_range():
    r = rp.recovered_ranges()
    assert r.min() == pytest.approx(41.8, abs=0.05) and r.max() == pytest.approx(82.9, abs=0.05)
    # round trip: Eq. 5 at the recovered range gives the published rectified depth back
    back = rp.eq10_cm(r, pd.TABLE2_RAW_CM, 0.0)
    np.testing.assert_allclose(back, pd.TABLE2_RECT_CM, atol=1e-8)


def test_recover_range_is_nan_when_no_range_fits():
    assert np.isnan(rp.recover_range(10.0, 12.0))  # 12 < 1.33 * 10: shallower than the nadir


def test_table4_matches_only_with_beta_sign_flipped():
    flipped = rp.table4(-1)
    printed = rp.table4(+1)
    assert max(c.max_abs_diff for c in flipped) < 0.05
    assert min(c.max_abs_diff for c in printed) > 0.5
    for c in flipped:
        np.testing.assert_allclose(c.mean_error, pd.TABLE4_MEAN_ERROR_CM[c.beta_label_deg],
                                   atol=0.03)


def test_fig10_change_is_small_for_small_rotations_only():
    betas = np.arange(1.0, 31.0)
    plus, minus = rp.fig10_curve(betas), rp.fig10_curve(-betas)
    assert np.all(np.abs(plus[:5]) < 0.5) and np.all(np.abs(minus[:5]) < 0.5)
    assert np.abs(minus).max() > 3.0


def test_obj1_case_study_grades_like_the_paper():
    c = rp.obj1_case()
    assert c.draft_change_cm == pytest.approx(3.57, abs=0.005)
    assert c.raw_level.name == "DEADZONE" and c.rect_level.name == "SAFE"
    assert c.rect_clearance_cm == pytest.approx(15.35, abs=0.01)


def test_run_replication_writes_every_output(tmp_path):
    summary = run_replication(PaperReplication(), tmp_path)
    for name in ("table2", "table2_ranges", "table4", "obj1_case", "eq5_error", "fig10"):
        assert (tmp_path / "tables" / f"{name}.csv").stat().st_size > 0
        assert (tmp_path / "tables" / f"{name}.md").stat().st_size > 0
    for fig in ("fig9_depths", "fig10_rotation", "eq5_error_heatmaps", "eq5_error_vs_bearing"):
        assert (tmp_path / "figures" / f"{fig}.png").read_bytes()[:4] == b"\x89PNG"
    assert json.loads((tmp_path / "summary.json").read_text()) == json.loads(json.dumps(summary))
    assert "8.94" in (tmp_path / "tables" / "table2.md").read_text()
    assert not list(tmp_path.rglob("*.tmp"))
    # the exact correction is exact; Eq. 5 is exact for a level camera and breaks with pitch
    e = summary["eq5_error"]
    assert all(v["max_exact_error_m"] < 1e-9 for v in e.values())
    assert e["pitch_0"]["max_abs_eq5"] < 1e-9
    assert e["pitch_45"]["max_abs_eq5"] > e["pitch_30"]["max_abs_eq5"] > e["pitch_15"]["max_abs_eq5"] > 0.05


def test_replication_is_byte_identical_twice(tmp_path):
    cfg = PaperReplication()
    a, b = tmp_path / "a", tmp_path / "b"
    run_replication(cfg, a)
    run_replication(cfg, b)
    for f in sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file()):
        assert (a / f).read_bytes() == (b / f).read_bytes(), f
