"""bench layer (docs/DESIGN.md, "Layers"): the judge.

- ``registry`` and ``config``: what a config can name (plug-in matchers, depth methods, heave
  estimators; experiment kinds) and the validated TOML models;
- ``chain/``: one frame through the algorithms and its scores (pipeline, frames, scans,
  scoring);
- ``motion/``: hull runs, their IMU streams and the IMU-side scores (Table III, heave);
- ``experiments/``: one module per experiment kind;
- ``sweep/``: cases, executors (local pool, Dask) and ``regress``;
- ``datasets/``: the EuRoC writer, its IMU files, the reader and ``verify``.

Public entry points (imported lazily): ``run_experiment``, ``load_experiment``,
``parse_experiment``, ``open_dataset``, ``verify``, ``regress``.
"""

from importlib import import_module

_EXPORTS = {
    "run_experiment": "simbench.bench.runner",
    "load_experiment": "simbench.bench.config",
    "parse_experiment": "simbench.bench.config",
    "open_dataset": "simbench.bench.datasets.reader",
    "verify": "simbench.bench.datasets.reader",
    "score_frame": "simbench.bench.chain.scoring",
    "confusion": "simbench.bench.chain.scoring",
}

__all__ = [*_EXPORTS, "regress"]


def __getattr__(name: str):
    if name == "regress":
        return import_module("simbench.bench.sweep.regress")
    if name in _EXPORTS:
        return getattr(import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'simbench.bench' has no attribute {name!r}")
