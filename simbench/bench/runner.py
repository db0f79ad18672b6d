"""Running an experiment file: ``run_experiment(path_or_config, out_dir)``.

The kind's runner (from the registry) writes its tables (CSV + Markdown) and figures (PNG)
and returns its metrics; ``run_experiment`` adds ``report.md`` (unless the kind writes its
own) and ``metrics.json``, both written atomically, metrics last.
"""

from __future__ import annotations

import sys
from pathlib import Path

from simbench.io import write_json, write_report

from .config import dump_toml, load_experiment
from .registry import RunContext, experiment_kind, load_object


def run_experiment(path_or_config, out_dir: Path | str, workers: int | None = None,
                   scheduler: str | None = None) -> dict:
    """Run one experiment (a TOML path or a parsed config) into ``out_dir``; its metrics.
    Sweeps run their cases on ``workers`` local processes or the Dask ``scheduler``."""
    cfg = load_experiment(path_or_config) if isinstance(path_or_config, (str, Path)) else path_or_config
    kind = experiment_kind(cfg.kind)
    if not kind.sweeps and (workers is not None or scheduler is not None):
        print(f"simbench: note: {cfg.kind} runs no sweep; --workers / --scheduler ignored",
              file=sys.stderr)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    metrics = load_object(kind.runner, f"runner of {cfg.kind!r}")(cfg, out, RunContext(workers, scheduler))
    if not kind.own_report:
        write_report(out, [f"# {cfg.name}\n", f"Config (resolved):\n\n```toml\n{dump_toml(cfg)}```\n",
                           f"Seed: {cfg.seed}\n"])
    write_json(out / "metrics.json", {"experiment": cfg.name, "kind": cfg.kind, "seed": cfg.seed,
                                      "metrics": metrics})
    return metrics


def summary_lines(cfg, metrics: dict, out: Path) -> list[str]:
    """What the CLI prints after a run: the kind's own summary, or where the results are."""
    kind = experiment_kind(cfg.kind)
    if kind.summary:
        return load_object(kind.summary, f"summary of {cfg.kind!r}")(metrics) + [f"Report: {out / 'report.md'}"]
    return [f"{cfg.name}: metrics in {out / 'metrics.json'}", f"Report: {out / 'report.md'}"]
