"""The paper's algorithms and better ones, on numpy arrays only.

Nothing here imports ``simbench.wave``, ``scenes`` or ``render``: these functions run on
real camera and IMU data as well as on simulated data.
"""

N_WATER = 1.333
"""Refractive index of water used by the simulators (the paper's replication keeps 1.33)."""
