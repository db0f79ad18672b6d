"""The perception chain on rendered frames: matcher -> Eq. 1 -> Eq. 5 / exact -> scans -> scores."""

import numpy as np
import pytest

from simbench.algorithms import N_WATER
from simbench.algorithms.camera import StereoRig
from simbench.bench.chain.pipeline import Chain

from ..render.conftest import need_mitsuba


@pytest.fixture(scope="module")
def bench_frame():
    need_mitsuba()
    from simbench.render import render_stereo, scene_parts
    from simbench.scenes.layout import benchmark_layout

    rig = StereoRig.d435i(0.085, np.radians(25), resolution=(424, 240))
    lay = benchmark_layout([0.11, 0.21, 0.29], [0.45, 0.6, 0.55], np.radians([-15, 0, 15]),
                           top_size=0.1)
    return rig, lay, render_stereo(scene_parts(lay, texture_px=512), rig, spp=4)


CHAIN = Chain("multirow", ("raw", "eq5", "exact"))


def test_exact_beats_eq5_beats_raw_on_benchmark_tops(bench_frame):
    from simbench.bench.chain.pipeline import process

    rig, lay, fr = bench_frame
    c = process(fr.left, fr.right, rig, CHAIN, N_WATER, mask=fr.truth.object_ids > 0)
    for ob in lay.obstacles:
        top = (fr.truth.object_ids == ob.obj_id) & (np.abs(fr.truth.true_points[..., 2] - ob.top_z) < 1e-3)
        top &= c.matched
        assert top.sum() > 30
        truth = -ob.top_z
        raw, eq5, exact = (abs(np.median(c.depth[m][top]) - truth) for m in ("raw", "eq5", "exact"))
        assert raw > 0.5 * truth          # uncorrected: far too shallow (the paper's 63-81 %)
        assert eq5 < 0.1 * truth and exact < 0.05 * truth


def test_score_frame_reports_every_class(bench_frame):
    from simbench.bench.chain.pipeline import process
    from simbench.bench.chain.scoring import score_frame

    rig, lay, fr = bench_frame
    c = process(fr.left, fr.right, rig, CHAIN, N_WATER, mask=fr.truth.object_ids > 0)
    s = score_frame(fr.truth, c, rig, lay)
    assert set(s) == {"box", "seabed"}
    assert s["box"]["valid_fraction"] > 0.6
    assert abs(s["box"]["stereo_vs_apparent"]["median"]) < 0.003
    assert s["seabed"]["exact_vs_true"]["n"] == 0  # the methods ran on boxes only here
    assert s["box"]["exact_vs_true"]["median_abs"] < s["box"]["raw_vs_true"]["median_abs"] / 5


def test_table2_sim_small(tmp_path):
    need_mitsuba()
    from simbench.bench.experiments.table2_sim import Table2Setup, measure, write_table2_sim

    setup = Table2Setup(depths=(0.14, 0.2), ranges=(0.5, 0.6), bearings=(-0.2, 0.2), hs=0.0,
                        times=(0.0,), resolution=(424, 240), pitch=np.radians(25))
    samples = measure(setup)
    assert np.all(samples.pixels > 20)
    summary = write_table2_sim(tmp_path, samples, setup)
    assert summary["average_ratio"]["raw"] > 0.5
    assert summary["average_ratio"]["exact"] < summary["average_ratio"]["raw"] / 5
    assert (tmp_path / "tables" / "table2_sim.md").is_file()
    assert (tmp_path / "figures" / "table2_sim.png").is_file()


def test_table2_reports_a_benchmark_a_method_missed_as_failed(tmp_path):
    """A matcher that finds a top in one wave phase of three (StereoBM on the 38 cm top: NaN,
    NaN, 2.32 m) has FAILED that benchmark: its ratio cell says so, its average runs over
    the other benchmarks and says over how many; it is never silently dropped."""
    from simbench.bench.experiments.table2_sim import Table2Samples, Table2Setup, write_table2_sim

    setup = Table2Setup(depths=(0.29, 0.38), ranges=(0.5, 0.6), bearings=(-0.2, 0.2), times=(0, 1, 2),
                        chain=Chain("sgbm", ("raw", "exact")))
    nan = np.nan
    samples = Table2Samples(
        depths=np.array([0.29, 0.38]),
        samples={"raw": np.array([[0.07, 0.07, 0.07], [0.10, 0.10, 0.10]]),
                 "exact": np.array([[0.29, 0.30, 0.28], [nan, nan, 2.32]])},
        pixels=np.array([[100.0, 100.0, 100.0], [100.0, 100.0, 100.0]]), variant="test")
    summary = write_table2_sim(tmp_path, samples, setup)
    assert summary["benchmarks_failed_cm"] == {"raw": [], "exact": [38.0]}
    assert summary["benchmarks_averaged"] == {"raw": 2, "exact": 1}
    assert summary["average_ratio"]["exact"] == pytest.approx(0.0)  # 29 cm only: mean 29 cm
    md = (tmp_path / "tables" / "table2_sim.md").read_text()
    assert "failed" in md and "FAILED: 38 cm" in md and "over 1 of 2 benchmarks" in md


def test_table2_sim_with_stereo_bm_fails_the_38cm_benchmark(tmp_path):
    """Issue 22 item 7: Table II rendered as the paper's (experiments/table2_sim.toml: seven
    benchmarks, D435i at 848x480 and 8.5 cm, Hs 1 cm, three wave phases, seed 0) but matched
    by OpenCV's StereoBM (tests.bench.plugin_fixtures:stereo_bm) reports the 38 cm benchmark
    as FAILED. The failure is the matcher's, not the frame's: the top lies clear of StereoBM's
    unsearchable left border (columns < 135 px), but through ~3 px of vertical disparity its
    row-only search finds 55-73 px where the truth is ~34 px, on a tenth of the top, and the
    speckle filter drops those: no matched pixel in any phase. The other six are measured in
    every phase (exact within 4 cm), so the averages run over six of seven benchmarks."""
    need_mitsuba()
    from simbench.bench.experiments.table2_sim import Table2Setup, measure, write_table2_sim

    methods = ("raw", "exact")
    setup = Table2Setup(chain=Chain("tests.bench.plugin_fixtures:stereo_bm", methods))
    assert 0.38 in setup.depths and len(setup.times) == 3 and setup.resolution == (848, 480)
    samples = measure(setup)
    i38 = setup.depths.index(0.38)
    others = np.arange(len(setup.depths)) != i38
    assert np.all(samples.pixels[i38] < 10)  # frames.MIN_TOP_PIXELS: no sample in any phase
    assert np.all(samples.pixels[others] > 100)
    assert np.all(np.abs(samples.samples["exact"][others] - samples.depths[others, None]) < 0.04)
    summary = write_table2_sim(tmp_path, samples, setup)
    assert summary["benchmarks_failed_cm"] == {m: [38.0] for m in methods}
    assert summary["benchmarks_averaged"] == {m: 6 for m in methods}
    assert summary["benchmarks_missing_cm"] == [38.0]
    assert summary["average_ratio"]["exact"] < 0.1 < summary["average_ratio"]["raw"]
    md = (tmp_path / "tables" / "table2_sim.md").read_text()
    row38 = next(line for line in md.splitlines() if line.lstrip("| ").startswith("38"))
    assert row38.count("failed") == len(methods)
    for m in methods:
        pct = round(100 * summary["average_ratio"][m], 2)
        assert f"{m} {pct} % over 6 of 7 benchmarks (FAILED: 38 cm)" in md
