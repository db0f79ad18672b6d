"""The registry: plug-in stages by name or "module:function", code identity, experiment kinds."""

import json
import sys

import numpy as np
import pytest

from simbench.algorithms import N_WATER
from simbench.algorithms.camera import StereoRig, to_paper_frame
from simbench.algorithms.heave import (algorithm1, algorithm1_debiased, algorithm1_online,
                                       estimate)
from simbench.algorithms.refraction import rectify_depth
from simbench.bench import registry
from simbench.bench.chain.pipeline import Chain, apply_methods
from simbench.bench.config import parse_experiment
from simbench.errors import ConfigError

FIXTURES = "tests.bench.plugin_fixtures"
RIG = StereoRig.d435i(0.085, np.radians(30))


def _points(n=50, seed=0):
    """Stereo points in W: under water 0.3-1.5 m ahead, some above it."""
    rng = np.random.default_rng(seed)
    p = np.column_stack([rng.uniform(0.3, 1.5, n), rng.uniform(-0.4, 0.4, n),
                         rng.uniform(-0.3, 0.05, n)])
    return p


def test_builtins_resolve_through_their_entry_points():
    assert registry.resolve(registry.DEPTH_METHOD, "eq5").__name__ == "eq5"
    assert registry.resolve(registry.MATCHER, "sgbm").__name__ == "match"
    assert set(registry.registered(registry.HEAVE_ESTIMATOR.group)) >= {
        "algorithm1", "algorithm1_debiased", "algorithm1_online"}


