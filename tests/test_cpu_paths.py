"""Emulated CPU paths (simbench.cpu_paths) really move each library onto the path they name,
and the provenance a baseline records reads those paths back."""

import json
import subprocess
import sys

import pytest

from simbench import cpu_paths
from simbench.bench import provenance

from .render.conftest import need_mitsuba

PROBE = "import json; from simbench.bench.provenance import machine; print(json.dumps(machine()))"


def _machine_on(path: str, extra: dict | None = None) -> dict:
    env = cpu_paths.env_for(path)
    env.update(extra or {})
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True,
                         timeout=300, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_every_path_names_known_switches_and_a_bad_name_is_one_line():
    assert "native" in cpu_paths.CPU_PATHS and not cpu_paths.get("native").env
    for p in cpu_paths.CPU_PATHS.values():
        assert set(p.env) <= set(cpu_paths.SWITCHES)
        if cpu_paths.LLVM_TARGET_ENV in p.env:
            cpu_paths.parse_llvm_target(p.env[cpu_paths.LLVM_TARGET_ENV])
    with pytest.raises(ValueError, match="must be one of native"):
        cpu_paths.get("avx1024")
    assert cpu_paths.env_for("sse42", {})["OPENCV_IPP"] == "sse42"


def test_llvm_target_text():
    assert cpu_paths.parse_llvm_target(";;16") == ("", "", 16)
    assert cpu_paths.parse_llvm_target("haswell;-avx512f;8") == ("haswell", "-avx512f", 8)
    for bad in ("haswell", ";;3", ";;wide", "a;b;4;5"):
        with pytest.raises(ValueError, match="SIMBENCH_LLVM_TARGET"):
            cpu_paths.parse_llvm_target(bad)


def test_cli_wrapper_runs_the_command_on_the_path():
    run = subprocess.run([sys.executable, "-m", "simbench.cpu_paths", "sse42", "--", sys.executable,
                          "-c", "import os; print(os.environ['OPENCV_IPP'])"],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0 and run.stdout.strip() == "sse42"
    bad = subprocess.run([sys.executable, "-m", "simbench.cpu_paths", "nope", "--", "true"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


def test_sse42_path_moves_opencv_numpy_openblas_and_numba():
    pytest.importorskip("cv2")
    pytest.importorskip("numba")
    here = _machine_on("native")
    down = _machine_on("sse42")
    assert "SSE4.2" in down["opencv_ipp"] or down["opencv_ipp"] == "disabled"
    assert "*AVX2?" in down["opencv_dispatch"] or "AVX2" not in down["opencv_dispatch"]
    assert "X86_V3" not in down["numpy_simd"].split()
    assert down.get("openblas_core", "Nehalem") == "Nehalem"
    assert down["numba_cpu"] == "nehalem"
    assert down["switches"]["OPENCV_IPP"] == "sse42" and here["switches"] == {}
    assert provenance.differences({"machine": here}, {"machine": down})


def test_drjit_compiles_for_the_vector_width_asked():
    need_mitsuba()
    from simbench.render.variant import choose_variant

    if not choose_variant().name.startswith("llvm"):
        pytest.skip("Dr.Jit's LLVM backend is not in use here")
    assert _machine_on("wide16")["drjit_vector_width"] == 16
    assert _machine_on("sse42")["drjit_vector_width"] == 4


def test_stack_and_differences():
    got = provenance.stack()
    from importlib import metadata

    assert got["numpy"] == metadata.version("numpy") and set(got) == set(provenance.STACK)
    a = {"stack": {"numpy": "2.4.6", "mujoco": "4.0.1"}, "machine": {"isa": "avx512f"}}
    b = {"stack": {"numpy": "2.4.6", "mujoco": "4.2.0"}, "machine": {"isa": "avx2", "cpu": "EPYC"}}
    assert provenance.differences(a, b) == ["stack.mujoco: 4.0.1 -> 4.2.0",
                                            "machine.cpu: - -> EPYC", "machine.isa: avx512f -> avx2"]
    assert provenance.differences(a, a) == []
