"""Running independent sweep cases, each once, into ``OUT/cases/<hash>/`` (docs/DESIGN.md,
"File formats", "Seeds and determinism").

``run_cases(cases, "package.module:function", out_dir)`` calls the task as
``fn(config, case_dir) -> metrics`` for every case whose folder has no ``COMPLETE`` marker,
on a local process pool (default), in-process (``workers=1``) or on a Dask distributed
cluster (``scheduler="tcp://HOST:PORT"``). A case folder holds ``config.json``,
``metrics.json`` and whatever the task wrote, then ``COMPLETE``, written last; a folder
without it is partial and is cleared before its case reruns. Results come back in the order
of ``cases`` whatever finished first. Progress goes to ``OUT/events.jsonl`` (one JSON object
a line) and a tqdm bar on stderr; child stdout is never read.
"""

from __future__ import annotations

import copy
import hashlib
import json
import multiprocessing
import os
import shutil
import sys
import time
import traceback
from collections import Counter, deque
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Literal, Sequence

from tqdm import tqdm

from simbench.bench.registry import load_object
from simbench.errors import ConfigError

from simbench.io import atomic_write_text, write_json

COMPLETE = "COMPLETE"
CONFIG = "config.json"
METRICS = "metrics.json"
ERROR = "error.txt"
EVENTS = "events.jsonl"
STATUSES = ("done", "reused", "failed")
Status = Literal["done", "reused", "failed"]


def _canonical_json(obj, what: str) -> str:
    """Sorted keys, no whitespace, floats by repr; ConfigError if ``obj`` is not JSON."""
    try:
        return json.dumps(obj, sort_keys=True, separators=(",", ":"))
    except (TypeError, ValueError) as err:
        raise ConfigError(f"{what} must be JSON-serialisable: {err}") from None


