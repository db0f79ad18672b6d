"""One registry for everything a config can name (docs/DESIGN.md, "Plug-in contracts").

Plug-in stages, each an entry-point group (simbench's own built-ins are registered through
the same groups in its pyproject, so built-ins and third-party code take one path), and any
``"package.module:function"`` string in a config:

- ``simbench.matchers``: ``matcher(left, right) -> disparity``;
- ``simbench.depth_methods``: ``method(points_w, rig, *, n_water, surface=None) -> points_w``;
- ``simbench.heave_estimators``: ``estimator(acc, gyro, fs) -> float``;
- ``simbench.risk_assessors``: ``assessor(points_p, *, params) -> Assessment``.

Experiment kinds: ``EXPERIMENT``, a Registry of ``EXPERIMENTS`` (kind -> config model,
runner, whether it sweeps, what it writes) plus third-party kinds through the entry-point
group ``simbench.experiments`` (each entry point names an ``ExperimentKind``; replacing a
built-in kind takes ``override.<kind>``). Everything is loaded lazily, by import path.

Code identity: ``identity(stage, name)`` names the function and hashes the source files of
the package that defines it (every ``.py`` and data file under its top-level package, or the
single module file), with the distribution's name and version where it has one. Sweep cases
put these identities in their cache key, so editing an algorithm reruns its cases.
"""

from __future__ import annotations

import hashlib
import importlib
import sys
from dataclasses import dataclass
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Callable

from simbench.errors import ConfigError
from simbench.plugins import Registry, load_object, registered  # noqa: F401  (re-exported)


class Stage(Registry):
    """A plug-in stage: a Registry (simbench.plugins) whose names come from its entry-point
    group only (simbench's built-ins too, through its pyproject) and whose entries are
    callables; a config may also name any ``"package.module:function"``."""


MATCHER = Stage("matcher", "simbench.matchers",
                "matcher(left, right) -> disparity: (H, W) uint8 rectified images -> (H, W) "
                "float32 px, NaN where invalid")
DEPTH_METHOD = Stage("methods", "simbench.depth_methods",
                     "method(points_w, rig, *, n_water, surface=None) -> points_w: stereo points "
                     "(..., 3) in W as the camera reports them -> true points (..., 3) in W, "
                     "NaN where none")
HEAVE_ESTIMATOR = Stage("heave_estimators", "simbench.heave_estimators",
                        "estimator(acc, gyro, fs) -> float: (N, 3) specific force m/s^2 and "
                        "(N, 3) rad/s in the IMU frame, oldest first -> heave range, m")
RISK_ASSESSOR = Stage("assessors", "simbench.risk_assessors",
                     "assessor(points_p, *, params) -> Assessment: a depth method's corrected "
                     "points (H, W, 3) in P, NaN where none, and ScanParams with the boat's "
                     "estimated R_h and D_change -> detections with D_ob and level, and a "
                     "(H, W) label image (simbench.algorithms.assessment)")
STAGES = (MATCHER, DEPTH_METHOD, HEAVE_ESTIMATOR, RISK_ASSESSOR)


def _available(stage: Stage) -> str:
    names = ", ".join(stage.names()) or "none (is simbench installed? pip install -e .)"
    return f"available: {names}, or 'package.module:function'"


def target_of(stage: Stage, name: str) -> str:
    """The import path behind ``name``: a registered name, or ``name`` itself if it is one."""
    if ":" in name:
        return name
    try:
        return stage.targets()[name]
    except KeyError:
        raise ConfigError(f"{stage.field}: unknown name {name!r}; {_available(stage)}") from None


def resolve(stage: Stage, name: str) -> Callable:
    """The callable a config's ``name`` stands for; ConfigError (one line) if there is none."""
    fn = load_object(target_of(stage, name), stage.field)
    if not callable(fn):
        raise ConfigError(f"{stage.field}: {name!r} is not callable; expected {stage.contract}")
    return fn


def check_names(stage: Stage, names: tuple[str, ...]) -> tuple[str, ...]:
    """``names`` if each resolves and none repeats (for config validators); else ValueError."""
    if len(set(names)) != len(names):
        raise ValueError(f"names must not repeat, got {list(names)}")
    for name in names:
        try:
            resolve(stage, name)
        except ConfigError as err:
            raise ValueError(str(err).split(": ", 1)[1]) from None
    return names


# --- code identity ------------------------------------------------------------------------

