"""The simbench command: outputs, and one-line errors with exit code 2 for bad input."""

import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from simbench.bench.config import PaperReplication, dump_toml, load_experiment, parse_experiment
from simbench.bench.registry import experiment_kind, experiment_kinds, load_object
from simbench.cli import main
from simbench.errors import ConfigError


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "simbench.cli", *args], capture_output=True,
                          text=True, timeout=300)


def test_shipped_experiment_parses_and_round_trips(tmp_path):
    cfg = load_experiment("experiments/paper_replication.toml")
    assert cfg == PaperReplication()
    again = tmp_path / "again.toml"
    again.write_text(dump_toml(cfg))
    assert load_experiment(again) == cfg


def test_config_show_prints_resolved_toml(capsys):
    assert main(["config", "show", "experiments/paper_replication.toml"]) == 0
    out = capsys.readouterr().out
    assert 'kind = "paper_replication"' in out and "[eq5_error.range_m]" in out


@pytest.mark.parametrize("toml, field", [
    ("kind = 'nope'", "kind"),
    ("[eq5_error]\ncamera_height_m = -1.0", "eq5_error.camera_height_m"),
    ("[eq5_error]\npitches_deg = [95.0]", "pitches_deg"),
    ("[eq5_error.range_m]\nstart = 1.0\nstop = 0.5\nnum = 3", "stop"),
    ("unknown_field = 3", "unknown_field"),
    ("seed = -4", "seed"),
    ("", "kind"),
])
def test_bad_config_is_one_line_exit_2(tmp_path, toml, field):
    path = tmp_path / "bad.toml"
    if toml and not toml.startswith("kind"):
        toml = "kind = 'paper_replication'\n" + toml
    path.write_text(toml)
    res = run_cli("run", str(path), "--out", str(tmp_path / "out"))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and "Traceback" not in res.stderr


def test_missing_file_and_bad_toml_exit_2(tmp_path):
    res = run_cli("config", "show", str(tmp_path / "missing.toml"))
    assert res.returncode == 2 and "not found" in res.stderr
    bad = tmp_path / "bad.toml"
    bad.write_text("this is = = not toml")
    res = run_cli("config", "show", str(bad))
    assert res.returncode == 2 and "TOML" in res.stderr and len(res.stderr.strip().splitlines()) == 1


def test_unwritable_output_exit_2(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = run_cli("replicate-paper", "--out", str(blocker / "sub"))
    assert res.returncode == 2 and "--out" in res.stderr and "Traceback" not in res.stderr


def test_replicate_paper_cli_writes_report(tmp_path):
    res = run_cli("replicate-paper", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    assert "Report:" in res.stdout and (tmp_path / "report.md").is_file()
    assert (tmp_path / "summary.json").is_file()


values = st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=True), st.text(max_size=5),
                   st.lists(st.floats(-1e3, 1e3), max_size=3), st.none(), st.booleans())


@settings(max_examples=150, deadline=None)
@given(data=st.dictionaries(st.sampled_from(["seed", "name", "kind", "fig10_beta_deg", "eq5_error",
                                             "bogus"]), values, max_size=3),
       grid=st.dictionaries(st.sampled_from(["camera_height_m", "n_water", "pitches_deg",
                                             "threshold", "range_m"]), values, max_size=3))
def test_random_configs_validate_or_raise_config_error(data, grid):
    data = {"kind": "paper_replication", **data}
    if grid:
        data = {**data, "eq5_error": grid}
    try:
        cfg = parse_experiment(data)
    except ConfigError as err:
        assert "\n" not in str(err)
    else:
        assert isinstance(cfg, PaperReplication)


@pytest.mark.parametrize("path", sorted(__import__("glob").glob("experiments/*.toml")))
def test_every_shipped_experiment_parses_and_round_trips(path, tmp_path):
    cfg = load_experiment(path)
    again = tmp_path / "again.toml"
    again.write_text(dump_toml(cfg))
    assert load_experiment(again) == cfg


@pytest.mark.parametrize("toml, field", [
    ("kind = 'table2_sim'\npitch_deg = 95.0", "pitch_deg"),
    ("kind = 'table2_sim'\ndepths_cm = [11.0]", "same length"),
    ("kind = 'table2_sim'\nmatcher = 'bm'", "matcher"),
    ("kind = 'table2_sim'\nmethods = ['eq5', 'nope']", "methods: unknown name 'nope'; available: eq5, exact, raw"),
    ("kind = 'table2_sim'\nmethods = ['no_such_module:f']", "methods"),
    ("kind = 'table2_sim'\nmethods = []", "methods"),
    ("kind = 'table2_sim'\nmethods = ['eq5', 'eq5']", "repeat"),
    ("kind = 'table3_sim'\nheave_estimators = ['kalman']", "heave_estimators: unknown name 'kalman'"),
    ("kind = 'fig11_scans'\nresolution = [10, 10]", "resolution"),
    ("kind = 'fig11_scans'\nsafety_coefficient = 0.5", "safety_coefficient"),
])
def test_bad_rendered_configs_name_the_field(tmp_path, toml, field):
    path = tmp_path / "bad.toml"
    path.write_text(toml)
    with pytest.raises(ConfigError, match=field):
        load_experiment(path)


