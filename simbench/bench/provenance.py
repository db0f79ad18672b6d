"""What produced a set of numbers: the software stack and the CPU facts that change last bits.

A regression baseline records both (``simbench regress --update``); ``simbench regress``
prints where the machine it runs on differs before its table, so a moved metric can be
told from a new CPU or a new library. The CPU facts are the code paths the libraries chose
here (simbench.cpu_paths lists the switches): Dr.Jit's LLVM target and vector width,
OpenCV's dispatch line and Intel IPP's path, NumPy's active SIMD targets, OpenBLAS's core,
numba's target CPU; plus the CPU's model and its widest vector ISA.
"""

from __future__ import annotations

import ctypes
import glob
import os
import platform
from importlib import metadata

from simbench.cpu_paths import SWITCHES, cpu_info

STACK = ("simbench", "numpy", "scipy", "mitsuba", "drjit", "karellen-llvm-core", "mujoco",
         "opencv-python-headless", "numba", "llvmlite", "capytaine", "trimesh", "OpenEXR")
"""The distributions whose versions change simbench's numbers."""


def stack() -> dict[str, str]:
    """{distribution: version} of STACK ('' where not installed)."""
    out = {}
    for name in STACK:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = ""
    return out


def _widest_isa(flags: set[str]) -> str:
    for isa in ("avx512f", "avx2", "avx", "sse4_2"):
        if isa in flags:
            return isa
    return platform.machine()


def _opencv() -> dict:
    try:
        import cv2
    except ImportError:
        return {}
    return {"opencv_dispatch": cv2.getCPUFeaturesLine(),
            "opencv_ipp": cv2.ipp.getIppVersion() if cv2.ipp.useIPP() else "disabled"}


def _numpy() -> dict:
    import numpy as np
    # where numpy.show_runtime() reads them (NumPy has no other public accessor)
    from numpy._core._multiarray_umath import __cpu_baseline__, __cpu_dispatch__, __cpu_features__

    active = [t for t in __cpu_dispatch__ if __cpu_features__.get(t)]
    out = {"numpy_simd": " ".join(__cpu_baseline__ + active)}
    libs = glob.glob(os.path.join(os.path.dirname(np.__file__), os.pardir, "numpy.libs",
                                  "libscipy_openblas*.so"))
    for path in libs:
        try:
            lib = ctypes.CDLL(path)
            for sym in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename"):
                if hasattr(lib, sym):
                    fn = getattr(lib, sym)
                    fn.restype = ctypes.c_char_p
                    out["openblas_core"] = fn().decode()
                    break
        except OSError:
            continue
    return out


def _numba() -> dict:
    try:
        import llvmlite.binding as llvm
        from numba.core import config
    except ImportError:
        return {}
    return {"numba_cpu": config.CPU_NAME or llvm.get_host_cpu_name()}


def _drjit() -> dict:
    try:
        from simbench.render.variant import llvm_target, mitsuba

        mitsuba()
    except ImportError:
        return {}
    target = llvm_target()
    if not target:
        return {}
    return {"drjit_llvm_cpu": target["cpu"], "drjit_vector_width": target["vector_width"]}


def machine() -> dict:
    """The CPU facts of this process: model, widest ISA and each library's chosen path, and
    the code-path switches set in the environment ({name: value}, only those set)."""
    model, flags = cpu_info()
    out = {"cpu": model or platform.processor(), "isa": _widest_isa(flags or set())}
    out.update(_drjit())
    out.update(_opencv())
    out.update(_numpy())
    out.update(_numba())
    out["switches"] = {k: os.environ[k] for k in SWITCHES if os.environ.get(k)}
    return out


def provenance() -> dict:
    """{'stack': stack(), 'machine': machine()}: what a baseline records."""
    return {"stack": stack(), "machine": machine()}


def differences(recorded: dict, now: dict) -> list[str]:
    """One line per fact that differs between two provenance() documents
    (``section.key: recorded -> now``); facts missing on one side show as '-'."""
    lines = []
    for section in ("stack", "machine"):
        a, b = recorded.get(section) or {}, now.get(section) or {}
        for key in sorted(set(a) | set(b)):
            if a.get(key) != b.get(key):
                lines.append(f"{section}.{key}: {a.get(key, '-')} -> {b.get(key, '-')}")
    return lines
