"""A third-party plug-in package, installed by entry point, judged like the built-ins.

The worked example in examples/plugin (Eq. 5 with n = 1.30, a high-pass double integration)
is copied to a temp folder and installed into this venv (``pip install -e``, no network);
every run goes through the ``simbench`` command in a fresh process, as a user's would.
"""

import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from ..render.conftest import need_mitsuba

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "plugin"
SIMBENCH = str(Path(sys.executable).with_name("simbench"))
FUNCTION = "simbench_plugin_example.methods:eq5_n130"


def _pip(*args):
    return subprocess.run([sys.executable, "-m", "pip", "--disable-pip-version-check", "-q", *args],
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def plugin(tmp_path_factory):
    """The example package, copied and installed editable; uninstalled afterwards."""
    need_mitsuba()
    copy = tmp_path_factory.mktemp("plugin") / "plugin"
    shutil.copytree(EXAMPLE, copy, ignore=shutil.ignore_patterns("*.egg-info", "__pycache__"))
    res = _pip("install", "--no-deps", "--no-build-isolation", "--no-index", "-e", str(copy))
    assert res.returncode == 0, res.stderr
    yield copy
    _pip("uninstall", "-y", "simbench-plugin-example")


def simbench(*args, cwd):
    return subprocess.run([SIMBENCH, *args], capture_output=True, text=True, timeout=600, cwd=cwd)


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def _statuses(out: Path) -> list[str]:
    doc = json.loads((out / "metrics.json").read_text())["metrics"]
    return [c["status"] for c in doc["cases"].values()]


def _edit_constant(plugin: Path) -> None:
    src = plugin / "simbench_plugin_example" / "methods.py"
    text = src.read_text()
    assert "N_WATER_EXAMPLE = 1.30" in text
    src.write_text(text.replace("N_WATER_EXAMPLE = 1.30", "N_WATER_EXAMPLE = 1.20"))


SWEEP = """kind = "sweep_height_pitch"
heights_m = [0.085]
pitches_deg = [25.0]
seas = [{{name = "calm"}}]
resolution = [320, 180]
matcher = "sgbm"
methods = {methods}
assessors = {assessors}
"""


def test_plugin_is_scored_beside_the_builtins_and_its_edits_are_caught(plugin, tmp_path):
    # 1. listed, and its regression suite passes from another directory
    listing = simbench("list", cwd=tmp_path)
    assert "eq5_n130 = simbench_plugin_example.methods:eq5_n130" in listing.stdout
    assert "highpass_double_integration" in listing.stdout
    res = simbench("regress", "--experiment", str(plugin / "regression.toml"), cwd=tmp_path)
    assert res.returncode == 0, res.stdout + res.stderr

    # 2. Table II from renders: by entry-point name and by "module:function", beside the built-ins
    t2 = _write(tmp_path / "t2.toml", 'kind = "table2_sim"\nresolution = [424, 240]\nhs_m = 0.0\n'
                'times_s = [0.0]\nmatcher = "sgbm"\ndepths_cm = [14.0, 21.0]\nranges_cm = [55.6, 71.1]\n'
                f'bearings_deg = [-9.0, 9.0]\nmethods = ["raw", "eq5", "exact", "eq5_n130", "{FUNCTION}"]\n')
    res = simbench("run", str(t2), "--out", str(tmp_path / "t2"), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    m = json.loads((tmp_path / "t2/metrics.json").read_text())["metrics"]
    ratio = m["average_ratio"]
    assert set(ratio) == {"raw", "eq5", "exact", "eq5_n130", FUNCTION}
    assert ratio["eq5_n130"] == ratio[FUNCTION]                  # one function, two names
    assert ratio["eq5_n130"] < ratio["raw"] / 3                  # it corrects, but
    with open(tmp_path / "t2/tables/table2_sim.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["Benchmark (cm)"] != "Average"]
    assert rows and all(float(r["eq5_n130 mean"]) < float(r["eq5 mean"]) for r in rows)  # n 1.30 < 1.333
    assert m["code"]["methods"]["eq5_n130"]["package"] == "simbench_plugin_example"
    assert "eq5_n130 mean" in (tmp_path / "t2/tables/table2_sim.md").read_text()
    assert (tmp_path / "t2/figures/table2_sim.png").is_file()

    # 3. a sweep with the plug-in and one without, into the same --out
    sweeps = tmp_path / "sweeps"
    with_plugin = _write(tmp_path / "with.toml", SWEEP.format(
        methods='["raw", "eq5", "eq5_n130"]', assessors='["paper", "top", "median_depth"]'))
    builtin = _write(tmp_path / "builtin.toml", SWEEP.format(methods='["raw", "eq5"]',
                                                             assessors='["paper", "top"]'))
    for cfg in (with_plugin, builtin):
        res = simbench("run", str(cfg), "--out", str(sweeps), "--workers", "1", cwd=tmp_path)
        assert res.returncode == 0, res.stderr
    assert _statuses(sweeps) == ["done"]
    table = (sweeps / "tables/sweep_height_pitch.md").read_text()
    assert "eq5 error ratio" in table and "eq5_n130" not in table  # the last run's table
    res = simbench("run", str(with_plugin), "--out", str(sweeps), "--workers", "1", cwd=tmp_path)
    assert _statuses(sweeps) == ["reused"]
    assert "eq5_n130 error ratio %" in (sweeps / "tables/sweep_height_pitch.md").read_text()
    assert (sweeps / "figures/sweep_error_ratio.png").is_file()
    case = next(iter(json.loads((sweeps / "metrics.json").read_text())["metrics"]["cases"].values()))
    assert set(case["metrics"]["eq5_n130"]["verdict"]) == {"paper", "top", "median_depth"}
    assert case["metrics"]["truth"]["verdict"]["median_depth"]["obstacles"] > 0

    # 4. one constant changed in the plug-in's source: exactly its cases rerun ...
    _edit_constant(plugin)
    res = simbench("run", str(with_plugin), "--out", str(sweeps), "--workers", "1", cwd=tmp_path)
    assert res.returncode == 0 and _statuses(sweeps) == ["done"]
    res = simbench("run", str(builtin), "--out", str(sweeps), "--workers", "1", cwd=tmp_path)
    assert res.returncode == 0 and _statuses(sweeps) == ["reused"]
    # ... and the example's own regression suite fails on it
    res = simbench("regress", "--experiment", str(plugin / "regression.toml"), cwd=tmp_path)
    assert res.returncode == 1, res.stdout + res.stderr
    assert "eq5_n130/pooled_median_error_ratio" in res.stdout and "REGRESSION" in res.stdout


def test_plugin_assessor_is_scored_in_the_demo(plugin, tmp_path):
    """The example's demo config names its depth method and its risk assessor: the demo's
    verdict grades every method (and the truth) through it, with no edit to simbench."""
    res = simbench("demo", "--config", str(plugin / "demo.toml"), "--out", str(tmp_path / "demo"),
                   cwd=tmp_path)
    assert res.returncode == 0, res.stdout + res.stderr
    verdict = json.loads((tmp_path / "demo/metrics.json").read_text())["verdict"]
    assert set(verdict) == {"raw", "exact", "eq5_n130", "truth"}
    assert all(set(v) == {"top", "median_depth"} for v in verdict.values())
    assert "median_depth" in (tmp_path / "demo/tables/demo_verdict.md").read_text()


def test_plugin_heave_estimator_is_scored_beside_algorithm1(plugin, tmp_path):
    cfg = _write(tmp_path / "t3.toml", 'kind = "table3_sim"\npresets = ["pool"]\nduration_s = 8.0\n'
                 'heave_estimators = ["algorithm1_debiased", "highpass_double_integration"]\n')
    res = simbench("run", str(cfg), "--out", str(tmp_path / "t3"), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    rows = json.loads((tmp_path / "t3/metrics.json").read_text())["metrics"]["pool"]["heave"]
    by = {(r["estimator"], r["imu"], r["window_s"]): r for r in rows}
    for w in (1.0, 2.0, 4.0):
        hp = by[("highpass_double_integration", "clean", w)]
        assert hp["n"] > 0 and hp["mae_m"] is not None
    assert by[("highpass_double_integration", "clean", 4.0)]["relative_error"] < 1.0
    assert "highpass_double_integration" in (tmp_path / "t3/pool/tables/heave_pool-v2.md").read_text()
