"""The height x pitch sweep as an experiment: identical results for any worker count, resume,
and the end-to-end demo."""

import json

from simbench.bench.config import parse_experiment
from simbench.bench.runner import run_experiment

from ..render.conftest import need_mitsuba

TINY = {"kind": "sweep_height_pitch", "heights_m": [0.085, 0.15], "pitches_deg": [25.0],
        "seas": [{"name": "calm"}], "resolution": [212, 120]}


def test_sweep_is_identical_for_any_worker_count_and_resumes(tmp_path):
    need_mitsuba()
    cfg = parse_experiment(TINY)
    a = run_experiment(cfg, tmp_path / "a", workers=1)
    b = run_experiment(cfg, tmp_path / "b", workers=2)
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    assert (tmp_path / "a/tables/sweep_height_pitch.md").read_text() == \
        (tmp_path / "b/tables/sweep_height_pitch.md").read_text()
    assert (tmp_path / "a/figures/sweep_error_ratio.png").is_file()
    again = run_experiment(cfg, tmp_path / "a", workers=2)
    assert all(c["status"] == "reused" for c in again["cases"].values())
    for case in a["cases"].values():
        m = case["metrics"]
        assert m["raw"]["error_ratio"] > 0.5 and m["exact"]["error_ratio"] < m["raw"]["error_ratio"] / 3
    # the verdict per cell, every method and the truth through every assessor, with intervals
    import csv

    with open(tmp_path / "a/tables/sweep_verdict.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 * (len(cfg.methods) + 1) * len(cfg.assessors)
    for r in rows:
        cost, ci = r["cost / obstacle [95 % CI]"].split(" [")
        lo, hi = (float(x) for x in ci.rstrip("]").split("-"))
        assert lo <= float(cost) <= hi
        assert r["beats references"] in ("yes", "NO")
    with open(tmp_path / "a/tables/sweep_verdict_pooled.csv") as f:
        pooled = {(r["method"], r["assessor"]): r for r in csv.DictReader(f)}
    assert pooled[("exact", "top")]["beats raw"] == "yes" and pooled[("raw", "top")]["beats raw"] == "NO"
    assert (tmp_path / "a/figures/sweep_cost_top.png").is_file() or \
        (tmp_path / f"a/figures/sweep_cost_{cfg.assessors[0]}.png").is_file()


def test_demo_end_to_end(tmp_path):
    need_mitsuba()
    from simbench.bench.experiments.demo import run_demo

    metrics = run_demo(tmp_path, resolution=(424, 240))
    assert len(metrics["frames"]) == 3
    for f in metrics["frames"]:
        # the IMU attitude is good enough for Eq. 11 (within 3 mm of Eq. 11 on the true angles),
        # but Eq. 11 itself falls short of the true keel-corner drop (roll and pitch add up)
        assert abs(f["draft_change_est"] - f["draft_change_eq11_true_angles"]) < 0.003
        assert f["draft_change_true"] > f["draft_change_eq11_true_angles"]
        assert f["draft_excursion_true"] > f["draft_change_true"] - 0.005
        assert f["heave_range_est"] < 0.02 and f["heave_range_true"] > 0
    assert (tmp_path / "report.md").is_file() and (tmp_path / "tables/demo.md").is_file()
    # the verdict: the true depth field with the true motion, through the top assessor, grades
    # no obstacle safer than it is; every rate carries its interval
    truth = metrics["verdict"]["truth"]["top"]
    assert truth["obstacles"] >= 6 and truth["false_safe"] == 0
    for by_assessor in metrics["verdict"].values():
        for h in by_assessor.values():
            assert h["false_safe_ci"][0] <= (h["false_safe_rate"] or 0) <= h["false_safe_ci"][1]
    assert "false-safe % [95 % CI]" in (tmp_path / "tables/demo_verdict.md").read_text()
    # exact's verdict is what its depth error implies: an obstacle exact grades safer than it
    # is either shows the matcher too few of its top's pixels to measure it, or exact's depth
    # over its top reads at a level that is safer (never a level the depth does not say)
    from simbench.algorithms.risk import assess
    from simbench.bench.chain.scans import PAPER_SCAN

    for f in metrics["frames"]:
        pred = {ob: p for ob, _, p in f["verdict"]["exact"]["top"]["graded"]}
        for o in f["obstacles"]:
            assert o["top_pixels"] >= o["matched_top_pixels"] >= 0
            if pred[o["id"]] > o["level"]:
                d = o["top_depth_m"]["exact"]
                if d == d:  # measured: its reading is of a safer level
                    lv = assess(max(d, 0.0), f["heave_range_est"], f["draft_change_est"],
                                PAPER_SCAN.draft, PAPER_SCAN.safety_coefficient)
                    assert lv > o["level"], (o, d)
    assert (tmp_path / "tables/demo_obstacles.md").is_file()


def test_sweep_on_a_dask_cluster_matches_the_local_run(tmp_path):
    need_mitsuba()
    import pytest

    distributed = pytest.importorskip("distributed")
    cfg = parse_experiment({**TINY, "heights_m": [0.085]})
    local = run_experiment(cfg, tmp_path / "local", workers=1)
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None)
    try:
        remote = run_experiment(cfg, tmp_path / "dask", scheduler=cluster.scheduler_address)
    finally:
        cluster.close()
    assert json.dumps(local, sort_keys=True) == json.dumps(remote, sort_keys=True)
