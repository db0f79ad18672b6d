"""Experiment configs: TOML files parsed into frozen, validated pydantic models.

Every model can be written back out fully resolved (``simbench config show``). A bad value
becomes one ``ConfigError`` line naming the field and what is allowed.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from simbench.algorithms import N_WATER
from simbench.algorithms.detection import PAPER_SCAN, ScanParams
from simbench.algorithms.stereo import SgbmParams
from simbench import MAX_SEED
from simbench.bench.datasets.formats import FORMAT
from simbench.scenes.layout import LAYOUT
from simbench.scenes.presets import PRESET
from simbench.errors import ConfigError

from .registry import (DEPTH_METHOD, HEAVE_ESTIMATOR, MATCHER, RISK_ASSESSOR, check_names,
                       experiment_kind, load_object)

DEFAULT_METHODS = ("raw", "eq5", "exact")
"""Depth methods scored when a config names none (entry-point names, docs/DESIGN.md,
"Plug-in contracts")."""
DEFAULT_HEAVE_ESTIMATORS = ("algorithm1", "algorithm1_debiased", "algorithm1_online")


class Frozen(BaseModel):
    """Configs: immutable, no unknown keys, no NaN or infinity in any float."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


HeaveEstimators = Annotated[tuple[str, ...], Field(min_length=1),
                            AfterValidator(lambda v: check_names(HEAVE_ESTIMATOR, v))]
Assessors = Annotated[tuple[str, ...], Field(min_length=1),
                      AfterValidator(lambda v: check_names(RISK_ASSESSOR, v))]
"""Heave estimators by registered name or "package.module:function" (metrics keyed by them)."""


class SurfaceRule(Frozen):
    """The surface scan's plausibility rule (``algorithms.detection.ScanParams``): points on
    image texture of at least ``min_texture`` grey levels / px (mean |horizontal gradient|
    over 5 px), seen at least ``min_depression_deg`` below the horizontal, in clusters whose
    5th-percentile height above the water is at most ``max_base_m`` (None: no limit) and that
    are one image patch of at least the scan's minimum points."""

    min_texture: float = Field(PAPER_SCAN.surface_min_texture, ge=0.0, le=255.0)
    min_depression_deg: float = Field(PAPER_SCAN.surface_min_depression_deg, ge=-90.0, lt=90.0)
    max_base_m: float | None = Field(PAPER_SCAN.surface_max_base, ge=0.0, le=1.0)

    def params(self, base: ScanParams = PAPER_SCAN) -> ScanParams:
        """``base`` with this rule."""
        return replace(base, surface_min_texture=self.min_texture,
                       surface_min_depression_deg=self.min_depression_deg,
                       surface_max_base=self.max_base_m)


def _resolution_check(min_width: int):
    def check(v: tuple[int, int]) -> tuple[int, int]:
        w, h = v
        if not (min_width <= w <= 4096 and 32 <= h <= 4096):
            raise ValueError(f"width must be in [{min_width}, 4096] px and height in [32, 4096] px")
        return v
    return AfterValidator(check)


MIN_MATCH_WIDTH = SgbmParams().num_disparities + SgbmParams().block_size - 1
"""Narrowest image (px) the built-in matchers can match: SGBM's disparity range plus its block."""


def _registered(registry, name: str) -> str:
    if name not in registry:
        raise ValueError(f"unknown {registry.field} {name!r}; {registry.available()}")
    return name


def _preset_name(name: str) -> str:
    return _registered(PRESET, name)


PresetName = Annotated[str, AfterValidator(_preset_name)]
"""A preset's name, as the registry (``scenes.presets.PRESET``) knows it."""
Resolution = Annotated[tuple[int, int], _resolution_check(32)]
"""(width, height) px of a rendered image."""
MatchedResolution = Annotated[tuple[int, int], _resolution_check(MIN_MATCH_WIDTH)]
Seed = Annotated[int, Field(ge=0, le=MAX_SEED)]
"""A seed a config takes: 0 .. MAX_SEED."""
"""(width, height) px of a rendered pair that a matcher must match."""


