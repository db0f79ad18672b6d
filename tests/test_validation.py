"""Validation at the edge: every failure class found by a hostile user gives exit 2 and one
line naming the field and its range, before any work starts; random values never give a
traceback."""

import argparse
import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from simbench.bench.config import MIN_MATCH_WIDTH, parse_experiment
from simbench.bench.registry import experiment_kinds
from simbench.cli import build_parser, main
from simbench.errors import ConfigError


@pytest.mark.parametrize("data, field", [
    ({"kind": "table2_sim", "times_s": [math.nan]}, "times_s"),  # was a SIGABRT in drjit
    ({"kind": "table2_sim", "hs_m": math.inf}, "hs_m"),
    ({"kind": "fig11_scans", "resolution": [100, 56]}, "resolution"),  # was a cv2 allocation error
    ({"kind": "sweep_height_pitch", "resolution": [64, 36]}, "resolution"),
    ({"kind": "table2_sim", "ranges_cm": [1e9] * 7}, "ranges_cm"),  # was "allocate 425 GiB"
    ({"kind": "table2_sim", "spp": "4"}, "spp"),  # no silent coercion
    ({"kind": "table2_sim", "seed": 1.0}, "seed"),
    ({"kind": "dataset", "seed": 2**32}, "seed"),
    ({"kind": "regression", "motion": {"seeds": [-1]}}, "seeds"),
    ({"kind": "table2_sim", "times_s": [-1.0]}, "times_s"),
    ({}, "kind"),  # an empty TOML
])
def test_each_bad_config_class_is_one_line_naming_the_field(data, field):
    with pytest.raises(ConfigError, match=field) as err:
        parse_experiment(data)
    assert "\n" not in str(err.value)


def test_the_narrowest_accepted_resolution_is_one_the_matcher_can_match():
    import numpy as np

    from simbench.algorithms.stereo import match

    cfg = parse_experiment({"kind": "fig11_scans", "resolution": [MIN_MATCH_WIDTH, 32]})
    w, h = cfg.resolution
    rng = np.random.default_rng(0)
    left = rng.integers(0, 255, (h, w), dtype=np.uint8)
    assert match(left, np.roll(left, -4, axis=1)).shape == (h, w)
    with pytest.raises(ConfigError):
        parse_experiment({"kind": "fig11_scans", "resolution": [MIN_MATCH_WIDTH - 1, 32]})


@pytest.mark.parametrize("argv, field", [
    (["simulate", "--preset", "pool", "--duration", "0.05", "--out", "X"], "--duration"),
    (["simulate", "--preset", "pool", "--duration", "nan", "--out", "X"], "--duration"),
    (["demo", "--seed", "-1"], "--seed"),
    (["demo", "--seed", "1.5"], "--seed"),
    (["generate", "--preset", "harbor", "--seed", str(2**32), "--out", "X"], "--seed"),
    (["generate", "--preset", "harbor", "--resolution", "10", "10", "--out", "X"], "--resolution"),
    (["generate", "--preset", "harbor", "--spp", "0", "--out", "X"], "--spp"),
    (["run", "experiments/regression.toml", "--out", "X", "--scheduler", "localhost"], "--scheduler"),
    (["run", "experiments/regression.toml", "--out", "X", "--workers", "0"], "--workers"),
    (["generate", "--preset", "harbor", "--duration", "0.1", "--fps", "4", "--out", "X"], "duration_s"),
    (["run", "experiments/table2_sim.toml", "--out", "X", "--workers", "2"], "--workers"),
    (["run", "experiments/fig11_scans.toml", "--out", "X", "--scheduler", "tcp://h:1"], "--scheduler"),
    (["frobnicate"], "invalid choice"),
])
def test_each_bad_cli_value_is_exit_2_and_one_line(argv, field, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(__import__("pathlib").Path(__file__).parents[1])
    argv = [str(tmp_path / "out") if a == "X" else a for a in argv]
    with pytest.raises(SystemExit) as exit_:
        raise SystemExit(main(argv))
    err = capsys.readouterr().err.strip().splitlines()
    assert exit_.value.code == 2 and len(err) == 1 and field in err[0], err
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir()) or \
        [p.name for p in (tmp_path / "out").iterdir()] == [".simbench.lock"]


