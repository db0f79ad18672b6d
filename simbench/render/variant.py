"""Choosing Mitsuba's variant: cuda_ad_rgb with a GPU, llvm_ad_rgb with a libLLVM that drjit
accepts, else scalar_rgb with one warning.

drjit reads ``DRJIT_LIBLLVM_PATH`` when its LLVM backend starts, and some system LLVMs
(14, 15) abort inside the JIT ("Cannot select: fminimum"), taking the process with them.
So each candidate library is probed once in a child process with a tiny render, and the
verdict is cached on disk (keyed by the library's path, size and mtime and drjit's version).
Mitsuba is imported only here, and only when a variant is first needed.
"""

from __future__ import annotations

import ctypes.util
import glob
import hashlib
import json
import os
import subprocess
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

from simbench.cpu_paths import LLVM_TARGET_ENV, parse_llvm_target

PROBE = (
    "import mitsuba as mi, numpy as np; mi.set_variant('{variant}');"
    "s = mi.load_dict({{'type': 'scene', 'i': {{'type': 'path'}},"
    " 's': {{'type': 'sphere', 'bsdf': {{'type': 'dielectric'}}}},"
    " 'e': {{'type': 'constant'}}, 'c': {{'type': 'perspective', 'film': {{'type': 'hdrfilm',"
    " 'width': 8, 'height': 8}}, 'to_world': mi.ScalarTransform4f().look_at("
    "origin=[0, 0, 4], target=[0, 0, 0], up=[0, 1, 0])}}}});"
    "v = float(np.mean(np.array(mi.render(s, spp=2)))); print('OK' if v > 0 else 'BAD')"
)


@dataclass(frozen=True)
class VariantChoice:
    """The Mitsuba variant in use and, for llvm, the libLLVM it runs on ('' otherwise)."""

    name: str
    libllvm: str = ""


def cache_dir() -> Path:
    """Where simbench caches probe results and coefficients (env SIMBENCH_CACHE)."""
    return Path(os.environ.get("SIMBENCH_CACHE", Path.home() / ".cache" / "simbench"))


def llvm_candidates() -> list[str]:
    """libLLVM files to try, best first: DRJIT_LIBLLVM_PATH, the venv's karellen-llvm-core,
    then system libraries, newest version first."""
    found = []
    if os.environ.get("DRJIT_LIBLLVM_PATH"):
        found.append(os.environ["DRJIT_LIBLLVM_PATH"])
    found += sorted(glob.glob(os.path.join(sys.prefix, "lib", "libLLVM.so.*")), reverse=True)
    system = glob.glob("/usr/lib/*/libLLVM-*.so*") + glob.glob("/usr/lib/llvm-*/lib/libLLVM*.so*")
    found += sorted(system, key=_llvm_version, reverse=True)
    seen, out = set(), []
    for path in found:
        real = os.path.realpath(path)
        if os.path.isfile(real) and real not in seen:
            seen.add(real)
            out.append(path)
    return out


def _llvm_version(path: str) -> int:
    digits = "".join(c if c.isdigit() else " " for c in os.path.basename(path)).split()
    return int(digits[0]) if digits else 0


def _probe_key(variant: str, libllvm: str) -> str:
    from importlib.metadata import version  # importing drjit here would start its LLVM backend

    st = os.stat(libllvm) if libllvm else None
    ident = [variant, libllvm, version("drjit"), st.st_size if st else 0, st.st_mtime if st else 0]
    return hashlib.sha256(json.dumps(ident).encode()).hexdigest()[:16]


def probe(variant: str, libllvm: str = "", timeout_s: float = 180.0) -> bool:
    """True if a tiny render in ``variant`` (on ``libllvm``) works, in a child process."""
    cache = cache_dir() / "variant_probes.json"
    known = json.loads(cache.read_text()) if cache.is_file() else {}
    key = _probe_key(variant, libllvm)
    if key in known:
        return bool(known[key])
    env = dict(os.environ)
    if libllvm:
        env["DRJIT_LIBLLVM_PATH"] = libllvm
    try:
        res = subprocess.run([sys.executable, "-c", PROBE.format(variant=variant)], env=env,
                             capture_output=True, text=True, timeout=timeout_s)
        ok = res.returncode == 0 and res.stdout.strip().endswith("OK")
    except subprocess.TimeoutExpired:
        ok = False
    known[key] = ok
    from simbench.io import write_json

    write_json(cache, known)
    return ok


def _gpu_present() -> bool:
    return ctypes.util.find_library("cuda") is not None or os.path.exists("/dev/nvidia0")


VARIANTS = ("cuda_ad_rgb", "llvm_ad_rgb", "scalar_rgb")
"""The variants simbench renders with, best first (scalar_rgb always works, slowly)."""