def case_hash(config: dict) -> str:
    """16 hex chars of sha256 over the canonical JSON of ``config`` (a resolved case config).

    Key order does not matter; types do (``1`` and ``1.0`` are different configs).
    """
    return hashlib.sha256(_canonical_json(config, "case config").encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Case:
    """One sweep case.

    config: resolved, JSON-serialisable config; kept in its JSON form (tuples become lists),
        which is what the task receives and ``config.json`` holds. Treat it as read-only.
    label: human name for reports, e.g. ``"h=0.085 pitch=30"``.
    """

    config: dict
    label: str

    def __post_init__(self):
        if not isinstance(self.config, dict):
            raise ConfigError(f"case {self.label!r}: config must be a dict, got {type(self.config).__name__}")
        object.__setattr__(self, "config", json.loads(_canonical_json(self.config, "case config")))

    @property
    def hash(self) -> str:
        """``case_hash(config)``: the name of the case's folder under ``OUT/cases/``."""
        return case_hash(self.config)

    def __hash__(self) -> int:
        return hash((self.hash, self.label))


@dataclass(frozen=True)
class CaseResult:
    """What became of one case.

    hash / label: the case's; status: 'done' (ran now), 'reused' (COMPLETE from an earlier
    run) or 'failed'; metrics: the task's metrics as stored in metrics.json (None if failed);
    error: ``"Type: message"`` if failed, else None; seconds: wall time of the task (0 if reused).
    """

    hash: str
    label: str
    status: Status
    metrics: dict | None
    error: str | None
    seconds: float


def summarize(results: Sequence[CaseResult]) -> dict:
    """Number of results per status: ``{"done": n, "reused": n, "failed": n}``."""
    counts = Counter(r.status for r in results)
    return {s: counts[s] for s in STATUSES}


# --- the task, run in a worker -------------------------------------------------------------


@dataclass(frozen=True)
class _Outcome:
    """What a worker sends back: metrics (JSON form) or an error, and the task's seconds."""

    metrics: dict | None
    error: str | None
    seconds: float


def load_task(task: str) -> Callable[[dict, Path], dict]:
    """The function named by ``task``, an import path ``"package.module:function"``."""
    return load_object(task, "task")


def _error_text(err: BaseException) -> str:
    """``"Type: message"`` of an exception."""
    return f"{type(err).__name__}: {err}"


def _json_form(metrics) -> dict:
    """``metrics`` as metrics.json will give it back (so fresh and reused results are equal)."""
    if not isinstance(metrics, dict):
        raise TypeError(f"the task must return a dict of metrics, got {type(metrics).__name__}")
    return json.loads(json.dumps(metrics, sort_keys=True))


def _reset(case_dir: Path) -> None:
    """Remove whatever a killed or failed run left in ``case_dir``; leave it empty."""
    if case_dir.exists():
        shutil.rmtree(case_dir)
    case_dir.mkdir(parents=True)


def _write_case(task: str, config: dict, case_dir: Path) -> dict:
    """Clear ``case_dir``, write config.json, run the task, write metrics.json, then COMPLETE."""
    _reset(case_dir)
    write_json(case_dir / CONFIG, config)
    metrics = _json_form(load_task(task)(copy.deepcopy(config), case_dir))
    write_json(case_dir / METRICS, metrics)
    atomic_write_text(case_dir / COMPLETE, "")
    return metrics


def run_case(task: str, config: dict, case_dir: Path) -> _Outcome:
    """Run one case in its folder (what every executor calls); never raises for a task error.

    task: import path of the task; config: the case's JSON config; case_dir: its folder.
    A failure leaves the folder without COMPLETE and with the traceback in error.txt.
    """
    start = time.perf_counter()
    try:
        metrics = _write_case(task, config, Path(case_dir))
    except Exception as err:
        _note_traceback(Path(case_dir))
        return _Outcome(None, _error_text(err), time.perf_counter() - start)
    return _Outcome(metrics, None, time.perf_counter() - start)


def _note_traceback(case_dir: Path) -> None:
    """Write the exception being handled into ``case_dir/error.txt``, if the folder is usable."""
    try:
        atomic_write_text(case_dir / ERROR, traceback.format_exc())
    except OSError:
        pass


# --- executors -----------------------------------------------------------------------------


class _InProcess(Executor):
    """Runs each call at submit, in this process (``workers=1``: no pool, easy to debug)."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as err:
            future.set_exception(err)
        return future


PARENT_POLL_S = 0.25
"""How often (s) a pool worker checks that the process that started it is still alive."""


def watch_parent(parent_pid: int) -> None:
    """Pool-worker initializer: a daemon thread ends this worker at once (``os._exit``) when
    its parent is gone (the worker has been re-parented), so a kill -9 of a sweep leaves no
    worker behind, still writing into OUT; the multiprocessing resource tracker then sees its
    last client go and exits too."""
    import threading
    import time

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="simbench-parent-watch", daemon=True).start()


class _Pool(Executor):
    """A spawn-started process pool that replaces itself when a worker process dies.

    A dead worker (segfault, OOM kill) breaks the futures in flight with BrokenProcessPool;
    the next submit gets a fresh pool (``_Sweep.execute`` reruns the lost cases alone).
    """

    def __init__(self, workers: int):
        self._workers = workers
        self._pool = self._new()

    def _new(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(self._workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=watch_parent, initargs=(os.getpid(),))

    def submit(self, fn, /, *args, **kwargs) -> Future:
        try:
            return self._pool.submit(fn, *args, **kwargs)
        except BrokenProcessPool:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = self._new()
            return self._pool.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)


@dataclass(frozen=True)
class _Runner:
    """An executor and how many cases to keep in flight on it (``slots()``, asked each time)."""

    executor: Executor
    slots: Callable[[], int]


SCHEDULER_TIMEOUT_S = 10
"""How long (s) to try to reach a Dask scheduler before giving up."""


def _dask_client(scheduler: str):
    """A ``distributed.Client`` on ``scheduler``; ImportError naming the extra if Dask is missing."""
    try:
        from distributed import Client
    except ImportError as err:
        raise ImportError(f"scheduler={scheduler!r} needs Dask distributed: "
                          "pip install 'simbench[dask]'") from err
    try:
        return Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
    except (OSError, TimeoutError) as err:
        raise ConfigError(f"--scheduler: cannot reach {scheduler} within {SCHEDULER_TIMEOUT_S} s "
                          f"({type(err).__name__})") from None


@contextmanager
def _dask_runner(scheduler: str, workers: int | None) -> Iterator[_Runner]:
    """Cases on a Dask cluster: as many in flight as it has threads (at most ``workers``)."""
    with _dask_client(scheduler) as client:
        def slots() -> int:
            threads = sum(client.nthreads().values())
            return max(1, min(threads, workers) if workers else threads)

        executor = client.get_executor(pure=False)
        try:
            yield _Runner(executor, slots)
        finally:
            executor.shutdown(wait=False)


@contextmanager
def _local_runner(workers: int, n_cases: int) -> Iterator[_Runner]:
    """Cases in this process (``workers == 1``) or on a pool of ``min(workers, n_cases)``."""
    if workers == 1:
        yield _Runner(_InProcess(), lambda: 1)
        return
    n = min(workers, n_cases)
    pool = _Pool(n)
    try:
        yield _Runner(pool, lambda: n)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _check_workers(workers) -> None:
    """ConfigError unless ``workers`` is None or a whole number >= 1."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ConfigError(f"workers must be a whole number >= 1, got {workers!r}")


def _runner(workers: int | None, scheduler: str | None, n_cases: int):
    """The executor context for ``run_cases`` arguments (see there)."""
    if scheduler is not None:
        return _dask_runner(scheduler, workers)
    return _local_runner(workers or os.cpu_count() or 1, n_cases)


# --- events and progress -------------------------------------------------------------------


@dataclass(frozen=True)
class _EventLog:
    """Appends one JSON object a line to ``path`` (``OUT/events.jsonl``)."""

    path: Path

    def write(self, event: str, case: Case | None = None, **fields) -> None:
        """event: 'sweep', 'started', 'finished', 'failed', 'reused' or 'retry' (its worker
        process died; it runs again alone); case: whose it is; fields: more to record."""
        record = {"event": event, "time_unix_s": round(time.time(), 6)}
        if case is not None:
            record |= {"hash": case.hash, "label": case.label}
        with self.path.open("a", encoding="utf-8") as f:
            f.write(json.dumps(record | fields, sort_keys=True) + "\n")


def _postfix(results: dict[str, CaseResult], running: int) -> str:
    """``"done=3 reused=1 running=2 failed=0"`` for the progress bar."""
    n = summarize(list(results.values()))
    return f"done={n['done']} reused={n['reused']} running={running} failed={n['failed']}"


# --- the sweep -----------------------------------------------------------------------------


def _check_unique(cases: Sequence[Case]) -> None:
    """ConfigError if two cases share a config (they would share a folder)."""
    seen: dict[str, str] = {}
    for case in cases:
        if case.hash in seen:
            raise ConfigError(f"cases {seen[case.hash]!r} and {case.label!r} have the same config "
                              f"(hash {case.hash}); a sweep runs each config once")
        seen[case.hash] = case.label


def _reused(case: Case, case_dir: Path) -> CaseResult | None:
    """The stored result of a case whose folder is COMPLETE, else None (it must run)."""
    if not (case_dir / COMPLETE).is_file():
        return None
    try:
        metrics = json.loads((case_dir / METRICS).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return CaseResult(case.hash, case.label, "reused", metrics, None, 0.0)


def _result(case: Case, future: Future, started: float) -> CaseResult:
    """The CaseResult of a finished future (a lost worker counts as the case failing)."""
    try:
        out = future.result()
    except Exception as err:
        out = _Outcome(None, _error_text(err), time.perf_counter() - started)
    status = "failed" if out.error is not None else "done"
    return CaseResult(case.hash, case.label, status, out.metrics, out.error, out.seconds)


@dataclass(frozen=True)
class _Sweep:
    """The state of one ``run_cases`` call: where it writes, what it reports, what is known."""

    task: str
    out: Path
    log: _EventLog
    bar: tqdm
    results: dict[str, CaseResult]

    def case_dir(self, case: Case) -> Path:
        return self.out / "cases" / case.hash

    def record(self, case: Case, result: CaseResult, running: int) -> None:
        """Keep ``result``, log its event, report a failure on stderr, advance the bar."""
        self.results[case.hash] = result
        if result.status == "failed":
            self.log.write("failed", case, error=result.error, seconds=result.seconds)
            tqdm.write(f"case {case.hash} ({case.label}) failed: {result.error}", file=sys.stderr)
        elif result.status == "done":
            self.log.write("finished", case, seconds=result.seconds)
        else:
            self.log.write("reused", case)
        self.bar.set_postfix_str(_postfix(self.results, running), refresh=False)
        self.bar.update(1)

    def start(self, case: Case, executor: Executor, flights: dict) -> None:
        """Log the case as started and hand it to ``executor``."""
        self.log.write("started", case)
        self.bar.set_postfix_str(_postfix(self.results, len(flights) + 1))
        future = executor.submit(run_case, self.task, case.config, self.case_dir(case))
        flights[future] = (case, time.perf_counter())

    def execute(self, todo: Sequence[Case], runner: _Runner) -> None:
        """Run ``todo`` keeping ``runner.slots()`` cases in flight; record each as it ends.

        The cases in flight when a pool worker process died are run again one at a time, so
        the death is pinned on the case that causes it and the others still finish.
        """
        lost = self._run(todo, runner.executor, runner.slots, retry=True)
        self._run(lost, runner.executor, lambda: 1, retry=False)

    def _run(self, todo: Sequence[Case], executor: Executor, slots: Callable[[], int],
             retry: bool) -> list[Case]:
        """Run ``todo`` with ``slots()`` in flight; the cases lost to a dead worker if ``retry``."""
        queue, flights, lost = deque(todo), {}, []
        while queue or flights:
            for _ in range(max(0, slots() - len(flights))):
                if queue:
                    self.start(queue.popleft(), executor, flights)
            finished, _ = wait(flights, return_when=FIRST_COMPLETED)
            for future in finished:
                case, started = flights.pop(future)
                result = _result(case, future, started)
                if retry and isinstance(future.exception(), BrokenProcessPool):
                    self.log.write("retry", case, error=result.error)
                    lost.append(case)
                else:
                    self.record(case, result, len(flights))
        return lost


def run_cases(cases: Sequence[Case], task: str, out_dir: Path | str, workers: int | None = None,
              scheduler: str | None = None, progress: bool = True) -> list[CaseResult]:
    """Run every case not already COMPLETE in ``out_dir/cases/<hash>/``; results in case order.

    cases: the sweep, each config distinct; task: ``"package.module:function"``, called as
        ``fn(config: dict, case_dir: Path) -> dict`` of JSON-serialisable metrics (importable
        in the workers too); out_dir: the experiment folder (``OUT``);
    workers: local processes (default ``os.cpu_count()``; 1 runs in this process, no pool);
        with a scheduler, the most cases in flight (default: the cluster's thread count);
    scheduler: ``"tcp://HOST:PORT"`` of a running Dask distributed scheduler whose workers
        share ``out_dir``'s file system; progress: show a tqdm bar on stderr (if a TTY).
    A failing case is reported on stderr and returned as 'failed'; the others go on. Events
    (sweep, started, finished, failed, reused, retry) are appended to ``out_dir/events.jsonl``.
    """
    cases = list(cases)
    _check_unique(cases)
    _check_workers(workers)
    load_task(task)
    out = Path(out_dir)
    (out / "cases").mkdir(parents=True, exist_ok=True)
    with tqdm(total=len(cases), unit="case", file=sys.stderr, disable=None if progress else True) as bar:
        sweep = _Sweep(task, out, _EventLog(out / EVENTS), bar, {})
        sweep.log.write("sweep", task=task, cases=len(cases))
        todo = [c for c in cases if not _reuse(sweep, c)]
        if todo:
            with _runner(workers, scheduler, len(todo)) as runner:
                sweep.execute(todo, runner)
    return [sweep.results[c.hash] for c in cases]


def _reuse(sweep: _Sweep, case: Case) -> bool:
    """Record ``case`` as reused if its folder is COMPLETE; whether it was."""
    result = _reused(case, sweep.case_dir(case))
    if result is not None:
        sweep.record(case, result, 0)
    return result is not None
