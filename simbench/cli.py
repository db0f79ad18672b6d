"""The ``simbench`` command.

Bad input (an invalid config value, a missing file, an unwritable output) prints one line
naming what is wrong and exits with code 2, without a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from simbench import MAX_SEED
from simbench.errors import ConfigError

EXIT_USAGE = 2
EXIT_FAILED = 1


class UsageError(Exception):
    """A problem with what the user asked for; printed as one line, exit code 2."""


LOCK_NAME = ".simbench.lock"
"""The lock file a run holds in its output folder while it writes there."""


def _lock(path: Path, what: str) -> None:
    from simbench.io import OutputLocked, hold_lock

    try:
        hold_lock(path, what)
    except OutputLocked as err:
        raise UsageError(str(err)) from None


def _lock_dataset(out: Path) -> None:
    """Lock a dataset and its .partial build (one writer at a time) by a file beside them."""
    _lock(out.parent / f".{out.name}.lock", f"--out: {out}")


def _writable_dir(path: str, lock: bool = True) -> Path:
    """The output folder, created, writable and (``lock``) locked for this process: a second
    run into the same folder exits 2 naming the one that writes it."""
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise UsageError(f"--out: cannot create {out}: {err.strerror}") from None
    if not os.access(out, os.W_OK):
        raise UsageError(f"--out: {out} is not writable")
    if lock:
        _lock(out / LOCK_NAME, f"--out: {out}")
    return out


def _need(extra: str):
    def wrap(fn):
        def inner(args):
            try:
                return fn(args)
            except ModuleNotFoundError as err:
                raise UsageError(f"missing dependency {err.name!r}: pip install 'simbench[{extra}]'") from None
        return inner
    return wrap


@_need("bench")
def cmd_replicate(args) -> int:
    from simbench.bench.config import PaperReplication
    from simbench.bench.runner import run_experiment, summary_lines

    out = _writable_dir(args.out)
    cfg = PaperReplication()
    print("\n".join(summary_lines(cfg, run_experiment(cfg, out), out)))
    return 0


def _failed_cases(metrics: dict) -> list[str]:
    """The failed cases a (sweep) run recorded, ``"hash: error"`` each."""
    return list(metrics.get("failed") or [])


@_need("bench")
def cmd_run(args) -> int:
    from simbench.bench.config import load_experiment
    from simbench.bench.runner import run_experiment, summary_lines

    from simbench.bench.registry import experiment_kind

    cfg = load_experiment(args.experiment)
    if not experiment_kind(cfg.kind).sweeps:
        for opt, value in (("--workers", args.workers), ("--scheduler", args.scheduler)):
            if value is not None:
                raise UsageError(f"{opt}: applies to sweep kinds only; {cfg.kind!r} runs in one "
                                 "process")
    out = _writable_dir(args.out)
    metrics = run_experiment(cfg, out, workers=args.workers, scheduler=args.scheduler)
    print("\n".join(summary_lines(cfg, metrics, out)))
    failed = _failed_cases(metrics)
    if failed:
        print(f"simbench: {len(failed)} case(s) failed: " + "; ".join(failed), file=sys.stderr)
        return 1
    return 0


@_need("bench")
def cmd_config_show(args) -> int:
    from simbench.bench.config import dump_toml, load_experiment, parse_experiment
    from simbench.bench.registry import experiment_kinds

    if not Path(args.experiment).exists() and args.experiment in experiment_kinds():
        cfg = parse_experiment({"kind": args.experiment})  # a kind's defaults
    else:
        cfg = load_experiment(args.experiment)
    print(dump_toml(cfg), end="")
    return 0


@_need("bench")
def cmd_list(args) -> int:
    from simbench.bench.registry import STAGES, experiment_kinds, registered

    print("experiment kinds: " + ", ".join(experiment_kinds()))
    for stage in STAGES:
        print(f"{stage.field} ({stage.group}): " + ", ".join(
            f"{name} = {target}" for name, target in registered(stage.group).items()))
    return 0


@_need("sim")
def cmd_simulate(args) -> int:
    from simbench.bench.experiments.simulation import run_simulation
    from simbench.scenes.presets import get_preset

    preset = get_preset(args.preset)
    out = _writable_dir(args.out)
    metrics = run_simulation(preset, args.duration, out, args.seed)
    for axis in ("X", "Y", "Z"):
        r = metrics["table3"][axis]
        print(f"{axis}: acc mean {r[2]:+.2f} std {r[3]:.3f} m/s^2, f {r[4]:.2f} Hz, "
              f"offset max {r[5]:.2f} cm, angle range {r[13]:.2f} deg")
    print(f"Report: {out / 'report.md'}")
    return 0


@_need("vision")
def cmd_process(args) -> int:
    import math

    from simbench.bench.chain.pipeline import Chain
    from simbench.bench.config import ChainConfig
    from simbench.bench.process import run_process

    try:
        cfg = ChainConfig(matcher=args.matcher, methods=tuple(args.methods))
    except ValueError as err:  # pydantic's ValidationError: its first message, one line
        first = err.errors()[0]["msg"] if hasattr(err, "errors") else str(err)
        raise ConfigError(f"process: {first}") from None
    out = _writable_dir(args.out)
    metrics = run_process(args.recording, out, args.height_m, math.radians(args.pitch_deg),
                          Chain.of(cfg), source=args.source)
    print(f"Processed {len(metrics['frames'])} frames of {args.recording} ({metrics['source']} "
          f"source; no truth: estimates only); report: {out / 'report.md'}")
    return 0


@_need("render")
def cmd_generate(args) -> int:
    from simbench.bench.datasets.formats import FORMAT
    from simbench.bench.datasets.writer import (DatasetError, GenerateConfig,
                                                GenerationTimes, check_format, clean_partial,
                                                generate, write_format)
    from simbench.scenes.presets import get_preset

    get_preset(args.preset)
    check_format(args.format)
    cfg = GenerateConfig(preset=args.preset, duration_s=args.duration, fps=args.fps,
                         seed=args.seed, layout=args.layout or args.preset.split("-")[0],
                         resolution=tuple(args.resolution), spp=args.spp)
    out = Path(args.out)
    _writable_dir(str(out.parent), lock=False)
    _lock_dataset(out)
    if args.restart:
        clean_partial(out)
    times = GenerationTimes()
    try:
        path = generate(cfg, out, progress=not args.quiet, times=times)
    except DatasetError as err:
        raise UsageError(str(err)) from None
    total = times.simulation_s + times.rendering_s + times.writing_s
    rate = 60.0 * times.frames_rendered / total if total > 0 and times.frames_rendered else 0.0
    print(f"Dataset: {path} ({len(cfg.frame_times)} frames; {times.frames_rendered} rendered now, "
          f"{rate:.1f} frames/min; simulation {times.simulation_s:.1f} s, rendering + truth "
          f"{times.rendering_s:.1f} s, writing {times.writing_s:.1f} s)")
    written = write_format(args.format, path)
    if written is not None:
        print(f"{FORMAT.get(args.format).what}: {written}")
    return 0


def _regress_paths(args) -> tuple[Path, Path]:
    """(experiment, baseline) of ``simbench regress``: the baseline defaults to the file the
    experiment's ``baseline`` field names (relative to the experiment file), else
    ``baseline.json`` beside it."""
    from simbench.bench.config import load_experiment

    experiment = Path(args.experiment)
    if not experiment.is_file():
        raise UsageError(f"--experiment: {experiment} not found (give --experiment FILE)")
    if args.baseline:
        return experiment, Path(args.baseline)
    named = getattr(load_experiment(experiment), "baseline", None)
    return experiment, experiment.parent / (named or "baseline.json")


@_need("bench")
def cmd_regress(args) -> int:
    import tempfile

    from simbench.bench.config import load_experiment
    from simbench.bench.provenance import differences, provenance
    from simbench.bench.runner import run_experiment
    from simbench.bench.sweep import regress
    from simbench.io import write_json

    experiment, baseline = _regress_paths(args)
    cfg = load_experiment(experiment)
    if not args.update and not baseline.is_file():
        raise UsageError(f"--baseline: {baseline} not found (create it with --update)")
    if args.update and not os.access(baseline.parent if not baseline.exists() else baseline, os.W_OK):
        raise UsageError(f"--baseline: {baseline} is not writable")
    stored = None if args.update else regress.read_baseline(baseline)
    if stored is not None and not args.allow_variant:
        from simbench.render.variant import choose_variant

        problem = regress.variant_mismatch(stored, choose_variant().name)
        if problem:
            raise UsageError(problem)
    with tempfile.TemporaryDirectory(prefix="simbench-regress-") as tmp:
        out = _writable_dir(args.out) if args.out else Path(tmp)
        metrics = run_experiment(cfg, out, workers=args.workers)
    failed = _failed_cases(metrics)
    if failed:
        print(f"simbench: regress: {len(failed)} case(s) failed, no comparison and no baseline "
              "written: " + "; ".join(failed), file=sys.stderr)
        return 1
    # an existing baseline's tolerances are the suite's own: --update keeps them
    kept = stored if stored is not None else (
        regress.read_baseline(baseline) if args.update and baseline.is_file() else None)
    rules = regress.DEFAULT_RULES if kept is None else regress.rules_of(kept)
    now = regress.flatten(metrics, rules)
    made_by = provenance()
    if args.update:
        write_json(baseline, regress.baseline_document(now, cfg.name, metrics, cfg, rules, made_by))
        print(f"baseline written: {baseline} ({len(now)} metrics)")
        return 0
    moved = differences(stored.get("made_by") or {}, made_by)
    if moved:
        print(f"this machine differs from the one that made {baseline} (numbers may move within "
              "the tolerances):\n  " + "\n  ".join(moved))
    verdicts = regress.compare(stored["metrics"], now, rules)
    print(regress.table(verdicts, only_changes=not args.all))
    bad = [v for v in verdicts if v.verdict in ("REGRESSION", "missing")]
    print(f"{len(verdicts)} metrics: {len(bad)} regressed or missing, "
          f"{sum(v.verdict == 'better' for v in verdicts)} better")
    return 1 if bad else 0


@_need("bench")
def cmd_compare(args) -> int:
    from simbench.bench.compare import compare, load_run, report
    from simbench.io import write_json

    result = compare(load_run(Path(args.run)), args.a, args.b, args.assessor)
    print(report(result))
    if args.json:
        write_json(Path(args.json), result)
    return 0


@_need("render")
def cmd_demo(args) -> int:
    import time

    from simbench.bench.experiments.demo import run_demo

    from simbench.bench.chain.pipeline import Chain
    from simbench.bench.config import DemoConfig, load_demo

    cfg = load_demo(args.config) if args.config else DemoConfig()
    out = _writable_dir(args.out)
    start = time.perf_counter()
    metrics = run_demo(out, cfg.seed if args.seed is None else args.seed, cfg.resolution,
                       Chain.of(cfg), cfg.frame_times_s, cfg.assessors, cfg.costs.model_dump(),
                       preset=cfg.preset, heave_estimators=cfg.heave_estimators)
    print(f"Preset {metrics['preset']}, layout {metrics['layout']}; R_h from "
          f"{cfg.heave_estimators[0]}")
    for f in metrics["frames"]:
        others = "".join(f"; {name} {100 * r:.2f}" for name, r in
                         list(f["heave_range_est_by"].items())[1:])
        print(f"t = {f['t_s']:g} s: R_h {100 * f['heave_range_est']:.2f} cm (true "
              f"{100 * f['heave_range_true']:.2f}, wave band {100 * f['heave_range_true_band']:.2f}"
              f"{others}), "
              f"D_change {100 * f['draft_change_est']:.2f} cm (true keel-corner drop "
              f"{100 * f['draft_change_true']:.2f}; Eq. 11 on true angles "
              f"{100 * f['draft_change_eq11_true_angles']:.2f})")
    print(f"Report: {out / 'report.md'} ({time.perf_counter() - start:.0f} s)")
    return 0


def cmd_verify(args) -> int:
    from simbench.bench.datasets.reader import verify

    problems = verify(args.dataset)
    for p in problems:
        print(p)
    print(f"{args.dataset}: {'OK' if not problems else f'{len(problems)} problem(s)'}")
    return 1 if problems else 0


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2), as every other bad input gets."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _number(kind, lo, hi, unit=""):
    """An argparse type: ``kind`` (int or float) in [lo, hi], finite; bool-looking or
    fractional whole numbers refused."""
    def parse(text: str):
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {'a whole number' if kind is int else 'a number'}"
                                             f" in [{lo}, {hi}]{unit}, got {text!r}") from None
        if not (lo <= v <= hi):  # also refuses NaN
            raise argparse.ArgumentTypeError(f"must be in [{lo}, {hi}]{unit}, got {text}")
        return v
    parse.__name__ = "value"
    return parse


SEED = _number(int, 0, MAX_SEED)
WORKERS = _number(int, 1, 256)


def _scheduler(text: str) -> str:
    import re

    if not re.fullmatch(r"(tcp|tls|ws|wss|ucx)://[A-Za-z0-9_.\-\[\]:]+:\d{1,5}", text):
        raise argparse.ArgumentTypeError(f"must be PROTOCOL://HOST:PORT of a Dask scheduler "
                                         f"(e.g. tcp://127.0.0.1:8786), got {text!r}")
    return text


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="simbench", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    rp = sub.add_parser("replicate-paper", help="recompute the paper's tables and figures")
    rp.add_argument("--out", required=True, help="output folder")
    rp.set_defaults(func=cmd_replicate)
    run = sub.add_parser("run", help="run an experiment file (experiments/*.toml)")
    run.add_argument("experiment")
    run.add_argument("--out", required=True)
    run.add_argument("--workers", type=WORKERS, default=None, help="local processes for sweeps")
    run.add_argument("--scheduler", type=_scheduler, default=None,
                     help="tcp://HOST:PORT of a Dask cluster (sweeps)")
    run.set_defaults(func=cmd_run)
    sim = sub.add_parser("simulate", help="hull + IMU run of a preset, in the EuRoC layout")
    sim.add_argument("--preset", required=True, help="pool, harbor (or pool-v2, harbor-v2, pool-v1, harbor-v1)")
    sim.add_argument("--duration", type=_number(float, 2.0, 3600.0, " s"), default=60.0,
                     help="seconds, 2 to 3600 (default 60)")
    sim.add_argument("--seed", type=SEED, default=0)
    sim.add_argument("--out", required=True)
    sim.set_defaults(func=cmd_simulate)
    gen = sub.add_parser("generate", help="a stereo + IMU + truth dataset in the EuRoC layout")
    gen.add_argument("--preset", required=True, help="pool, harbor (or pool-v2, harbor-v2, pool-v1, harbor-v1)")
    gen.add_argument("--duration", type=_number(float, 0.0, 3600.0, " s"), default=10.0,
                     help="seconds (default 10)")
    gen.add_argument("--fps", type=_number(float, 0.0, 90.0, " Hz"), default=10.0,
                     help="camera rate, Hz (default 10)")
    gen.add_argument("--seed", type=SEED, default=0)
    gen.add_argument("--layout", choices=("harbor", "pool", "fig11"), default=None,
                     help="obstacle layout (default: the preset's)")
    gen.add_argument("--resolution", type=_number(int, 32, 4096, " px"), nargs=2,
                     default=(848, 480), metavar=("W", "H"))
    gen.add_argument("--spp", type=_number(int, 1, 4096), default=4)
    from simbench.bench.datasets.formats import FORMAT

    gen.add_argument("--format", choices=FORMAT.names(), default="euroc",
                     help="euroc (default); or also rosbag2: a ROS 2 bag (MCAP) in OUT.rosbag2; "
                          "or also realsense: a RealSense recording OUT.db3")
    gen.add_argument("--restart", action="store_true", help="discard a partial build, start clean")
    gen.add_argument("--quiet", action="store_true", help="no progress bar")
    gen.add_argument("--out", required=True)
    gen.set_defaults(func=cmd_generate)
    proc = sub.add_parser("process", help="the chain on a recording (EuRoC folder or RealSense "
                                          "file), no truth")
    proc.add_argument("recording", help="a EuRoC-layout folder (mav0/cam0, cam1, imu0) or a "
                                        "RealSense recording (.db3 / .bag: IR pair and / or depth, "
                                        "accel, gyro)")
    proc.add_argument("--source", choices=("ir", "depth"), default=None,
                      help="what the chain starts from: ir (the IR pair through the matcher) or "
                           "depth (the camera's own z16 depth); default ir where the pair is "
                           "recorded, else depth")
    proc.add_argument("--height-m", type=_number(float, 0.0, 10.0, " m"), required=True,
                      help="left camera above the mean water level (m; the recording cannot know it)")
    proc.add_argument("--pitch-deg", type=_number(float, -89.0, 89.0, " deg"), required=True,
                      help="down-tilt of the optical axis (deg)")
    proc.add_argument("--matcher", default="multirow", help="registered matcher (default multirow)")
    proc.add_argument("--methods", nargs="+", default=["raw", "eq5", "exact"],
                      help="registered depth methods (default raw eq5 exact)")
    proc.add_argument("--out", required=True)
    proc.set_defaults(func=cmd_process)
    demo = sub.add_parser("demo", help="a preset (default harbor) end to end, with a report")
    demo.add_argument("--out", default="out/demo")
    demo.add_argument("--seed", type=SEED, default=None, help="overrides the config's seed (default 0)")
    demo.add_argument("--config", default=None,
                      help="a demo TOML: preset, seed, frame_times_s, resolution, matcher, "
                           "methods, assessors, heave_estimators (the first gives the chain's "
                           "R_h), [costs] (simbench.bench.config.DemoConfig)")
    demo.set_defaults(func=cmd_demo)
    reg = sub.add_parser("regress", help="rerun the regression suite, compare with the baseline")
    reg.add_argument("--experiment", default="experiments/regression.toml",
                     help="the regression experiment TOML (default: experiments/regression.toml)")
    reg.add_argument("--baseline", default=None,
                     help="baseline JSON (default: the experiment's `baseline`, else "
                          "baseline.json beside the experiment file)")
    reg.add_argument("--update", action="store_true", help="rewrite the baseline from this run")
    reg.add_argument("--allow-variant", action="store_true",
                     help="compare even if this machine renders with another variant than the baseline's")
    reg.add_argument("--all", action="store_true", help="print unchanged metrics too")
    reg.add_argument("--workers", type=WORKERS, default=None)
    reg.add_argument("--out", default=None, help="keep the run here (default: a temp folder)")
    reg.set_defaults(func=cmd_regress)
    cmp_ = sub.add_parser("compare", help="paired difference of two methods' verdicts in one run")
    cmp_.add_argument("run", help="a sweep or regression run folder (or its metrics.json)")
    cmp_.add_argument("a", help="method A (as named in the run; 'truth' is the true depth field)")
    cmp_.add_argument("b", help="method B")
    cmp_.add_argument("--assessor", default="top", help="the risk assessor (default top)")
    cmp_.add_argument("--json", default=None, help="also write the comparison here")
    cmp_.set_defaults(func=cmd_compare)
    ver = sub.add_parser("verify", help="check a dataset's files, hashes, headers and timestamps")
    ver.add_argument("dataset")
    ver.set_defaults(func=cmd_verify)
    cfg = sub.add_parser("config", help="inspect experiment configs")
    cfg_sub = cfg.add_subparsers(dest="config_command", required=True)
    show = cfg_sub.add_parser("show", help="print an experiment file fully resolved, or a "
                                           "kind's defaults")
    show.add_argument("experiment", help="a TOML file or an experiment kind")
    show.set_defaults(func=cmd_config_show)
    lst = sub.add_parser("list", help="experiment kinds and registered matchers, depth "
                                      "methods and heave estimators")
    lst.set_defaults(func=cmd_list)
    return p


def _check_variant_env() -> None:
    """An unknown SIMBENCH_VARIANT is refused before any work starts (not at the first render)."""
    import os

    from simbench.render.variant import VARIANTS

    name = os.environ.get("SIMBENCH_VARIANT")
    if name and name not in VARIANTS:
        raise ConfigError(f"SIMBENCH_VARIANT: must be one of {', '.join(VARIANTS)}, got {name!r}")


def _one_line_warning(message, category, filename, lineno, line=None) -> str:
    """Warnings as the CLI prints them: one line, no source location (SIMBENCH_DEBUG keeps
    Python's form)."""
    return f"simbench: warning: {message}\n"


def main(argv: list[str] | None = None) -> int:
    """The CLI: the command's exit code (warnings one line each while it runs)."""
    import warnings

    args = build_parser().parse_args(argv)
    python_form = warnings.formatwarning
    if not os.environ.get("SIMBENCH_DEBUG"):
        warnings.formatwarning = _one_line_warning
    try:
        return _run(args)
    finally:
        warnings.formatwarning = python_form


def _run(args) -> int:
    """``args.func(args)``, its failures turned into one line and an exit code."""
    try:
        _check_variant_env()
        return args.func(args)
    except UsageError as err:
        print(f"simbench: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    except ConfigError as err:
        print(f"simbench: error: {str(err).splitlines()[0]}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("simbench: interrupted", file=sys.stderr)
        return 130
    except Exception as err:  # a failed run: one line (the traceback on request), exit 1
        if os.environ.get("SIMBENCH_DEBUG"):
            raise
        first = (str(err).splitlines() or [""])[0]
        print(f"simbench: {args.command} failed: {type(err).__name__}: {first} (partial results "
              "stay where they were written; SIMBENCH_DEBUG=1 shows the traceback)", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
