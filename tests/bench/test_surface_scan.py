"""The surface scan finds the surface obstacles and not the sky's reflection: the Fig. 11
scene at the D435i's 848x480 (the shipped experiment), every depth method."""

import tomllib
from pathlib import Path

from simbench.bench.config import parse_experiment

from ..render.conftest import need_mitsuba

FIG11 = Path(__file__).parents[2] / "experiments" / "fig11_scans.toml"


def test_fig11_surface_scan_precision_and_recall_at_least_0_9(tmp_path):
    need_mitsuba()
    from simbench.bench.experiments.fig11_scans import run_fig11

    cfg = parse_experiment(tomllib.loads(FIG11.read_text()))
    assert tuple(cfg.resolution) == (848, 480)
    scans = run_fig11(cfg, tmp_path)["scans"]
    assert set(scans) == set(cfg.methods)
    for method, s in scans.items():
        surface = s["surface"]
        assert len(surface["expected"]) >= 2, method  # the scene has dry obstacles in view
        assert surface["precision"] >= 0.9 and surface["recall"] >= 0.9, (method, surface)


def test_the_texture_rule_cuts_the_sky_reflection_that_plain_sgbm_matches(tmp_path):
    """With plain SGBM the sky's reflection near the horizon makes false surface clusters, and
    the rule (min_texture, the depression cut) removes some of them. The multi-row matcher
    (its vertical-disparity field and ZNCC check) no longer matches the reflection at all on
    this frame, rule or not (measured: 0 false clusters either way), so the shipped chain's
    precision above does not hinge on the rule alone."""
    need_mitsuba()
    from simbench.bench.experiments.fig11_scans import run_fig11

    data = tomllib.loads(FIG11.read_text())
    data["methods"], data["matcher"] = ["exact"], "sgbm"
    ruled = run_fig11(parse_experiment(data), tmp_path / "rule")["scans"]["exact"]["surface"]
    data["surface"] = {"min_texture": 0.0, "min_depression_deg": -90.0}
    bare = run_fig11(parse_experiment(data), tmp_path / "bare")["scans"]["exact"]["surface"]
    assert bare["false_clusters"] >= 2 and bare["precision"] < 0.5
    assert ruled["false_clusters"] < bare["false_clusters"]
    assert ruled["precision"] > bare["precision"] and ruled["recall"] >= bare["recall"]