@pytest.mark.parametrize("name, message", [
    ("nope", "unknown name 'nope'; available: eq5, exact, raw, or 'package.module:function'"),
    ("no_such_pkg.mod:f", "cannot be loaded"),
    (f"{FIXTURES}:missing", "cannot be loaded"),
    (f"{FIXTURES}:NOT_CALLABLE", "not callable"),
])
def test_bad_names_are_one_line_config_errors(name, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")) as err:
        registry.resolve(registry.DEPTH_METHOD, name)
    assert "\n" not in str(err.value) and str(err.value).startswith("methods: ")


def test_builtin_methods_keep_their_contract():
    pts = _points()
    out = apply_methods(pts[None], RIG, Chain("sgbm", ("raw", "eq5", "exact")).method_functions())
    np.testing.assert_array_equal(out["raw"][0], pts)
    p = to_paper_frame(pts, RIG)
    want = rectify_depth(p[:, 0], p[:, 1], p[:, 2], RIG.height, n_water=N_WATER)
    np.testing.assert_allclose(to_paper_frame(out["eq5"][0], RIG)[:, 2], want, atol=1e-12)
    np.testing.assert_allclose(to_paper_frame(out["eq5"][0], RIG)[:, :2], p[:, :2], atol=1e-12)
    dry = p[:, 2] <= 0
    np.testing.assert_allclose(out["exact"][0][dry], pts[dry])          # nothing to correct
    assert np.all(to_paper_frame(out["exact"][0], RIG)[~dry, 2] > p[~dry, 2])  # deeper


def test_a_module_function_method_is_applied_like_a_builtin_and_masked():
    pts = _points()[None].repeat(2, axis=0)
    pts[1, :5] = np.nan
    mask = np.ones(pts.shape[:2], bool)
    mask[0, :3] = False
    fn = registry.resolve(registry.DEPTH_METHOD, f"{FIXTURES}:deeper_by_10pct")
    got = apply_methods(pts, RIG, {"deeper": fn}, mask=mask)["deeper"]
    assert np.isnan(got[0, :3]).all() and np.isnan(got[1, :5]).all()
    under = pts[0, 3:, 2] < 0
    np.testing.assert_allclose(got[0, 3:][under, 2], 1.1 * pts[0, 3:][under, 2])


def test_a_method_breaking_the_contract_is_named():
    fn = registry.resolve(registry.DEPTH_METHOD, f"{FIXTURES}:drops_points")
    with pytest.raises(ValueError, match="drops"):
        apply_methods(_points()[None], RIG, {"drops": fn})


def test_source_hash_changes_with_one_line_of_the_package(tmp_path, monkeypatch):
    pkg = tmp_path / "mypkg_for_hash"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "m.py").write_text("K = 1.30\ndef f(points_w, rig, *, n_water, surface=None):\n"
                              "    return points_w\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    first = registry.identity(registry.DEPTH_METHOD, "mypkg_for_hash.m:f")
    assert first["target"] == "mypkg_for_hash.m:f" and first["package"] == "mypkg_for_hash"
    assert first["source_sha256"] == registry.identity(registry.DEPTH_METHOD, "mypkg_for_hash.m:f")["source_sha256"]
    (pkg / "m.py").write_text((pkg / "m.py").read_text().replace("1.30", "1.20"))
    assert registry.source_hash("mypkg_for_hash") != first["source_sha256"]
    sys.modules.pop("mypkg_for_hash.m", None)
    sys.modules.pop("mypkg_for_hash", None)


def test_case_keys_change_with_the_code_identity(monkeypatch):
    from simbench.bench.experiments.sweep_height_pitch import cases

    cfg = parse_experiment({"kind": "sweep_height_pitch", "heights_m": [0.085], "pitches_deg": [30.0],
                            "seas": [{"name": "calm"}], "methods": ["raw", f"{FIXTURES}:deeper_by_10pct"]})
    before = [c.hash for c in cases(cfg)]
    assert before == [c.hash for c in cases(cfg)]
    real = registry.source_hash
    monkeypatch.setattr(registry, "source_hash", lambda top: "edited" if top == "tests" else real(top))
    after = [c.hash for c in cases(cfg)]
    assert after != before
    plain = parse_experiment({**cfg.model_dump(), "methods": ["raw"]})
    monkeypatch.setattr(registry, "source_hash", real)
    unchanged = [c.hash for c in cases(plain)]
    monkeypatch.setattr(registry, "source_hash", lambda top: "edited" if top == "tests" else real(top))
    assert [c.hash for c in cases(plain)] == unchanged  # cases not using the edited code keep their key


def _edited(monkeypatch, suffix: str):
    """Make every read of the source file ending in ``suffix`` return edited bytes."""
    from pathlib import Path

    real = Path.read_bytes
    monkeypatch.setattr(Path, "read_bytes", lambda self: real(self) + b"# edited\n"
                        if self.as_posix().endswith(suffix) else real(self))


@pytest.mark.parametrize("edited, reruns", [
    ("simbench/cli.py", False), ("simbench/bench/sweep/regress.py", False),
    ("simbench/bench/motion/heave_score.py", False),
    ("simbench/algorithms/depth_methods.py", True), ("simbench/render/truth.py", True),
    ("simbench/wave/__init__.py", True), ("simbench/bench/experiments/height_pitch.py", True)])
def test_a_rendered_case_key_covers_exactly_the_code_it_runs(monkeypatch, edited, reruns):
    """A built-in's identity hashes the algorithms layer only, a rendered case adds the sea,
    scenes, renderer, chain and its task module: an edit to the CLI, to regress or to the
    motion scoring reruns no rendered case; an edit to an algorithm, the renderer or the
    task does."""
    from simbench.bench.experiments.sweep_height_pitch import cases

    cfg = parse_experiment({"kind": "sweep_height_pitch", "heights_m": [0.085], "pitches_deg": [30.0],
                            "seas": [{"name": "calm"}]})
    before = [c.hash for c in cases(cfg)]
    _edited(monkeypatch, edited)
    assert ([c.hash for c in cases(cfg)] != before) is reruns


@pytest.mark.parametrize("edited, reruns", [("simbench/cli.py", False),
                                            ("simbench/render/truth.py", False),
                                            ("simbench/algorithms/heave.py", True),
                                            ("simbench/bench/motion/simulate.py", True)])
def test_a_motion_case_key_covers_exactly_the_code_it_runs(monkeypatch, edited, reruns):
    from simbench.bench.config import MotionSuite
    from simbench.bench.motion.suite import cases

    motion = MotionSuite(presets=("pool",), seeds=(0,))
    before = [c.hash for c in cases(motion)]
    _edited(monkeypatch, edited)
    assert ([c.hash for c in cases(motion)] != before) is reruns


def test_no_committed_baseline_carries_a_code_identity():
    """Baselines change when accepted numbers do: code identities key caches and sit in run
    metadata, never in a committed baseline (nor in what ``--update`` writes)."""
    from pathlib import Path

    from simbench.bench.sweep import regress

    root = Path(__file__).resolve().parents[2]
    for path in (root / "experiments/baseline.json", root / "examples/plugin/baseline.json"):
        doc = json.loads(path.read_text())
        assert "code" not in doc and "source_sha256" not in path.read_text(), path
    doc = regress.baseline_document({"a/median_abs": 0.1}, "x", {"cases": {}, "code": {"m": {}}})
    assert "code" not in doc


def _entry_points(monkeypatch, by_group: dict):
    from simbench import plugins

    real = plugins.registered
    monkeypatch.setattr(plugins, "registered", lambda group: by_group.get(group) or real(group))


def test_a_preset_layout_and_output_format_register_by_entry_point_like_a_matcher(tmp_path, monkeypatch):
    """One registry type: a package adds a preset, a layout and an output format through
    their entry-point groups and every config and command can name them."""
    from simbench.bench.config import DemoConfig, parse_experiment
    from simbench.bench.datasets.formats import FORMAT
    from simbench.bench.datasets.writer import GenerateConfig, write_format
    from simbench.scenes.layout import LAYOUT, Layout
    from simbench.scenes.presets import get_preset

    with pytest.raises(ConfigError, match="preset: unknown name 'glass'"):
        get_preset("glass")
    _entry_points(monkeypatch, {"simbench.presets": {"glass": f"{FIXTURES}:CALM_HARBOR"},
                                "simbench.layouts": {"one_box": f"{FIXTURES}:one_box_layout"},
                                "simbench.output_formats": {"listing": f"{FIXTURES}:LISTING"}})
    assert get_preset("glass").name == "harbor-glass" and get_preset("glass").hs == 0.0005
    assert DemoConfig(preset="glass").preset == "glass"
    lay = LAYOUT.get("one_box")(3)
    assert isinstance(lay, Layout) and lay.obstacles[0].top_z == pytest.approx(-0.12)
    assert GenerateConfig(layout="one_box", preset="glass").layout == "one_box"
    assert parse_experiment({"kind": "dataset", "layout": "one_box", "format": "listing"}).format == "listing"
    data = tmp_path / "dataset"
    (data / "mav0").mkdir(parents=True)
    (data / "mav0" / "a.csv").write_text("x")
    out = write_format("listing", data)
    assert out == tmp_path / "dataset.txt" and out.read_text() == "mav0/a.csv\n"
    assert "listing" in FORMAT.names() and "euroc" in FORMAT.names()


def test_a_plugin_overrides_a_builtin_only_when_it_says_so(monkeypatch):
    from simbench.scenes.presets import get_preset

    _entry_points(monkeypatch, {"simbench.presets": {"pool": f"{FIXTURES}:CALM_HARBOR"}})
    with pytest.raises(ConfigError, match="reuses a built-in's name; name it 'override.pool'"):
        get_preset("pool")
    _entry_points(monkeypatch, {"simbench.presets": {"override.pool": f"{FIXTURES}:CALM_HARBOR"}})
    assert get_preset("pool").name == "harbor-glass"
    assert get_preset("harbor").name == "harbor-v2"
    _entry_points(monkeypatch, {"simbench.presets": {"override.sea": f"{FIXTURES}:CALM_HARBOR"}})
    with pytest.raises(ConfigError, match="overrides nothing"):
        get_preset("pool")


def test_a_third_party_experiment_kind_runs_through_the_entry_point_group(tmp_path, monkeypatch):
    from simbench.bench.runner import run_experiment

    _entry_points(monkeypatch, {registry.EXPERIMENT_GROUP: {"toy": f"{FIXTURES}:TOY"}})
    cfg = parse_experiment({"kind": "toy", "value": 2.5})
    assert run_experiment(cfg, tmp_path) == {"twice": 5.0}
    assert json.loads((tmp_path / "toy.json").read_text()) == {"value": 2.5}
    assert json.loads((tmp_path / "metrics.json").read_text())["kind"] == "toy"
    assert (tmp_path / "report.md").is_file()
    with pytest.raises(ConfigError, match="value"):
        parse_experiment({"kind": "toy", "value": "x"})


def _sine_heave(amplitude_m=0.02, f_hz=1.0, fs=250.0, seconds=4.0, bias=0.0):
    """IMU readings of a pure vertical oscillation z = A sin(2 pi f t), z-down sensor axis."""
    t = np.arange(int(seconds * fs)) / fs
    w = 2 * np.pi * f_hz
    acc = np.zeros((t.size, 3))
    acc[:, 2] = -(9.80665 - amplitude_m * w**2 * np.sin(w * t)) + bias
    return acc, np.zeros_like(acc), fs


def test_builtin_heave_estimators_recover_a_pure_sine():
    acc, gyro, fs = _sine_heave()
    for fn in (algorithm1, algorithm1_debiased, algorithm1_online):
        assert fn(acc, gyro, fs) == pytest.approx(0.04, rel=0.05), fn.__name__
    assert algorithm1_debiased(acc, gyro, fs) == estimate(acc[:, 2], fs, 4.0, 5, gravity="mean").range_m


def test_nominal_gravity_integrates_a_bias_the_debiased_variants_do_not():
    acc, gyro, fs = _sine_heave(bias=0.3)
    assert algorithm1_debiased(acc, gyro, fs) == pytest.approx(0.04, rel=0.05)
    assert algorithm1_online(acc, gyro, fs) == pytest.approx(0.04, rel=0.05)
    assert algorithm1(acc, gyro, fs) > 1.2 * 0.04  # the paper's fixed g: the bias shows up


def test_a_plugin_replaces_a_builtin_experiment_kind_only_by_override(monkeypatch):
    _entry_points(monkeypatch, {registry.EXPERIMENT_GROUP: {"table2_sim": f"{FIXTURES}:TOY"}})
    with pytest.raises(ConfigError, match="reuses a built-in's name"):
        registry.experiment_kinds()
    _entry_points(monkeypatch, {registry.EXPERIMENT_GROUP: {"override.table2_sim": f"{FIXTURES}:TOY"}})
    assert registry.experiment_kind("table2_sim") is registry.load_object(f"{FIXTURES}:TOY")