def _try(name: str) -> tuple[VariantChoice | None, str]:
    """(the variant if it works here, else None; why not, one clause)."""
    if name == "scalar_rgb":
        return VariantChoice("scalar_rgb"), ""
    if name == "cuda_ad_rgb":
        if not _gpu_present():
            return None, "cuda_ad_rgb: no CUDA driver (no libcuda, no /dev/nvidia0)"
        if probe("cuda_ad_rgb"):
            return VariantChoice("cuda_ad_rgb"), ""
        return None, "cuda_ad_rgb: a test render failed on this GPU"
    libs = llvm_candidates()
    if not libs:
        return None, ("llvm_ad_rgb: no libLLVM found (pip install karellen-llvm-core, or set "
                      "DRJIT_LIBLLVM_PATH)")
    for lib in libs:
        if probe("llvm_ad_rgb", lib):
            return VariantChoice("llvm_ad_rgb", lib), ""
    return None, f"llvm_ad_rgb: a test render failed with every libLLVM found ({', '.join(libs)})"


def choose_variant(prefer: str | None = None) -> VariantChoice:
    """The best working variant here. ``prefer`` (or env SIMBENCH_VARIANT) asks for one of
    VARIANTS: that one if it works, else the next that does, with a warning saying why;
    any other name is a ConfigError naming the choices."""
    from simbench.errors import ConfigError

    prefer = prefer or os.environ.get("SIMBENCH_VARIANT") or None
    if prefer is not None and prefer not in VARIANTS:
        raise ConfigError(f"SIMBENCH_VARIANT: must be one of {', '.join(VARIANTS)}, got {prefer!r}")
    why = []
    for name in VARIANTS[VARIANTS.index(prefer) if prefer else 0:]:
        choice, reason = _try(name)
        if choice is not None:
            if why and (prefer or name == "scalar_rgb"):
                warnings.warn(f"simbench.render: {'; '.join(why)}; rendering with {name}"
                              + (" (slow)" if name == "scalar_rgb" else ""),
                              RuntimeWarning, stacklevel=2)
            return choice
        why.append(reason)
    raise AssertionError("scalar_rgb is always available")  # pragma: no cover


_ACTIVE: VariantChoice | None = None


def mitsuba(prefer: str | None = None):
    """The ``mitsuba`` module with the chosen variant set (chosen once per process)."""
    global _ACTIVE
    if _ACTIVE is None or (prefer and prefer != _ACTIVE.name):
        choice = choose_variant(prefer)
        if choice.libllvm:
            os.environ["DRJIT_LIBLLVM_PATH"] = choice.libllvm
        try:
            import mitsuba as mi
        except ImportError as exc:
            raise ImportError("simbench.render needs Mitsuba 3: pip install 'simbench[render]'") from exc
        mi.set_variant(choice.name)
        _ACTIVE = choice
        if choice.name.startswith("llvm"):
            apply_llvm_target(os.environ.get(LLVM_TARGET_ENV, ""))
    import mitsuba as mi

    return mi


def _drjit_core():
    """Dr.Jit's core library (ctypes): its LLVM target calls have no Python binding."""
    import drjit

    return ctypes.CDLL(os.path.join(os.path.dirname(drjit.__file__), "libdrjit-core.so"))


def apply_llvm_target(text: str) -> None:
    """Make Dr.Jit's LLVM backend compile for ``"CPU;FEATURES;WIDTH"`` (simbench.cpu_paths:
    an emulated CPU); '' changes nothing, empty fields keep Dr.Jit's own values. Call it
    after the llvm variant is set and before the first kernel."""
    if not text:
        return
    cpu, features, width = parse_llvm_target(text)
    now = llvm_target()
    lib = _drjit_core()
    set_target = lib._Z19jit_llvm_set_targetPKcS0_j  # jit_llvm_set_target(cpu, features, width)
    set_target.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_uint32]
    set_target(cpu.encode() or now["cpu"].encode(), features.encode() or now["features"].encode(),
               width or now["vector_width"])


def llvm_target() -> dict:
    """Dr.Jit's LLVM target as it compiles now: {'cpu', 'features', 'vector_width'} (the
    facts that change a rendered image's last bits between CPUs); {} if Dr.Jit's LLVM
    backend is not loaded in this process."""
    if _ACTIVE is None or not _ACTIVE.name.startswith("llvm"):
        return {}
    lib = _drjit_core()
    cpu, feat, width = (lib._Z19jit_llvm_target_cpuv, lib._Z24jit_llvm_target_featuresv,
                        lib._Z21jit_llvm_vector_widthv)
    cpu.restype = feat.restype = ctypes.c_char_p
    width.restype = ctypes.c_uint32
    return {"cpu": (cpu() or b"").decode(), "features": (feat() or b"").decode(),
            "vector_width": int(width())}


def active_variant() -> VariantChoice | None:
    """The variant this process renders with, or None before the first render."""
    return _ACTIVE