class ChainConfig(Frozen):
    """The algorithms a depth-scoring experiment runs: a matcher and the depth methods, by
    registered name or ``"package.module:function"``; metrics are keyed by these names; the
    surface scan's rule (``[surface]``)."""

    matcher: str = "multirow"
    methods: tuple[str, ...] = Field(DEFAULT_METHODS, min_length=1)
    surface: SurfaceRule = SurfaceRule()

    @field_validator("matcher")
    @classmethod
    def _matcher(cls, v: str) -> str:
        return check_names(MATCHER, (v,))[0]

    @field_validator("methods")
    @classmethod
    def _methods(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        return check_names(DEPTH_METHOD, v)


class Linspace(Frozen):
    """``num`` evenly spaced values from ``start`` to ``stop`` (inclusive)."""

    start: float
    stop: float
    num: int = Field(ge=1, le=2000)

    @model_validator(mode="after")
    def _ordered(self):
        if self.stop < self.start:
            raise ValueError(f"stop ({self.stop}) must be >= start ({self.start})")
        return self

    def values(self):
        import numpy as np

        return np.linspace(self.start, self.stop, self.num)


class Eq5ErrorGrid(Frozen):
    """The beyond-the-paper grid: where does Eq. 5 break down for a real stereo pair?"""

    camera_height_m: float = Field(0.085, gt=0.0, le=5.0)
    n_water: float = Field(N_WATER, gt=1.0, le=2.0)
    pitches_deg: tuple[float, ...] = Field((0.0, 15.0, 30.0, 45.0), min_length=1)
    range_m: Linspace = Linspace(start=0.1, stop=1.5, num=29)
    bearing_deg: Linspace = Linspace(start=0.0, stop=43.5, num=16)
    depth_m: Linspace = Linspace(start=0.05, stop=0.5, num=19)
    threshold: float = Field(0.05, gt=0.0, lt=1.0, description="relative error called a breakdown")

    @model_validator(mode="after")
    def _ranges(self):
        for p in self.pitches_deg:
            if not -10.0 <= p <= 80.0:
                raise ValueError(f"pitches_deg values must be in [-10, 80] deg, got {p}")
        if self.range_m.start <= 0 or self.depth_m.start <= 0:
            raise ValueError("range_m and depth_m must start > 0 m")
        if not (0.0 <= self.bearing_deg.start and self.bearing_deg.stop <= 89.0):
            raise ValueError("bearing_deg must lie in [0, 89] deg")
        return self


class PaperReplication(Frozen):
    """The paper's own tables and figures recomputed from its published numbers."""

    kind: Literal["paper_replication"] = "paper_replication"
    name: str = "paper_replication"
    seed: int = Field(0, ge=0, description="unused (no randomness), recorded for uniformity")
    fig10_beta_deg: Linspace = Linspace(start=1.0, stop=30.0, num=30)
    eq5_error: Eq5ErrorGrid = Eq5ErrorGrid()


class RenderedScene(ChainConfig):
    """Camera, sea and rendering shared by the rendered experiments (SI units, angles in deg)."""

    seed: Seed = 0
    camera_height_m: float = Field(0.085, gt=0.01, le=1.0)
    pitch_deg: float = Field(25.0, ge=0.0, le=80.0)
    hs_m: float = Field(0.01, ge=0.0, le=0.5, description="significant wave height; 0 = calm")
    tp_s: float = Field(1.5, gt=0.2, le=20.0)
    resolution: MatchedResolution = (848, 480)
    spp: int = Field(4, ge=1, le=4096)


class BenchmarkTops(Frozen):
    """The paper's benchmark tops (Table II depths at the ranges recovered from it): flat box
    tops at ``depths_cm`` below the water, ``ranges_cm`` / ``bearings_deg`` from the camera's
    foot, ``top_size_m`` wide, over a seabed at ``seabed_depth_m``."""

    depths_cm: tuple[float, ...] = (11.0, 14.0, 17.0, 20.0, 21.0, 29.0, 38.0)
    ranges_cm: tuple[float, ...] = (67.7, 55.6, 50.2, 70.9, 71.1, 56.8, 74.9)
    bearings_deg: tuple[float, ...] = (-27.0, -18.0, -9.0, 0.0, 9.0, 18.0, 27.0)
    top_size_m: float = Field(0.1, gt=0.01, le=0.5)
    seabed_depth_m: float = Field(0.45, gt=0.05, le=5.0)

    @model_validator(mode="after")
    def _benchmarks(self):
        if not len(self.depths_cm) == len(self.ranges_cm) == len(self.bearings_deg):
            raise ValueError("depths_cm, ranges_cm and bearings_deg must have the same length")
        if not 1 <= len(self.depths_cm) <= 64:
            raise ValueError(f"1 to 64 benchmark tops, got {len(self.depths_cm)}")
        if any(not 0 < d < self.seabed_depth_m * 100 for d in self.depths_cm):
            raise ValueError(f"depths_cm must lie in (0, {self.seabed_depth_m * 100:g}) cm")
        # the scene (seabed, water mesh, truth height field) spans the tops: keep it to the
        # few metres a D435i sees, as the scans do (3 m)
        if any(not 10.0 <= r <= 300.0 for r in self.ranges_cm):
            raise ValueError(f"ranges_cm must lie in [10, 300] cm, got {self.ranges_cm}")
        if any(not -80.0 <= b <= 80.0 for b in self.bearings_deg):
            raise ValueError(f"bearings_deg must lie in [-80, 80] deg, got {self.bearings_deg}")
        return self

    def benchmarks_si(self) -> dict:
        """The tops in SI units: depths_m, ranges_m, bearings_rad (lists), top_size_m,
        seabed_depth_m."""
        import numpy as np

        return {"depths_m": [d / 100 for d in self.depths_cm],
                "ranges_m": [r / 100 for r in self.ranges_cm],
                "bearings_rad": [float(b) for b in np.radians(self.bearings_deg)],
                "top_size_m": self.top_size_m, "seabed_depth_m": self.seabed_depth_m}


class Table2Sim(RenderedScene, BenchmarkTops):
    """Table II from rendered stereo (each configured depth method)."""

    kind: Literal["table2_sim"] = "table2_sim"
    name: str = "table2_sim"
    times_s: tuple[Annotated[float, Field(ge=0.0, le=600.0)], ...] = Field(
        (0.0, 0.4, 0.8), min_length=1, max_length=50)


class Table4Sim(Table2Sim):
    """Table IV from rendered frames: the boat pitched by -5 / 0 / +5 deg (calm water)."""

    kind: Literal["table4_sim"] = "table4_sim"
    name: str = "table4_sim"
    hs_m: float = Field(0.0, ge=0.0, le=0.0, description="calm: the rotation is the variable")
    times_s: tuple[Annotated[float, Field(ge=0.0, le=600.0)], ...] = Field((0.0,), min_length=1,
                                                                           max_length=50)


class Fig11Scans(RenderedScene):
    """The three scans of Fig. 11 on a rendered pool scene, scored against the truth."""

    kind: Literal["fig11_scans"] = "fig11_scans"
    name: str = "fig11_scans"
    time_s: float = Field(0.5, ge=0.0, le=600.0)
    pose: Literal["fixed", "hull"] = Field("fixed", description="camera fixed above calm "
                                           "level, or riding the simulated hull of `preset`")
    preset: PresetName = "pool"
    heave_range_m: float = Field(PAPER_SCAN.heave_range, ge=0.0, le=1.0)
    draft_change_m: float = Field(PAPER_SCAN.draft_change, ge=0.0, le=1.0)
    draft_m: float = Field(PAPER_SCAN.draft, gt=0.0, le=1.0)
    safety_coefficient: float = Field(PAPER_SCAN.safety_coefficient, ge=1.0, le=10.0)


LayoutName = Annotated[str, AfterValidator(lambda v: _registered(LAYOUT, v))]
"""A layout's name, as the registry (``scenes.layout.LAYOUT``) knows it."""


class GenerateSettings(Frozen):
    """What ``simbench generate`` makes, typed once for the ``dataset`` kind, the command and
    ``datasets.writer.GenerateConfig`` (which validates through it). preset; layout: the
    obstacle layout; duration_s, fps: length (s) and camera rate (Hz); resolution, spp:
    rendering; seed: root seed (waves, IMU noise, layout, rendering)."""

    seed: Seed = 0
    preset: PresetName = "harbor"
    layout: LayoutName = "harbor"
    duration_s: float = Field(10.0, gt=0.0, le=3600.0)
    fps: float = Field(10.0, gt=0.0, le=90.0, description="the D435i tops out at 90 Hz")
    resolution: Resolution = (848, 480)
    spp: int = Field(4, ge=1, le=4096)

    @model_validator(mode="after")
    def _frames(self):
        if int(self.duration_s * self.fps + 1e-9) < 1:
            raise ValueError(f"duration_s {self.duration_s:g} s at fps {self.fps:g} gives no frame; "
                             f"need duration_s >= 1 / fps = {1 / self.fps:g} s")
        return self


class DatasetExperiment(GenerateSettings):
    """A EuRoC-layout dataset (``simbench generate`` as a file), written to OUT/dataset."""

    kind: Literal["dataset"] = "dataset"
    name: str = "dataset"
    # rosbag2: also OUT/dataset.rosbag2 (datasets.formats.FORMAT)
    format: Annotated[str, AfterValidator(lambda v: _registered(FORMAT, v))] = "euroc"


class Table3Sim(Frozen):
    """Table III for each preset (hull + IMU), beside the paper's rows, with Algorithm 1
    scored against the true heave."""

    kind: Literal["table3_sim"] = "table3_sim"
    name: str = "table3_sim"
    seed: Seed = 0
    presets: tuple[PresetName, ...] = ("pool", "harbor")
    duration_s: float = Field(60.0, gt=2.0, le=3600.0)
    heave_estimators: HeaveEstimators = DEFAULT_HEAVE_ESTIMATORS


class HullValidation(Frozen):
    """The hull's time-domain simulation against capytaine's frequency-domain model: regular
    wave RAOs (head and beam seas), calm-water decays and an irregular sea's response spectra."""

    kind: Literal["hull_validation"] = "hull_validation"
    name: str = "hull_validation"
    seed: Seed = 0
    frequencies_hz: tuple[Annotated[float, Field(ge=0.1, le=3.0)], ...] = Field(
        (0.3, 0.5, 0.7, 0.9, 1.1, 1.3, 1.6, 2.0), min_length=1)
    headings_deg: tuple[Annotated[float, Field(ge=-180.0, le=180.0)], ...] = Field((0.0, 90.0), min_length=1)
    amplitude_m: float = Field(0.001, gt=0.0, le=0.05)
    regular_s: float = Field(30.0, ge=5.0, le=600.0)
    decay_s: float = Field(12.0, ge=2.0, le=120.0)
    irregular_s: float = Field(300.0, ge=0.0, le=3600.0)
    irregular_hs_m: float = Field(0.043, gt=0.0, le=0.3)
    irregular_tp_s: float = Field(1.8, gt=0.3, le=10.0)
    n_components: int = Field(128, ge=1, le=1024)


class Sea(Frozen):
    """A sea state: JONSWAP Hs (m; 0 = calm) and Tp (s)."""

    name: str
    hs_m: float = Field(0.0, ge=0.0, le=0.5)
    tp_s: float = Field(1.5, gt=0.2, le=20.0)


class ErrorCosts(Frozen):
    """Cost per obstacle of each error in the verdict's headline (bench.chain.verdict)."""

    false_safe: float = Field(5.0, ge=0.0, le=1e6, description="graded safer than true")
    false_alarm: float = Field(1.0, ge=0.0, le=1e6, description="graded more dangerous than true")


class SweepHeightPitch(ChainConfig, BenchmarkTops):
    """Camera height x pitch x sea state over obstacle tops: by default flat tops whose true
    depths straddle the risk thresholds on a grid (``scenes.layout.threshold_layout``, a third
    in each level); ``scenario = "family"``: a seeded member of the procedural family per case
    (``scenes.layout.family_layout``: boxes and rocks straddling the thresholds, pillars
    piercing the surface, low debris, at random ranges and bearings); or the paper's Table II
    benchmark tops (``scenario = "table2"``)."""

    kind: Literal["sweep_height_pitch"] = "sweep_height_pitch"
    name: str = "sweep_height_pitch"
    seed: Seed = 0
    scenario: Literal["family", "thresholds", "table2"] = "thresholds"
    tops_per_level: int = Field(3, ge=1, le=9, description="family and thresholds scenarios: "
                                "tops in each true level (DEADZONE / SEMISAFE / SAFE)")
    pillars: int = Field(2, ge=0, le=6, description="family scenario: pillars piercing the surface")
    debris: int = Field(2, ge=0, le=6, description="family scenario: low debris on the seabed")
    assessors: Assessors = Field(("paper", "top"), description="risk assessors "
                                 "(simbench.risk_assessors) each method's points go through")
    costs: ErrorCosts = ErrorCosts()
    heights_m: tuple[float, ...] = Field((0.04, 0.085, 0.15, 0.30), min_length=1, max_length=32)
    pitches_deg: tuple[float, ...] = Field((0.0, 15.0, 30.0, 45.0), min_length=1, max_length=32)
    seas: tuple[Sea, ...] = Field((Sea(name="calm"), Sea(name="ripple", hs_m=0.01, tp_s=1.5)),
                                  min_length=1, max_length=16)
    time_s: float = Field(0.5, ge=0.0, le=600.0)
    resolution: MatchedResolution = (848, 480)
    spp: int = Field(4, ge=1, le=4096)

    @model_validator(mode="after")
    def _check(self):
        if any(not 0.01 <= h <= 2.0 for h in self.heights_m):
            raise ValueError(f"heights_m must lie in [0.01, 2] m, got {self.heights_m}")
        if any(not -10.0 <= p <= 80.0 for p in self.pitches_deg):
            raise ValueError(f"pitches_deg must lie in [-10, 80] deg, got {self.pitches_deg}")
        return self


class DemoConfig(ChainConfig):
    """``simbench demo --config FILE``: the demo's preset (its water picks the obstacle
    layout), frames and algorithms. Frame times need the 2 s IMU window before them. Each
    heave estimator's R_h is recorded per frame; the first one's is the R_h the chain uses."""

    preset: PresetName = "harbor"
    seed: Seed = 0
    frame_times_s: tuple[Annotated[float, Field(ge=2.0, le=60.0)], ...] = Field(
        (4.0, 6.0, 8.0), min_length=1, max_length=20)
    resolution: MatchedResolution = (848, 480)
    assessors: Assessors = ("paper", "top")
    heave_estimators: HeaveEstimators = ("algorithm1_debiased",)
    costs: ErrorCosts = ErrorCosts()


def load_demo(path: Path | str) -> DemoConfig:
    """The demo config of a TOML file; ConfigError (one line) on a missing file, bad TOML or
    a bad value."""
    return validated(DemoConfig, read_toml(path, "--config: file not found"), "demo")


class MotionSuite(Frozen):
    """The regression suite's motion cases: per preset and seed a hull + IMU run of
    ``duration_s``, every heave estimator over windows of ``windows_s`` ending every
    ``step_s``, and the draft-change estimate, against the physical truths. ``presets = []``
    runs none."""

    presets: tuple[PresetName, ...] = ("pool", "harbor")
    seeds: tuple[int, ...] = Field((0, 1, 2), min_length=1, max_length=32)
    duration_s: float = Field(20.0, gt=4.0, le=600.0)
    windows_s: tuple[float, ...] = Field((1.0, 2.0, 4.0), min_length=1, max_length=16)
    step_s: float = Field(0.5, ge=0.05, le=10.0)
    heave_estimators: HeaveEstimators = DEFAULT_HEAVE_ESTIMATORS

    @model_validator(mode="after")
    def _windows(self):
        if any(not 0.2 <= w <= self.duration_s / 2 for w in self.windows_s):
            raise ValueError(f"windows_s must lie in [0.2, duration_s / 2] s, got {self.windows_s}")
        if any(s < 0 or s > MAX_SEED for s in self.seeds):
            raise ValueError(f"seeds must lie in [0, {MAX_SEED}], got {self.seeds}")
        return self


class Regression(SweepHeightPitch):
    """The CI regression suite (``simbench regress``): a small height x pitch x sea sweep and
    the ``motion`` cases (heave estimators, draft change; ``[motion] presets = []`` for none)."""

    kind: Literal["regression"] = "regression"
    name: str = "regression"
    motion: MotionSuite = MotionSuite()
    baseline: str | None = Field(None, description="baseline JSON for `simbench regress`, "
                                 "relative to the experiment file (default baseline.json)")


def _format(err: ValidationError, kind: str) -> str:
    first = err.errors()[0]
    loc = [str(p) for p in first["loc"] if not str(p).startswith("function-")]
    where = ".".join(loc)
    more = f" (+{err.error_count() - 1} more)" if err.error_count() > 1 else ""
    got = first.get("input")
    got = "" if isinstance(got, dict) else f", got {got!r}"
    msg = first["msg"].removeprefix("Value error, ")
    return f"{where or kind}: {msg}{got}{more}"


def parse_experiment(data: dict):
    """A validated experiment model from a dict (the parsed TOML)."""
    kind = data.get("kind")
    if not isinstance(kind, str):
        raise ConfigError(f"kind: required, one of the experiment kinds, got {kind!r}")
    model = load_object(experiment_kind(kind).config, f"config model of {kind!r}")
    return validated(model, data, kind)


def validated(model, data: dict, what: str):
    """``model`` validated from ``data`` strictly, as JSON ("4" is not an int, 1.0 is not a
    whole number, arrays are tuples); ConfigError naming the field (``what`` where none)."""
    try:
        text = json.dumps(dict(data), allow_nan=True)
    except (TypeError, ValueError) as err:  # a TOML date or time: no config field takes one
        raise ConfigError(f"{what}: values must be numbers, strings, booleans, arrays or "
                          f"tables ({err})") from None
    try:
        return model.model_validate_json(text, strict=True)
    except ValidationError as err:
        raise ConfigError(_format(err, what)) from None


def read_toml(path: Path | str, missing: str = "experiment file not found") -> dict:
    """The parsed TOML at ``path``; ConfigError '<missing>: PATH' if there is no such file,
    'PATH: not valid TOML (...)' if it does not parse."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{missing}: {path}")
    try:
        return tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path}: not valid TOML ({err})") from None


def load_experiment(path: Path | str):
    """Parse an experiment TOML file; ConfigError on a missing file, bad TOML or bad value."""
    return parse_experiment(read_toml(path))


def dump_toml(model: BaseModel) -> str:
    """The fully resolved model as TOML text (tables for nested models)."""
    data = model.model_dump(mode="json", exclude_none=True)  # TOML has no null: None = default
    first = {k: data.pop(k) for k in ("kind", "name") if k in data}
    return _toml_table({**first, **data}, [])


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    return repr(v)


def _toml_table(d: dict, prefix: list[str]) -> str:
    scalars = [f"{k} = {_toml_value(v)}" for k, v in d.items() if not isinstance(v, dict)]
    out = ("[" + ".".join(prefix) + "]\n" if prefix and scalars else "") + "\n".join(scalars)
    out += "\n" if scalars else ""
    for k, v in d.items():
        if isinstance(v, dict):
            out += "\n" + _toml_table(v, prefix + [k])
    return out