values = st.one_of(st.integers(-10**12, 10**12), st.floats(allow_nan=True, allow_infinity=True),
                   st.text(max_size=6), st.lists(st.floats(-1e3, 1e3), max_size=3),
                   st.lists(st.integers(-10**4, 10**4), min_size=2, max_size=2), st.none(),
                   st.booleans())
KINDS = sorted(experiment_kinds())


@settings(max_examples=300, deadline=None)
@given(kind=st.sampled_from(KINDS), data=st.data())
def test_an_accepted_config_holds_only_finite_runnable_values(kind, data):
    from simbench.bench.registry import experiment_kind, load_object

    fields = sorted(load_object(experiment_kind(kind).config).model_fields)
    edits = data.draw(st.dictionaries(st.sampled_from(fields), values, max_size=3))
    try:
        cfg = parse_experiment({"kind": kind, **edits})
    except ConfigError as err:
        assert str(err) and "\n" not in str(err)
        return
    json.dumps(cfg.model_dump(mode="json"), allow_nan=False)  # no NaN / inf got in
    res = getattr(cfg, "resolution", None)
    if res is not None and hasattr(cfg, "matcher"):
        assert res[0] >= MIN_MATCH_WIDTH and res[1] >= 32


def _numeric_options():
    """(subcommand, option, its argparse type) for every typed option of every subcommand."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    out = []
    for name, p in sub.choices.items():
        for a in p._actions:
            if a.option_strings and a.type is not None and a.type is not str:
                out.append((name, a.option_strings[0], a.nargs))
    return out


OPTIONS = _numeric_options()
REQUIRED = {"simulate": ["--preset", "pool", "--out", "X"], "generate": ["--preset", "harbor", "--out", "X"],
            "run": ["exp.toml", "--out", "X"], "demo": [], "regress": [],
            "process": ["REC", "--height-m", "0.1", "--pitch-deg", "10", "--out", "X"]}
TEXT = st.one_of(st.integers(-10**12, 10**12).map(str), st.floats(allow_nan=True).map(repr),
                 st.sampled_from(["nan", "inf", "-inf", "", "1e400", "0x10", "tcp://a:1", "one"]))


def test_every_numeric_cli_option_is_covered():
    assert {("simulate", "--duration"), ("simulate", "--seed"), ("generate", "--seed"),
            ("generate", "--resolution"), ("generate", "--spp"), ("demo", "--seed"),
            ("run", "--workers"), ("run", "--scheduler"), ("regress", "--workers")} <= \
        {(c, o) for c, o, _ in OPTIONS}


@settings(max_examples=300, deadline=None)
@given(which=st.sampled_from(OPTIONS), text=TEXT, text2=TEXT)
def test_random_cli_values_parse_within_range_or_exit_2_with_one_line(which, text, text2):
    import contextlib
    import io

    command, option, nargs = which
    given_ = [text, text2] if nargs == 2 else [text]
    argv = [command, *REQUIRED.get(command, []), option, *given_]
    stderr = io.StringIO()
    try:
        with contextlib.redirect_stderr(stderr):
            args = build_parser().parse_args(argv)
    except SystemExit as exit_:
        err = stderr.getvalue().strip().splitlines()
        assert exit_.code == 2 and len(err) == 1 and option in err[0], err
        return
    value = getattr(args, option.lstrip("-").replace("-", "_"))
    for v in (value if isinstance(value, list) else [value]):
        assert isinstance(v, str) or math.isfinite(v)


@pytest.mark.parametrize("toml, field", [
    ("frame_times_s = [1.0]", "frame_times_s"),
    ('assessors = ["nope"]', "assessors"),
    ("[costs]\nfalse_safe = -1.0", "costs.false_safe"),
    ("resolution = [10, 10]", "resolution"),
    ("not toml =", "not valid TOML"),
])
def test_a_bad_demo_config_is_exit_2_and_one_line(toml, field, tmp_path, capsys):
    from simbench.cli import main

    cfg = tmp_path / "demo.toml"
    cfg.write_text(toml + "\n")
    assert main(["demo", "--config", str(cfg), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert field in err and len(err.splitlines()) == 1
    assert not (tmp_path / "out").exists()
    assert main(["demo", "--config", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o")]) == 2
