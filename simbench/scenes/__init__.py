"""scenes layer (docs/DESIGN.md, "Layers"): the USV-G hull floating in a wave field.

`Hull` (box-hull geometry and hydrostatics, paper Table I) -> `hydro_coefficients` (capytaine
added mass and radiation damping, cached; the default hull's ship in usv_g_bem.json) ->
`FloatingHull` (usv_g.xml in MuJoCo with the wave-force kernel of hydro.py) ->
`FloatingHull.run(duration_s) -> Trajectory` (true pose, velocity, heave, IMU and camera
site samples). Frames: W (z up, z = 0 mean water level), B (x forward, y left, z up, origin
at the waterplane centre at rest). `ImuModel` (BMI055-grade D435i IMU) and the presets
(`get_preset("pool")`, `get_preset("harbor")`, versioned pool-v2 / harbor-v2 and v1). mujoco and
capytaine are imported only when used.
"""

from simbench.scenes.bem import HydroCoefficients, hydro_coefficients
from simbench.scenes.floating import FloatingHull, InitialPose, Trajectory
from simbench.scenes.hull import Hull
from simbench.scenes.hydro import HydroConfig
from simbench.scenes.imu import ImuModel, ImuStreams
from simbench.scenes.presets import PRESETS, Preset, get_preset
from simbench.scenes.usv_g import Mount

__all__ = [
    "FloatingHull",
    "Hull",
    "HydroCoefficients",
    "HydroConfig",
    "ImuModel",
    "ImuStreams",
    "InitialPose",
    "Mount",
    "PRESETS",
    "Preset",
    "Trajectory",
    "get_preset",
    "hydro_coefficients",
]
