"""simbench: a simulation test bench for USV stereo obstacle detection through the water surface.

Layers (docs/DESIGN.md, "Layers"): ``wave`` (sea spectra and wave fields), ``scenes`` (hull in
MuJoCo, IMU, obstacle layouts), ``render`` (Mitsuba 3 stereo through water), ``algorithms``
(the paper's methods, pure numpy) and ``bench`` (experiments, scoring, datasets).
Importing ``simbench`` imports none of the heavy back ends.

It sets ``OPENBLAS_NUM_THREADS=1`` unless the environment already says otherwise (it must be
set before NumPy loads OpenBLAS, so it only takes effect when simbench is imported first, as
the ``simbench`` command does). Our BLAS work is small products (3x3 rotations of point
arrays, the wave grid's 64-component sums) between Mitsuba's and numba's threaded kernels;
OpenBLAS's own threads then spin against them: the same product ran 6 -> 160 ms, and a
4-frame dataset took 31.9 s of rendering + truth against 24.9 s with one BLAS thread
(measured on 2 cores). Set the variable yourself (e.g. for a big capytaine solve) to override.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

__version__ = "0.1.0"

MAX_SEED = 2**32 - 1
"""The largest seed a config or the CLI takes (NumPy's legacy seeds and numba's are 32-bit)."""
