"""A guard that taints the simulator's truth and fails if it reaches a non-oracle algorithm.

``install(monkeypatch)`` marks as truth, wherever the bench gets it from:
- the hull's true motion: every array of ``SimRun.trajectory`` but its time stamps (the IMU
  streams are sampled from it before, so they stay clean) and ``SimRun.camera_pose``;
- every rendered frame's per-pixel truth (``PixelTruth`` arrays) and the water surface the
  renderer and the truth were given.
Marked arrays are a ``Tainted`` ndarray subclass, which NumPy keeps through ufuncs and
slicing (not through ``np.asarray``, so the guard also remembers the buffers and the true
camera poses themselves). Every algorithm the bench resolves from the registry (matchers,
depth methods, heave estimators) is wrapped: it raises ``OracleLeak`` if an argument, or an
array on a rig / camera it was given, is marked or is a view of a truth buffer, if a rig it
gets sits at a true camera pose (centre within 1 nm, rotation within 1e-9), or if it gets a
non-None ``surface``. Only ``pipeline.oracle_depth`` (the method named ``exact+true_pose``)
and ``pipeline.oracle_assessments`` (``truth`` through the risk assessors) may.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np


class Tainted(np.ndarray):
    """An array derived from the simulator's truth."""


class OracleLeak(AssertionError):
    """Truth reached an algorithm that is not named as an oracle."""


def taint(x):
    """``x`` (an array) marked as truth; other values unchanged."""
    return np.asarray(x).view(Tainted) if isinstance(x, np.ndarray) else x


def _arrays(value, depth: int = 0):
    """The arrays in ``value`` and, two levels down, in the fields of objects and containers
    (a rig's cameras' centres and rotations)."""
    if isinstance(value, np.ndarray):
        yield value
    elif depth < 3:
        if isinstance(value, (list, tuple)):
            items = value
        elif isinstance(value, dict):
            items = value.values()
        elif dataclasses.is_dataclass(value) and not isinstance(value, type):
            items = [getattr(value, f.name) for f in dataclasses.fields(value)]
        else:
            items = list(getattr(value, "__dict__", {}).values())
        for item in items:
            yield from _arrays(item, depth + 1)


class Guard:
    """The installed guard: ``calls`` counts the checked algorithm calls per stage field."""

    def __init__(self):
        self.calls: dict[str, int] = {}
        self.oracle_depth = 0  # > 0 while pipeline.oracle_depth runs
        self.buffers: list[np.ndarray] = []  # truth arrays (their memory)
        self.poses: list[tuple[np.ndarray, np.ndarray]] = []  # true (centre, rotation), W

    def mark(self, x):
        """``x`` tainted, its buffer remembered."""
        x = taint(x)
        if isinstance(x, np.ndarray):
            self.buffers.append(x)
        return x

    def _at_true_pose(self, value) -> bool:
        cam = getattr(value, "left", None)
        c, r = getattr(cam, "center", None), getattr(cam, "rotation", None)
        if c is None or r is None:
            return False
        return any(np.allclose(c, pc, rtol=0, atol=1e-9) and np.allclose(r, pr, rtol=0, atol=1e-9)
                   for pc, pr in self.poses)

    def _is_truth(self, a: np.ndarray) -> bool:
        return isinstance(a, Tainted) or any(np.may_share_memory(a, b) for b in self.buffers)

    def check(self, field: str, name: str, args, kwargs) -> None:
        self.calls[field] = self.calls.get(field, 0) + 1
        if self.oracle_depth:
            return
        if kwargs.get("surface") is not None:
            raise OracleLeak(f"{field} {name!r} was given a water surface")
        for value in (*args, *kwargs.values()):
            if self._at_true_pose(value):
                raise OracleLeak(f"{field} {name!r} was given the simulator's true camera pose")
            if any(self._is_truth(a) for a in _arrays(value)):
                raise OracleLeak(f"{field} {name!r} was given the simulator's truth "
                                 f"({type(value).__name__})")


def install(monkeypatch) -> Guard:
    """Taint the truth sources and wrap the registry's algorithms (see the module docstring)."""
    from simbench.bench import registry
    from simbench.bench.chain import frames, pipeline
    from simbench.bench.motion.simulate import SimRun

    guard = Guard()
    init = SimRun.__init__

    def tainted_init(self, *args, **kwargs):
        init(self, *args, **kwargs)
        tr = self.trajectory
        clean = {"t"}
        changes = {f.name: guard.mark(getattr(tr, f.name)) for f in dataclasses.fields(tr)
                   if f.name not in clean}
        object.__setattr__(self, "trajectory", dataclasses.replace(tr, **changes))

    monkeypatch.setattr(SimRun, "__init__", tainted_init)
    camera_pose = SimRun.camera_pose

    def true_pose(self, t):
        c, r = camera_pose(self, t)
        guard.poses.append((np.array(c, dtype=float), np.array(r, dtype=float)))
        return guard.mark(c), guard.mark(r)

    monkeypatch.setattr(SimRun, "camera_pose", true_pose)

    render = frames.render_stereo

    def tainted_render(*args, **kwargs):
        frame = render(*args, **kwargs)
        truth = frame.truth
        marked = {f.name: guard.mark(getattr(truth, f.name)) for f in dataclasses.fields(truth)}
        return dataclasses.replace(frame, truth=dataclasses.replace(truth, **marked))

    monkeypatch.setattr(frames, "render_stereo", tainted_render)

    load = registry.load_object

    def guarded_load(target: str, field: str = "target"):
        obj = load(target, field)
        if not callable(obj) or field not in {s.field for s in registry.STAGES}:
            return obj

        @functools.wraps(obj)
        def guarded(*args, **kwargs):
            guard.check(field, target, args, kwargs)
            return obj(*args, **kwargs)

        return guarded

    monkeypatch.setattr(registry, "load_object", guarded_load)
    for name in ORACLES:
        oracle = getattr(pipeline, name)

        def marked_oracle(*args, _oracle=oracle, **kwargs):
            guard.oracle_depth += 1
            try:
                return _oracle(*args, **kwargs)
            finally:
                guard.oracle_depth -= 1

        for module in _importers(name, oracle):
            monkeypatch.setattr(module, name, marked_oracle)
    return guard


ORACLES = ("oracle_depth", "oracle_assessments")
"""The bench's named oracles: ``exact+true_pose`` and the true depth field through the
assessors (``truth``); only these may hand truth to a registered algorithm."""


def _importers(name: str, obj) -> list:
    """The loaded simbench modules that hold ``obj`` under ``name``."""
    import sys

    return [m for key, m in list(sys.modules.items())
            if key.startswith("simbench") and getattr(m, name, None) is obj]