SOURCE_SUFFIXES = (".py", ".json", ".xml", ".toml")


@lru_cache(maxsize=None)
def _package_files(top: str) -> tuple[Path, tuple[Path, ...]]:
    """(root, source files) of the top-level module or package ``top``."""
    module = sys.modules.get(top) or importlib.import_module(top)
    paths = list(getattr(module, "__path__", []))
    if not paths:
        file = Path(module.__file__)
        return file.parent, (file,)
    files = sorted(p for root in paths for p in Path(root).rglob("*")
                   if p.suffix in SOURCE_SUFFIXES and "__pycache__" not in p.parts)
    return Path(paths[0]).parent, tuple(files)


def source_hash(top: str) -> str:
    """16 hex chars of sha256 over the relative paths and bytes of ``top``'s source files."""
    root, files = _package_files(top)
    h = hashlib.sha256()
    for f in files:
        h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()[:16]


@lru_cache(maxsize=None)
def _distribution(top: str) -> str | None:
    names = metadata.packages_distributions().get(top) or []
    if not names:
        return None
    return f"{names[0]} {metadata.version(names[0])}"


def scope(module: str) -> str:
    """The package a code identity covers for code in ``module``: within simbench the layer
    package holding it (``simbench.algorithms`` for every built-in stage: the layer imports
    nothing else of simbench, the import-linter contract), for anything else its top-level
    package (a plug-in's own package)."""
    parts = module.split(".")
    return ".".join(parts[:2]) if parts[0] == "simbench" and len(parts) > 2 else parts[0]


def identity(stage: Stage, name: str) -> dict:
    """What a config's ``name`` runs: its import path, the package its identity covers
    (``scope``), the distribution it comes from and that package's source hash. An edit to
    simbench outside the algorithms layer (the CLI, the bench) changes no built-in's
    identity, so it reruns no cached case."""
    fn = resolve(stage, name)
    module = getattr(fn, "__module__", None) or target_of(stage, name).partition(":")[0]
    package = scope(module)
    return {"target": f"{module}:{getattr(fn, '__qualname__', name)}", "package": package,
            "distribution": _distribution(module.split(".")[0]), "source_sha256": source_hash(package)}


def identities(stage: Stage, names) -> dict[str, dict]:
    """``{name: identity}`` for each name."""
    return {name: identity(stage, name) for name in names}


RENDERED_CASE_CODE = ("simbench.wave", "simbench.scenes", "simbench.render", "simbench.bench.chain")
"""The packages a rendered case runs besides its algorithms: the sea, the layout and hull,
the renderer and truth, the chain that feeds the stages."""
RENDERED_CASE_STACK = ("mitsuba", "drjit", "numpy", "scipy", "opencv-python-headless", "numba", "trimesh")
MOTION_CASE_CODE = ("simbench.wave", "simbench.scenes", "simbench.bench.motion")
MOTION_CASE_STACK = ("mujoco", "numpy", "scipy")


def case_identity(task: str, packages: tuple[str, ...], stack: tuple[str, ...]) -> dict:
    """The code identity of a case task beyond its stages (for cache keys and run metadata,
    never baselines): the task's module and ``packages`` hashed (``source_hash``), the
    versions of the ``stack`` distributions, and the render variant asked for
    (SIMBENCH_VARIANT; the one used is in each case's metrics)."""
    import os

    module = task.partition(":")[0]
    h = hashlib.sha256()
    for top in (*packages, module):
        h.update(top.encode() + b"\0" + source_hash(top).encode() + b"\0")
    versions = {}
    for dist in stack:
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[dist] = None
    return {"task": task, "packages": list(packages), "source_sha256": h.hexdigest()[:16],
            "stack": versions, "variant_asked": os.environ.get("SIMBENCH_VARIANT")}


# --- experiment kinds ---------------------------------------------------------------------


@dataclass(frozen=True)
class ExperimentKind:
    """One experiment kind.

    config: ``"module:Class"`` of its pydantic config model (with a ``kind`` literal field);
    runner: ``"module:function"`` called as ``run(cfg, out: Path, ctx: RunContext) -> dict``
        of metrics (JSON-serialisable);
    sweeps: whether it runs cases on ``--workers`` / ``--scheduler`` (others refuse them);
    writes: what it writes under OUT besides metrics.json and report.md;
    own_report: the runner writes report.md itself (else a resolved-config report is made);
    summary: optional ``"module:function"``, ``summary(metrics) -> list[str]`` of lines the
        CLI prints after a run.
    """

    config: str
    runner: str
    sweeps: bool = False
    writes: tuple[str, ...] = ()
    own_report: bool = False
    summary: str | None = None


