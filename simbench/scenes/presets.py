"""Named, versioned scenarios calibrated to the paper's Table III: ``pool-v2``, ``harbor-v2``
(and the earlier ``pool-v1``, ``harbor-v1``).

The version changes whenever the meaning changes, so a table can cite an exact scenario;
``pool`` and ``harbor`` name the latest version.

v2 (every motion has a physical source; the Cummins hull model of cummins.py):
- waves: JONSWAP sea realised from the case seed, linear excitation per component;
- propulsion: the boat under way at the paper's 13.51 cm/s (twin stern thrusters, speed and
  heading control, propulsion.py); in the pool it shuttles between the walls of a 6.5 m pool;
- wind (harbor): a Froya-spectrum wind on the hull's and camera's windage (wind.py);
- propeller pulsation at the 2.5 Hz shaft rate shaking the hull and the sprung camera mast
  (disturbance.PropellerVibration, usv_g.MountSpring): the 2-3 Hz "typical frequency" as
  real motion of the IMU and the camera, no vibration added to the accelerometer alone;
- imu_tilt: as v1.

v1 (the pressure-integration model, HydroConfig(model='pressure'), kept for citing old
results). What each term explains:
- waves: JONSWAP sea (Hs, Tp, direction) realised from the case seed (heave, roll, pitch);
- gusts: slow roll/pitch torque (harbor: 2-3 deg of roll and pitch with ~0.5 cm of heave,
  which linear waves on this hull cannot give together);
- vibration: band-limited accelerometer vibration at 2.5 Hz (propulsion / mount), the only
  source of the paper's 2-3 Hz "typical frequency" (the hull's heave resonance is 1.07 Hz);
- imu_tilt: the IMU sits in the camera housing, tilted with the camera: the paper's mean X
  and Y readings (sea 1.07 / -0.46, pool 0.73 / -0.37 m/s^2) are gravity seen at
  asin(X / g) = 6.3 / 4.3 deg of pitch and asin(Y / g) = -2.7 / -2.2 deg of roll.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from simbench.errors import ConfigError
from simbench.plugins import Registry
from simbench.wave import Spectrum

from .disturbance import Gusts, HeadingHold, PropellerVibration
from .hydro import HydroConfig
from .imu import STANDARD_GRAVITY, Z_DOWN_AXES, ImuModel, ImuNoise, Vibration
from .propulsion import Pool, Propulsion
from .usv_g import Mount, MountSpring
from .wind import Wind, WindLoad


CALIBRATED_ACCEL_BIAS = 0.05
"""Turn-on accelerometer bias std (m/s^2) after a user calibration of the D435i IMU: the
paper's mean readings (Z -9.68 / -9.70) leave no room for the BMI055's raw +-70 mg."""


@dataclass(frozen=True)
class Preset:
    """A scenario. Lengths in m, times in s, angles in rad.

    hs, tp, gamma, direction: the JONSWAP sea; water_depth: None = deep; gusts: slow torque
    or None (v1); vibration: accelerometer-only vibration or None (v1); imu_tilt: (roll,
    pitch) of the IMU against the body; mount: camera mount (v2: on a sprung mast);
    paper_row: the Table III scenario it is calibrated to; hydro: the hull model; wind,
    propeller, propulsion: the physical disturbances of v2 (FloatingHull's wind, vibration
    and propulsion), or None.
    """

    name: str
    hs: float
    tp: float
    gamma: float = 3.3
    direction: float = 0.0
    water_depth: float | None = None
    gusts: Gusts | None = None
    vibration: Vibration | None = None
    imu_tilt: tuple[float, float] = (0.0, 0.0)
    mount: Mount = field(default_factory=Mount)
    paper_row: str = "pool"
    accel_bias_std: float = CALIBRATED_ACCEL_BIAS
    heading_hold: HeadingHold | None = field(default_factory=HeadingHold)
    hydro: HydroConfig = field(default_factory=HydroConfig)
    wind: WindLoad | None = None
    propeller: PropellerVibration | None = None
    propulsion: Propulsion | None = None

    def hull_kwargs(self) -> dict:
        """FloatingHull keyword arguments of this scenario (all but the waves, seed, pose)."""
        return {"mount": self.mount, "hydro": self.hydro, "disturbance": self.gusts,
                "heading_hold": self.heading_hold, "wind": self.wind, "vibration": self.propeller,
                "propulsion": self.propulsion}

    @property
    def spectrum(self) -> Spectrum:
        return Spectrum.jonswap(self.hs, self.tp, self.gamma, mean_direction=self.direction)

    def imu_axes(self) -> np.ndarray:
        """Sensor-from-site rotation: the paper's z-down axes, tilted by imu_tilt, chosen so
        that the level boat at rest reads +g sin(pitch) on X and +g sin(roll) on Y, as the
        paper's X / Y means do (in B, the sensor's x axis is tilted up by the pitch)."""
        roll, pitch = self.imu_tilt
        cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
        ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
        rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
        return np.array(Z_DOWN_AXES) @ ry @ rx

    def imu_model(self, noise: ImuNoise | None = None) -> ImuModel:
        """The D435i IMU of this scenario (its vibration replaces ``noise``'s)."""
        noise = replace(noise or ImuNoise(accel_bias_std=self.accel_bias_std),
                        vibration=self.vibration)
        return ImuModel(noise=noise, axes=self.imu_axes())


def _tilt(x_mean: float, y_mean: float) -> tuple[float, float]:
    return (math.asin(y_mean / STANDARD_GRAVITY), math.asin(x_mean / STANDARD_GRAVITY))


PAPER_SPEED_MPS = 0.1351  # "the USV speed is 13.51 cm/s in our experiments"
_PRESSURE = HydroConfig(model="pressure")
_MAST = Mount(pitch_rad=math.radians(25.0), spring=MountSpring())

PRESETS = {
    "pool-v1": Preset(
        name="pool-v1", hs=0.040, tp=1.8, direction=math.radians(65.0), water_depth=0.4,
        vibration=Vibration(rms=0.08, centre_hz=2.5, bandwidth_hz=0.4),
        imu_tilt=_tilt(0.73, -0.37), mount=Mount(pitch_rad=math.radians(25.0)), paper_row="pool",
        hydro=_PRESSURE),
    "harbor-v1": Preset(
        name="harbor-v1", hs=0.003, tp=2.0, direction=math.radians(45.0),
        gusts=Gusts(roll_torque_rms=0.55, pitch_torque_rms=1.4),
        vibration=Vibration(rms=0.05, centre_hz=2.5, bandwidth_hz=0.4),
        imu_tilt=_tilt(1.07, -0.46), mount=Mount(pitch_rad=math.radians(25.0)), paper_row="sea",
        hydro=_PRESSURE),
    "pool-v2": Preset(  # Hs 3 cm: the Cummins hull's heave resonance (1.07 Hz) is right now
        name="pool-v2", hs=0.030, tp=1.8, direction=math.radians(65.0), water_depth=0.4,
        imu_tilt=_tilt(0.73, -0.37), mount=_MAST, paper_row="pool", heading_hold=None,
        propeller=PropellerVibration(),
        propulsion=Propulsion(speed_mps=PAPER_SPEED_MPS, guidance="shuttle", pool=Pool())),
    "harbor-v2": Preset(
        name="harbor-v2", hs=0.003, tp=2.0, direction=math.radians(45.0),
        imu_tilt=_tilt(1.07, -0.46), mount=_MAST, paper_row="sea", heading_hold=None,
        wind=WindLoad(Wind(mean_speed_mps=3.0, direction_rad=math.radians(90.0))),
        propeller=PropellerVibration(),
        propulsion=Propulsion(speed_mps=PAPER_SPEED_MPS, lookahead_m=math.inf)),
}
ALIASES = {"pool": "pool-v2", "harbor": "harbor-v2"}
PRESET = Registry("preset", "simbench.presets", "a simbench.scenes.presets.Preset",
                  {**PRESETS, **{alias: PRESETS[key] for alias, key in ALIASES.items()}})
"""Every preset a config can name: the versioned built-ins, their aliases, and any a package
registers in the entry-point group ``simbench.presets`` (``name = "module:PRESET_OBJECT"``)."""


def get_preset(name: str) -> Preset:
    """The preset called ``name`` (a versioned name, an alias or a registered one);
    ConfigError otherwise."""
    preset = PRESET.get(name)
    if not isinstance(preset, Preset):
        raise ConfigError(f"preset: {name!r} is not a Preset; expected {PRESET.contract}")
    return preset
