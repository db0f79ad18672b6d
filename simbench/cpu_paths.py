"""Other CPUs' code paths on this machine: named sets of the switches that pick them.

The numbers simbench produces pass through libraries that choose their machine code by CPU
at run time, so one commit can give other last bits on another machine:

- OpenCV: Intel IPP's code path (``OPENCV_IPP``: ``sse42``, ``avx2``, ``avx512``,
  ``disabled``) and OpenCV's own dispatched kernels (``OPENCV_CPU_DISABLE``, the names of
  ``cv2.getCPUFeaturesLine()``);
- NumPy's dispatched SIMD loops (``NPY_DISABLE_CPU_FEATURES``, the names of
  ``numpy._core._multiarray_umath.__cpu_dispatch__``) and OpenBLAS's kernels
  (``OPENBLAS_CORETYPE``: ``Nehalem``, ``Haswell``, ``SkylakeX``, ...);
- numba's LLVM target (``NUMBA_CPU_NAME``, ``NUMBA_CPU_FEATURES``);
- Dr.Jit's LLVM backend, which compiles Mitsuba's kernels for the host's CPU and vector width
  (8 lanes on AVX2, 16 on AVX-512). It has no environment variable of its own: simbench reads
  ``SIMBENCH_LLVM_TARGET`` = ``"CPU;FEATURES;WIDTH"`` and applies it when it sets Mitsuba's
  variant (``render.variant.apply_llvm_target``).

Each switch can only take a path the CPU has: these profiles go *down* (fewer features),
never up. All are read when their library loads, so a profile is applied to a new process:
``python -m simbench.cpu_paths sse42 -- COMMAND ...`` (or ``env_for(name)``). What no switch
reaches: Embree's ray/triangle code (Mitsuba's CPU ray tracing; its AVX2 and AVX-512 paths
round differently near edges) and MuJoCo's own SIMD; the tolerances of tests and of
``simbench regress`` cover those (docs/DESIGN.md, "Same numbers on every machine").
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

LLVM_TARGET_ENV = "SIMBENCH_LLVM_TARGET"
"""``"CPU;FEATURES;WIDTH"`` for Dr.Jit's LLVM backend (an LLVM CPU name, an LLVM feature
string, lanes per vector); empty fields keep Dr.Jit's own choice."""

_AVX512_NPY = "X86_V4 AVX512_ICL AVX512_SPR"
_AVX512_CV = "AVX512-SKX,AVX512-CLX,AVX512-CNL,AVX512-ICL"
_AVX512_LLVM = "-avx512f,-avx512cd,-avx512bw,-avx512dq,-avx512vl,-avx512vnni,-avx512bf16,-avx512fp16"


@dataclass(frozen=True)
class CpuPath:
    """One emulated CPU: the environment that makes each library take that CPU's path.

    name: registry key; about: what kind of machine it stands for; env: variables to set.
    """

    name: str
    about: str
    env: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "env", MappingProxyType(dict(self.env)))


CPU_PATHS: Mapping[str, CpuPath] = MappingProxyType({p.name: p for p in (
    CpuPath("native", "this machine's own dispatch (nothing set)"),
    CpuPath("avx2", "an AVX2 machine without AVX-512 (e.g. AMD Zen 1-3, Intel Haswell-Comet "
            "Lake); on such a machine it is the native path", {
                "OPENCV_IPP": "avx2",
                "OPENCV_CPU_DISABLE": _AVX512_CV,
                "NPY_DISABLE_CPU_FEATURES": _AVX512_NPY,
                "OPENBLAS_CORETYPE": "Haswell",
                "NUMBA_CPU_NAME": "haswell",
                LLVM_TARGET_ENV: f"haswell;{_AVX512_LLVM};8",
            }),
    CpuPath("wide16", "an AVX-512 machine's 16-lane kernels (Dr.Jit) on this CPU's own "
            "instructions; the other libraries native", {LLVM_TARGET_ENV: ";;16"}),
    CpuPath("sse42", "an SSE4.2 machine's kernels for OpenCV, IPP, NumPy, OpenBLAS and numba; "
            "Dr.Jit at 4 lanes (Dr.Jit's LLVM kernels need FMA: '-fma' aborts with 'a global "
            "offset table was generated', so it keeps this CPU's features)", {
                "OPENCV_IPP": "sse42",
                "OPENCV_CPU_DISABLE": "AVX,FP16,AVX2,AVX_VNNI,FMA3," + _AVX512_CV,
                "NPY_DISABLE_CPU_FEATURES": "X86_V3 " + _AVX512_NPY,
                "OPENBLAS_CORETYPE": "Nehalem",
                "NUMBA_CPU_NAME": "nehalem",
                LLVM_TARGET_ENV: f";{_AVX512_LLVM};4",
            }),
)})
"""The emulated paths, by name."""