KINDS = sorted(experiment_kinds())
FIELDS = sorted({f for k in KINDS for f in load_object(experiment_kind(k).config).model_fields})


def test_every_kind_has_valid_defaults():
    for kind in KINDS:
        assert parse_experiment({"kind": kind}).kind == kind


def test_config_show_prints_a_kinds_defaults(capsys):
    assert main(["config", "show", "table2_sim"]) == 0
    out = capsys.readouterr().out
    assert 'methods = ["raw", "eq5", "exact"]' in out and 'kind = "table2_sim"' in out


@settings(max_examples=200, deadline=None)
@given(kind=st.sampled_from(KINDS + ["nope", ""]),
       fields=st.dictionaries(st.sampled_from(FIELDS + ["bogus"]), values, max_size=4))
def test_any_kind_with_random_values_gives_config_error_not_traceback(kind, fields):
    try:
        parse_experiment({"kind": kind, **fields})
    except ConfigError as err:
        assert "\n" not in str(err) and str(err)


def test_a_failing_generate_exits_1_with_one_line_and_keeps_its_partial(tmp_path, monkeypatch, capsys):
    from simbench.bench.datasets import writer
    from simbench.cli import main

    def broken(*args):
        raise RuntimeError("renderer fell over\nsecond line")

    monkeypatch.setattr(writer, "_render_frame", broken)
    monkeypatch.delenv("SIMBENCH_DEBUG", raising=False)
    out = tmp_path / "ds"
    code = main(["generate", "--preset", "harbor", "--duration", "0.5", "--fps", "2",
                 "--resolution", "64", "36", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1
    assert "generate failed: RuntimeError: renderer fell over" in err[0]
    assert not out.exists() and (tmp_path / "ds.partial").is_dir()  # resumable, never "complete"


def test_a_warning_is_one_line(monkeypatch):
    """While a command runs, the CLI formats a warning as one ``simbench: warning:`` line,
    without Python's file, line and source text (SIMBENCH_DEBUG keeps Python's form); after
    it, Python's form is back."""
    import argparse
    import warnings

    from simbench import cli

    seen = []

    class Parser:
        def parse_args(self, argv):
            return argparse.Namespace(func=lambda args: seen.append(warnings.formatwarning(
                "the camera left", RuntimeWarning, "/x/writer.py", 316, "code")) or 0)

    monkeypatch.setattr(cli, "build_parser", Parser)
    before = warnings.formatwarning
    monkeypatch.delenv("SIMBENCH_DEBUG", raising=False)
    assert cli.main([]) == 0
    monkeypatch.setenv("SIMBENCH_DEBUG", "1")
    assert cli.main([]) == 0
    assert seen[0] == "simbench: warning: the camera left\n"
    assert "writer.py:316" in seen[1]
    assert warnings.formatwarning is before


def test_demo_config_passes_its_preset_and_heave_estimators_to_the_demo(tmp_path, monkeypatch, capsys):
    """``simbench demo --config`` hands run_demo the config's preset and heave estimators."""
    from simbench.bench.experiments import demo

    seen = {}

    def fake_run_demo(out, *args, **kwargs):
        seen.update(kwargs)
        return {"preset": "pool-v2", "layout": "pool", "frames": [{
            "t_s": 4.0, "heave_range_est": 0.01, "heave_range_true": 0.02,
            "heave_range_true_band": 0.02, "draft_change_est": 0.0, "draft_change_true": 0.0,
            "draft_change_eq11_true_angles": 0.0,
            "heave_range_est_by": {"algorithm1": 0.01, "algorithm1_debiased": 0.03}}]}

    monkeypatch.setattr(demo, "run_demo", fake_run_demo)
    cfg = tmp_path / "demo.toml"
    cfg.write_text('preset = "pool"\nheave_estimators = ["algorithm1", "algorithm1_debiased"]\n')
    assert main(["demo", "--config", str(cfg), "--out", str(tmp_path / "out")]) == 0
    assert seen["preset"] == "pool" and seen["heave_estimators"] == ("algorithm1", "algorithm1_debiased")
    out = capsys.readouterr().out
    assert "pool-v2" in out and "algorithm1_debiased 3.00" in out