_CFG = "simbench.bench.config"
_EXP = "simbench.bench.experiments"
EXPERIMENTS: dict[str, ExperimentKind] = {
    "paper_replication": ExperimentKind(
        f"{_CFG}:PaperReplication", f"{_EXP}.paper_replication:run",
        writes=("tables/{table2,table2_ranges,table4,obj1_case,eq5_error,fig10}.*",
                "figures/{fig9_depths,fig10_rotation,eq5_error_heatmaps,eq5_error_vs_bearing}.png",
                "summary.json", "report.md"),
        own_report=True, summary=f"{_EXP}.paper_replication:summary_lines"),
    "table2_sim": ExperimentKind(f"{_CFG}:Table2Sim", f"{_EXP}.table2_sim:run",
                                 writes=("tables/table2_sim.*", "figures/table2_sim.png")),
    "table4_sim": ExperimentKind(f"{_CFG}:Table4Sim", f"{_EXP}.table4_sim:run",
                                 writes=("tables/table4_sim.*",)),
    "table3_sim": ExperimentKind(f"{_CFG}:Table3Sim", f"{_EXP}.table3_sim:run",
                                 writes=("<preset>/ (EuRoC IMU files, Table III, heave scores)",)),
    "hull_validation": ExperimentKind(
        f"{_CFG}:HullValidation", f"{_EXP}.hull_validation:run",
        writes=("tables/hull_validation_{radiation,rao,decay,irregular}.*",
                "figures/hull_validation_{rao,decay,spectra}.png")),
    "fig11_scans": ExperimentKind(f"{_CFG}:Fig11Scans", f"{_EXP}.fig11_scans:run",
                                  writes=("tables/fig11_scans.*", "tables/fig11_depth.*",
                                          "figures/fig11_<method>.png")),
    "dataset": ExperimentKind(f"{_CFG}:DatasetExperiment", f"{_EXP}.dataset:run",
                              writes=("dataset/ (EuRoC layout)", "dataset.rosbag2/ (format rosbag2)")),
    "sweep_height_pitch": ExperimentKind(
        f"{_CFG}:SweepHeightPitch", f"{_EXP}.sweep_height_pitch:run", sweeps=True,
        writes=("cases/<hash>/", "events.jsonl", "tables/sweep_height_pitch.*",
                "figures/sweep_*.png")),
    "regression": ExperimentKind(
        f"{_CFG}:Regression", f"{_EXP}.regression:run", sweeps=True,
        writes=("cases/<hash>/", "events.jsonl", "tables/sweep_height_pitch.*",
                "tables/regression_motion.*", "figures/sweep_*.png")),
}
EXPERIMENT_GROUP = "simbench.experiments"


EXPERIMENT = Registry("kind", EXPERIMENT_GROUP, "an ExperimentKind (simbench.bench.registry)",
                      EXPERIMENTS)
"""Every experiment kind: simbench's (EXPERIMENTS) and those of the ``simbench.experiments``
entry-point group; a package replaces a built-in kind only as ``override.<kind>``."""


def experiment_kinds() -> dict[str, ExperimentKind]:
    """Every kind: simbench's and those of the ``simbench.experiments`` entry-point group."""
    kinds = {}
    for name in EXPERIMENT.names():
        kind = EXPERIMENT.get(name)
        if not isinstance(kind, ExperimentKind):
            raise ConfigError(f"entry point {name!r} in {EXPERIMENT_GROUP} must name an "
                              f"ExperimentKind, got {type(kind).__name__}")
        kinds[name] = kind
    return kinds


def experiment_kind(kind: str) -> ExperimentKind:
    """The registered kind; ConfigError listing the kinds if there is none."""
    kinds = experiment_kinds()
    if kind not in kinds:
        raise ConfigError(f"kind: unknown experiment kind {kind!r}; available: {', '.join(kinds)}")
    return kinds[kind]


@dataclass(frozen=True)
class RunContext:
    """How a run was asked to execute: local ``workers`` or a Dask ``scheduler`` (sweeps)."""

    workers: int | None = None
    scheduler: str | None = None