SWITCHES = tuple(sorted({k for p in CPU_PATHS.values() for k in p.env}))
"""Every environment variable a path sets."""


def get(name: str) -> CpuPath:
    """The path called ``name``; ValueError naming the choices otherwise."""
    try:
        return CPU_PATHS[name]
    except KeyError:
        raise ValueError(f"cpu path: must be one of {', '.join(CPU_PATHS)}, got {name!r}") from None


def env_for(name: str, base: Mapping[str, str] | None = None) -> dict[str, str]:
    """``base`` (default: os.environ) with every switch of another path removed and those of
    path ``name`` set (so ``native`` is the machine's own dispatch even from inside a path)."""
    path = get(name)
    out = {k: v for k, v in (os.environ if base is None else base).items() if k not in SWITCHES}
    out.update(path.env)
    if "OPENCV_CPU_DISABLE" in out:  # OpenCV warns at import of every feature the CPU lacks
        have = cpu_info()[1]
        keep = [f for f in out["OPENCV_CPU_DISABLE"].split(",")
                if have is None or _OPENCV_FLAG.get(f, "") in have]
        out["OPENCV_CPU_DISABLE"] = ",".join(keep)
        if not keep:
            del out["OPENCV_CPU_DISABLE"]
    return out


_OPENCV_FLAG = {"AVX": "avx", "FP16": "f16c", "AVX2": "avx2", "FMA3": "fma", "AVX_VNNI": "avx_vnni",
                "AVX512-SKX": "avx512f", "AVX512-CLX": "avx512_vnni", "AVX512-CNL": "avx512ifma",
                "AVX512-ICL": "avx512_vbmi2"}
"""OpenCV's feature names -> the /proc/cpuinfo flag that says the CPU has it."""


def cpu_info() -> tuple[str, set[str] | None]:
    """(model name, flags) of the CPU from /proc/cpuinfo; ('', None) where it cannot be read."""
    model, flags = "", None
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                key, _, val = line.partition(":")
                if key.strip() == "model name" and not model:
                    model = val.strip()
                elif key.strip() == "flags" and flags is None:
                    flags = set(val.split())
    except OSError:
        pass
    return model, flags


def parse_llvm_target(text: str) -> tuple[str, str, int]:
    """``"CPU;FEATURES;WIDTH"`` -> (cpu, features, width); '' / 0 for empty fields.
    ValueError naming SIMBENCH_LLVM_TARGET and the form if malformed."""
    parts = text.split(";")
    if len(parts) != 3 or (parts[2] and not parts[2].isdigit()) or \
            (parts[2] and int(parts[2]) not in (1, 2, 4, 8, 16, 32)):
        raise ValueError(f"{LLVM_TARGET_ENV}: must be 'CPU;FEATURES;WIDTH' with WIDTH one of "
                         f"1, 2, 4, 8, 16, 32 (or empty), got {text!r}")
    return parts[0], parts[1], int(parts[2] or 0)


def main(argv: list[str] | None = None) -> int:
    """``python -m simbench.cpu_paths NAME -- COMMAND ...``: run COMMAND on path NAME."""
    argv = sys.argv[1:] if argv is None else argv
    if "--" in argv:
        i = argv.index("--")
        names, cmd = argv[:i], argv[i + 1:]
    else:
        names, cmd = argv[:1], argv[1:]
    if len(names) != 1 or not cmd:
        print("usage: python -m simbench.cpu_paths {" + ",".join(CPU_PATHS) + "} -- COMMAND ...",
              file=sys.stderr)
        return 2
    try:
        env = env_for(names[0])
    except ValueError as err:
        print(f"simbench.cpu_paths: {err}", file=sys.stderr)
        return 2
    os.execvpe(cmd[0], cmd, env)
    return 0  # pragma: no cover - exec does not return


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
