"""Writing results without ever leaving a half-written file: temp file + rename."""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from pathlib import Path
from typing import Iterable, Sequence


def _umask() -> int:
    """The process's umask, read without changing it where the OS tells (Linux), else by the
    set-and-restore idiom."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except OSError:
        pass
    old = os.umask(0o022)
    os.umask(old)
    return old


def file_mode() -> int:
    """Mode of a new regular file under the current umask (0o666 & ~umask): what ``open``
    would give. mkstemp creates 0o600 files; every output gets this mode before its rename."""
    return 0o666 & ~_umask()


def publish(tmp: Path | str, path: Path | str) -> Path:
    """Give the finished temp file ``tmp`` the umask's mode and rename it to ``path``."""
    os.chmod(tmp, file_mode())
    os.replace(tmp, path)
    return Path(path)


class OutputLocked(Exception):
    """Another live process holds the lock on an output (its pid and command in the message)."""


_HELD_LOCKS: dict[str, int] = {}


def hold_lock(path: Path | str, what: str) -> Path:
    """Take the exclusive lock file ``path`` for ``what`` (e.g. "--out: out/sweep") and hold it
    until this process exits, however it exits: the kernel drops a flock when its holder dies,
    so a lock left by a killed run is simply free again (its file stays, with the dead pid).
    OutputLocked, naming the holder, if a live process holds it. Taking it twice in one
    process is a no-op."""
    import fcntl
    import sys

    path = Path(path)
    key = str(path.resolve())
    if key in _HELD_LOCKS:
        return path
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        holder = os.pread(fd, 400, 0).decode("utf-8", "replace").strip() or "another process"
        os.close(fd)
        raise OutputLocked(f"{what} is being written by {holder}; wait for it to finish or "
                           "choose another output") from None
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"pid {os.getpid()} ({' '.join(os.path.basename(a) for a in sys.argv[:2])})\n"
              .encode(), 0)
    _HELD_LOCKS[key] = fd
    return path


class AtomicFile:
    """A file written piece by piece that appears at ``path`` only when complete: writes go
    to a temp file in the same folder; ``commit`` fsyncs and renames it into place,
    ``abort`` (or leaving a ``with`` block by an exception) removes it. Text is UTF-8."""

    def __init__(self, path: Path | str):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, self._tmp = tempfile.mkstemp(dir=self.path.parent, prefix=f".{self.path.name}.",
                                         suffix=".tmp")
        self._f = os.fdopen(fd, "wb")

    def write(self, data: bytes | str) -> None:
        self._f.write(data.encode("utf-8") if isinstance(data, str) else data)

    def commit(self) -> Path:
        self._f.flush()
        os.fsync(self._f.fileno())
        self._f.close()
        return publish(self._tmp, self.path)

    def abort(self) -> None:
        if not self._f.closed:
            self._f.close()
        Path(self._tmp).unlink(missing_ok=True)

    def __enter__(self) -> "AtomicFile":
        return self

    def __exit__(self, kind, *_) -> None:
        if kind is not None:
            self.abort()


def atomic_write_bytes(path: Path | str, data: bytes) -> Path:
    """Write ``data`` to ``path`` via a temp file in the same folder and an atomic rename."""
    with AtomicFile(path) as f:
        f.write(data)
        return f.commit()


def atomic_write_text(path: Path | str, text: str) -> Path:
    return atomic_write_bytes(path, text.encode("utf-8"))


def write_json(path: Path | str, obj) -> Path:
    """Deterministic JSON (sorted keys, fixed float repr) written atomically."""
    return atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=True, allow_nan=True) + "\n")


def csv_text(header: Sequence[str], rows: Iterable[Sequence]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def markdown_table(header: Sequence[str], rows: Iterable[Sequence], caption: str = "") -> str:
    lines = ["| " + " | ".join(map(str, header)) + " |",
             "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(map(str, r)) + " |" for r in rows]
    return (f"{caption}\n\n" if caption else "") + "\n".join(lines) + "\n"


def percent(v, digits: int = 2) -> float | str:
    """A fraction as a table cell in percent, rounded to ``digits``; '' for None or NaN."""
    if v is None or v != v:
        return ""
    return round(100.0 * float(v), digits)


def write_table(out_dir: Path | str, name: str, header: Sequence[str], rows: Sequence[Sequence],
                caption: str = "") -> tuple[Path, Path]:
    """``tables/<name>.csv`` and ``tables/<name>.md`` (the caption goes in the Markdown)."""
    out = Path(out_dir) / "tables"
    rows = [list(r) for r in rows]
    return (atomic_write_text(out / f"{name}.csv", csv_text(header, rows)),
            atomic_write_text(out / f"{name}.md", markdown_table(header, rows, caption)))


def save_figure(fig, path: Path | str, dpi: int = 120) -> Path:
    """Save a matplotlib figure as PNG atomically (deterministic metadata) and close it."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None}, bbox_inches="tight")
    plt.close(fig)
    return atomic_write_bytes(path, buf.getvalue())


def write_report(out_dir: Path | str, head: Sequence[str]) -> Path:
    """``report.md``: the ``head`` paragraphs, then every ``tables/*.md`` and every
    ``figures/*.png`` under ``out_dir`` (sub-folders included), in path order."""
    out = Path(out_dir)
    parts = list(head)
    parts += [p.read_text() for p in sorted(out.glob("**/tables/*.md"))]
    parts += [f"![{p.stem}]({p.relative_to(out).as_posix()})\n" for p in sorted(out.glob("**/figures/*.png"))]
    return atomic_write_text(out / "report.md", "\n".join(parts))


def file_stem(name: str) -> str:
    """``name`` (e.g. a plug-in's ``"package.module:function"``) made safe as a file name."""
    import re

    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)
