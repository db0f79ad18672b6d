"""Float tolerances named for their cause (issue: same numbers on every machine).

A value that passes through a library that picks its machine code by CPU at run time can
differ in its last bits from one machine to the next, so tests compare such values within
one of these and say which. Exact equality stays only where the path is integers or plain
scalar IEEE arithmetic that no dispatch changes, and the test says so.

- OpenCV's float32 kernels go through Intel IPP, whose code path (sse42, avx2, avx512) is
  chosen by the CPU (``OPENCV_IPP``): matchTemplate's scores, and the sub-pixel peaks fitted
  to them, differ by a few float32 ulps (measured: 2.0 with sse42, 1.9999998 with avx2).
- NumPy's dispatched SIMD loops (sum, exp, sin, ...) and OpenBLAS's kernels differ by a few
  float64 ulps between AVX2 and AVX-512 machines; pocketfft's likewise.
- numba and Dr.Jit compile for the host CPU (FMA contraction, vector width): a few ulps of
  the working precision per operation.
"""

import numpy as np

F32_EPS = float(np.finfo(np.float32).eps)
F64_EPS = float(np.finfo(np.float64).eps)

OPENCV_F32 = {"rtol": 8 * F32_EPS, "atol": 8 * F32_EPS}
"""A float32 result of OpenCV (IPP's dispatch): 8 float32 ulps, relative and near zero."""

SIMD_F64 = {"rtol": 64 * F64_EPS, "atol": 0.0}
"""A float64 result of NumPy's SIMD loops, BLAS or FFTs: 64 ulps (sums of up to ~1e3 terms)."""

JIT_F32 = {"rtol": 16 * F32_EPS, "atol": 0.0}
"""A float32 result of a Dr.Jit kernel (LLVM target, vector width, FMA): 16 float32 ulps."""
