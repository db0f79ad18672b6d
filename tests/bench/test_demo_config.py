"""``simbench demo --config FILE``: the preset and the heave estimators (issue 22 item 8).
The config parses them, a bad one is a one-line ConfigError naming the field (exit 2 from the
command, no traceback), and the demo runs the configured preset and records every estimator's
R_h, the first one's being the R_h the chain uses."""

import math
import subprocess
import sys

import pytest

from simbench.bench.config import DemoConfig, load_demo
from simbench.errors import ConfigError

from ..render.conftest import need_mitsuba


def _toml(tmp_path, text: str):
    path = tmp_path / "demo.toml"
    path.write_text(text + "\n")
    return path


def test_demo_config_parses_preset_and_heave_estimators(tmp_path):
    from simbench.bench.experiments import demo

    cfg = load_demo(_toml(tmp_path, 'preset = "pool-v1"\n'
                                    'heave_estimators = ["algorithm1", "algorithm1_debiased"]'))
    assert cfg.preset == "pool-v1" and cfg.heave_estimators == ("algorithm1", "algorithm1_debiased")
    cfg = load_demo(_toml(tmp_path, 'heave_estimators = ["simbench.algorithms.heave:algorithm1_online"]'))
    assert cfg.heave_estimators == ("simbench.algorithms.heave:algorithm1_online",)
    # the defaults are the demo's own: harbor, Algorithm 1 with the window mean removed
    default = DemoConfig()
    assert default.preset == "harbor" and default.heave_estimators == demo.HEAVE_ESTIMATORS
    assert default.assessors == demo.ASSESSORS


BAD = [
    ('preset = "atlantis"', "preset"),
    ("preset = 3", "preset"),
    ('heave_estimators = ["nope"]', "heave_estimators"),
    ('heave_estimators = ["no_such_module:fn"]', "heave_estimators"),
    ("heave_estimators = []", "heave_estimators"),
    ('heave_estimators = ["algorithm1", "algorithm1"]', "heave_estimators"),
    ('heave_estimators = "algorithm1"', "heave_estimators"),
]


@pytest.mark.parametrize("toml, field", BAD)
def test_bad_demo_preset_or_heave_estimator_is_one_line_naming_the_field(tmp_path, toml, field):
    with pytest.raises(ConfigError) as err:
        load_demo(_toml(tmp_path, toml))
    msg = str(err.value)
    assert msg.startswith(field) and "\n" not in msg, msg


@pytest.mark.parametrize("toml, field", [BAD[0], BAD[2]])
def test_demo_command_with_a_bad_config_exits_2_without_traceback(tmp_path, toml, field):
    res = subprocess.run([sys.executable, "-m", "simbench.cli", "demo", "--config",
                          str(_toml(tmp_path, toml)), "--out", str(tmp_path / "out")],
                         capture_output=True, text=True, timeout=300)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1 and field in lines[0], res.stderr
    assert "Traceback" not in res.stderr and not (tmp_path / "out").exists()


@pytest.mark.parametrize("kwargs, field", [({"preset": "atlantis"}, "preset"),
                                           ({"heave_estimators": ("nope",)}, "heave_estimators")])
def test_run_demo_refuses_an_unknown_preset_or_estimator_before_simulating(tmp_path, kwargs, field):
    from simbench.bench.experiments.demo import run_demo

    with pytest.raises(ConfigError, match=f"^{field}: "):
        run_demo(tmp_path / "out", **kwargs)
    assert not (tmp_path / "out").exists()


def test_demo_runs_the_pool_preset_with_two_heave_estimators(tmp_path):
    """One low-resolution frame in the pool: the metrics, table and report name pool-v2 and
    its layout; both estimators' R_h are recorded, the first one's is the chain's."""
    need_mitsuba()
    from simbench.bench.chain.pipeline import Chain
    from simbench.bench.experiments.demo import run_demo

    names = ("algorithm1", "algorithm1_debiased")
    metrics = run_demo(tmp_path, resolution=(212, 120), chain=Chain("sgbm", ("raw",)),
                       times=(4.0,), preset="pool", heave_estimators=names)
    assert metrics["preset"] == "pool-v2" and metrics["layout"] == "pool"
    assert metrics["heave_estimators"] == list(names)
    (frame,) = metrics["frames"]
    by = frame["heave_range_est_by"]
    assert list(by) == list(names)
    assert all(math.isfinite(r) and r >= 0 for r in by.values())
    assert frame["heave_range_est"] == by[names[0]] != by[names[1]]
    assert frame["draft_excursion_est"] == by[names[0]] + frame["draft_change_est"]
    heave = (tmp_path / "tables/demo_heave.md").read_text()
    assert "pool-v2" in heave and all(n in heave for n in names)
    assert (tmp_path / "tables/demo.md").read_text().startswith("**pool-v2 demo")
    report = (tmp_path / "report.md").read_text()
    assert "pool-v2" in report and "Harbor demo" not in report
