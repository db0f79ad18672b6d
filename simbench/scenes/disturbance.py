"""Slow disturbances that linear waves on this hull do not produce: wind gusts and uneven
thrust rocking the boat in roll and pitch (the harbor row of Table III: 2-3 deg of roll and
pitch with only half a centimetre of heave).

A ``Gusts`` disturbance is band-limited Gaussian torque about the body x (roll) and y
(pitch) axes, flat in its band, scaled to the given RMS, deterministic from a seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Gusts:
    """Band-limited torque. roll_torque_rms, pitch_torque_rms: N m RMS about body x and y;
    band_hz: (low, high) of the flat spectrum (Hz)."""

    roll_torque_rms: float = 0.0
    pitch_torque_rms: float = 0.0
    band_hz: tuple[float, float] = (0.05, 0.5)

    def __post_init__(self) -> None:
        if self.roll_torque_rms < 0 or self.pitch_torque_rms < 0:
            raise ValueError("roll_torque_rms and pitch_torque_rms must be >= 0 N m")
        lo, hi = self.band_hz
        if not 0 < lo < hi:
            raise ValueError(f"band_hz must satisfy 0 < low < high, got {self.band_hz}")

    def torques(self, n: int, dt: float, seed) -> np.ndarray:
        """(n, 2) roll and pitch torques (N m, body axes) at steps of dt (s)."""
        rng = np.random.default_rng(seed)
        f = np.fft.rfftfreq(n, dt)
        band = (f >= self.band_hz[0]) & (f <= self.band_hz[1])
        out = np.zeros((n, 2))
        for k, rms in enumerate((self.roll_torque_rms, self.pitch_torque_rms)):
            spec = (rng.normal(size=f.size) + 1j * rng.normal(size=f.size)) * band
            x = np.fft.irfft(spec, n)
            std = x.std()
            out[:, k] = x * (rms / std) if std > 0 and rms > 0 else 0.0
        return out


@dataclass(frozen=True)
class HeadingHold:
    """The USV's differential thrust holding its heading: a PD yaw torque (N m) about W z,
    -kp * (yaw - yaw0) - kd * yaw_rate. Without it, wave drift moments spin the free hull
    (tens of degrees a minute), which the paper's few degrees of yaw (Table III) rule out.
    kp in N m/rad, kd in N m s/rad; defaults give a ~0.2 Hz, 0.7-damped heading loop."""

    kp: float = 3.4
    kd: float = 3.8

    def __post_init__(self) -> None:
        if self.kp < 0 or self.kd < 0:
            raise ValueError("kp and kd must be >= 0")

    def torque(self, rot: np.ndarray, omega_body: np.ndarray, yaw0: float) -> np.ndarray:
        """Generalized torque (3,) on the free joint's rotational dofs (body frame)."""
        yaw = np.arctan2(rot[1, 0], rot[0, 0])
        err = (yaw - yaw0 + np.pi) % (2 * np.pi) - np.pi
        rate = (rot @ omega_body)[2]
        return rot[2] * (-self.kp * err - self.kd * rate)
